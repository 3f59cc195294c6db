// The scene's triangles, materials and albedo textures as the volume mode draws them, read by the baker's own loader (OBJ + MTL, glTF).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "texture.h"

namespace shview {

/// DESIGN.md's material model: Lambertian Kd, normalised Phong Ks/Ns about the mirror direction,
/// a perfect mirror of reflectance Ks (illum 3 or 5, no diffuse part), one-sided emission Ke;
/// `texture` (an index into SceneMesh::textures, -1 for none) multiplies Kd.
struct SceneMaterial {
  std::string name;
  std::array<float, 3> kd{0.5f, 0.5f, 0.5f}, ks{0, 0, 0}, ke{0, 0, 0};
  float ns = 0;
  bool mirror = false;
  int texture = -1;
};

struct SceneMesh {
  std::vector<std::array<float, 3>> positions;
  std::vector<std::array<int32_t, 3>> faces;  // counter-clockwise seen from the front
  std::vector<int32_t> face_material;
  /// Per face, its corners' texture coordinates (u0 v0 u1 v1 u2 v2; texture.h's convention), when
  /// any material has a texture (else empty).
  std::vector<std::array<float, 6>> face_uv;
  std::vector<SceneMaterial> materials;
  std::vector<shbake::Texture> textures;
  std::array<float, 3> lo{0, 0, 0}, hi{0, 0, 0};  // bounds of the faces' vertices
  std::vector<std::string> warnings;
};

/// Reads an OBJ (+ MTL) or a glTF file through the baker's loader (scene.h, gltf_scene.h): the
/// same triangles, material rule and textures as the bake, so that the volume mode draws what was
/// baked. Throws shbake::InputError naming the file, as the baker would.
SceneMesh load_scene_mesh(const std::string& path);

}  // namespace shview
