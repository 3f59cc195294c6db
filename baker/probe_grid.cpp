// Probe placement by test rays. See probe_grid.h.
#include "probe_grid.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <unordered_map>

#include <tbb/parallel_for.h>

#include "sh.h"
#include "sobol.h"
#include "sphere_lattice.h"
#include "trace_context.h"

namespace shbake {

namespace {

enum class Verdict { Valid, Moved, NoGeometry, InsideSolid, TooClose };

struct Probe {
  Verdict verdict;
  Vec3 position;
};

struct RaySummary {
  int hits = 0, back = 0;
};

RaySummary cast(const Scene& scene, const RayTracer& tracer, const std::vector<Vec3>& dirs, const Vec3& p) {
  RaySummary s;
  for (const Vec3& d : dirs) {
    Hit hit;
    // From tnear = epsilon: a centre on a surface plane (within round-off, on either side) must
    // not count that surface, which it would see from behind half the time.
    if (!tracer.intersect(p, d, tracer.epsilon(), 1e300, hit)) continue;
    ++s.hits;
    if (glm::dot(scene.triangle_cross(hit.triangle), d) > 0) ++s.back;
  }
  return s;
}

/// The nearest surface plane within `clearance` of p along any test line: segments from
/// p - clearance d to p + clearance d catch surfaces through p too, which rays starting at p miss.
struct NearSurface {
  bool found = false;
  double distance = 1e300;  // signed distance of p from the plane, positive on the front side
  Vec3 normal{0.0};         // unit front normal of that face
};

NearSurface nearest_surface(const Scene& scene, const RayTracer& tracer, const std::vector<Vec3>& dirs, const Vec3& p,
                            double clearance) {
  NearSurface near;
  for (const Vec3& d : dirs) {
    Hit hit;
    if (!tracer.intersect(p - clearance * d, d, 0.0, 2.0 * clearance, hit)) continue;
    const Vec3 n = glm::normalize(scene.triangle_cross(hit.triangle));
    const Vec3 h = p - clearance * d + hit.t * d;
    const double dist = glm::dot(p - h, n);
    if (std::abs(dist) < std::abs(near.distance)) {
      near.found = true;
      near.distance = dist;
      near.normal = n;
    }
  }
  return near;
}

Probe test_probe(const Scene& scene, const RayTracer& tracer, const std::vector<Vec3>& dirs, const ProbeParams& params,
                 double clearance, const Vec3& centre) {
  const RaySummary s = cast(scene, tracer, dirs, centre);
  if (s.hits == 0) return params.keep_open ? Probe{Verdict::Valid, centre} : Probe{Verdict::NoGeometry, centre};
  if (s.back > params.back_face_share * s.hits) return {Verdict::InsideSolid, centre};
  NearSurface near = nearest_surface(scene, tracer, dirs, centre, clearance);
  if (!near.found || std::abs(near.distance) >= clearance) return {Verdict::Valid, centre};
  // Behind a surface within the clearance: inside the solid it bounds. A centre within the ray
  // tracer's epsilon of the plane lies on it (the hit point is only that exact): at scale 1e-4 a
  // centre on a wall came out 1e-12 behind it and was taken for inside a solid.
  const double on_plane = std::max(1e-9 * clearance, tracer.epsilon());
  if (near.distance < -on_plane) return {Verdict::InsideSolid, centre};
  // Push off the nearest surfaces along their front normals (three pushes for a corner), never
  // more than half a voxel, never through anything, and check the new place like the first.
  Vec3 p = centre;
  for (int attempt = 0; attempt < 3 && near.found && std::abs(near.distance) < clearance; ++attempt) {
    if (near.distance < -on_plane) return {Verdict::TooClose, centre};
    const double shift = 1.05 * clearance - near.distance;
    Hit hit;
    if (tracer.intersect(p, near.normal, 1e-6 * clearance, shift + clearance, hit)) return {Verdict::TooClose, centre};
    p += near.normal * shift;
    if (glm::length(p - centre) > 0.5 * params.voxel) return {Verdict::TooClose, centre};
    near = nearest_surface(scene, tracer, dirs, p, clearance);
  }
  if (near.found && std::abs(near.distance) < clearance) return {Verdict::TooClose, centre};
  const RaySummary moved = cast(scene, tracer, dirs, p);
  if (moved.hits == 0 || moved.back > params.back_face_share * moved.hits) return {Verdict::TooClose, centre};
  return {Verdict::Moved, p};
}

/// x mod s in [0, s) for negative x too.
int32_t floor_mod(int32_t x, int32_t s) { return ((x % s) + s) % s; }

/// Whether every corner of voxel c's cell at stride s that its trilinear weights read is a valid voxel.
template <typename IsValid>
bool corners_valid(const std::array<int32_t, 3>& c, int32_t s, const IsValid& valid) {
  std::array<CellCorner, 8> corners;
  const int n = cell_corners(c, s, corners);
  for (int i = 0; i < n; ++i)
    if (!valid(corners[size_t(i)].coord)) return false;
  return true;
}

/// Bands 0-2 of the direct light's incident field at each point (channel mean), from the same K
/// light samples at every point (common random numbers: the estimate varies smoothly where the
/// light does, and a shadow edge is a step at all samples at once): C_k = (1/K) sum_j Li_j Y_k(w_j)
/// V_j / p_j, p_j the sample's solid-angle density (for a delta light its pick's probability,
/// Li_j then its irradiance). 9 floats per point; `rays` counts the shadow rays.
constexpr int kLightTestCoeffs = 9;
std::vector<float> direct_fields(const TraceContext& ctx, const std::vector<Vec3>& points, int samples, uint64_t& rays) {
  const ScrambledSobol sobol(0x9b0e'1e7e'15ull);
  std::vector<std::array<double, 3>> u(size_t(std::max(1, samples)));
  for (size_t j = 0; j < u.size(); ++j) u[j] = {sobol.sample(j, 0), sobol.sample(j, 1), sobol.sample(j, 2)};
  std::vector<float> out(points.size() * kLightTestCoeffs, 0.0f);
  std::vector<uint64_t> traced(points.size(), 0);
  tbb::parallel_for(size_t(0), points.size(), [&](size_t n) {
    std::vector<ShadowRay> batch;
    std::vector<std::array<double, kLightTestCoeffs>> carried;
    for (const auto& s3 : u) {
      const LightSample s = ctx.lights.sample(points[n], s3[0], s3[1], s3[2]);
      if (!s.valid || !(s.pdf > 0)) continue;
      const double f = channel_mean(s.li) / s.pdf;
      if (!(f > 0) || !std::isfinite(f)) continue;
      std::array<double, kLightTestCoeffs> y{};
      sh_eval(2, s.wi.x, s.wi.y, s.wi.z, y);
      for (double& c : y) c *= f;
      batch.push_back(light_shadow_ray(ctx, points[n], s));
      carried.push_back(y);
    }
    ctx.tracer.occluded(batch);
    std::array<double, kLightTestCoeffs> sum{};
    for (size_t r = 0; r < batch.size(); ++r)
      if (!batch[r].blocked)
        for (int k = 0; k < kLightTestCoeffs; ++k) sum[size_t(k)] += carried[r][size_t(k)];
    for (int k = 0; k < kLightTestCoeffs; ++k) out[n * kLightTestCoeffs + size_t(k)] = static_cast<float>(sum[size_t(k)] / double(u.size()));
    traced[n] = batch.size();
  });
  for (uint64_t t : traced) rays += t;
  return out;
}

}  // namespace

int cell_corners(const std::array<int32_t, 3>& c, int32_t s, std::array<CellCorner, 8>& out) {
  int n = 0;
  for (int corner = 0; corner < 8; ++corner) {
    CellCorner k{{}, 1.0};
    for (int a = 0; a < 3; ++a) {
      const int32_t r = floor_mod(c[a], s);
      const bool upper = (corner >> a) & 1;
      const double t = double(r) / s;  // the upper corner's weight along this axis
      k.weight *= upper ? t : 1.0 - t;
      k.coord[size_t(a)] = c[a] - r + (upper ? s : 0);
    }
    if (k.weight > 0) out[size_t(n++)] = k;
  }
  return n;
}

double level_distance(int stride, double voxel, double clearance) {
  return double(stride - 1) * std::sqrt(3.0) * voxel + clearance;
}

ProbeSet place_probes(const Scene& scene, const RayTracer& tracer, const ProbeParams& params, const LightSet* lights) {
  if (!(params.voxel > 0)) throw std::invalid_argument("voxel size must be positive");
  if (params.levels < 1 || params.levels > 4) throw std::invalid_argument("probe levels must be 1 to 4");
  ProbeSet set;
  set.voxel = params.voxel;
  set.clearance = params.clearance_fraction * params.voxel;
  // A bound that is a whole number of voxels in decimal is rarely one in binary, and the OBJ's
  // coordinates arrive as float (1e-4f / 2.5e-5 = 3.9999999): round to the nearest index when
  // within a few float roundings of it.
  constexpr double kIndexTolerance = 1e-5;
  auto first_index = [&](double x) { return static_cast<int64_t>(std::ceil(x / params.voxel - kIndexTolerance)); };
  auto last_index = [&](double x) { return static_cast<int64_t>(std::floor(x / params.voxel + kIndexTolerance)); };
  std::array<int64_t, 3> lo{}, hi{};
  double count = 1;
  // With regions, the candidates' index box shrinks to the scene's bounds met with the regions' hull.
  Bounds box = scene.bounds;
  if (!params.regions.empty()) {
    Bounds hull{params.regions[0].lo, params.regions[0].hi};
    for (const Bounds& r : params.regions) {
      hull.lo = glm::min(hull.lo, r.lo);
      hull.hi = glm::max(hull.hi, r.hi);
    }
    box.lo = glm::max(box.lo, hull.lo);
    box.hi = glm::min(box.hi, hull.hi);
  }
  for (int a = 0; a < 3; ++a) {
    lo[a] = first_index(box.lo[a]);
    hi[a] = last_index(box.hi[a]);
    count *= double(std::max<int64_t>(0, hi[a] - lo[a] + 1));
  }
  if (count > double(1 << 27))
    throw std::invalid_argument("voxel size " + std::to_string(params.voxel) + " gives " + std::to_string(count) +
                                " probe candidates (more than 2^27); use a larger --voxel");
  const std::vector<Vec3> dirs = fibonacci_directions(size_t(params.test_rays));
  const int64_t nx = hi[0] - lo[0] + 1, ny = hi[1] - lo[1] + 1, nz = hi[2] - lo[2] + 1;
  const size_t total = count > 0 ? size_t(nx * ny * nz) : 0;
  auto index_of = [&](size_t idx) {
    return std::array<int64_t, 3>{lo[0] + int64_t(idx) % nx, lo[1] + (int64_t(idx) / nx) % ny, lo[2] + int64_t(idx) / (nx * ny)};
  };
  auto centre = [&](size_t idx) {
    const auto c = index_of(idx);
    return params.voxel * Vec3(double(c[0]), double(c[1]), double(c[2]));
  };
  // A region holds the voxel centres from its lower bound to its upper one, both included, with the
  // same rounding as the scene's bounds (in index space, so that 0.3 holds 0.1 * 3 either way).
  std::vector<std::array<int64_t, 6>> region_index;
  for (const Bounds& r : params.regions)
    region_index.push_back({first_index(r.lo.x), first_index(r.lo.y), first_index(r.lo.z), last_index(r.hi.x), last_index(r.hi.y), last_index(r.hi.z)});
  std::vector<size_t> candidates;  // voxel indices inside a region (all of them without regions)
  for (size_t idx = 0; idx < total; ++idx) {
    const auto c = index_of(idx);
    bool inside = region_index.empty();
    for (size_t r = 0; r < region_index.size() && !inside; ++r) {
      const auto& b = region_index[r];
      inside = c[0] >= b[0] && c[1] >= b[1] && c[2] >= b[2] && c[0] <= b[3] && c[1] <= b[4] && c[2] <= b[5];
    }
    if (inside) candidates.push_back(idx);
  }
  std::vector<Probe> probes(candidates.size());
  tbb::parallel_for(size_t(0), candidates.size(), [&](size_t n) {
    probes[n] = test_probe(scene, tracer, dirs, params, set.clearance, centre(candidates[n]));
  });
  set.candidates = candidates.size();
  set.levels = params.levels;
  auto coord_of = [&](size_t n) {
    const auto c = index_of(candidates[n]);
    return std::array<int32_t, 3>{int32_t(c[0]), int32_t(c[1]), int32_t(c[2])};
  };
  // The stride each valid voxel is interpolated at (1: baked), from its distance to the surfaces.
  std::vector<int32_t> stride(candidates.size(), 1);
  if (params.levels > 1) {
    const int32_t max_stride = int32_t(1) << (params.levels - 1);
    const double reach = level_distance(max_stride, params.voxel, set.clearance);
    tbb::parallel_for(size_t(0), candidates.size(), [&](size_t n) {
      if (probes[n].verdict != Verdict::Valid) return;  // a moved probe is near a surface
      const double d = tracer.distance_to_surface(probes[n].position, reach);
      for (int32_t s = max_stride; s > 1; s /= 2)
        if (d >= level_distance(s, params.voxel, set.clearance)) {
          stride[n] = s;
          break;
        }
    });
    // The valid voxels by index, for the corners' test.
    std::unordered_map<int64_t, size_t> valid;
    auto key = [&](const std::array<int32_t, 3>& c) { return (int64_t(c[2]) - lo[2]) * nx * ny + (int64_t(c[1]) - lo[1]) * nx + (int64_t(c[0]) - lo[0]); };
    for (size_t n = 0; n < candidates.size(); ++n)
      if (probes[n].verdict == Verdict::Valid || probes[n].verdict == Verdict::Moved) valid.emplace(int64_t(candidates[n]), n);
    auto is_valid = [&](const std::array<int32_t, 3>& q) {
      for (int a = 0; a < 3; ++a)
        if (q[a] < lo[a] || q[a] > hi[a]) return false;
      return valid.count(key(q)) > 0;
    };
    // A voxel on the lattice of its stride is baked; one whose corners are not all valid (the
    // scene's bounds, a solid's inside) drops to the next finer stride, down to being baked.
    auto settle = [&](const std::array<int32_t, 3>& c, int32_t s) {
      auto on_lattice = [&](int32_t t) { return !floor_mod(c[0], t) && !floor_mod(c[1], t) && !floor_mod(c[2], t); };
      while (s > 1 && !on_lattice(s) && !corners_valid(c, s, is_valid)) s /= 2;
      return s > 1 && on_lattice(s) ? 1 : s;
    };
    for (size_t n = 0; n < candidates.size(); ++n) stride[n] = settle(coord_of(n), stride[n]);
    if (lights && params.level_tolerance > 0) {
      // The light test, stride by stride from the largest: a voxel is compared with the
      // interpolation of its corners' final values (baked: their own direct field; filled: what
      // their fill gives), so it judges the very blend the file will hold. One that departs goes
      // to the next finer stride (or is baked); a corner's value is settled before it is read,
      // since corners at stride s lie on the lattice of s and are filled, if at all, at a larger one.
      // Only the voxels the test can read get a direct field: each voxel that may be filled, and
      // the valid corners of its cell at its stride and every finer one (where a failed test sends
      // it). A voxel near a surface that is no such corner is baked whatever the test finds.
      const TraceContext ctx{scene, tracer, *lights};
      std::vector<uint8_t> read(candidates.size(), 0);
      for (size_t n = 0; n < candidates.size(); ++n) {
        if (stride[n] == 1) continue;
        read[n] = 1;
        const auto c = coord_of(n);
        for (int32_t s = stride[n]; s > 1; s /= 2) {
          std::array<CellCorner, 8> corners;
          const int used = cell_corners(c, s, corners);
          for (int i = 0; i < used; ++i)
            if (is_valid(corners[size_t(i)].coord)) read[valid.at(key(corners[size_t(i)].coord))] = 1;
        }
      }
      std::vector<size_t> valid_n;
      std::vector<Vec3> points;
      for (size_t n = 0; n < candidates.size(); ++n)
        if (read[n]) {
          valid_n.push_back(n);
          points.push_back(probes[n].position);
        }
      const std::vector<float> direct = direct_fields(ctx, points, params.level_light_samples, set.light_test_rays);
      std::vector<size_t> slot(candidates.size(), 0);  // candidate -> its row of direct
      for (size_t r = 0; r < valid_n.size(); ++r) slot[valid_n[r]] = r;
      auto norm = [](const float* c) {
        double s2 = 0;
        for (int k = 0; k < kLightTestCoeffs; ++k) s2 += double(c[k]) * c[k];
        return std::sqrt(s2);
      };
      std::vector<double> norms(valid_n.size());
      for (size_t r = 0; r < valid_n.size(); ++r) norms[r] = norm(&direct[r * kLightTestCoeffs]);
      std::vector<double> sorted = norms;
      std::sort(sorted.begin(), sorted.end());
      const double floor = sorted.empty() ? 0.0 : 1e-3 * sorted[std::min(sorted.size() - 1, size_t(0.99 * double(sorted.size())))];
      std::vector<float> value = direct;  // final values: filled rows are overwritten by their blend
      std::vector<uint8_t> kept(candidates.size(), 0);
      for (int32_t level = max_stride; level > 1; level /= 2)
        for (size_t n = 0; n < candidates.size(); ++n) {
          if (stride[n] != level) continue;
          const auto c = coord_of(n);
          const size_t row = slot[n];
          const int32_t s = level;
          std::array<double, kLightTestCoeffs> blend{};
          std::array<CellCorner, 8> corners;
          const int used = cell_corners(c, s, corners);
          for (int i = 0; i < used; ++i) {
            const size_t qrow = slot[valid.at(key(corners[size_t(i)].coord))];
            for (int k = 0; k < kLightTestCoeffs; ++k) blend[size_t(k)] += corners[size_t(i)].weight * value[qrow * kLightTestCoeffs + size_t(k)];
          }
          double d2 = 0;
          for (int k = 0; k < kLightTestCoeffs; ++k) {
            const double d = blend[size_t(k)] - direct[row * kLightTestCoeffs + size_t(k)];
            d2 += d * d;
          }
          if (std::sqrt(d2) <= params.level_tolerance * norms[row] + floor) {
            for (int k = 0; k < kLightTestCoeffs; ++k) value[row * kLightTestCoeffs + size_t(k)] = static_cast<float>(blend[size_t(k)]);
            continue;
          }
          kept[n] = 1;
          stride[n] = settle(c, s / 2);  // tested again at its finer stride, further down this loop
        }
      set.kept_for_light = uint64_t(std::count(kept.begin(), kept.end(), uint8_t(1)));
    }
  }
  std::vector<size_t> filled;
  for (size_t n = 0; n < candidates.size(); ++n) {
    const Probe& p = probes[n];
    switch (p.verdict) {
      case Verdict::NoGeometry: ++set.no_geometry; continue;
      case Verdict::InsideSolid: ++set.inside_solid; continue;
      case Verdict::TooClose: ++set.too_close; continue;
      case Verdict::Moved: ++set.moved_count; break;
      case Verdict::Valid: break;
    }
    if (stride[n] > 1) {
      filled.push_back(n);
      continue;
    }
    set.coord.push_back(coord_of(n));
    set.position.push_back(p.position);
    set.moved.push_back(p.verdict == Verdict::Moved ? 1 : 0);
  }
  std::stable_sort(filled.begin(), filled.end(), [&](size_t a, size_t b) { return stride[a] > stride[b]; });
  for (size_t n : filled) {
    set.filled_coord.push_back(coord_of(n));
    set.filled_stride.push_back(stride[n]);
  }
  return set;
}

}  // namespace shbake
