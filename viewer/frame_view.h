// One frame's camera matrices and settings, as the two render modes receive them.
#pragma once

#include <array>

#include "camera.h"
#include "view_settings.h"

namespace shview {

struct FrameView {
  std::array<float, 16> view_proj{};  // column major, world to clip
  std::array<float, 3> eye{};
  ViewSettings settings;
  /// Draw depth first and shade only the visible fragment of each pixel (two geometry passes, one
  /// shading per pixel); false: one pass with the depth test (the same picture, the nearest
  /// fragment wins), cheaper when the pixels are few and the geometry many (dynamic resolution).
  bool depth_prepass = true;
};

/// The projection of glm::perspective(fovy, width / height, ...) with reversed, infinite depth, times
/// glm::lookAt(eye, target, up); the near plane is a small fraction of the scene's bounds.
FrameView make_frame_view(const shbake::Camera& camera, int width, int height, const std::array<float, 3>& lo,
                          const std::array<float, 3>& hi, const ViewSettings& settings);

}  // namespace shview
