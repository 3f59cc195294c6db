// What a probe sees around it: the octahedral map of directions and the depth moments that keep probe light from passing through walls.
//
// A probe's light is valid only where the probe can see: interpolating it into a point behind a
// wall thinner than the probe spacing carries the far room's light through the wall. As in DDGI
// (Majercik et al. 2019, "Dynamic Diffuse Global Illumination with Ray-Traced Irradiance Fields"),
// each probe stores, per texel of an octahedral map of directions (Engelhardt and Dachsbacher
// 2008; Cigolle et al. 2014), the mean and the mean square of the distance to the first surface
// along the texel's directions (capped). A point at distance r from the probe in direction d is
// then weighted by Chebyshev's one-sided bound on P(distance >= r),
//     w = 1 where r <= mu, else sigma^2 / (sigma^2 + (r - mu)^2),   sigma^2 = E[d^2] - mu^2,
// cubed, as DDGI does, to darken the penumbra: a wall between the probe and the point gives r well
// past mu with a small sigma, so w is near 0. The bake stores the moments (sh_vdb.h); shview's
// volume mode (shaders/volume_mode.frag) and the tests' CPU reconstruction weight the probes with
// these same functions.
#pragma once

#include <algorithm>
#include <cmath>

#include "vec3.h"

namespace shbake {

/// The map's default resolution (texels per side) and the bake's rays per texel (a 4 x 4
/// stratified grid), and the cap on distances in voxels (a point is at most sqrt(3) voxels from any
/// of the eight probes around it; beyond the cap nothing is told apart).
inline constexpr int kVisibilityResolution = 8;
inline constexpr int kVisibilityRaysPerSide = 4;
inline constexpr double kVisibilityMaxDistanceVoxels = 2.0;
/// The point is moved this many voxels along its normal (turned toward the viewer) and toward the
/// eye before the test (DDGI's surface bias, n 0.2 + v 0.8 in its units): the surface it lies on
/// must not shadow it, and a point on the floor where a thin wall stands would otherwise sit within
/// the spread of the lit side's texels, whose rays meet the wall and the floor at nearly the same
/// distance (measured on tests/scenes/thin-wall.obj, the dark room's brightest pixel over the lit
/// room's mean: 5.2% with a normal bias of 0.2 alone, 0.04% with 0.05 and 0.3 toward the eye, 0
/// with 0.1 and 0.5).
inline constexpr double kVisibilityNormalBiasVoxels = 0.1;
inline constexpr double kVisibilityViewBiasVoxels = 0.4;
/// A probe whose weight falls below this is left out of the interpolation altogether (its light
/// would otherwise come back, however faint, when the weights are normalised).
inline constexpr double kVisibilityFloor = 1e-3;

/// The square [-1, 1]^2 of the octahedral map for a unit direction: the octahedron |x|+|y|+|z| = 1,
/// its lower half folded over the upper.
inline void octahedral_encode(const Vec3& d, double& u, double& v) {
  const double s = std::abs(d.x) + std::abs(d.y) + std::abs(d.z);
  double x = d.x / s, y = d.y / s;
  if (d.z < 0) {
    const double fx = (1.0 - std::abs(y)) * (x >= 0 ? 1.0 : -1.0), fy = (1.0 - std::abs(x)) * (y >= 0 ? 1.0 : -1.0);
    x = fx;
    y = fy;
  }
  u = x;
  v = y;
}

/// The unit direction of a point (u, v) of [-1, 1]^2: the inverse of octahedral_encode.
inline Vec3 octahedral_decode(double u, double v) {
  Vec3 d(u, v, 1.0 - std::abs(u) - std::abs(v));
  if (d.z < 0) {
    const double x = (1.0 - std::abs(v)) * (u >= 0 ? 1.0 : -1.0), y = (1.0 - std::abs(u)) * (v >= 0 ? 1.0 : -1.0);
    d.x = x;
    d.y = y;
  }
  return glm::normalize(d);
}

/// The Chebyshev weight of a point at distance r, from a texel's mean distance and mean square.
inline double chebyshev_visibility(double mean, double mean2, double r) {
  if (r <= mean) return 1.0;
  const double variance = std::max(mean2 - mean * mean, 1e-8 * mean * mean + 1e-30);
  const double d = r - mean;
  const double w = variance / (variance + d * d);
  return w * w * w;
}

/// The moments toward direction d, bilinear over the texels of one probe's map (clamped at the
/// map's edges): `moments(tx, ty, i)` gives texel (tx, ty)'s moment i (0 mean, 1 mean square).
template <class Moments>
void visibility_moments(const Vec3& d, int resolution, Moments&& moments, double& mean, double& mean2) {
  double u = 0, v = 0;
  octahedral_encode(d, u, v);
  // Texel centres at ((i + 0.5) / N) * 2 - 1.
  const double fx = std::clamp((u + 1.0) * 0.5 * resolution - 0.5, 0.0, resolution - 1.0);
  const double fy = std::clamp((v + 1.0) * 0.5 * resolution - 0.5, 0.0, resolution - 1.0);
  const int last_pair = std::max(resolution - 2, 0);  // the lower corner of the last 2x2 block
  const int x0 = std::min(int(fx), last_pair), y0 = std::min(int(fy), last_pair);
  const int x1 = std::min(x0 + 1, resolution - 1), y1 = std::min(y0 + 1, resolution - 1);
  const double ax = fx - x0, ay = fy - y0;
  double m[2];
  for (int i = 0; i < 2; ++i)
    m[i] = (1 - ay) * ((1 - ax) * moments(x0, y0, i) + ax * moments(x1, y0, i)) + ay * ((1 - ax) * moments(x0, y1, i) + ax * moments(x1, y1, i));
  mean = m[0];
  mean2 = m[1];
}

}  // namespace shbake
