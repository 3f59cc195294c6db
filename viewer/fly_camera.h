// Mouse look and WASD flying: turns input into a new shbake::Camera (no GL, no window).
#pragma once

#include "camera.h"

namespace shview {

struct FlyInput {
  double forward = 0, right = 0, up = 0;  // -1, 0 or 1 each (W/S, D/A, E/Q)
  bool fast = false;                      // Shift: four times the speed
  double look_dx = 0, look_dy = 0;        // mouse drag in pixels
};

class FlyCamera {
 public:
  /// speed: scene units per second.
  FlyCamera(const shbake::Camera& start, double speed);
  void update(const FlyInput& in, double seconds);
  void scale_speed(double factor) { speed_ *= factor; }
  double speed() const { return speed_; }
  const shbake::Camera& camera() const { return camera_; }

 private:
  shbake::Camera camera_;
  double speed_;
};

}  // namespace shview
