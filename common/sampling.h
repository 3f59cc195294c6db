// Sampling warps and orthonormal frames: the square-to-sphere maps the estimators use, with their pdfs.
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>

#include "vec3.h"

namespace shbake {

/// An orthonormal frame (t, b, n) around the unit vector n (Duff et al. 2017, "Building an
/// orthonormal basis, revisited": branchless and continuous except at n.z = -1's sign flip).
struct Frame {
  Vec3 t, b, n;
  explicit Frame(const Vec3& normal) : n(normal) {
    const double sign = std::copysign(1.0, n.z);
    const double a = -1.0 / (sign + n.z);
    const double bb = n.x * n.y * a;
    t = Vec3(1.0 + sign * n.x * n.x * a, sign * bb, -sign * n.x);
    b = Vec3(bb, sign + n.y * n.y * a, -n.y);
  }
  Vec3 to_world(const Vec3& v) const { return v.x * t + v.y * b + v.z * n; }
};

/// Cosine-weighted direction about +z: pdf = cos(theta) / pi.
inline Vec3 sample_cosine_hemisphere(double u1, double u2) {
  const double r = std::sqrt(u1);
  const double phi = 2.0 * std::numbers::pi * u2;
  return Vec3(r * std::cos(phi), r * std::sin(phi), std::sqrt(std::max(0.0, 1.0 - u1)));
}
inline double cosine_hemisphere_pdf(double cos_theta) { return cos_theta > 0 ? cos_theta / std::numbers::pi : 0.0; }

/// Direction about +z distributed as (n + 1) / (2 pi) cos^n(alpha) (the normalised Phong lobe):
/// cos(alpha) = u1^(1 / (n + 1)).
inline Vec3 sample_cosine_power(double n, double u1, double u2) {
  const double c = std::pow(u1, 1.0 / (n + 1.0));
  const double s = std::sqrt(std::max(0.0, 1.0 - c * c));
  const double phi = 2.0 * std::numbers::pi * u2;
  return Vec3(s * std::cos(phi), s * std::sin(phi), c);
}
inline double cosine_power_pdf(double n, double cos_alpha) {
  return cos_alpha > 0 ? (n + 1.0) / (2.0 * std::numbers::pi) * std::pow(cos_alpha, n) : 0.0;
}

/// Uniform point on a triangle by barycentrics (Turk 1990): returns (b1, b2), b0 = 1 - b1 - b2.
/// A direction uniform over the unit sphere (pdf 1 / (4 pi)) from two uniform numbers in [0, 1).
inline Vec3 sample_uniform_sphere(double u1, double u2) {
  const double z = 1.0 - 2.0 * u1, phi = 2.0 * std::numbers::pi * u2;
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  return Vec3(r * std::cos(phi), r * std::sin(phi), z);
}

/// The power heuristic (exponent 2) weight of a strategy of density a against one of density b for
/// the same sample (Veach 1997, section 9.2): a^2 / (a^2 + b^2), computed as 1 / (1 + (b/a)^2)
/// because a squared pdf overflows above ~1.3e154 (inf / inf = NaN) and underflows below ~1.5e-162
/// (0 / 0: two tiny pdfs lost the sample); the weight depends only on the ratio. w(a, b) + w(b, a)
/// = 1 whenever a or b is positive. 0 where a is 0 (this strategy cannot have made the sample),
/// also where b is as well, and, as the squared form gave, where either is NaN. An infinite a
/// against a finite b gets 1; two infinite densities share the sample, 1/2 each (the limit a = b).
inline double power_heuristic(double a, double b) {
  if (!(a > 0) || std::isnan(b)) return 0.0;
  if (std::isinf(a)) return std::isinf(b) ? 0.5 : 1.0;
  const double r = b / a;  // in [0, inf]; where r * r overflows the weight's limit, 0, is right
  return 1.0 / (1.0 + r * r);
}

inline glm::dvec2 sample_triangle(double u1, double u2) {
  const double su = std::sqrt(u1);
  return {1.0 - su, u2 * su};
}

/// Mirror of the direction w about the normal n (both pointing away from the surface).
inline Vec3 reflect_about(const Vec3& w, const Vec3& n) { return 2.0 * glm::dot(w, n) * n - w; }

}  // namespace shbake
