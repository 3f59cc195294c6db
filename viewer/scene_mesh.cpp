// OBJ loading for the volume mode. See scene_mesh.h.
#include "scene_mesh.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <tiny_obj_loader.h>

#include "error.h"
#include "gltf_scene.h"

namespace shview {

namespace {

/// The baker's scene (a glTF file's) as the volume mode's mesh.
SceneMesh from_baker_scene(const shbake::Scene& s) {
  SceneMesh mesh;
  for (const auto& p : s.positions) mesh.positions.push_back({float(p.x), float(p.y), float(p.z)});
  for (const auto& t : s.triangles) mesh.faces.push_back({int32_t(t[0]), int32_t(t[1]), int32_t(t[2])});
  for (uint32_t m : s.triangle_material) mesh.face_material.push_back(int32_t(m));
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
    mesh.materials.push_back(mat);
  }
  for (int i = 0; i < 3; ++i) {
    mesh.lo[size_t(i)] = float(s.bounds.lo[i]);
    mesh.hi[size_t(i)] = float(s.bounds.hi[i]);
  }
  mesh.warnings = s.warnings;
  return mesh;
}

}  // namespace

SceneMesh load_scene_mesh(const std::string& path) {
  if (shbake::is_gltf_path(path)) return from_baker_scene(shbake::load_gltf_scene(path).scene);
  if (!std::filesystem::is_regular_file(path)) throw shbake::InputError(path, "cannot open the scene (expected an OBJ or glTF file)");
  tinyobj::ObjReaderConfig config;
  config.triangulate = true;
  config.vertex_color = false;
  config.mtl_search_path = std::filesystem::path(path).parent_path().string();
  tinyobj::ObjReader reader;
  if (!reader.ParseFromFile(path, config)) {
    std::string err = reader.Error();
    while (!err.empty() && err.back() == '\n') err.pop_back();
    throw shbake::InputError(path, "cannot parse OBJ: " + (err.empty() ? std::string("unknown error") : err));
  }
  const std::string& warn = reader.Warning();
  if (warn.find("Material file") != std::string::npos || warn.find("Failed to load material") != std::string::npos)
    throw shbake::InputError(path, "missing material library: " + warn.substr(0, warn.find('\n')));

  SceneMesh mesh;
  const auto& attrib = reader.GetAttrib();
  const size_t nv = attrib.vertices.size() / 3;
  for (size_t i = 0; i < nv; ++i) mesh.positions.push_back({attrib.vertices[3 * i], attrib.vertices[3 * i + 1], attrib.vertices[3 * i + 2]});
  for (const auto& m : reader.GetMaterials()) {
    SceneMaterial mat;
    mat.name = m.name;
    for (int c = 0; c < 3; ++c) {
      mat.kd[c] = m.diffuse[c];
      mat.ks[c] = m.specular[c];
      mat.ke[c] = m.emission[c];
    }
    mat.ns = m.shininess;
    mat.mirror = m.illum == 3 || m.illum == 5;
    if (mat.mirror) mat.kd = {0, 0, 0};
    mesh.materials.push_back(mat);
  }
  int default_material = -1;
  size_t degenerate = 0;
  bool first = true;
  for (const auto& shape : reader.GetShapes()) {
    const auto& sm = shape.mesh;
    for (size_t f = 0; f < sm.num_face_vertices.size(); ++f) {
      if (sm.num_face_vertices[f] != 3) throw shbake::InputError(path, "a face of '" + shape.name + "' is not a triangle");
      std::array<int32_t, 3> tri{};
      for (int j = 0; j < 3; ++j) {
        const int idx = sm.indices[3 * f + j].vertex_index;
        if (idx < 0 || static_cast<size_t>(idx) >= nv)
          throw shbake::InputError(path, "a face of '" + shape.name + "' refers to vertex " + std::to_string(idx + 1) + ", which does not exist");
        tri[j] = idx;
      }
      int mat = sm.material_ids.empty() ? -1 : sm.material_ids[f];
      if (mat < 0 || static_cast<size_t>(mat) >= mesh.materials.size()) {
        if (default_material < 0) {
          SceneMaterial d;
          d.name = "(default)";
          default_material = static_cast<int>(mesh.materials.size());
          mesh.materials.push_back(d);
          mesh.warnings.push_back("faces without a material get the default: diffuse, Kd = 0.5");
        }
        mat = default_material;
      }
      const auto& a = mesh.positions[tri[0]];
      const auto& b = mesh.positions[tri[1]];
      const auto& c = mesh.positions[tri[2]];
      const float e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
      const float cr[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
      const float area2 = std::sqrt(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]);
      const float scale = std::max({std::abs(e1[0]), std::abs(e1[1]), std::abs(e1[2]), std::abs(e2[0]), std::abs(e2[1]), std::abs(e2[2])});
      if (!(area2 > 1e-12f * scale * scale)) {
        ++degenerate;
        continue;
      }
      mesh.faces.push_back(tri);
      mesh.face_material.push_back(mat);
      for (int32_t v : tri)
        for (int i = 0; i < 3; ++i) {
          mesh.lo[i] = first ? mesh.positions[v][i] : std::min(mesh.lo[i], mesh.positions[v][i]);
          mesh.hi[i] = first ? mesh.positions[v][i] : std::max(mesh.hi[i], mesh.positions[v][i]);
          if (i == 2) first = false;
        }
    }
  }
  if (degenerate) mesh.warnings.push_back("skipped " + std::to_string(degenerate) + " zero-area triangles");
  if (mesh.faces.empty()) throw shbake::InputError(path, "the scene has no (non-degenerate) triangles");
  return mesh;
}

}  // namespace shview
