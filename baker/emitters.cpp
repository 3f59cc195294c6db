// Power-proportional emitter sampling. See emitters.h.
#include "emitters.h"

#include <algorithm>

namespace shbake {

EmitterSet::EmitterSet(const Scene& scene) : scene_(scene), prob_of_triangle_(scene.triangles.size(), 0.0) {
  double total = 0.0;
  std::vector<double> cdf;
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
    cdf.push_back(total);
  }
  for (size_t i = 0; i < triangles_.size(); ++i) {
    const double p = (cdf[i] - (i ? cdf[i - 1] : 0.0)) / total;
    prob_of_triangle_[triangles_[i]] = p;
  }
  for (double& c : cdf) c /= total;
  if (!cdf.empty()) cdf.back() = 1.0;
  search_ = GuidedCdf(std::move(cdf));
  for (uint32_t t : triangles_) {
    const auto& tri = scene.triangles[t];
    const Vec3 cross = scene.triangle_cross(t);
    emitters_.push_back({{scene.positions[tri[0]], scene.positions[tri[1]], scene.positions[tri[2]]},
                         glm::normalize(cross),
                         scene.material_of(t).ke,
                         prob_of_triangle_[t] / (0.5 * glm::length(cross))});
  }
}

EmitterSample EmitterSet::sample(double u_pick, double u1, double u2) const {
  // A binary search here was 8.5% of a Cornell box bake's time (5% without branches): its 256
  // emitter triangles make it a chain of dependent loads (docs/PERFORMANCE.md).
  const size_t i = search_.index(u_pick);
  const Emitter& e = emitters_[i];
  const glm::dvec2 b = sample_triangle(u1, u2);
  EmitterSample s;
  s.triangle = triangles_[i];
  s.position = (1.0 - b.x - b.y) * e.corners[0] + b.x * e.corners[1] + b.y * e.corners[2];
  s.normal = e.normal;
  s.radiance = e.radiance;
  s.pdf_area = e.pdf_area;
  return s;
}

double EmitterSet::pdf_area(uint32_t t) const {
  if (prob_of_triangle_[t] <= 0.0) return 0.0;
  return prob_of_triangle_[t] / (0.5 * glm::length(scene_.triangle_cross(t)));
}

}  // namespace shbake
