// Geometry and light extremes (issue 6): a correct result or a clear error, and never NaN or Inf.
// Scenes are written on the fly from the unit furnace (albedo 0.5, Le 1: radiance 2 everywhere).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "error.h"
#include "test_util.h"

#include <unistd.h>  // getpid: a folder per test process, so that ctest -j runs do not collide

namespace shbake {

namespace {

namespace fs = std::filesystem;

fs::path scratch() {
  return test::scratch_dir("shbake-extremes");
}

/// The unit furnace's six inward walls, each point mapped through `f`, plus `extra` OBJ lines;
/// materials: `wall` (Kd 0.5, Ke 1) or, with emitting_walls false, Ke 0, plus `lamp` (Ke lamp_ke).
std::string write_box(const std::string& name, const std::function<Vec3(Vec3)>& f, const std::string& extra = "",
                      bool emitting_walls = true, double lamp_ke = 0) {
  const fs::path obj = scratch() / (name + ".obj"), mtl = scratch() / (name + ".mtl");
  {
    std::ofstream m(mtl);
    m << "newmtl wall\nKd 0.5 0.5 0.5\nKe " << (emitting_walls ? "1 1 1" : "0 0 0") << "\n";
    m << "newmtl lamp\nKd 0 0 0\nKe " << lamp_ke << " " << lamp_ke << " " << lamp_ke << "\n";
  }
  const double quads[6][4][3] = {{{0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1}}, {{1, 0, 1}, {1, 1, 1}, {1, 1, 0}, {1, 0, 0}},
                                 {{0, 0, 1}, {1, 0, 1}, {1, 0, 0}, {0, 0, 0}}, {{0, 1, 0}, {1, 1, 0}, {1, 1, 1}, {0, 1, 1}},
                                 {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{0, 1, 1}, {1, 1, 1}, {1, 0, 1}, {0, 0, 1}}};
  std::ofstream o(obj);
  o.precision(17);
  o << "mtllib " << mtl.filename().string() << "\nusemtl wall\n";
  int v = 0;
  for (const auto& q : quads) {
    for (const auto& p : q) {
      const Vec3 w = f(Vec3(p[0], p[1], p[2]));
      o << "v " << w.x << " " << w.y << " " << w.z << "\n";
    }
    o << "f " << v + 1 << " " << v + 2 << " " << v + 3 << " " << v + 4 << "\n";
    v += 4;
  }
  o << extra;
  return obj.string();
}

void expect_all_finite(const test::BakedScene& b) {
  for (double x : b.result.mean) ASSERT_TRUE(std::isfinite(x));
  for (double x : b.result.std_error) ASSERT_TRUE(std::isfinite(x));
  for (float x : b.mesh.coeffs) ASSERT_TRUE(std::isfinite(x));
  for (float x : b.volume.coeffs) ASSERT_TRUE(std::isfinite(x));
}

/// Every point's C_0 within `tolerance` of the furnace's 2 (vertices' front sides and probes).
double worst_furnace_deviation(const test::BakedScene& b, double tolerance) {
  const double exact = 2.0 * std::sqrt(std::numbers::pi) * 2.0;
  const SamplePoints& pts = *b.points;
  double worst = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    const double rel = std::abs(b.result.mean[pts.slot(i, 0, 0, 1)] / exact - 1.0);
    worst = std::max(worst, rel);
    EXPECT_LT(rel, tolerance) << (pts.is_probe(i) ? "probe " : "vertex ") << i << " at " << pts.position[i].x << " "
                              << pts.position[i].y << " " << pts.position[i].z;
  }
  return worst;
}

// With 20k paths a vertex of this furnace has a standard error of about 0.55% (0.17% at 200k,
// Furnace tests): 3% is over 5 of them, so a failure means a real loss, not noise.
constexpr double kFurnaceTolerance = 0.03;

BakeParams quick(uint64_t paths, EstimatorKind kind = EstimatorKind::Local) { return test::bake_params(paths, kind, 17); }

}  // namespace

// Radiance does not depend on units or position (DESIGN.md): the furnace scaled to 1e-4 and 1e4,
// and moved 1e6 away from the origin (where float has 1/16 of a unit), gives 2 everywhere. The ray
// tracer works relative to the scene's centre and its epsilon scales with the scene.
TEST(Extremes, ScaleAndDistanceFromTheOrigin) {
  size_t points_at_unit_scale = 0;
  struct Case {
    const char* name;
    double scale, offset;
  } cases[] = {{"unit", 1, 0}, {"tiny", 1e-4, 0}, {"huge", 1e4, 0}, {"far", 1, 1e6}, {"far-tiny", 1e-2, 1e5}};
  for (const Case& c : cases) {
    const std::string path = write_box(c.name, [&](Vec3 p) { return p * c.scale + Vec3(c.offset); });
    test::BakeSpec spec;
    spec.max_edge = 0.25 * c.scale;
    spec.voxel = 0.25 * c.scale;
    const test::BakedScene b = test::bake_file(path, spec, quick(20000));
    expect_all_finite(b);
    // The same probes are valid at every scale and place (placement works relative to the scene).
    if (points_at_unit_scale == 0) points_at_unit_scale = b.points->size();
    EXPECT_EQ(b.points->size(), points_at_unit_scale) << c.name;
    const double worst = worst_furnace_deviation(b, kFurnaceTolerance);
    std::printf("  %s (scale %g, offset %g): %zu points, worst deviation %.2f%%\n", c.name, c.scale, c.offset, b.points->size(),
                100 * worst);
  }
}

// Probes a hair (1e-7 of the box) inside a wall: moved off it or left out, never baked on it; the
// moved ones see the furnace's radiance like the others.
TEST(Extremes, ProbesAHairFromAWall) {
  const std::string path = write_box("hair", [](Vec3 p) { return p * (1.0 + 1e-7); });
  test::BakeSpec spec;
  spec.vertices = false;
  spec.voxel = 0.25;  // probes at 0 and 1: on the walls, or 1e-7 inside them
  const test::BakedScene b = test::bake_file(path, spec, quick(40000));
  expect_all_finite(b);
  const double clearance = b.probes.clearance;
  for (const Vec3& p : b.probes.position)
    for (int a = 0; a < 3; ++a) {
      EXPECT_GE(p[a], clearance * 0.999) << "probe within the clearance of a wall";
      EXPECT_LE(p[a], 1.0 + 1e-7 - clearance * 0.999);
    }
  EXPECT_GT(b.probes.moved_count + b.probes.too_close, 0u);
  const double worst = worst_furnace_deviation(b, kFurnaceTolerance);
  std::printf("  %zu probes (%llu moved, %llu too close, %llu outside), worst deviation %.2f%%\n", b.probes.position.size(),
              (unsigned long long)b.probes.moved_count, (unsigned long long)b.probes.too_close,
              (unsigned long long)b.probes.inside_solid, 100 * worst);
}

// Degenerate triangles (a repeated vertex, three collinear points, a sliver of area 1e-30) are
// skipped with a warning, and the rest of the furnace bakes as before.
TEST(Extremes, DegenerateTrianglesAreSkipped) {
  const std::string extra =
      "v 0.5 0.5 0.5\nv 0.6 0.5 0.5\nv 0.7 0.5 0.5\nv 0.5 0.5 0.500000000000001\n"
      "f 25 25 26\nf 25 26 27\nf 25 26 28\n";
  const std::string path = write_box("degenerate", [](Vec3 p) { return p; }, extra);
  test::BakeSpec spec;
  spec.max_edge = 0.25;
  const test::BakedScene b = test::bake_file(path, spec, quick(40000));
  expect_all_finite(b);
  EXPECT_FALSE(b.scene->warnings.empty());
  const double worst = worst_furnace_deviation(b, kFurnaceTolerance);
  std::printf("  %zu warnings, worst deviation %.2f%%\n", b.scene->warnings.size(), 100 * worst);
}

// Lights at the extremes, in a box whose walls do not emit: a light a millionth of the box with
// Ke 1e12 (the power of a unit lamp), a light touching two walls, and a light standing on edge to
// the floor (grazing). The two estimators reach the light by different means (connections from its
// nodes; next-event estimation from every point), so their band-0 means must agree within their
// combined standard errors, Sidak-corrected (family rate 1e-3). Beside a touching or grazing light
// the walls near it are bright secondary sources that a path from a far point finds only by chance:
// at 2048 paths per point the forward means there are skewed low, by up to 8% with a spread that
// does not show it (at 16384 paths the worst such point agreed with the local estimate within
// 1.5%). Those two cases allow kForwardSkew of the value on top of z standard errors; the tiny
// light allows nothing. Sides darker than 1% of the median (the gap above the touching light) are
// not compared: the error figure judges them against that floor (docs/ERROR.md).
TEST(Extremes, TinyTouchingAndGrazingLights) {
  constexpr double kForwardSkew = 0.10;
  struct Case {
    const char* name;
    std::string lamp;
    double ke, skew;
  } cases[] = {
      {"tiny", "v 0.5 0.999 0.5\nv 0.500001 0.999 0.5\nv 0.500001 0.999 0.500001\nv 0.5 0.999 0.500001\n", 1e12, 0.0},
      // Against the walls x = 0 and z = 0, 0.01 below the ceiling, facing down. (In the ceiling's
      // own plane the two surfaces would overlap: which one a ray meets is then arbitrary.)
      {"touching", "v 0 0.99 0\nv 0.3 0.99 0\nv 0.3 0.99 0.3\nv 0 0.99 0.3\n", 10, kForwardSkew},
      // Upright, its normal along +x, grazing the floor it stands on.
      {"grazing", "v 0.5 0 0.4\nv 0.5 0.2 0.4\nv 0.5 0.2 0.6\nv 0.5 0 0.6\n", 10, kForwardSkew},
  };
  for (const Case& c : cases) {
    const std::string lamp = "usemtl lamp\n" + c.lamp + "f 25 26 27 28\n";
    const std::string path = write_box(std::string("lamp-") + c.name, [](Vec3 p) { return p; }, lamp, false, c.ke);
    test::BakeSpec spec;
    spec.max_edge = 0.25;
    spec.voxel = 0.25;
    const test::BakedScene local = test::bake_file(path, spec, quick(20000));
    // 2048 paths per point: at 256 the forward means of the probes beside the grazing light were
    // half their value, with a spread that did not show it (a few rare bright paths carry them).
    const test::BakedScene fwd = test::bake_file(path, spec, quick(2048, EstimatorKind::Forward));
    expect_all_finite(local);
    expect_all_finite(fwd);
    const SamplePoints& pts = *local.points;
    const double z = test::sidak_z(1e-3, pts.size() * 2);
    std::vector<double> values;
    for (size_t i = 0; i < pts.size(); ++i)
      for (int s = 0; s < pts.sides[i]; ++s)
        if (local.result.point_side_error[2 * i + s] >= 0) values.push_back(local.result.mean[pts.slot(i, s, 0, 1)]);
    std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
    const double floor = 0.01 * values[values.size() / 2];
    double worst = 0;
    size_t compared = 0;
    for (size_t i = 0; i < pts.size(); ++i)
      for (int s = 0; s < pts.sides[i]; ++s) {
        if (local.result.point_side_error[2 * i + s] < 0 || fwd.result.point_side_error[2 * i + s] < 0) continue;
        if (!pts.is_probe(i) && local.scene->materials[pts.material[i]].is_emitter()) continue;
        if (local.result.mean[pts.slot(i, s, 0, 1)] < floor) continue;
        const size_t j = pts.slot(i, s, 0, 1);
        const double se = std::hypot(local.result.std_error[j], fwd.result.std_error[j]);
        const double d = std::abs(local.result.mean[j] - fwd.result.mean[j]);
        ++compared;
        worst = std::max(worst, d / se);
        EXPECT_LT(d, z * se + c.skew * fwd.result.mean[j]) << c.name << ": point " << i << " side " << s << " at " << pts.position[i].x << " "
                             << pts.position[i].y << " " << pts.position[i].z << ": local " << local.result.mean[j] << ", forward "
                             << fwd.result.mean[j];
      }
    EXPECT_GT(compared, pts.size() / 2) << c.name;
    std::printf("  %s light: %zu sides compared, worst |z| %.2f (bound %.2f); estimated error local %.2f%%, forward %.2f%%\n", c.name,
                compared, worst, z, 100 * local.result.stats.relative_error, 100 * fwd.result.stats.relative_error);
  }
}

}  // namespace shbake
