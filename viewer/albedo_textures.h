// The scene's albedo textures in two storage buffers for the shaders' own bilinear lookup (shaders/albedo.glsl).
#pragma once

#include <string>
#include <vector>

#include "gl.h"
#include "texture.h"

namespace shview {

/// The images a vertex file's `comment TextureFile` lines name (relative to the PLY's folder unless
/// absolute), in order. One that cannot be read is a warning and a white texel (T = 1: the file's
/// own radiance, texture-free), so that a moved PLY still opens.
std::vector<shbake::Texture> load_mesh_textures(const std::vector<std::string>& files, const std::string& ply_path, std::vector<std::string>& warnings);

/// Bindings 6 (texels) and 7 (table) of shaders/albedo.glsl.
class AlbedoTextures {
 public:
  AlbedoTextures() = default;
  /// Packs and uploads the textures (none: a one-texel placeholder, so that the bindings are valid).
  /// All texels share one storage buffer of 4 bytes a texel; where they would not fit this GL's
  /// largest storage block, the largest textures are halved (2 x 2 texels averaged in linear
  /// light) until they do, and `warnings` says so.
  AlbedoTextures(const std::vector<shbake::Texture>& textures, std::vector<std::string>& warnings);
  void bind() const;
  bool empty() const { return count_ == 0; }

 private:
  gl::StorageBuffer texels_, table_;
  size_t count_ = 0;
};

}  // namespace shview
