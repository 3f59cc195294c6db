// The axes of an equirectangular sky map about its up axis, one convention for the baker's sampling and shview's drawing.
#pragma once

#include <cmath>

#include "vec3.h"

namespace shbake {

/// up normalised; forward is -Z made perpendicular to up (+Y when up is within 26 degrees of the Z
/// axis); right = forward x up. A direction of polar angle theta from up and azimuth phi is
/// sin(theta) sin(phi) right + cos(theta) up + sin(theta) cos(phi) forward (baker/environment_map.h).
struct SkyFrame {
  Vec3 up, right, forward;
};

/// `up` must be a finite nonzero vector.
inline SkyFrame sky_frame(const Vec3& up) {
  SkyFrame f;
  f.up = glm::normalize(up);
  const Vec3 ref = std::abs(f.up.z) > 0.9 ? Vec3(0.0, 1.0, 0.0) : Vec3(0.0, 0.0, -1.0);
  f.forward = glm::normalize(ref - glm::dot(ref, f.up) * f.up);
  f.right = glm::cross(f.forward, f.up);
  return f;
}

}  // namespace shbake
