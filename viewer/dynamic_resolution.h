// The render scale of each frame: low enough while the camera moves to hold a frame-time target, full resolution when it stops.
#pragma once

namespace shview {

/// A frame's cost is about a fixed part plus a part in proportion to its pixels, that is to
/// scale^2. While the camera moves, each frame's scale is the last one's times
/// sqrt(aim / last frame time), aim kAim times the target (so that frame times, which scatter by
/// some 10% from one frame to the next on a shared machine, stay within the target rather than
/// straddle it): at once when the frame was far off the aim (more than 1.5 times it, or under
/// half), else moved halfway there in log scale, so that near the aim the
/// noise of frame times does not make the scale jitter; within [min_scale, 1] and on a grid of
/// 1/64 (so that the offscreen target is not reallocated every frame). When the camera stops, the
/// next frame is at full resolution; the moving scale is remembered for the next move, and until
/// a moving frame has been timed it is guessed from the full-resolution frames' time.
class DynamicResolution {
 public:
  /// The share of the target that moving frames aim at.
  static constexpr double kAim = 0.9;
  explicit DynamicResolution(double target_seconds = 1.0 / 30.0, double min_scale = 1.0 / 8.0);
  /// The scale of the next frame: 1 when the camera is still.
  double next(bool moving);
  /// The time the frame at the scale next() gave took, to steer the following ones.
  void frame_done(double seconds);
  double target_seconds() const { return target_; }

 private:
  double target_, min_scale_;
  double moving_scale_ = 1.0;  // what the next moving frame uses
  double last_scale_ = 1.0;
  bool last_moving_ = false;
  bool measured_moving_ = false;
};

}  // namespace shview
