// The sky a bake was lit by, drawn behind the scene: constant, or its equirectangular map (from the files' sky metadata).
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "frame_view.h"
#include "gl.h"

namespace shview {

class SkyBackground {
 public:
  using Metadata = std::vector<std::pair<std::string, std::string>>;
  /// The sky of a baked file's metadata (LightSet::sky_metadata: sky_radiance, or sky_map with
  /// sky_map_rotate, sky_map_scale and sky_up), or null when it has none. A map that cannot be read
  /// gives null and says why in `warning` (the scene is then drawn on black, as before).
  static std::unique_ptr<SkyBackground> from_metadata(const Metadata& meta, const std::string& shader_dir, std::string& warning);
  /// Fills the bound target's colour with the sky's radiance toward each pixel (no depth written).
  void draw(const FrameView& view) const;

 private:
  SkyBackground() = default;
  gl::Program program_;
  gl::Texture3D map_;
  int kind_ = 0;  // 1 constant, 2 map
  float radiance_[3] = {0, 0, 0};
  float scale_ = 1, rotate_ = 0;
  float up_[3] = {0, 1, 0}, right_[3] = {1, 0, 0}, forward_[3] = {0, 0, -1};
  int size_[2] = {0, 0};
};

}  // namespace shview
