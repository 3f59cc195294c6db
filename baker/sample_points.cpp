// Splitting scene vertices into sample points. See sample_points.h.
#include "sample_points.h"

#include <cmath>
#include <unordered_map>

#include "sh.h"

namespace shbake {

SamplePoints build_surface_points(const Scene& scene, int order, BandRule rule) {
  SamplePoints pts;
  pts.order = order;
  const double cos_crease = std::cos(kCreaseAngleDegrees * std::numbers::pi / 180.0);
  struct Cluster {
    Vec3 first_normal, normal_sum;
    double min_edge;
    uint32_t point;
  };
  // Key: scene vertex index and material; each key holds its clusters of face normals.
  std::unordered_map<uint64_t, std::vector<Cluster>> clusters;
  pts.faces.reserve(scene.triangles.size());
  for (size_t t = 0; t < scene.triangles.size(); ++t) {
    const auto& tri = scene.triangles[t];
    const Vec3 cross = scene.triangle_cross(t);
    const Vec3 n = glm::normalize(cross);
    std::array<uint32_t, 3> face{};
    for (int j = 0; j < 3; ++j) {
      const uint64_t key = uint64_t(tri[j]) << 32 | scene.triangle_material[t];
      auto& list = clusters[key];
      Cluster* c = nullptr;
      for (auto& cand : list)
        if (glm::dot(cand.first_normal, n) > cos_crease) {
          c = &cand;
          break;
        }
      const Vec3 p = scene.positions[tri[j]];
      const double e1 = glm::length(scene.positions[tri[(j + 1) % 3]] - p);
      const double e2 = glm::length(scene.positions[tri[(j + 2) % 3]] - p);
      if (!c) {
        list.push_back({n, Vec3(0.0), 1e300, static_cast<uint32_t>(pts.position.size())});
        c = &list.back();
        pts.position.push_back(p);
        pts.material.push_back(scene.triangle_material[t]);
      }
      c->normal_sum += cross;  // area-weighted
      c->min_edge = std::min({c->min_edge, e1, e2});
      face[j] = c->point;
    }
    pts.faces.push_back(face);
  }
  const size_t n = pts.position.size();
  pts.sample_position.resize(n);
  pts.normal.resize(n);
  std::vector<double> min_edge(n);
  for (const auto& [key, list] : clusters)
    for (const Cluster& c : list) {
      pts.normal[c.point] = glm::normalize(c.normal_sum);
      min_edge[c.point] = c.min_edge;
    }
  pts.kind.resize(n);
  pts.coeff_count.resize(n);
  pts.sides.resize(n);
  pts.offset.resize(n);
  size_t slot = 0;
  std::vector<uint32_t> material_count(scene.materials.size());  // coefficients each material keeps
  for (size_t m = 0; m < scene.materials.size(); ++m) material_count[m] = uint32_t(sh_count(material_order(scene.materials[m], order, rule)));
  for (size_t i = 0; i < n; ++i) {
    pts.sample_position[i] = pts.position[i];
    const Material& m = scene.materials[pts.material[i]];
    pts.kind[i] = m.mirror ? SampleKind::Mirror : SampleKind::Outgoing;
    pts.coeff_count[i] = material_count[pts.material[i]];  // Lambertian: band 0 only
    pts.sides[i] = m.mirror ? 1 : 2;
    pts.offset[i] = slot;
    slot += size_t(pts.sides[i]) * pts.coeff_count[i] * 3;
  }
  pts.slot_count = slot;
  pts.surface_count = n;
  // A vertex on a crease sees the neighbouring face exactly edge-on, so its radiance is not the
  // limit of its face's radiance (the value the viewer interpolates). The connections therefore
  // end a thousandth of the shortest adjacent edge inside the point's faces, toward the mean of
  // their centroids, within the tangent plane.
  std::vector<int> face_count(n, 0);
  std::vector<Vec3> centroid_mean(n, Vec3(0.0));
  for (size_t t = 0; t < pts.faces.size(); ++t) {
    const auto& tri = scene.triangles[t];
    const Vec3 centroid = (scene.positions[tri[0]] + scene.positions[tri[1]] + scene.positions[tri[2]]) / 3.0;
    for (uint32_t p : pts.faces[t]) {
      centroid_mean[p] += centroid;
      ++face_count[p];
    }
  }
  for (size_t i = 0; i < n; ++i) {
    Vec3 d = centroid_mean[i] / double(face_count[i]) - pts.position[i];
    d -= glm::dot(d, pts.normal[i]) * pts.normal[i];
    const double len = glm::length(d);
    // An interior vertex has its faces all around: d cancels to round-off, whose direction is
    // noise, partly along the normal (at scale 1e-4 it moved a wall's vertex 1.8e-9 behind it,
    // more than the ray offset, and every shadow ray was blocked). Such a vertex needs no nudge.
    constexpr double kMeaningfulShare = 1e-6;
    if (len > kMeaningfulShare * min_edge[i]) pts.sample_position[i] = pts.position[i] + (1e-3 * min_edge[i] / len) * d;
  }
  return pts;
}

void append_probes(SamplePoints& pts, const std::vector<Vec3>& positions) {
  for (const Vec3& p : positions) {
    pts.position.push_back(p);
    pts.sample_position.push_back(p);
    pts.normal.push_back(Vec3(0.0));
    pts.material.push_back(kNoMaterial);
    pts.kind.push_back(SampleKind::Probe);
    pts.coeff_count.push_back(sh_count(pts.order));
    pts.sides.push_back(1);
    pts.offset.push_back(pts.slot_count);
    pts.slot_count += size_t(sh_count(pts.order)) * 3;
  }
}

}  // namespace shbake
