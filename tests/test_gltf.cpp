// glTF 2.0 input (gltf_scene.h, docs/GLTF.md): node transforms to world space, the material rule,
// KHR_lights_punctual, GLB, strips and fans, and a bake of a glTF scene against a closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>

#include <nlohmann/json.hpp>
#include <unistd.h>

#include "error.h"
#include "gltf_scene.h"
#include "sh.h"
#include "test_util.h"

namespace shbake {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

fs::path gltf_dir(const std::string& name) { return test::fresh_dir("gltf", name); }

std::string base64(const std::string& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const uint32_t v = uint32_t(uint8_t(in[i])) << 16 | uint32_t(uint8_t(in[i + 1])) << 8 | uint8_t(in[i + 2]);
    for (int s = 18; s >= 0; s -= 6) out += k[(v >> s) & 63];
  }
  if (i + 1 == in.size()) {
    const uint32_t v = uint32_t(uint8_t(in[i])) << 16;
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == in.size()) {
    const uint32_t v = uint32_t(uint8_t(in[i])) << 16 | uint32_t(uint8_t(in[i + 1])) << 8;
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += k[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

/// A glTF document under construction: one buffer, accessors appended to it.
struct Doc {
  json j = {{"asset", {{"version", "2.0"}}}, {"accessors", json::array()}, {"bufferViews", json::array()}, {"meshes", json::array()},
            {"nodes", json::array()}, {"materials", json::array()}};
  std::string bin;

  int add_floats(const std::vector<float>& v, const char* type) {
    return add_raw(std::string(reinterpret_cast<const char*>(v.data()), v.size() * 4), 5126, v.size() / (std::strcmp(type, "VEC3") == 0 ? 3 : 1),
                   type);
  }
  int add_indices(const std::vector<uint16_t>& v) {
    return add_raw(std::string(reinterpret_cast<const char*>(v.data()), v.size() * 2), 5123, v.size(), "SCALAR");
  }
  int add_raw(const std::string& bytes, int component, size_t count, const char* type) {
    while (bin.size() % 4) bin.push_back('\0');
    j["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", bytes.size()}});
    bin += bytes;
    j["accessors"].push_back({{"bufferView", j["bufferViews"].size() - 1}, {"componentType", component}, {"count", count}, {"type", type}});
    return int(j["accessors"].size()) - 1;
  }
  int add_mesh(const json& primitives) {
    j["meshes"].push_back({{"primitives", primitives}});
    return int(j["meshes"].size()) - 1;
  }
  int add_node(json node) {
    j["nodes"].push_back(std::move(node));
    return int(j["nodes"].size()) - 1;
  }
  int add_material(json m) {
    j["materials"].push_back(std::move(m));
    return int(j["materials"].size()) - 1;
  }
  void finish(const std::vector<int>& roots) {
    j["buffers"] = json::array({{{"byteLength", bin.size()}, {"uri", "data:application/octet-stream;base64," + base64(bin)}}});
    j["scenes"] = json::array({{{"nodes", roots}}});
    j["scene"] = 0;
  }
  std::string write(const fs::path& path) {
    std::ofstream(path) << j.dump();
    return path.string();
  }
  /// The same as a GLB: the JSON chunk (buffer 0 without a uri) and the BIN chunk.
  std::string write_glb(const fs::path& path) {
    json g = j;
    g["buffers"] = json::array({{{"byteLength", bin.size()}}});
    std::string js = g.dump();
    while (js.size() % 4) js.push_back(' ');
    std::string b = bin;
    while (b.size() % 4) b.push_back('\0');
    std::string out = "glTF";
    auto u32 = [&](uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
    u32(2);
    u32(uint32_t(12 + 8 + js.size() + 8 + b.size()));
    u32(uint32_t(js.size()));
    u32(0x4E4F534Au);  // JSON
    out += js;
    u32(uint32_t(b.size()));
    u32(0x004E4942u);  // BIN
    out += b;
    std::ofstream(path, std::ios::binary) << out;
    return path.string();
  }
};

/// A unit quad in the xz plane, normal +y (counter-clockwise seen from above): 4 vertices, 2 triangles.
int quad_mesh(Doc& d, int material) {
  const int pos = d.add_floats({0, 0, 0, 0, 0, 1, 1, 0, 1, 1, 0, 0}, "VEC3");
  const int idx = d.add_indices({0, 1, 2, 0, 2, 3});
  json prim = {{"attributes", {{"POSITION", pos}}}, {"indices", idx}};
  if (material >= 0) prim["material"] = material;
  return d.add_mesh(json::array({prim}));
}

Vec3 face_normal(const Scene& s, size_t t) { return glm::normalize(s.triangle_cross(t)); }

// A parent node with translation, rotation (90 degrees about +x) and scale, a child with a
// column-major matrix, both instancing one quad: every world position is the composed transform of
// its local one (to 1e-12), the rotation turns the front side from +y to +z, and a mirroring
// matrix (scale -1 in x) keeps the front side as the transform maps it (the winding is flipped).
TEST(Gltf, NodeTransformsComposeToWorldSpace) {
  const fs::path dir = gltf_dir("nodes");
  Doc d;
  const int mesh = quad_mesh(d, -1);
  const double s = std::sqrt(0.5);
  // child: translate by (0, 0, 5) (column-major matrix)
  const int child = d.add_node({{"mesh", mesh}, {"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 5, 1}}});
  const int parent = d.add_node({{"mesh", mesh}, {"translation", {10, 0, 0}}, {"rotation", {s, 0, 0, s}}, {"scale", {2, 2, 2}}, {"children", {child}}});
  const int mirror = d.add_node({{"mesh", mesh}, {"matrix", {-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 3, 0, 1}}});
  d.finish({parent, mirror});
  const SceneFile f = load_gltf_scene(d.write(dir / "nodes.gltf"));
  const Scene& sc = f.scene;
  ASSERT_EQ(sc.triangles.size(), 6u);
  ASSERT_EQ(sc.positions.size(), 12u);
  // Parent: p -> (10, 0, 0) + R_x(90) (2 p); R_x(90) (x, y, z) = (x, -z, y).
  auto parent_of = [](const Vec3& p) { return Vec3(10 + 2 * p.x, -2 * p.z, 2 * p.y); };
  const Vec3 local[4] = {Vec3(0, 0, 0), Vec3(0, 0, 1), Vec3(1, 0, 1), Vec3(1, 0, 0)};
  for (int i = 0; i < 4; ++i) {
    EXPECT_LT(glm::length(sc.positions[size_t(i)] - parent_of(local[i])), 1e-12) << i;
    EXPECT_LT(glm::length(sc.positions[size_t(4 + i)] - parent_of(local[i] + Vec3(0, 0, 5))), 1e-12) << i;
    EXPECT_LT(glm::length(sc.positions[size_t(8 + i)] - (Vec3(-local[i].x, local[i].y + 3, local[i].z))), 1e-12) << i;
  }
  for (size_t t = 0; t < 4; ++t) EXPECT_GT(face_normal(sc, t).z, 0.999) << t;  // +y turned to +z
  for (size_t t = 4; t < 6; ++t) EXPECT_GT(face_normal(sc, t).y, 0.999) << t;  // mirrored in x: still +y
  EXPECT_FALSE(sc.warnings.empty());  // the default material
  fs::remove_all(dir);
}

// The metallic-roughness rule of docs/GLTF.md, one material per row, and the emission with
// KHR_materials_emissive_strength.
TEST(Gltf, MaterialsFollowTheDocumentedRule) {
  const fs::path dir = gltf_dir("materials");
  Doc d;
  const json base = {0.8, 0.6, 0.4, 1.0};
  const int dielectric = d.add_material({{"pbrMetallicRoughness", {{"baseColorFactor", base}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.5}}}});
  const int rough = d.add_material({{"pbrMetallicRoughness", {{"baseColorFactor", base}, {"metallicFactor", 0.0}, {"roughnessFactor", 1.0}}}});
  const int mirror = d.add_material({{"pbrMetallicRoughness", {{"baseColorFactor", base}, {"metallicFactor", 1.0}, {"roughnessFactor", 0.0}}}});
  const int metal = d.add_material({{"pbrMetallicRoughness", {{"baseColorFactor", base}, {"metallicFactor", 1.0}, {"roughnessFactor", 0.3}}}});
  const int lamp = d.add_material({{"emissiveFactor", {1.0, 0.5, 0.25}}, {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 8.0}}}}}});
  std::vector<int> roots;
  for (int m : {dielectric, rough, mirror, metal, lamp}) roots.push_back(d.add_node({{"mesh", quad_mesh(d, m)}}));
  d.finish(roots);
  const Scene sc = load_gltf_scene(d.write(dir / "materials.gltf")).scene;
  ASSERT_EQ(sc.materials.size(), 5u);
  const Vec3 b(0.8, 0.6, 0.4);
  auto near = [](const Vec3& a, const Vec3& e) { return glm::length(a - e) < 1e-12; };
  const Material& m0 = sc.materials[0];
  EXPECT_TRUE(near(m0.kd, 0.96 * b));
  EXPECT_TRUE(near(m0.ks, Vec3(0.04)));
  EXPECT_NEAR(m0.ns, (2.0 / std::pow(0.5, 4) - 2.0) / 4.0, 1e-9);  // 7.5
  const Material& m1 = sc.materials[1];
  EXPECT_TRUE(near(m1.kd, 0.96 * b + Vec3(0.04)));
  EXPECT_FALSE(m1.has_phong());
  EXPECT_TRUE(sc.materials[2].mirror);
  EXPECT_TRUE(near(sc.materials[2].ks, b));
  const Material& m3 = sc.materials[3];
  EXPECT_FALSE(m3.mirror);
  EXPECT_TRUE(near(m3.kd, Vec3(0.0)));
  EXPECT_TRUE(near(m3.ks, b));
  EXPECT_NEAR(m3.ns, (2.0 / std::pow(0.3, 4) - 2.0) / 4.0, 1e-9);
  EXPECT_TRUE(near(sc.materials[4].ke, Vec3(8.0, 4.0, 2.0)));
  for (const Material& m : sc.materials)
    for (int c = 0; c < 3; ++c) EXPECT_LE(m.kd[c] + m.ks[c], 1.0 + 1e-12) << m.name;
  fs::remove_all(dir);
}

// KHR_lights_punctual: a point, a spot and a directional light on nodes (the spot turned by its
// node's rotation), as our lamps and sun; then a bake of a glTF plane lit by the point light alone
// matches I cos(theta) / d^2 at every vertex to 1e-5 (exact given one shadow ray, as in
// Lights.PointLampOverAPlaneGivesICosOverDSquared).
TEST(Gltf, PunctualLightsLightTheBake) {
  const fs::path dir = gltf_dir("lights");
  Doc d;
  const int grey = d.add_material({{"pbrMetallicRoughness", {{"baseColorFactor", {0.5, 0.5, 0.5, 1}}, {"metallicFactor", 0.0}, {"roughnessFactor", 1.0}}}});
  // The plane: the unit quad scaled to 10 x 10 about the origin; 0.96 * 0.5 + 0.04 = 0.52 albedo.
  const int plane = d.add_node({{"mesh", quad_mesh(d, grey)}, {"translation", {-5, 0, -5}}, {"scale", {10, 1, 10}}});
  const int lamp = d.add_node({{"translation", {0.5, 2, -0.5}}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  d.j["extensionsUsed"] = {"KHR_lights_punctual"};
  d.j["extensions"] = {{"KHR_lights_punctual", {{"lights", {{{"type", "point"}, {"color", {1.0, 0.5, 0.25}}, {"intensity", 4.0}}}}}}};
  d.finish({plane, lamp});
  const std::string path = d.write(dir / "lit.gltf");
  const SceneFile f = load_gltf_scene(path);
  ASSERT_EQ(f.lights.points.size(), 1u);
  EXPECT_LT(glm::length(f.lights.points[0].position - Vec3(0.5, 2, -0.5)), 1e-12);
  EXPECT_LT(glm::length(f.lights.points[0].intensity - Vec3(4.0, 2.0, 1.0)), 1e-12);

  BakeJob job;
  job.scene = path;
  job.max_edge = 2.0;
  job.params.paths = 400;
  job.params.batch_paths = 8;  // 2 gathers per point and batch exactly: the clamped share is deterministic too
  job.params.order = 2;
  const BakeOutcome b = run_bake(job);
  const SamplePoints& pts = *b.points;
  size_t lit = 0;
  for (uint32_t i = 0; i < pts.surface_count; ++i)
    for (int side = 0; side < pts.sides[i]; ++side) {
      const Vec3 n = side == 0 ? pts.normal[i] : -pts.normal[i];
      const Vec3 to = Vec3(0.5, 2, -0.5) - pts.sample_position[i];
      const double d2 = glm::dot(to, to), c = glm::dot(n, to) / std::sqrt(d2);
      const double want = c > 0 ? 2.0 * std::sqrt(std::numbers::pi) * 0.52 * (2.0 * c / d2) / std::numbers::pi : 0.0;  // green: I = 2
      const double got = b.result.mean[pts.slot(i, side, 0, 1)];
      EXPECT_NEAR(got, want, 1e-5 * std::max(want, 1e-3)) << "vertex " << i << " side " << side;
      lit += c > 0;
    }
  EXPECT_GT(lit, 30u);

  // Spot and directional: a node rotated 90 degrees about +x turns local -Z to +y.
  Doc e;
  const double s = std::sqrt(0.5);
  const int q = e.add_node({{"mesh", quad_mesh(e, -1)}});
  const int spot = e.add_node({{"translation", {1, 2, 3}}, {"rotation", {s, 0, 0, s}}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  const int sun = e.add_node({{"rotation", {s, 0, 0, s}}, {"extensions", {{"KHR_lights_punctual", {{"light", 1}}}}}});
  e.j["extensionsUsed"] = {"KHR_lights_punctual"};
  e.j["extensions"] = {{"KHR_lights_punctual",
                        {{"lights",
                          {{{"type", "spot"}, {"intensity", 3.0}, {"spot", {{"innerConeAngle", 0.2}, {"outerConeAngle", 0.6}}}},
                           {{"type", "directional"}, {"color", {1.0, 1.0, 0.5}}, {"intensity", 2.0}}}}}}};
  e.finish({q, spot, sun});
  const SceneFile g = load_gltf_scene(e.write(dir / "spot.gltf"));
  ASSERT_EQ(g.lights.spots.size(), 1u);
  ASSERT_EQ(g.lights.suns.size(), 1u);
  EXPECT_LT(glm::length(g.lights.spots[0].position - Vec3(1, 2, 3)), 1e-12);
  EXPECT_LT(glm::length(g.lights.spots[0].axis - Vec3(0, 1, 0)), 1e-12);  // R_x(90) (0, 0, -1) = (0, 1, 0)
  EXPECT_NEAR(g.lights.spots[0].inner_deg, 0.2 * 180 / std::numbers::pi, 1e-9);
  EXPECT_NEAR(g.lights.spots[0].outer_deg, 0.6 * 180 / std::numbers::pi, 1e-9);
  EXPECT_LT(glm::length(g.lights.suns[0].direction - Vec3(0, -1, 0)), 1e-12);  // toward the sun: against its travel
  EXPECT_LT(glm::length(g.lights.suns[0].irradiance - Vec3(2, 2, 1)), 1e-12);
  EXPECT_EQ(g.lights.suns[0].angle_deg, 0.0);
  fs::remove_all(dir);
}

// The same scene as GLB and as .gltf loads the same; a non-indexed primitive, a strip and a fan
// give the triangles they encode (2, 2 and 2 of the quad), with the strip's odd triangle turned to
// keep the winding.
TEST(Gltf, GlbNonIndexedStripsAndFans) {
  const fs::path dir = gltf_dir("glb");
  Doc d;
  const int mesh = quad_mesh(d, -1);
  const int plain = d.add_floats({0, 0, 0, 0, 0, 1, 1, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 0}, "VEC3");  // two triangles, no indices
  const int strip_pos = d.add_floats({0, 0, 0, 0, 0, 1, 1, 0, 0, 1, 0, 1}, "VEC3");              // 0-1-2, then 2-1-3
  const int fan_pos = d.add_floats({0, 0, 0, 0, 0, 1, 1, 0, 1, 1, 0, 0}, "VEC3");
  const int m2 = d.add_mesh(json::array({{{"attributes", {{"POSITION", plain}}}},
                                         {{"attributes", {{"POSITION", strip_pos}}}, {"mode", 5}},
                                         {{"attributes", {{"POSITION", fan_pos}}}, {"mode", 6}},
                                         {{"attributes", {{"POSITION", fan_pos}}}, {"mode", 1}}}));  // lines: skipped
  d.finish({d.add_node({{"mesh", mesh}}), d.add_node({{"mesh", m2}})});
  const Scene a = load_gltf_scene(d.write(dir / "s.gltf")).scene;
  const Scene b = load_gltf_scene(d.write_glb(dir / "s.glb")).scene;
  ASSERT_EQ(a.triangles.size(), 8u);
  ASSERT_EQ(b.triangles.size(), a.triangles.size());
  for (size_t i = 0; i < a.positions.size(); ++i) EXPECT_EQ(a.positions[i], b.positions[i]);
  for (size_t t = 0; t < a.triangles.size(); ++t) EXPECT_GT(face_normal(a, t).y, 0.999) << "triangle " << t << " faces +y";
  bool skipped = false;
  for (const std::string& w : a.warnings) skipped |= w.find("skipped 1 primitives of points or lines") != std::string::npos;
  EXPECT_TRUE(skipped);
  // The dispatcher: by extension, any case.
  EXPECT_EQ(load_scene_file(d.write(dir / "S.GLTF")).scene.triangles.size(), 8u);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace shbake
