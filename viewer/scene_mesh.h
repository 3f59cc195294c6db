// The scene's triangles and materials as the volume mode draws them (OBJ + MTL read with tinyobjloader, glTF through the baker's loader; the baker's semantics).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace shview {

/// DESIGN.md's material model: Lambertian Kd, normalised Phong Ks/Ns about the mirror direction,
/// a perfect mirror of reflectance Ks (illum 3 or 5, no diffuse part), one-sided emission Ke.
struct SceneMaterial {
  std::string name;
  std::array<float, 3> kd{0.5f, 0.5f, 0.5f}, ks{0, 0, 0}, ke{0, 0, 0};
  float ns = 0;
  bool mirror = false;
};

struct SceneMesh {
  std::vector<std::array<float, 3>> positions;
  std::vector<std::array<int32_t, 3>> faces;  // counter-clockwise seen from the front
  std::vector<int32_t> face_material;
  std::vector<SceneMaterial> materials;
  std::array<float, 3> lo{0, 0, 0}, hi{0, 0, 0};  // bounds of the faces' vertices
  std::vector<std::string> warnings;
};

/// Throws shbake::InputError naming the file on a missing or broken OBJ or MTL, or no triangles.
/// Faces without a material get the baker's default (diffuse, Kd 0.5); zero-area faces are skipped.
/// A .gltf or .glb is read by the baker's own loader (gltf_scene.h: world-space triangles, its
/// material rule), so that the volume mode draws what was baked.
SceneMesh load_scene_mesh(const std::string& path);

}  // namespace shview
