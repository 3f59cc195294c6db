// Power-proportional emitter sampling. See emitters.h.
#include "emitters.h"

#include <algorithm>

namespace shbake {

EmitterSet::EmitterSet(const Scene& scene) : scene_(scene), prob_of_triangle_(scene.triangles.size(), 0.0) {
  double total = 0.0;
  for (uint32_t t = 0; t < scene.triangles.size(); ++t) {
    const Material& m = scene.material_of(t);
    if (!m.is_emitter()) continue;
    const double area = 0.5 * glm::length(scene.triangle_cross(t));
    const Vec3 power = std::numbers::pi * area * m.ke;
    const double p = (power.x + power.y + power.z) / 3.0;  // pick by mean channel power
    if (!(p > 0.0)) continue;
    total_power_ += power;
    triangles_.push_back(t);
    total += p;
    cdf_.push_back(total);
  }
  for (size_t i = 0; i < triangles_.size(); ++i) {
    const double p = (cdf_[i] - (i ? cdf_[i - 1] : 0.0)) / total;
    prob_of_triangle_[triangles_[i]] = p;
  }
  for (double& c : cdf_) c /= total;
  if (!cdf_.empty()) cdf_.back() = 1.0;
}

EmitterSample EmitterSet::sample(double u_pick, double u1, double u2) const {
  const size_t i = std::min<size_t>(std::upper_bound(cdf_.begin(), cdf_.end(), u_pick) - cdf_.begin(), cdf_.size() - 1);
  const uint32_t t = triangles_[i];
  const auto& tri = scene_.triangles[t];
  const glm::dvec2 b = sample_triangle(u1, u2);
  const Vec3 p0 = scene_.positions[tri[0]], p1 = scene_.positions[tri[1]], p2 = scene_.positions[tri[2]];
  EmitterSample s;
  s.triangle = t;
  s.position = (1.0 - b.x - b.y) * p0 + b.x * p1 + b.y * p2;
  const Vec3 cross = scene_.triangle_cross(t);
  const double area = 0.5 * glm::length(cross);
  s.normal = glm::normalize(cross);
  s.radiance = scene_.material_of(t).ke;
  s.pdf_area = prob_of_triangle_[t] / area;
  return s;
}

double EmitterSet::pdf_area(uint32_t t) const {
  if (prob_of_triangle_[t] <= 0.0) return 0.0;
  return prob_of_triangle_[t] / (0.5 * glm::length(scene_.triangle_cross(t)));
}

}  // namespace shbake
