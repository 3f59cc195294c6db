// --max-edge auto: refinement where the direct light varies (mesh_refine.h).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "mesh_refine.h"
#include "scene.h"
#include "sh_ply.h"
#include "test_util.h"

namespace shbake {

namespace {

// A 10 x 10 floor at y = 0 under a sun straight above (a delta light), with or without a square
// occluder of half-side kHalf at height 1 whose shadow on the floor is the square |x|, |z| < kHalf.
// kHalf is not a dyadic fraction of the floor, so no subdivided edge lies on the shadow's boundary.
constexpr double kHalf = 2.3;
constexpr double kCoarse = 1.0, kFine = kCoarse / 16;

/// Appends the quad a b c d (counter-clockwise seen from the side it faces) as two triangles of
/// material 0.
void add_quad(Scene& s, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const uint32_t i = uint32_t(s.positions.size());
  for (const Vec3& q : {a, b, c, d}) {
    s.positions.push_back(q);
    s.bounds.extend(q);
  }
  s.triangles.push_back({i, i + 1, i + 2});
  s.triangles.push_back({i, i + 2, i + 3});
  s.triangle_material.insert(s.triangle_material.end(), 2, 0);
}

Scene floor_scene(bool occluder) {
  Scene s;
  Material grey;
  grey.name = "grey";
  grey.kd = Vec3(0.5);
  s.materials.push_back(grey);
  // Counter-clockwise seen from +y: both faces up.
  auto quad = [&](double h, double y) { add_quad(s, Vec3(-h, y, -h), Vec3(-h, y, h), Vec3(h, y, h), Vec3(h, y, -h)); };
  quad(5.0, 0.0);
  if (occluder) quad(kHalf, 1.0);
  return s;
}

LightSpecs sun_above() {
  LightSpecs l;
  SunLight sun;
  sun.direction = Vec3(0, 1, 0);
  sun.irradiance = Vec3(1.0);
  sun.angle_deg = 0;
  l.suns.push_back(sun);
  return l;
}

RefineParams params() {
  RefineParams p;
  p.enabled = true;
  p.coarse = kCoarse;
  p.fine = kFine;
  return p;
}

double longest_edge(const Scene& s, size_t t) {
  double m = 0;
  for (int j = 0; j < 3; ++j) m = std::max(m, glm::length(s.positions[s.triangles[t][j]] - s.positions[s.triangles[t][(j + 1) % 3]]));
  return m;
}

bool in_shadow(const Vec3& p) { return std::abs(p.x) < kHalf && std::abs(p.z) < kHalf; }
/// Distance in the floor's plane from p to the shadow square's boundary.
double to_boundary(const Vec3& p) {
  const double dx = std::abs(p.x) - kHalf, dz = std::abs(p.z) - kHalf;
  if (dx < 0 && dz < 0) return std::min(-dx, -dz);
  return std::hypot(std::max(dx, 0.0), std::max(dz, 0.0));
}

}  // namespace

// Across the shadow's boundary every floor triangle is split down to the finest edge (the
// centroid's interpolated value lies between a lit and a shadowed corner's, a third of the sun's
// irradiance or more from either, over the 10% tolerance); far from it (1.5 coarse edges) the floor
// stays as coarse as the uniform subdivision left it, and the occluder, lit evenly, is not split.
// The mesh stays crack-free: every edge is used by two triangles, except the two squares' outer edges.
TEST(Refine, SplitsAcrossAShadowBoundaryAndNowhereElse) {
  Scene s = floor_scene(true);
  const RefineStats st = refine_mesh(s, sun_above(), params());
  EXPECT_GT(st.rounds, 3) << "the boundary should be refined through several halvings";
  size_t straddling = 0, far_floor = 0;
  double coarse_longest[2] = {0, 0};  // of the floor's and the occluder's triangles after the uniform subdivision
  {
    Scene c = floor_scene(true);
    subdivide_scene(c, kCoarse);
    for (size_t t = 0; t < c.triangles.size(); ++t) {
      double& m = coarse_longest[c.positions[c.triangles[t][0]].y > 0.5];
      m = std::max(m, longest_edge(c, t));
    }
    EXPECT_EQ(st.coarse_triangles, c.triangles.size());
  }
  for (size_t t = 0; t < s.triangles.size(); ++t) {
    const auto& tri = s.triangles[t];
    const Vec3 a = s.positions[tri[0]], b = s.positions[tri[1]], c = s.positions[tri[2]];
    if (a.y > 0.5) {  // the occluder
      EXPECT_GE(longest_edge(s, t), 0.99 * coarse_longest[1]) << "occluder triangle " << t << " was split";
      continue;
    }
    if (in_shadow(a) != in_shadow(b) || in_shadow(a) != in_shadow(c)) {
      ++straddling;
      EXPECT_LE(longest_edge(s, t), kFine * (1 + 1e-6)) << "triangle " << t << " across the boundary at " << a.x << ", " << a.z;
    }
    if (std::min({to_boundary(a), to_boundary(b), to_boundary(c)}) > 1.5 * kCoarse) {
      ++far_floor;
      EXPECT_GE(longest_edge(s, t), 0.99 * coarse_longest[0]) << "floor triangle " << t << " far from the boundary was split";
    }
  }
  EXPECT_GT(straddling, size_t(4 * 4 * kHalf / kFine)) << "the boundary's length over the finest edge, at least once";
  EXPECT_GT(far_floor, 50u);
  // Against a uniform subdivision to the finest edge: the refined mesh is much smaller.
  Scene uniform = floor_scene(true);
  subdivide_scene(uniform, kFine);
  EXPECT_LT(s.triangles.size() * 5, uniform.triangles.size()) << s.triangles.size() << " refined, " << uniform.triangles.size() << " uniform";
  std::map<uint64_t, int> uses;
  for (const auto& tri : s.triangles)
    for (int j = 0; j < 3; ++j) ++uses[edge_key(tri[j], tri[(j + 1) % 3])];
  for (const auto& [key, n] : uses) {
    const Vec3 a = s.positions[uint32_t(key >> 32)], b = s.positions[uint32_t(key & 0xffffffffu)];
    const double h = a.y > 0.5 ? kHalf : 5.0;
    const bool outer = (std::abs(std::abs(a.x) - h) < 1e-9 && std::abs(std::abs(b.x) - h) < 1e-9 && a.x == b.x) ||
                       (std::abs(std::abs(a.z) - h) < 1e-9 && std::abs(std::abs(b.z) - h) < 1e-9 && a.z == b.z);
    EXPECT_EQ(n, outer ? 1 : 2) << "edge (" << a.x << ", " << a.y << ", " << a.z << ") - (" << b.x << ", " << b.y << ", " << b.z << ")";
  }
}

// --refine-cover 1: a thin wall standing on the floor under the sun overhead: the strip it covers (kWall wide,
// narrower than the lattice's step on every coarse triangle, so most of their ten test points miss
// it) is dark, and the viewer would show it lit. The segments between the test points, traced just
// above the floor, meet the wall: every floor triangle across the strip is refined to FINE, and
// those 1.5 COARSE away are left as the subdivision made them.
TEST(Refine, SplitsWhereSomethingStandsOnTheFace) {
  constexpr double kWallX = 0.37, kWall = 0.02, kWallZ = 3.0;  // the strip |x - kWallX| < kWall / 2, |z| < kWallZ
  Scene s = floor_scene(false);
  {
    const Vec3 lo(kWallX - kWall / 2, 0.0, -kWallZ), hi(kWallX + kWall / 2, 0.5, kWallZ);
    // Each face counter-clockwise seen from outside.
    const Vec3 p000 = lo, p100(hi.x, lo.y, lo.z), p010(lo.x, hi.y, lo.z), p110(hi.x, hi.y, lo.z);
    const Vec3 p001(lo.x, lo.y, hi.z), p101(hi.x, lo.y, hi.z), p011(lo.x, hi.y, hi.z), p111 = hi;
    add_quad(s, p010, p011, p111, p110);  // top, +y
    add_quad(s, p000, p100, p101, p001);  // bottom, -y, on the floor
    add_quad(s, p000, p001, p011, p010);  // -x
    add_quad(s, p100, p110, p111, p101);  // +x
    add_quad(s, p000, p010, p110, p100);  // -z
    add_quad(s, p001, p101, p111, p011);  // +z
  }
  RefineParams with_cover = params();
  with_cover.cover = true;
  const RefineStats st = refine_mesh(s, sun_above(), with_cover);
  EXPECT_GT(st.split_for_cover, 0u);
  auto on_floor = [&](size_t t) {
    for (int j = 0; j < 3; ++j)
      if (s.positions[s.triangles[t][j]].y != 0.0) return false;
    return glm::cross(s.positions[s.triangles[t][1]] - s.positions[s.triangles[t][0]],
                      s.positions[s.triangles[t][2]] - s.positions[s.triangles[t][0]]).y > 0;
  };
  size_t across = 0, far = 0;
  for (size_t t = 0; t < s.triangles.size(); ++t) {
    if (!on_floor(t)) continue;
    double x0 = 1e9, x1 = -1e9, z0 = 1e9, z1 = -1e9;
    for (int j = 0; j < 3; ++j) {
      const Vec3 q = s.positions[s.triangles[t][j]];
      x0 = std::min(x0, q.x), x1 = std::max(x1, q.x), z0 = std::min(z0, q.z), z1 = std::max(z1, q.z);
    }
    // A triangle inside the strip's z range that has corners on both sides of the wall (or in it).
    if (z0 > -kWallZ + kCoarse && z1 < kWallZ - kCoarse && x0 < kWallX - kWall / 2 && x1 > kWallX + kWall / 2) {
      ++across;
      EXPECT_LE(longest_edge(s, t), kFine * 1.01) << "floor triangle " << t << " across the wall, x " << x0 << " to " << x1;
    }
    const double dx = std::max({0.0, kWallX - kWall / 2 - x1, x0 - kWallX - kWall / 2});
    const double dz = std::max({0.0, -kWallZ - z1, z0 - kWallZ});
    if (std::hypot(dx, dz) > 1.5 * kCoarse) {
      ++far;
      EXPECT_GT(longest_edge(s, t), 0.5 * kCoarse) << "floor triangle " << t << " far from the wall was split";
    }
  }
  EXPECT_GT(across, size_t(2 * (2 * kWallZ - 2 * kCoarse) / kFine)) << "the wall's length over the finest edge, on each side";
  EXPECT_GT(far, 20u);
}

// A plane the sun lights evenly has no departure from linear anywhere: nothing is split.
TEST(Refine, LeavesAUniformlyLitPlaneAlone) {
  Scene s = floor_scene(false);
  const RefineStats st = refine_mesh(s, sun_above(), params());
  EXPECT_EQ(st.rounds, 0);
  EXPECT_EQ(st.triangles, st.coarse_triangles);
  EXPECT_EQ(st.split_for_light, 0u);
}

// The tests use fixed light samples and no shared state: the same mesh for any thread count.
TEST(Refine, IsTheSameForAnyThreadCount) {
  Scene one = floor_scene(true), two = floor_scene(true);
  refine_mesh(one, sun_above(), params(), 1);
  refine_mesh(two, sun_above(), params(), 2);
  EXPECT_TRUE(one.triangles == two.triangles);
  EXPECT_TRUE(one.positions == two.positions);
}

// The command line: --max-edge auto bakes the refined mesh, says so in the report and the file's
// metadata, and malformed forms are refused with exit status 2.
TEST(Refine, CommandLine) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("shbake-refine-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string box = test::source_dir() + "/scenes/cornell-box/cornell-box.obj";
  const std::string bin = SHBAKE_BINARY;
  const fs::path ply = dir / "auto.ply", report = dir / "auto.json";
  const auto r = test::run_command(bin + " bake " + box + " --max-edge auto:70 --paths 64 --quiet --out " + ply.string() +
                                       " --report " + report.string(),
                                   dir / "log");
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(report));
  ASSERT_TRUE(j.contains("refine")) << j.dump();
  EXPECT_EQ(j["refine"]["coarse"].get<double>(), 70.0);
  EXPECT_EQ(j["refine"]["fine"].get<double>(), 70.0 / 16);
  EXPECT_GT(j["refine"]["triangles"].get<size_t>(), j["refine"]["coarse_triangles"].get<size_t>());
  EXPECT_EQ(j["triangles"].get<size_t>(), j["refine"]["triangles"].get<size_t>());
  const ShMesh mesh = read_sh_ply(ply.string());
  EXPECT_EQ(mesh.meta("max_edge").rfind("auto: coarse 70, fine 4.375, tolerance 0.1", 0), 0u) << mesh.meta("max_edge");
  // Probes alone: the refinement, which only places vertices, is left out and the report says so.
  {
    const fs::path vdb = dir / "probes.vdb", probe_report = dir / "probes.json";
    const auto p = test::run_command(bin + " bake " + box + " --max-edge auto:70 --voxel 100 --paths 64 --quiet --out " + vdb.string() +
                                         " --report " + probe_report.string(),
                                     dir / "log");
    ASSERT_EQ(p.code, 0) << p.output;
    const nlohmann::json pj = nlohmann::json::parse(std::ifstream(probe_report));
    EXPECT_FALSE(pj.contains("refine")) << pj.dump();
    EXPECT_EQ(pj["max_edge"].get<std::string>(), "auto, not run: no vertices to bake");
    EXPECT_LT(pj["triangles"].get<size_t>(), j["refine"]["coarse_triangles"].get<size_t>()) << "the mesh as loaded";
  }
  for (const char* bad : {"auto:0", "auto:10:20", "auto:", "auto:x", "automatic", "-1", "auto:5:0"}) {
    const auto b = test::run_command(bin + " bake " + box + " --max-edge " + bad + " --paths 8 --quiet --out " + ply.string(), dir / "log");
    EXPECT_EQ(b.code, 2) << bad << ": " << b.output;
    EXPECT_NE(b.output.find("--max-edge"), std::string::npos) << b.output;
  }
  fs::remove_all(dir);
}

}  // namespace shbake
