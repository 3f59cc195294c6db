// Probe placement by test rays. See probe_grid.h.
#include "probe_grid.h"

#include <cmath>
#include <stdexcept>

#include <tbb/parallel_for.h>

namespace shbake {

namespace {

/// Spherical Fibonacci points: n near-uniform unit directions (Marques et al. 2013).
std::vector<Vec3> fibonacci_directions(int n) {
  std::vector<Vec3> dirs;
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    dirs.emplace_back(r * std::cos(golden * i), r * std::sin(golden * i), z);
  }
  return dirs;
}

enum class Verdict { Valid, Moved, NoGeometry, InsideSolid, TooClose };

struct Probe {
  Verdict verdict;
  Vec3 position;
};

struct RaySummary {
  int hits = 0, back = 0;
  double nearest = 1e300;
  Vec3 nearest_dir{0.0};
};

RaySummary cast(const Scene& scene, const RayTracer& tracer, const std::vector<Vec3>& dirs, const Vec3& p) {
  RaySummary s;
  for (const Vec3& d : dirs) {
    Hit hit;
    if (!tracer.intersect(p, d, 0.0, 1e300, hit)) continue;
    ++s.hits;
    if (glm::dot(scene.triangle_cross(hit.triangle), d) > 0) ++s.back;
    if (hit.t < s.nearest) {
      s.nearest = hit.t;
      s.nearest_dir = d;
    }
  }
  return s;
}

Probe test_probe(const Scene& scene, const RayTracer& tracer, const std::vector<Vec3>& dirs, const ProbeParams& params,
                 double clearance, const Vec3& centre) {
  const RaySummary s = cast(scene, tracer, dirs, centre);
  if (s.hits == 0) return {Verdict::NoGeometry, centre};
  if (s.back > params.back_face_share * s.hits) return {Verdict::InsideSolid, centre};
  if (s.nearest >= clearance) return {Verdict::Valid, centre};
  // Move away from the nearest surface, up to twice (a corner needs two pushes), never through
  // anything, and never more than half a voxel.
  Vec3 p = centre;
  RaySummary cur = s;
  for (int attempt = 0; attempt < 2 && cur.nearest < clearance; ++attempt) {
    const Vec3 away = -cur.nearest_dir;
    const double shift = 1.05 * (clearance - cur.nearest);
    Hit hit;
    if (tracer.intersect(p, away, 0.0, shift + clearance, hit)) return {Verdict::TooClose, centre};
    p += away * shift;
    if (glm::length(p - centre) > 0.5 * params.voxel) return {Verdict::TooClose, centre};
    cur = cast(scene, tracer, dirs, p);
    if (cur.hits == 0 || cur.back > params.back_face_share * cur.hits) return {Verdict::TooClose, centre};
  }
  if (cur.nearest < clearance) return {Verdict::TooClose, centre};
  return {Verdict::Moved, p};
}

}  // namespace

ProbeSet place_probes(const Scene& scene, const RayTracer& tracer, const ProbeParams& params) {
  if (!(params.voxel > 0)) throw std::invalid_argument("voxel size must be positive");
  ProbeSet set;
  set.voxel = params.voxel;
  set.clearance = params.clearance_fraction * params.voxel;
  std::array<int64_t, 3> lo{}, hi{};
  double count = 1;
  for (int a = 0; a < 3; ++a) {
    lo[a] = static_cast<int64_t>(std::ceil(scene.bounds.lo[a] / params.voxel));
    hi[a] = static_cast<int64_t>(std::floor(scene.bounds.hi[a] / params.voxel));
    count *= double(std::max<int64_t>(0, hi[a] - lo[a] + 1));
  }
  if (count > double(1 << 27))
    throw std::invalid_argument("voxel size " + std::to_string(params.voxel) + " gives " + std::to_string(count) +
                                " probe candidates (more than 2^27); use a larger --voxel");
  const std::vector<Vec3> dirs = fibonacci_directions(params.test_rays);
  const int64_t nx = hi[0] - lo[0] + 1, ny = hi[1] - lo[1] + 1, nz = hi[2] - lo[2] + 1;
  const size_t total = count > 0 ? size_t(nx * ny * nz) : 0;
  std::vector<Probe> probes(total);
  tbb::parallel_for(size_t(0), total, [&](size_t idx) {
    const int64_t i = lo[0] + int64_t(idx) % nx, j = lo[1] + (int64_t(idx) / nx) % ny, k = lo[2] + int64_t(idx) / (nx * ny);
    probes[idx] = test_probe(scene, tracer, dirs, params, set.clearance, params.voxel * Vec3(double(i), double(j), double(k)));
  });
  set.candidates = total;
  for (size_t idx = 0; idx < total; ++idx) {
    const Probe& p = probes[idx];
    switch (p.verdict) {
      case Verdict::NoGeometry: ++set.no_geometry; continue;
      case Verdict::InsideSolid: ++set.inside_solid; continue;
      case Verdict::TooClose: ++set.too_close; continue;
      case Verdict::Moved: ++set.moved_count; break;
      case Verdict::Valid: break;
    }
    set.coord.push_back({int32_t(lo[0] + int64_t(idx) % nx), int32_t(lo[1] + (int64_t(idx) / nx) % ny), int32_t(lo[2] + int64_t(idx) / (nx * ny))});
    set.position.push_back(p.position);
    set.moved.push_back(p.verdict == Verdict::Moved ? 1 : 0);
  }
  return set;
}

}  // namespace shbake
