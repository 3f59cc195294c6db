// Transport that the local estimator's connections cannot carry (light straight off a mirror), and
// light that must not arrive at all (through a contact of two surfaces): issue 13, items 1 and 2.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <unistd.h>

#include "lights.h"
#include "ray_tracer.h"
#include "rng.h"
#include "scene.h"
#include "sh.h"
#include "trace_context.h"
#include "sh_mesh_query.h"
#include "test_util.h"

namespace shbake {
namespace {

namespace fs = std::filesystem;

BakeParams params(uint64_t paths, EstimatorKind kind, uint64_t seed = 23) { return test::bake_params(paths, kind, seed); }

using test::kFamilyAlpha;

/// Local against forward, coefficient by coefficient (green channel, bands 0 to `max_band`), at
/// every lit point side that `use` accepts: the two estimators reach light off a mirror by
/// different means (gathers continued through the mirror; per-point paths), so their means must
/// agree within z combined standard errors, z Sidak-corrected over the comparisons at family
/// false-alarm rate kFamilyAlpha and widened to Student's t for the batches' degrees of freedom.
/// Coefficients below kFloorShare of the point's C_0 are not compared: there both means are noise
/// about zero and the test would only restate the standard errors. Returns the worst |z|.
constexpr double kFloorShare = 0.05;

template <class Use>
double compare_estimators(const test::BakedScene& local, const test::BakedScene& fwd, int max_band, Use&& use, size_t& compared) {
  const SamplePoints& pts = *local.points;
  struct Item {
    size_t i;
    int side, k;
  };
  std::vector<Item> items;
  for (size_t i = 0; i < pts.size(); ++i) {
    if (!use(i)) continue;
    for (int s = 0; s < pts.sides[i]; ++s) {
      if (local.result.point_side_error[2 * i + s] < 0 || fwd.result.point_side_error[2 * i + s] < 0) continue;
      const double c0 = std::abs(fwd.result.mean[pts.slot(i, s, 0, 1)]);
      const int kmax = std::min<int>(pts.coeff_count[i], (max_band + 1) * (max_band + 1));
      for (int k = 0; k < kmax; ++k)
        if (std::abs(fwd.result.mean[pts.slot(i, s, k, 1)]) > kFloorShare * c0) items.push_back({i, s, k});
    }
  }
  compared = items.size();
  const double dof = double(std::min(local.result.stats.batches, fwd.result.stats.batches) - 1);
  const double z = test::student_bound(test::sidak_z(kFamilyAlpha, std::max<size_t>(items.size(), 1)), dof);
  double worst = 0;
  for (const Item& it : items) {
    const size_t j = pts.slot(it.i, it.side, it.k, 1);
    const double se = std::hypot(local.result.std_error[j], fwd.result.std_error[j]);
    const double d = local.result.mean[j] - fwd.result.mean[j];
    worst = std::max(worst, std::abs(d) / se);
    EXPECT_LT(std::abs(d), z * se) << "point " << it.i << " side " << it.side << " coefficient " << it.k << " at (" << pts.position[it.i].x << ", "
                                   << pts.position[it.i].y << ", " << pts.position[it.i].z << "): local " << local.result.mean[j]
                                   << ", forward " << fwd.result.mean[j] << ", combined standard error " << se;
  }
  std::printf("  %zu coefficients compared, worst |z| %.2f (bound %.2f)\n", items.size(), worst, z);
  return worst;
}

}  // namespace

// A box whose floor is a mirror and whose other walls are black (tests/scenes/mirror-image.obj):
// a probe sees the lamp above and its image in the mirror below, and most probes are farther from
// the mirror than the clamp radius (0.69), so no compensation gather reached the image before the
// fix. Before it, the local band 0 was 0.855 of the forward one (median; 5th percentile 0.74) and
// the band-1 coefficient toward the mirror up to 30% off; this test failed at most probes.
TEST(Transport, ProbesSeeTheLampsImageInAMirrorBeyondTheClampRadius) {
  test::BakeSpec spec;
  spec.voxel = 0.5;
  const std::string scene = test::source_dir() + "/tests/scenes/mirror-image.obj";
  const test::BakedScene local = test::bake_file(scene, spec, params(100000, EstimatorKind::Local));
  const test::BakedScene fwd = test::bake_file(scene, spec, params(16384, EstimatorKind::Forward));
  const SamplePoints& pts = *local.points;
  size_t probes = 0, beyond = 0;
  for (size_t i = pts.surface_count; i < pts.size(); ++i) {
    ++probes;
    if (pts.sample_position[i].z > local.scene->bounds.diagonal() * kDefaultProbeClampFraction) ++beyond;
  }
  ASSERT_GT(probes, 100u);
  EXPECT_GT(beyond, probes / 2) << "most probes should be beyond the clamp radius from the mirror";
  size_t compared = 0;
  compare_estimators(local, fwd, 2, [&](size_t i) { return pts.is_probe(i); }, compared);
  EXPECT_GT(compared, 3 * probes) << "band 0 and the band-1 coefficient toward the mirror, at least, at every probe";
}

namespace {

/// The built-in Cornell box with its green wall made a perfect mirror of reflectance 0.9.
std::string mirror_wall_cornell_box() {
  const fs::path dir = fs::temp_directory_path() / ("shbake-mirror-box-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  fs::copy_file(test::source_dir() + "/scenes/cornell-box/cornell-box.obj", dir / "cornell-box.obj", fs::copy_options::overwrite_existing);
  std::ifstream in(test::source_dir() + "/scenes/cornell-box/cornell-box.mtl");
  std::stringstream mtl;
  std::string line;
  bool green = false;
  while (std::getline(in, line)) {
    if (line.rfind("newmtl", 0) == 0) green = line == "newmtl green";
    if (green && line.rfind("Kd", 0) == 0) line = "illum 3\nKd 0 0 0";
    if (green && line.rfind("Ks", 0) == 0) line = "Ks 0.9 0.9 0.9";
    mtl << line << "\n";
  }
  std::ofstream(dir / "cornell-box.mtl") << mtl.str();
  return (dir / "cornell-box.obj").string();
}

}  // namespace

// The Cornell box with a mirror for its green wall: probes and the floor's vertices, local against
// forward (bands 0 and 1). Before the fix the local C_0 of the probes was 0.90 of the forward one
// (median, 194 probes at voxel 100: issue 13) and this test failed.
TEST(Transport, MirrorWallCornellBoxLocalAgreesWithForward) {
  test::BakeSpec spec;
  spec.voxel = 140;
  spec.max_edge = 140;
  const std::string scene = mirror_wall_cornell_box();
  const test::BakedScene local = test::bake_file(scene, spec, params(120000, EstimatorKind::Local));
  const test::BakedScene fwd = test::bake_file(scene, spec, params(8192, EstimatorKind::Forward));
  fs::remove_all(fs::path(scene).parent_path());
  const SamplePoints& pts = *local.points;
  auto on_floor = [&](size_t i) { return !pts.is_probe(i) && pts.position[i].y < 1e-6 && std::abs(pts.normal[i].y) > 0.99; };
  size_t floor_vertices = 0;
  for (size_t i = 0; i < pts.surface_count; ++i) floor_vertices += on_floor(i);
  ASSERT_GT(floor_vertices, 10u);
  ASSERT_GT(pts.size() - pts.surface_count, 50u);
  size_t compared = 0;
  compare_estimators(local, fwd, 1, [&](size_t i) { return pts.is_probe(i) || on_floor(i); }, compared);
  EXPECT_GT(compared, pts.size() - pts.surface_count + floor_vertices);
}

// Two rooms split by a wall of zero thickness that stands on the floor and meets the ceiling and
// the side walls along T-junctions (tests/scenes/two-rooms.obj); the lamp is in one room. Nothing
// can reach the other room, so anything a bake puts there came through a contact. Transport without
// leaks gives exactly 0 there; kLeakBound allows for round-off in the connections of the wall's
// edge-on vertices. The two mechanisms this catches (shadow rays whose last stretch was never
// tested, and rays that slip between the two triangles of a quad) and what each let through are in
// docs/STABILITY.md, section 7.
TEST(Transport, NoLightThroughContacts) {
  constexpr double kLeakBound = 1e-6;
  const std::string scene = test::source_dir() + "/tests/scenes/two-rooms.obj";
  test::BakeSpec spec;
  spec.max_edge = 0.2;
  for (EstimatorKind kind : {EstimatorKind::Local, EstimatorKind::Forward}) {
    const test::BakedScene b = test::bake_file(scene, spec, params(kind == EstimatorKind::Local ? 40000 : 8192, kind));
    const SamplePoints& pts = *b.points;
    double lit_sum = 0, dark_max = 0;
    size_t lit = 0, dark = 0;
    Vec3 worst(0.0);
    for (size_t i = 0; i < pts.surface_count; ++i) {
      if (b.scene->materials[pts.material[i]].is_emitter()) continue;
      for (int s = 0; s < pts.sides[i]; ++s) {
        // Which room a side faces: a step off the surface along the side's normal.
        const double x = pts.position[i].x + (s == 0 ? 1e-3 : -1e-3) * pts.normal[i].x;
        const double c0 = b.result.mean[pts.slot(i, s, 0, 1)];
        if (x < 0.9 && pts.position[i].x < 0.9 + 1e-9) {
          lit_sum += c0;
          ++lit;
        } else if (x > 0.9) {
          ++dark;
          if (c0 > dark_max) {
            dark_max = c0;
            worst = pts.position[i];
          }
        }
      }
    }
    ASSERT_GT(lit, 500u);
    ASSERT_GT(dark, 500u);
    const double ratio = dark_max / (lit_sum / double(lit));
    std::printf("  %s: brightest dark side %.3g of the lit mean, at (%g, %g, %g)\n", kind == EstimatorKind::Local ? "local" : "forward", ratio,
                worst.x, worst.y, worst.z);
    EXPECT_LT(ratio, kLeakBound) << (kind == EstimatorKind::Local ? "local" : "forward") << " estimator: light leaked to (" << worst.x << ", "
                                 << worst.y << ", " << worst.z << ")";
  }
}

// The cause of a leak that NoLightThroughContacts caught once (with Embree's AVX2 kernels and
// another stream of gather directions): a ray from the dark room met the floor at the very foot of
// the partition, and the hit point, rebuilt from float barycentrics, came out at x = 0.899999976,
// behind the wall at x = 0.9; the path went on in the lit room. make_surface_hit steps the point
// back along the ray (trace_context.h). Here rays from both rooms aim exactly at the partition's
// four contact lines (floor, ceiling, side walls), from random points, under each of Embree's
// kernels this CPU runs; every hit, offset off its surface as every ray and connection from it is,
// must stay in the room its ray came from. Without the step, 12-13% of these hits came out behind
// the wall under every kernel (checked when this was written). Deterministic: no tolerance.
TEST(Transport, HitsAtContactLinesStayOnTheRaysSide) {
  constexpr double kWall = 0.9;
  Scene scene = load_obj_scene(test::source_dir() + "/tests/scenes/two-rooms.obj");
  const LightSet lights(scene, LightSpecs{});
  int configs = 0;
  for (const char* config : {"", "isa=sse4.2", "isa=avx2", "isa=avx512"}) {
    std::unique_ptr<RayTracer> tracer;
    try {
      tracer = std::make_unique<RayTracer>(scene, config);
    } catch (const std::runtime_error&) {
      continue;  // a kernel this CPU does not run
    }
    ++configs;
    const TraceContext ctx{scene, *tracer, lights};
    const double eps = tracer->epsilon();
    Pcg32 rng(77, 1);
    int hits = 0, wrong = 0;
    for (int r = 0; r < 40000; ++r) {
      const bool dark = r % 2 == 0;
      const Vec3 origin(dark ? 0.95 + 1.0 * rng.uniform() : 0.05 + 0.8 * rng.uniform(), 0.05 + 0.9 * rng.uniform(), 0.05 + 0.9 * rng.uniform());
      const double a = 0.02 + 0.96 * rng.uniform();
      const Vec3 targets[4] = {Vec3(kWall, 0, a), Vec3(kWall, 1, a), Vec3(kWall, a, 0), Vec3(kWall, a, 1)};
      const Vec3 dir = glm::normalize(targets[(r / 2) % 4] - origin);
      Hit hit;
      if (!tracer->intersect(origin, dir, 0.0, 1e300, hit)) continue;
      ++hits;
      const SurfaceHit s = make_surface_hit(ctx, hit, dir);
      const Vec3 next = s.position + s.facing_normal * eps;  // where every ray from the hit starts
      if ((next.x > kWall) != dark) ++wrong;
    }
    EXPECT_GT(hits, 39000) << config;
    EXPECT_EQ(wrong, 0) << "Embree \"" << config << "\": " << wrong << " of " << hits << " hits at the contact lines came out behind the wall";
  }
  EXPECT_GE(configs, 1);
}

namespace {

/// A closed black box [0,1]^3 with an emissive mirror (Ke 2, Ks 0.5) across its middle at y = 0.5,
/// facing up, and optionally a lamp (Ke 1) under it that lights the mirror's back.
std::string emissive_mirror_box(bool lamp_below) {
  const fs::path dir = fs::temp_directory_path() / ("shbake-emissive-mirror-" + std::to_string(::getpid()) + (lamp_below ? "-lamp" : ""));
  fs::create_directories(dir);
  std::ofstream(dir / "box.mtl") << "newmtl black\nKd 0 0 0\nnewmtl glowing_mirror\nillum 3\nKs 0.5 0.5 0.5\nKe 2 2 2\n"
                                    "newmtl lamp\nKd 0 0 0\nKe 1 1 1\n";
  std::ofstream obj(dir / "box.obj");
  obj << "mtllib box.mtl\nusemtl black\n"
         "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
         "f 1 2 3 4\nf 5 8 7 6\nf 1 5 6 2\nf 2 6 7 3\nf 3 7 8 4\nf 4 8 5 1\n"
         // The mirror, counter-clockwise seen from above: its front (and its Ke) faces +y.
         "usemtl glowing_mirror\nv 0.25 0.5 0.25\nv 0.25 0.5 0.75\nv 0.75 0.5 0.75\nv 0.75 0.5 0.25\nf 9 10 11 12\n";
  if (lamp_below) obj << "usemtl lamp\nv 0.3 0.1 0.3\nv 0.3 0.1 0.7\nv 0.7 0.1 0.7\nv 0.7 0.1 0.3\nf 13 14 15 16\n";
  return (dir / "box.obj").string();
}

}  // namespace

// An emissive mirror (illum 3 with Ke) shows its Ke from the front: its vertices store the incident
// field, looked up in the reflected direction, so Ke is a constant added to it. In a black box the
// mirror reflects nothing, and the radiance seen from above is Ke exactly (float round-off:
// kExact). Before the fix the emission was dropped and this read 0. With a lamp under it, the
// mirror's back copy (it is lit from behind) shows no Ke: emission is one-sided.
TEST(Transport, EmissiveMirrorShowsItsKeFromTheFrontOnly) {
  constexpr double kExact = 1e-5;
  constexpr double kKe = 2.0;
  test::BakeSpec spec;
  {
    const std::string scene = emissive_mirror_box(false);
    const test::BakedScene b = test::bake_file(scene, spec, params(2000, EstimatorKind::Local));
    fs::remove_all(fs::path(scene).parent_path());
    for (const std::array<double, 3>& dir : {std::array<double, 3>{0, -1, 0}, {0.3, -1, 0.2}, {-0.3, -0.7, 0.1}}) {
      const auto q = query_radiance(b.mesh, {0.5, 0.9, 0.5}, dir);
      ASSERT_TRUE(q.has_value());
      ASSERT_EQ(b.mesh.kinds[b.mesh.faces[q->face][0]], static_cast<uint8_t>(SampleKind::Mirror));
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(q->radiance[c], kKe, kExact * kKe) << "channel " << c;
    }
  }
  {
    const std::string scene = emissive_mirror_box(true);
    const test::BakedScene b = test::bake_file(scene, spec, params(20000, EstimatorKind::Local));
    fs::remove_all(fs::path(scene).parent_path());
    const ShMesh& m = b.mesh;
    const int nk = sh_count(m.order);
    size_t pairs = 0;
    for (size_t front = 0; front < m.positions.size(); ++front) {
      if (m.kinds[front] != static_cast<uint8_t>(SampleKind::Mirror) || m.normals[front][1] < 0.5f) continue;
      for (size_t back = 0; back < m.positions.size(); ++back) {
        if (m.kinds[back] != static_cast<uint8_t>(SampleKind::Mirror) || m.normals[back][1] > -0.5f || m.positions[back] != m.positions[front])
          continue;
        ++pairs;
        for (int k = 0; k < nk; ++k)
          for (int c = 0; c < 3; ++c) {
            const double expected = m.coeffs[size_t(nk) * 3 * front + 3 * k + c] - (k == 0 ? kTwoSqrtPi * kKe : 0.0);
            EXPECT_NEAR(m.coeffs[size_t(nk) * 3 * back + 3 * k + c], expected, kExact * kTwoSqrtPi * kKe) << "coefficient " << k;
          }
      }
    }
    EXPECT_EQ(pairs, 4u) << "every corner of the mirror has a back copy";
  }
}

}  // namespace shbake
