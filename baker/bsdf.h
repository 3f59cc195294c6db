// Reflection models of DESIGN.md (Lambertian, normalised modified Phong, perfect mirror): evaluation and sampling.
#pragma once

#include <numbers>

#include "scene.h"

namespace shbake {

/// Directions point away from the surface; n is the shading normal turned to the side of wi.
/// f(wi, wo) = Kd / pi + Ks (Ns + 2) / (2 pi) max(0, wo . reflect(wi, n))^Ns for wo on n's side,
/// 0 below it. A mirror's f is a delta and evaluates to 0 here.
Vec3 bsdf_eval(const Reflectance& m, const Vec3& n, const Vec3& wi, const Vec3& wo);

/// What bsdf_eval gives a material without Phong lobe or mirror toward the side of its normal: Kd / pi.
inline Vec3 diffuse_bsdf(const Vec3& kd) { return kd * (1.0 / std::numbers::pi); }

struct BsdfSample {
  Vec3 wo{0.0};
  Vec3 weight{0.0};  // f cos(theta_o) / pdf, or Ks for a mirror
  bool delta = false;
  bool valid = false;  // false: the sample was absorbed (went below the horizon)
};

/// Samples wo from the mixture (p_d cosine lobe + p_s Phong lobe about the mirror direction),
/// p_d : p_s = mean(Kd) : mean(Ks), and returns its weight f cos / pdf with the mixture pdf.
BsdfSample bsdf_sample(const Reflectance& m, const Vec3& n, const Vec3& wi, double u_lobe, double u1, double u2);

/// The mixture pdf of bsdf_sample (solid angle measure); 0 for a mirror.
double bsdf_pdf(const Reflectance& m, const Vec3& n, const Vec3& wi, const Vec3& wo);

}  // namespace shbake
