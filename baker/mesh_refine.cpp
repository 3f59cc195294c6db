// Refinement of the mesh where the light varies. See mesh_refine.h.
//
// The viewer shows a vertex bake by interpolating the vertices' radiance linearly across each
// triangle, so a mesh is fine enough where the radiance is close to linear over every triangle.
// Each round tests, at the ten points of the barycentric lattice {(i, j, k) / 3 : i + j + k = 3} of
// every triangle not yet settled, an estimate of the irradiance on each side of the face,
//   E(x) = (1 / K) sum_j Le_j |n . w_j| V(x, w_j) / p_j            (direct: next-event samples)
//        + (1 / G) sum_g kd(y_g) Le_g cos_g V(y_g, w'_g) / p'_g     (one bounce, below)
// where y_g is the surface met along the g-th of G cosine-distributed directions (pdf cos / pi, so
// that pi L_r(y) = kd(y) E_d(y) for a Lambertian y) and E_d(y_g) is taken from one light sample.
// The direct term carries the sharp part (shadow boundaries, penumbrae, the falloff near lamps),
// the bounce term the strong gradients of the first indirect bounce (a sunlit floor lighting the
// arches above it); later bounces are smoother still and left to `coarse`. The triangle is split
// where, at a lattice point that is not a corner, |E(x) - sum_c b_c E(corner c)| exceeds all of
//   - `tolerance` times the largest E of that side over the lattice (a relative departure: what
//     tone mapping makes visible at any brightness),
//   - kNoiseZ times the standard error of that difference (from the samples' spread, the corners'
//     and the point's taken as independent, which overstates it: the samples are shared), so that
//     noise in the test never splits, and
//   - kFloorShare of the scene's bright level (the 99th percentile over triangles of their largest
//     E in round 0), so that nearly black regions are left coarse.
// The samples are the same at every point (one Owen-scrambled Sobol' set for the whole mesh:
// common random numbers), so E varies smoothly from point to point where the light does, and a
// shadow boundary is a step of E at all samples at once. A split triangle is cut into four similar
// ones (every edge halved); triangles beside it whose two edges were halved have their third
// halved too, so that repeated rounds do not make slivers. No edge shorter than `fine` is halved.
// With `cover` (--refine-cover 1), a triangle is split too where one of the 18 segments between
// neighbouring lattice points, traced just off either side of the face, meets another surface:
// something stands on the face there (a wall on a floor, a block on a ledge) and covers a dark part
// of it that the lattice's points may all miss. Such a split needs the triangle's largest E above
// the floor (a covered part of a dark triangle changes nothing). It is off by default: the covered
// part is hidden, and the dark vertices the split puts there can darken the visible face around them.
// What this leaves coarse it cannot see: indirect detail beyond one bounce, and light that varies
// between two lattice points only (a shadow thinner than a third of a triangle, a cover that
// crosses none of the segments).
#include "mesh_refine.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <unordered_set>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "number_format.h"
#include "sampling.h"
#include "ray_tracer.h"
#include "sobol.h"
#include "trace_context.h"

namespace shbake {

namespace {

constexpr int kLatticeSteps = 3;   // lattice points (i, j, k) / 3: 10 per triangle
constexpr int kLatticePoints = (kLatticeSteps + 1) * (kLatticeSteps + 2) / 2;
constexpr double kNoiseZ = 3.0;     // a departure must exceed this many standard errors
constexpr double kFloorShare = 1e-3;  // departures below this share of the bright level never split
/// Test points sit this share of the way toward the centroid, off the triangle's own edges and
/// corners, where another surface may touch (a wall standing on the floor).
constexpr double kInset = 1e-3;
constexpr int kMaxRounds = 32;

struct Lattice {
  double b[kLatticePoints][3];
  bool corner[kLatticePoints];
  /// The lattice's segments: pairs of neighbouring points (one step of i, j or k), 18 in all.
  std::vector<std::array<int, 2>> segments;
  Lattice() {
    int p = 0, index[kLatticeSteps + 1][kLatticeSteps + 1];
    for (int i = 0; i <= kLatticeSteps; ++i)
      for (int j = 0; j <= kLatticeSteps - i; ++j, ++p) {
        const int k = kLatticeSteps - i - j;
        b[p][0] = double(i) / kLatticeSteps;
        b[p][1] = double(j) / kLatticeSteps;
        b[p][2] = double(k) / kLatticeSteps;
        corner[p] = i == kLatticeSteps || j == kLatticeSteps || k == kLatticeSteps;
        index[i][j] = p;
      }
    for (int i = 0; i <= kLatticeSteps; ++i)
      for (int j = 0; j <= kLatticeSteps - i; ++j) {
        if (i + j < kLatticeSteps) segments.push_back({index[i][j], index[i + 1][j]});      // k -> i
        if (i + j < kLatticeSteps) segments.push_back({index[i][j], index[i][j + 1]});      // k -> j
        if (i > 0) segments.push_back({index[i][j], index[i - 1][j + 1]});                  // i -> j
      }
  }
};

/// One triangle's test: the largest departure that passes the tolerance and noise tests (0: none),
/// and the largest E it showed on either side.
struct TriangleTest {
  double departure = 0, peak = 0;
  bool covered = false;  // something stands on a side of the face, across a lattice segment
  uint64_t rays = 0;
};

/// The fixed samples every test point uses: (pick, u1, u2) per direct-light sample; per gather, a
/// cosine direction (u1, u2) and the light sample at the surface it meets (pick, u1, u2).
struct SampleSet {
  std::vector<std::array<double, 3>> light;
  std::vector<std::array<double, 5>> gather;
};

/// Mean and variance of the mean of a sum of samples, from their sum and sum of squares.
struct Moments {
  double s1 = 0, s2 = 0;
  void add(double f) {
    s1 += f;
    s2 += f * f;
  }
  double mean(size_t n) const { return s1 / double(n); }
  double var_of_mean(size_t n) const {
    if (n < 2) return 0;
    const double m = mean(n);
    return std::max(0.0, s2 / double(n) - m * m) / double(n - 1);
  }
};

TriangleTest test_triangle(const TraceContext& ctx, const Scene& scene, uint32_t t, const Lattice& lattice,
                           const SampleSet& samples, double tolerance, bool with_cover) {
  const auto& tri = scene.triangles[t];
  const Vec3 a = scene.positions[tri[0]], b = scene.positions[tri[1]], c = scene.positions[tri[2]];
  const Vec3 n = glm::normalize(scene.triangle_cross(t));
  const Vec3 centroid = (a + b + c) / 3.0;
  const double eps = ctx.tracer.epsilon();
  const size_t K = samples.light.size(), G = samples.gather.size();
  const Frame frame[2] = {Frame(n), Frame(-n)};
  // Every shadow ray of the triangle, traced together, with what it carries where it is not blocked.
  struct Pending {
    int point, side;
    bool gather;
    double f;
  };
  std::vector<ShadowRay> rays;
  std::vector<Pending> pending;
  rays.reserve(kLatticePoints * (K + 2 * G));
  pending.reserve(rays.capacity());
  TriangleTest out;
  Vec3 points[kLatticePoints];
  for (int p = 0; p < kLatticePoints; ++p) {
    const Vec3 on = lattice.b[p][0] * a + lattice.b[p][1] * b + lattice.b[p][2] * c;
    points[p] = centroid + (1.0 - kInset) * (on - centroid);
  }
  // Cover: a segment between neighbouring test points, just off a side of the face, that meets
  // another surface crosses something standing on (or through) the face there, a wall on a floor
  // or a block on a ledge. The part it covers is dark, which the lattice's ten points may all miss
  // (a strip thinner than a third of the triangle); the segments see it wherever it crosses them.
  std::vector<ShadowRay> cover;
  if (with_cover) cover.reserve(2 * lattice.segments.size());
  for (int sd = 0; sd < (with_cover ? 2 : 0); ++sd)
    for (const auto& seg : lattice.segments) {
      const Vec3 off = (sd == 0 ? eps : -eps) * n;
      cover.push_back(shadow_ray_between(ctx, points[seg[0]] + off, points[seg[1]] + off));
    }
  if (!cover.empty()) ctx.tracer.occluded(cover);
  out.rays += cover.size();
  for (const auto& r : cover) out.covered = out.covered || r.blocked;
  for (int p = 0; p < kLatticePoints; ++p) {
    const Vec3 x = points[p];
    // Direct: E_d = (1/K) sum_j Le cos / p, on the side the sample's direction lies.
    for (size_t j = 0; j < K; ++j) {
      const LightSample s = ctx.lights.sample(x, samples.light[j][0], samples.light[j][1], samples.light[j][2]);
      const double cosine = s.valid ? glm::dot(n, s.wi) : 0.0;
      const double f = s.valid && s.pdf > 0 ? channel_mean(s.li) * std::abs(cosine) / s.pdf : 0.0;
      if (!(f > 0) || !std::isfinite(f)) continue;
      const int sd = cosine >= 0 ? 0 : 1;
      rays.push_back(light_shadow_ray(ctx, x + (sd == 0 ? eps : -eps) * n, s));
      pending.push_back({p, sd, false, f});
    }
    // One bounce: E_i = (1/G) sum_g kd(y) E_d(y), y the surface met along a cosine-distributed
    // direction (pdf cos / pi, so pi L_r(y) = kd(y) E_d(y) for a Lambertian y) and E_d(y) from one
    // light sample. What the gathers see of the sky and the sun is direct light, counted above.
    for (int sd = 0; sd < 2; ++sd)
      for (size_t g = 0; g < G; ++g) {
        const auto& u = samples.gather[g];
        const Vec3 w = frame[sd].to_world(sample_cosine_hemisphere(u[0], u[1]));
        Hit hit;
        ++out.rays;
        if (!ctx.tracer.intersect(x + (sd == 0 ? eps : -eps) * n, w, 0.0, std::numeric_limits<double>::infinity(), hit)) continue;
        const SurfaceHit y = make_surface_hit(ctx, hit, w);
        const double albedo = channel_mean(y.kd);
        if (!(albedo > 0)) continue;
        const LightSample s = ctx.lights.sample(y.position, u[2], u[3], u[4]);
        const double cosine = s.valid ? glm::dot(y.facing_normal, s.wi) : 0.0;
        const double f = s.valid && s.pdf > 0 && cosine > 0 ? albedo * channel_mean(s.li) * cosine / s.pdf : 0.0;
        if (!(f > 0) || !std::isfinite(f)) continue;
        rays.push_back(light_shadow_ray(ctx, y.position + eps * y.facing_normal, s));
        pending.push_back({p, sd, true, f});
      }
  }
  if (!rays.empty()) ctx.tracer.occluded(rays);
  out.rays += rays.size();
  Moments direct[kLatticePoints][2], bounce[kLatticePoints][2];
  for (size_t r = 0; r < rays.size(); ++r)
    if (!rays[r].blocked) (pending[r].gather ? bounce : direct)[pending[r].point][pending[r].side].add(pending[r].f);
  double mean[kLatticePoints][2], se2[kLatticePoints][2];
  for (int p = 0; p < kLatticePoints; ++p)
    for (int sd = 0; sd < 2; ++sd) {
      mean[p][sd] = direct[p][sd].mean(K) + (G > 0 ? bounce[p][sd].mean(G) : 0.0);
      se2[p][sd] = direct[p][sd].var_of_mean(K) + bounce[p][sd].var_of_mean(G);
    }
  int corner_of[3] = {0, 0, 0};  // the lattice index of corners a, b, c
  for (int p = 0; p < kLatticePoints; ++p)
    for (int k = 0; k < 3; ++k)
      if (lattice.b[p][k] == 1.0) corner_of[k] = p;
  for (int sd = 0; sd < 2; ++sd) {
    double peak = 0;
    for (int p = 0; p < kLatticePoints; ++p) peak = std::max(peak, mean[p][sd]);
    out.peak = std::max(out.peak, peak);
    for (int p = 0; p < kLatticePoints; ++p) {
      if (lattice.corner[p]) continue;
      double lerp = 0, noise2 = se2[p][sd];
      for (int k = 0; k < 3; ++k) {
        lerp += lattice.b[p][k] * mean[corner_of[k]][sd];
        noise2 += lattice.b[p][k] * lattice.b[p][k] * se2[corner_of[k]][sd];
      }
      const double dev = std::abs(mean[p][sd] - lerp);
      if (dev > tolerance * peak && dev > kNoiseZ * std::sqrt(noise2)) out.departure = std::max(out.departure, dev);
    }
  }
  return out;
}

double longest_edge2(const Scene& scene, uint32_t t) {
  const auto& tri = scene.triangles[t];
  return std::max({edge_length2(scene, tri[0], tri[1]), edge_length2(scene, tri[1], tri[2]), edge_length2(scene, tri[2], tri[0])});
}

}  // namespace

RefineStats refine_mesh(Scene& scene, const LightSpecs& specs, const RefineParams& params, int threads,
                        const RefineProgress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  RefineStats st;
  st.ran = true;
  const Vec3 extent = scene.bounds.hi - scene.bounds.lo;
  st.coarse = params.coarse > 0 ? params.coarse : std::max({extent.x, extent.y, extent.z}) / 8.0;
  st.fine = params.fine > 0 ? std::min(params.fine, st.coarse) : st.coarse / 16.0;
  subdivide_scene(scene, st.coarse);
  st.coarse_triangles = scene.triangles.size();
  st.coarse_vertices = scene.positions.size();

  // The tests trace against the coarse mesh: halving planar triangles changes no ray's hit.
  const Scene base = scene;
  const RayTracer tracer(base);
  const LightSet lights(base, specs);
  const TraceContext ctx{base, tracer, lights};
  SampleSet samples;
  const ScrambledSobol sobol(params.seed ^ 0x5ef1'7e5a'0000'0001ull);
  for (int j = 0; j < std::max(1, params.light_samples); ++j)
    samples.light.push_back({sobol.sample(uint64_t(j), 0), sobol.sample(uint64_t(j), 1), sobol.sample(uint64_t(j), 2)});
  for (int g = 0; g < params.gathers; ++g) {
    std::array<double, 5> u;
    for (int d = 0; d < 5; ++d) u[size_t(d)] = sobol.sample(uint64_t(g), 3 + d);
    samples.gather.push_back(u);
  }
  const Lattice lattice;
  const double fine2 = st.fine * st.fine * (1.0 + kEdgeTolerance);

  tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
  std::vector<uint8_t> settled(scene.triangles.size(), 0);  // tested and kept whole since
  for (int round = 0; round < kMaxRounds; ++round) {
    std::vector<uint32_t> candidates;
    for (uint32_t t = 0; t < scene.triangles.size(); ++t)
      if (!settled[t] && !scene.material_of(t).is_emitter() && longest_edge2(scene, t) > fine2) candidates.push_back(t);
    std::vector<TriangleTest> tests(candidates.size());
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<size_t>(0, candidates.size(), 64), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t i = r.begin(); i < r.end(); ++i) tests[i] = test_triangle(ctx, scene, candidates[i], lattice, samples, params.tolerance, params.cover);
      });
    });
    st.tested += candidates.size();
    for (const auto& tt : tests) st.shadow_rays += tt.rays;
    if (round == 0) {
      std::vector<double> peaks;
      for (const auto& tt : tests) peaks.push_back(tt.peak);
      if (!peaks.empty()) {
        const size_t q = std::min(peaks.size() - 1, size_t(0.99 * double(peaks.size())));
        std::nth_element(peaks.begin(), peaks.begin() + q, peaks.end());
        st.floor = kFloorShare * peaks[q];
      }
    }
    // Halve every edge longer than `fine` of the triangles that failed the test.
    std::unordered_set<uint64_t> marked;
    auto long_edge = [&](uint32_t a, uint32_t b) { return edge_length2(scene, a, b) > fine2; };
    size_t split = 0;
    for (size_t i = 0; i < candidates.size(); ++i) {
      const uint32_t t = candidates[i];
      const bool for_light = tests[i].departure > st.floor && tests[i].departure > 0;
      const bool for_cover = tests[i].covered && tests[i].peak > st.floor;
      if (for_light || for_cover) {
        ++split;
        if (!for_light) ++st.split_for_cover;
        const auto& tri = scene.triangles[t];
        for (int j = 0; j < 3; ++j)
          if (long_edge(tri[j], tri[(j + 1) % 3])) marked.insert(edge_key(tri[j], tri[(j + 1) % 3]));
      } else {
        settled[t] = 1;
      }
    }
    st.split_for_light += split;
    if (marked.empty()) {
      if (progress) progress(round, candidates.size(), 0, scene.triangles.size());
      break;
    }
    // A triangle with two halved edges has its third (if long) halved too: four similar children
    // in place of a corner and a quad, which would leave ever thinner triangles over the rounds.
    for (bool changed = true; changed;) {
      changed = false;
      for (const auto& tri : scene.triangles) {
        int n = 0, open = -1;
        for (int j = 0; j < 3; ++j) {
          if (marked.count(edge_key(tri[j], tri[(j + 1) % 3])))
            ++n;
          else
            open = j;
        }
        if (n == 2 && long_edge(tri[open], tri[(open + 1) % 3])) {
          marked.insert(edge_key(tri[open], tri[(open + 1) % 3]));
          changed = true;
        }
      }
    }
    const EdgeSplit s = split_edges(scene, [&](uint32_t a, uint32_t b) { return marked.count(edge_key(a, b)) > 0; });
    std::vector<uint8_t> next(scene.triangles.size());
    for (size_t t = 0; t < next.size(); ++t) next[t] = s.kept[t] && settled[s.parent[t]];
    settled = std::move(next);
    ++st.rounds;
    if (progress) progress(round, candidates.size(), split, scene.triangles.size());
  }
  if (st.rounds == kMaxRounds && progress) progress(kMaxRounds, 0, 0, scene.triangles.size());  // the last word
  st.triangles = scene.triangles.size();
  st.vertices = scene.positions.size();
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return st;
}

std::string refine_setting(const RefineParams& params) {
  std::string s = "auto:";
  s += format_double(params.coarse);
  s += ':';
  s += format_double(params.fine);
  s += ", tolerance " + format_double(params.tolerance) + ", " + std::to_string(params.light_samples) + " light samples, " +
       std::to_string(params.gathers) + " gathers" + (params.cover ? ", cover test" : "");
  return s;
}

std::string refine_description(const RefineParams& params, const RefineStats& stats) {
  return "auto: coarse " + format_double(stats.coarse) + ", fine " + format_double(stats.fine) + ", tolerance " +
         format_double(params.tolerance) + ", " + std::to_string(params.light_samples) + " light samples, " +
         std::to_string(params.gathers) + " gathers per side" + (params.cover ? ", cover test" : "");
}

}  // namespace shbake
