// Scenes from glTF 2.0 (.gltf with its buffers, or .glb), read with tinygltf: world-space triangles, materials mapped onto ours, and KHR_lights_punctual.
#pragma once

#include <string>

#include "lights.h"
#include "scene.h"

namespace shbake {

/// A scene file's contents: the triangles and materials, and the lights it declares besides its
/// emissive triangles (glTF's KHR_lights_punctual; none for OBJ).
struct SceneFile {
  Scene scene;
  LightSpecs lights;
};

/// Loads a glTF 2.0 file: the default scene's node hierarchy (matrix or TRS transforms) with every
/// mesh's triangle primitives (indexed or not; strips and fans unrolled; points and lines skipped
/// with a warning) in world space. Materials (docs/GLTF.md): metallic >= 0.5 with roughness <=
/// 0.05 is a mirror of reflectance baseColor; otherwise Kd = baseColor (1 - metallic) 0.96 and a
/// Phong lobe Ks = 0.04 (1 - metallic) + baseColor metallic of exponent (2 / roughness^4 - 2) / 4
/// (folded into Kd where that exponent is below 1); Ke = emissiveFactor times
/// KHR_materials_emissive_strength. Textures are not read yet: a material with one gets its
/// factor and a warning. Throws InputError naming the file for anything malformed.
SceneFile load_gltf_scene(const std::string& path);

/// Whether `path` names a glTF file: the extension .gltf or .glb, in any case.
bool is_gltf_path(const std::string& path);

/// glTF where is_gltf_path, otherwise OBJ (with its MTL).
SceneFile load_scene_file(const std::string& path);

}  // namespace shbake
