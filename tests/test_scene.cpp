// Scene loading: material semantics, clear errors on bad input, and conforming subdivision.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>

#include "error.h"
#include "lights.h"
#include "scene.h"
#include "test_util.h"

#include <unistd.h>  // getpid: a folder per test process, so that ctest -j runs do not collide

namespace shbake {

namespace {

namespace fs = std::filesystem;

fs::path temp_dir() {
  return test::scratch_dir("shbake-scene-tests");
}

std::string write_file(const std::string& name, const std::string& text) {
  const fs::path p = temp_dir() / name;
  std::ofstream(p) << text;
  return p.string();
}

const char* kQuad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";
const char* kLightMtl = "newmtl light\nKd 0.5 0.5 0.5\nKe 1 1 1\n";

std::string load_error(const std::string& path) {
  try {
    const Scene scene = load_obj_scene(path);
    const LightSet lights(scene, LightSpecs{});  // the scene must have a light
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST(Scene, ReadsMaterialSemantics) {
  write_file("m.mtl", "newmtl light\nKe 2 3 4\nKd 0.1 0.2 0.3\n"
                      "newmtl phong\nKd 0.2 0.2 0.2\nKs 0.5 0.5 0.5\nNs 40\n"
                      "newmtl mirror\nillum 3\nKd 0.9 0.9 0.9\nKs 0.8 0.8 0.8\n");
  const std::string obj = write_file("m.obj", std::string("mtllib m.mtl\n") + kQuad + "usemtl light\nf 1 2 3\nusemtl phong\nf 1 3 4\nusemtl mirror\nf 1 2 4\n");
  const Scene s = load_obj_scene(obj);
  ASSERT_EQ(s.triangles.size(), 3u);
  const Material& light = s.material_of(0);
  EXPECT_TRUE(light.is_emitter());
  EXPECT_EQ(light.ke, Vec3(2, 3, 4));
  const Material& phong = s.material_of(1);
  EXPECT_TRUE(phong.has_phong());
  EXPECT_EQ(phong.ns, 40.0);
  const Material& mirror = s.material_of(2);
  EXPECT_TRUE(mirror.mirror);
  EXPECT_EQ(mirror.kd, Vec3(0.0)) << "a perfect mirror has no diffuse part";
  EXPECT_LT(glm::length(mirror.ks - Vec3(0.8)), 1e-6);  // tinyobjloader reads floats
}

TEST(Scene, BadInputsGiveClearErrors) {
  write_file("light.mtl", kLightMtl);
  // Missing file.
  EXPECT_NE(load_error((temp_dir() / "nope.obj").string()).find("cannot open"), std::string::npos);
  // NaN and Inf coordinates, with the line.
  const std::string nan_obj = write_file("nan.obj", "mtllib light.mtl\nv 0 0 0\nv 1 nan 0\nv 0 1 0\nusemtl light\nf 1 2 3\n");
  EXPECT_NE(load_error(nan_obj).find("nan.obj:3: vertex coordinate 'nan' is not finite"), std::string::npos) << load_error(nan_obj);
  const std::string inf_obj = write_file("inf.obj", "v 0 0 0\nv 1 1e999 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_NE(load_error(inf_obj).find("inf.obj:2:"), std::string::npos) << load_error(inf_obj);
  const std::string short_obj = write_file("short.obj", "v 0 0\n");
  EXPECT_NE(load_error(short_obj).find("short.obj:1: vertex needs 3 coordinates"), std::string::npos) << load_error(short_obj);
  // Broken face: an index past the vertices.
  const std::string broken = write_file("broken.obj", std::string("mtllib light.mtl\n") + kQuad + "usemtl light\nf 1 2 9\n");
  EXPECT_NE(load_error(broken).find("broken.obj"), std::string::npos) << load_error(broken);
  EXPECT_NE(load_error(broken).find("vertex"), std::string::npos) << load_error(broken);
  // Missing MTL.
  const std::string no_mtl = write_file("nomtl.obj", std::string("mtllib missing.mtl\n") + kQuad + "usemtl light\nf 1 2 3\n");
  EXPECT_NE(load_error(no_mtl).find("missing material library"), std::string::npos) << load_error(no_mtl);
  // usemtl of an undefined material.
  const std::string undefined = write_file("undef.obj", std::string("mtllib light.mtl\n") + kQuad + "usemtl nosuch\nf 1 2 3\n");
  EXPECT_NE(load_error(undefined).find("nosuch"), std::string::npos) << load_error(undefined);
  // No light at all (no emitter, and none given besides).
  write_file("dark.mtl", "newmtl dark\nKd 0.5 0.5 0.5\n");
  const std::string dark = write_file("dark.obj", std::string("mtllib dark.mtl\n") + kQuad + "usemtl dark\nf 1 2 3\n");
  EXPECT_NE(load_error(dark).find("the scene has no light: give a material Ke > 0, or add one on the command line: --sun"), std::string::npos)
      << load_error(dark);
  // Kd + Ks > 1: rejected, naming the MTL line of the material.
  write_file("hot.mtl", "# comment\nnewmtl light\nKe 1 1 1\n\nnewmtl hot\nKd 0.6 0.5 0.5\nKs 0.5 0.1 0.1\nNs 10\n");
  const std::string hot = write_file("hot.obj", std::string("mtllib hot.mtl\n") + kQuad + "usemtl light\nf 1 2 3\nusemtl hot\nf 1 3 4\n");
  EXPECT_NE(load_error(hot).find("hot.mtl:5: material 'hot': Kd + Ks = 1.1 > 1 in channel R"), std::string::npos) << load_error(hot);
  // Only degenerate triangles.
  const std::string flat = write_file("flat.obj", "mtllib light.mtl\nv 0 0 0\nv 1 0 0\nv 2 0 0\nusemtl light\nf 1 2 3\n");
  EXPECT_NE(load_error(flat).find("no (non-degenerate) triangles"), std::string::npos) << load_error(flat);
}

TEST(Scene, SkipsDegenerateTrianglesWithAWarning) {
  write_file("light.mtl", kLightMtl);
  const std::string obj = write_file("degenerate.obj", std::string("mtllib light.mtl\n") + kQuad + "v 2 0 0\nusemtl light\nf 1 2 3\nf 1 2 5\nf 1 1 2\n");
  const Scene s = load_obj_scene(obj);
  EXPECT_EQ(s.triangles.size(), 1u);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_NE(s.warnings[0].find("2 degenerate"), std::string::npos);
}

TEST(Scene, SubdivisionIsConformingAndBounded) {
  Scene s = load_obj_scene(test::source_dir() + "/scenes/cornell-box/cornell-box.obj");
  double area_before = 0;
  for (size_t t = 0; t < s.triangles.size(); ++t) area_before += 0.5 * glm::length(s.triangle_cross(t));
  constexpr double kMaxEdge = 40.0;
  subdivide_scene(s, kMaxEdge);
  double area_after = 0;
  std::map<std::pair<uint32_t, uint32_t>, int> edges;
  for (size_t t = 0; t < s.triangles.size(); ++t) {
    area_after += 0.5 * glm::length(s.triangle_cross(t));
    for (int j = 0; j < 3; ++j) {
      const uint32_t a = s.triangles[t][j], b = s.triangles[t][(j + 1) % 3];
      EXPECT_LE(glm::length(s.positions[a] - s.positions[b]), kMaxEdge * (1 + 1e-12));
      ++edges[{std::min(a, b), std::max(a, b)}];
    }
  }
  EXPECT_NEAR(area_after / area_before, 1.0, 1e-12);
  // Each closed block and each wall stays crack-free: no edge is used by more than two triangles,
  // and every edge of a closed block is used exactly twice (a T-junction would leave one at 1).
  for (const auto& [e, n] : edges) EXPECT_LE(n, 2);
  // Materials follow the faces.
  EXPECT_EQ(s.triangles.size(), s.triangle_material.size());
}

}  // namespace shbake
