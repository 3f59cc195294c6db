// Projection of a point's stored lobe onto SH. See lobe_projector.h.
#include "lobe_projector.h"

#include "sh.h"

namespace shbake {

namespace {
constexpr double kTwoOverSqrtPi = 1.1283791670955126;  // 2 / sqrt(pi) = 4 pi Y_00 / pi
}  // namespace

LobeProjector::LobeProjector(const Scene& scene, const SamplePoints& points) : scene_(scene), pts_(points) {
  for (const Material& m : scene.materials) {
    std::vector<double> f;
    if (m.has_phong()) {
      f = cosine_power_lobe_factors(m.ns, points.order);
      for (double& a : f) a *= (m.ns + 2.0) / (m.ns + 1.0);
    }
    phong_factor_.push_back(std::move(f));
  }
}

double LobeProjector::deposit(uint32_t i, int side, const Vec3& value, const Vec3& w, std::vector<double>& accum,
                            std::span<double> sh) const {
  double* a = accum.data() + pts_.slot(i, side, 0, 0);
  if (pts_.kind[i] != SampleKind::Outgoing) {  // mirror vertex or probe: the incident field
    sh_eval(pts_.order, w.x, w.y, w.z, sh);
    for (uint32_t k = 0; k < pts_.coeff_count[i]; ++k)
      for (int c = 0; c < 3; ++c) a[3 * k + c] += value[c] * sh[k];
    return (value.x + value.y + value.z) * sh[0];
  }
  const Material& m = scene_.materials[pts_.material[i]];
  double c0 = 0;
  for (int c = 0; c < 3; ++c) c0 += value[c] * m.kd[c] * kTwoOverSqrtPi;
  for (int c = 0; c < 3; ++c) a[c] += value[c] * m.kd[c] * kTwoOverSqrtPi;
  if (m.has_phong()) {
    const Vec3 n = side == 0 ? pts_.normal[i] : -pts_.normal[i];
    const Vec3 r = reflect_about(w, n);
    // The bands the point keeps (band_rule.h: a Phong point may stop below the bake's order).
    const int order = sh_band(int(pts_.coeff_count[i]) - 1);
    sh_eval(order, r.x, r.y, r.z, sh);
    const auto& factor = phong_factor_[pts_.material[i]];
    for (int l = 0, k = 0; l <= order; ++l) {
      const double fl = factor[l];
      for (int mm = -l; mm <= l; ++mm, ++k) {
        const double y = fl * sh[k];
        for (int c = 0; c < 3; ++c) a[3 * k + c] += value[c] * m.ks[c] * y;
        if (k == 0)
          for (int c = 0; c < 3; ++c) c0 += value[c] * m.ks[c] * y;
      }
    }
  }
  return c0;
}

Vec3 LobeProjector::band0_weight(uint32_t i) const {
  if (pts_.kind[i] != SampleKind::Outgoing) return Vec3(kY00);
  const Material& m = scene_.materials[pts_.material[i]];
  Vec3 w = m.kd * kTwoOverSqrtPi;
  if (m.has_phong()) w += m.ks * (phong_factor_[pts_.material[i]][0] * kY00);
  return w;
}

}  // namespace shbake
