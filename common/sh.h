// Real spherical harmonics in shbake's convention: basis evaluation, indexing and zonal lobes.
//
// The convention (DESIGN.md, "Spherical harmonics convention") is the contract between the baker,
// the viewer and every tool that reads our files:
//   - real, orthonormal on the unit sphere: integral of Y_i Y_j over the sphere = delta_ij;
//   - index k = l (l + 1) + m, 0 <= l <= L, -l <= m <= l, so (L + 1)^2 coefficients per channel;
//   - no Condon-Shortley phase;
//   - world-space directions, theta measured from +z, phi from +x toward +y, hence
//       Y_00 = 1 / (2 sqrt(pi)),  Y_1,-1 = c y,  Y_1,0 = c z,  Y_1,1 = c x,  c = sqrt(3 / (4 pi));
//   - for m > 0:  Y_lm = sqrt(2) N_lm P_l^m(cos theta) cos(m phi),
//     for m < 0:  Y_lm = sqrt(2) N_l|m| P_l^|m|(cos theta) sin(|m| phi),
//     with N_lm = sqrt((2l + 1) / (4 pi) (l - m)! / (l + m)!).
// A constant radiance L over the sphere therefore has C_0 = 2 sqrt(pi) L and nothing else.
#pragma once

#include <cmath>
#include <numbers>
#include <span>
#include <vector>

namespace shbake {

/// Highest SH order the library supports (tested up to this band).
inline constexpr int kMaxShOrder = 64;

/// Number of coefficients per colour channel for order L: (L + 1)^2.
constexpr int sh_count(int order) { return (order + 1) * (order + 1); }
/// Flat index of (l, m): l (l + 1) + m.
constexpr int sh_index(int l, int m) { return l * (l + 1) + m; }
/// Band l of flat index k.
inline int sh_band(int k) { return static_cast<int>(std::floor(std::sqrt(static_cast<double>(k)) + 1e-9)); }

/// Y_00 = 1 / (2 sqrt(pi)).
inline constexpr double kY00 = 0.28209479177387814347;
/// 2 sqrt(pi) = 1 / Y_00: the C_0 of a constant 1 (a constant radiance L has C_0 = 2 sqrt(pi) L).
inline constexpr double kTwoSqrtPi = 3.5449077018110318;

/// The highest band holding a nonzero coefficient of one point's `count` coefficients of RGB
/// (rgb[3 k + c]); 0 if none: the band the files store a point up to (sh_ply.h, sh_vdb.h).
inline int highest_nonzero_band(const float* rgb, int count) {
  for (int k = count - 1; k > 0; --k)
    if (rgb[3 * k] != 0 || rgb[3 * k + 1] != 0 || rgb[3 * k + 2] != 0) return sh_band(k);
  return 0;
}

/// Evaluates every Y_k(w), k < (order + 1)^2, at the unit direction (x, y, z) into out.
///
/// Method: the fully normalised associated Legendre functions divided by sin^m(theta),
/// pbar_lm(z) = N_lm P_l^m(z) / s^m with s = sin(theta), follow the stable three-term recurrences
///   pbar_mm     = sqrt((2m + 1) / (2m)) pbar_{m-1,m-1},              pbar_00 = 1 / sqrt(4 pi)
///   pbar_{m+1,m} = sqrt(2m + 3) z pbar_mm
///   pbar_lm     = a_lm (z pbar_{l-1,m} - b_lm pbar_{l-2,m}),
///     a_lm = sqrt((4 l^2 - 1) / (l^2 - m^2)),  b_lm = sqrt(((l - 1)^2 - m^2) / (4 (l - 1)^2 - 1)),
/// and s^m cos(m phi), s^m sin(m phi) are the real and imaginary parts of (x + i y)^m. No factorial
/// and no trigonometric call is needed, and nothing divides by s, so the poles are exact.
/// (The recurrence is the standard one, e.g. Press et al., Numerical Recipes 3rd ed., section 6.7.)
void sh_eval(int order, double x, double y, double z, std::span<double> out);

/// Convenience overload returning a new vector.
std::vector<double> sh_eval(int order, double x, double y, double z);

/// Zonal factors a_l, l = 0..order, of the normalised clamped cosine-power lobe
/// h(t) = (n + 1) / (2 pi) max(0, t)^n, such that its SH coefficients about the axis a are
/// C_lm = a_l Y_lm(a) (Funk-Hecke: a_l = 2 pi integral_{-1}^{1} h(t) P_l(t) dt).
/// Closed form: a_0 = 1, a_1 = (n + 1) / (n + 2), a_l = a_{l-2} (n - l + 2) / (n + l + 1).
std::vector<double> cosine_power_lobe_factors(double n, int order);

/// The last band d from which on a lobe with zonal factors a (l = 0..a.size() - 1) weights only
/// even bands: the smallest even d >= 2 such that a_l is exactly zero for every odd l > d, or the
/// last band where there is none. A reader of the lobe's bands can then visit 0..d and the even
/// bands above d and skip nothing it needs. Exact zeros arise for an odd integer exponent n of
/// cosine_power_lobe_factors: the recurrence's factor n - l + 2 vanishes at l = n + 2, and every
/// odd band after it carries that zero (n = 1, the clamped cosine, gives d = 2).
int even_bands_above(const std::vector<double>& a);

/// Zonal factors of the clamped cosine max(0, t) (the irradiance kernel, not normalised):
/// A_0 = pi, A_1 = 2 pi / 3, A_2 = pi / 4, A_l = 0 for odd l > 1 (Ramamoorthi and Hanrahan 2001).
std::vector<double> clamped_cosine_factors(int order);

/// Relative L2 error ||f_L - h|| / ||h|| of the Phong lobe h(t) = (n + 2) / (2 pi) max(0, t)^n (the
/// lobe a Phong vertex stores, lobe_projector.h) truncated to bands 0..order. By Parseval, with the
/// lobe's zonal factors g_l = (n + 2) / (n + 1) a_l(n), the kept energy is
/// sum_l g_l^2 (2l + 1) / (4 pi) of the exact integral of h^2, 2 pi ((n + 2) / (2 pi))^2 / (2n + 1).
double phong_truncation_error(double n, int order);

/// The lowest SH order whose truncation of a Phong lobe of exponent n has at most `tolerance`
/// relative L2 error (phong_truncation_error), capped at max_order. For n >= 10 this is about
/// 3 sqrt(n) at 1% (DESIGN.md); below, the kink of max(0, t)^n at the horizon needs more
/// (n = 1: order 14 for 1%, Bands.PhongKeepsTheLowestOrderWithinOnePercentOfItsLobe).
int phong_bands_needed(double n, int max_order, double tolerance = 0.01);

}  // namespace shbake
