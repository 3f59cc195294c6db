// Dynamic resolution. See dynamic_resolution.h.
#include "dynamic_resolution.h"

#include <algorithm>
#include <cmath>

namespace shview {

DynamicResolution::DynamicResolution(double target_seconds, double min_scale) : target_(target_seconds), min_scale_(min_scale) {}

double DynamicResolution::next(bool moving) {
  last_moving_ = moving;
  last_scale_ = moving ? moving_scale_ : 1.0;
  return last_scale_;
}

void DynamicResolution::frame_done(double seconds) {
  if (!(seconds > 0)) return;
  const auto snap = [&](double x) { return std::clamp(std::round(std::clamp(x, min_scale_, 1.0) * 64.0) / 64.0, min_scale_, 1.0); };
  if (!last_moving_) {
    // A full-resolution frame: until a moving frame has been timed, it says where to start.
    if (!measured_moving_) moving_scale_ = snap(std::sqrt(kAim * target_ / seconds));
    return;
  }
  measured_moving_ = true;
  // The scale that would have taken the aim, if the whole cost went with the pixels; taken at
  // once when the frame was far off (more than 1.5 times or less than half the aim), else
  // halfway there in log scale (the square root of the product of the two).
  const double aim = kAim * target_;
  const double ideal = last_scale_ * std::sqrt(aim / seconds);
  const bool far = seconds > 1.5 * aim || seconds < 0.5 * aim;
  moving_scale_ = snap(far ? ideal : std::sqrt(last_scale_ * ideal));
}

}  // namespace shview
