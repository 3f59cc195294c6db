// The volume mode's scene. See scene_mesh.h.
#include "scene_mesh.h"

#include <cmath>
#include <utility>

#include "gltf_scene.h"

namespace shview {

SceneMesh load_scene_mesh(const std::string& path) {
  shbake::Scene s = shbake::load_scene_file(path).scene;
  SceneMesh mesh;
  for (const auto& p : s.positions) mesh.positions.push_back({float(p.x), float(p.y), float(p.z)});
  for (const auto& t : s.triangles) mesh.faces.push_back({int32_t(t[0]), int32_t(t[1]), int32_t(t[2])});
  for (uint32_t m : s.triangle_material) mesh.face_material.push_back(int32_t(m));
  for (const auto& uv : s.triangle_uv) {
    std::array<float, 6> f{};
    for (int j = 0; j < 3; ++j)
      for (int c = 0; c < 2; ++c) f[size_t(2 * j + c)] = std::isfinite(uv[size_t(j)][c]) ? float(uv[size_t(j)][c]) : 0.0f;
    mesh.face_uv.push_back(f);
  }
  for (const shbake::Material& m : s.materials) {
    SceneMaterial mat;
    mat.name = m.name;
    for (int c = 0; c < 3; ++c) {
      mat.kd[size_t(c)] = float(m.kd[c]);
      mat.ks[size_t(c)] = float(m.ks[c]);
      mat.ke[size_t(c)] = float(m.ke[c]);
    }
    mat.ns = float(m.ns);
    mat.mirror = m.mirror;
    mat.texture = m.kd_texture;
    mesh.materials.push_back(mat);
  }
  mesh.textures = std::move(s.textures);  // (the texels are the bulk of a textured scene)
  for (int i = 0; i < 3; ++i) {
    mesh.lo[size_t(i)] = float(s.bounds.lo[i]);
    mesh.hi[size_t(i)] = float(s.bounds.hi[i]);
  }
  mesh.warnings = s.warnings;
  return mesh;
}

}  // namespace shview
