// One frame's camera matrices and settings, as the two render modes receive them.
#pragma once

#include <array>

#include "camera.h"
#include "gl.h"
#include "view_settings.h"

namespace shview {

struct FrameView {
  std::array<float, 16> view_proj{};  // column major, world to clip
  std::array<float, 3> eye{};
  ViewSettings settings;
  /// The ray through the pixel at normalised device coordinates (x, y) runs from eye along
  /// ray_forward + x ray_right + y ray_up (the inverse of view_proj, computed in double).
  std::array<float, 3> ray_forward{}, ray_right{}, ray_up{};
  std::array<float, 2> viewport_size{};  // pixels
  /// A frame of dynamic resolution while the camera moves (scale < 1): the modes may draw it with
  /// their lean programs (volume_mode.h).
  bool moving = false;
  /// Sets the uniforms of mesh_face.glsl's pixel rays (ray_origin ..., viewport_size) in p, in use.
  void set_pixel_rays(const gl::Program& p) const;
};

/// The projection of glm::perspective(fovy, width / height, ...) with reversed, infinite depth, times
/// glm::lookAt(eye, target, up); the near plane is a small fraction of the scene's bounds.
FrameView make_frame_view(const shbake::Camera& camera, int width, int height, const std::array<float, 3>& lo,
                          const std::array<float, 3>& hi, const ViewSettings& settings);

}  // namespace shview
