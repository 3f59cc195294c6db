// Lambertian + normalised Phong + mirror. See bsdf.h.
#include "bsdf.h"

#include <cmath>

namespace shbake {

Vec3 bsdf_eval(const Reflectance& m, const Vec3& n, const Vec3& wi, const Vec3& wo) {
  if (m.mirror || glm::dot(n, wo) <= 0.0) return Vec3(0.0);
  Vec3 f = diffuse_bsdf(m.kd);
  if (m.has_phong()) {
    const double c = glm::dot(wo, reflect_about(wi, n));
    if (c > 0.0) f += m.ks * ((m.ns + 2.0) / (2.0 * std::numbers::pi) * std::pow(c, m.ns));
  }
  return f;
}

double bsdf_pdf(const Reflectance& m, const Vec3& n, const Vec3& wi, const Vec3& wo) {
  if (m.mirror) return 0.0;
  const double pd = channel_mean(m.kd), ps = m.has_phong() ? channel_mean(m.ks) : 0.0;
  if (pd + ps <= 0.0) return 0.0;
  const double cos_o = glm::dot(n, wo);
  double pdf = pd / (pd + ps) * cosine_hemisphere_pdf(cos_o);
  if (ps > 0.0) pdf += ps / (pd + ps) * cosine_power_pdf(m.ns, glm::dot(wo, reflect_about(wi, n)));
  return pdf;
}

BsdfSample bsdf_sample(const Reflectance& m, const Vec3& n, const Vec3& wi, double u_lobe, double u1, double u2) {
  BsdfSample s;
  if (m.mirror) {
    s.wo = reflect_about(wi, n);
    s.weight = m.ks;
    s.delta = true;
    s.valid = true;
    return s;
  }
  const double pd = channel_mean(m.kd), ps = m.has_phong() ? channel_mean(m.ks) : 0.0;
  if (pd + ps <= 0.0) return s;
  if (u_lobe * (pd + ps) < pd) {
    s.wo = Frame(n).to_world(sample_cosine_hemisphere(u1, u2));
  } else {
    s.wo = Frame(reflect_about(wi, n)).to_world(sample_cosine_power(m.ns, u1, u2));
  }
  const double cos_o = glm::dot(n, s.wo);
  if (cos_o <= 0.0) return s;
  const double pdf = bsdf_pdf(m, n, wi, s.wo);
  if (!(pdf > 0.0)) return s;
  s.weight = bsdf_eval(m, n, wi, s.wo) * (cos_o / pdf);
  s.valid = true;
  return s;
}

}  // namespace shbake
