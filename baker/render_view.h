// What `shbake render` images: the camera, the image size, which multiplicity it keeps, and its pixels as the bake's sample points.
#pragma once

#include <cstdint>

#include "camera.h"
#include "sample_points.h"

namespace shbake {

/// Mirror reflections a camera ray's chain follows by default (visualization_points.h); a pixel
/// whose chain is longer sees black beyond it.
inline constexpr int kDefaultMaxMirrors = 16;

struct RenderView {
  Camera camera;
  int width = 256, height = 256;
  /// --multiplicity: keep only the light that was reflected exactly this many times between its
  /// emitter and the eye, mirrors counted (0: emitters seen directly; 1: direct light; -1: all).
  int multiplicity = -1;
  int max_mirrors = kDefaultMaxMirrors;

  bool keeps(int reflections) const { return multiplicity < 0 || reflections == multiplicity; }
  size_t pixels() const { return size_t(width) * size_t(height); }
  /// Unit direction through the continuous image point (px, py): pixel (x, y) spans [x, x + 1) x
  /// [y, y + 1), the top row first; a box filter samples it uniformly.
  Vec3 ray(double px, double py) const { return to_vec3(camera_ray(camera, width, height, px, py)); }
  Vec3 eye() const { return to_vec3(camera.eye); }
};

/// The pixels as sample points of the bake's machinery (bake.h): one radiance per channel each,
/// one side, at accumulator slots 3 (y W + x) + c. They are laid out as probes (order 0, one
/// side), which is what the batch statistics and the error figures need of them; no estimator of
/// the bake ever sees them.
SamplePoints image_points(const RenderView& view);

}  // namespace shbake
