// Fly camera. See fly_camera.h.
#include "fly_camera.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "vec3.h"

namespace shview {

namespace {
constexpr double kRadiansPerPixel = 0.004;
constexpr double kMaxPitchCos = 0.995;  // keep the view off the up axis, where yaw is undefined
using shbake::to_array;
using shbake::to_vec3;
}  // namespace

FlyCamera::FlyCamera(const shbake::Camera& start, double speed) : camera_(start), speed_(speed) {}

void FlyCamera::update(const FlyInput& in, double seconds) {
  const glm::dvec3 eye = to_vec3(camera_.eye), up = glm::normalize(to_vec3(camera_.up));
  const double dist = std::max(glm::length(to_vec3(camera_.target) - eye), 1e-9);
  glm::dvec3 fwd = glm::normalize(to_vec3(camera_.target) - eye);
  // Yaw about the up vector, pitch about the right vector.
  if (in.look_dx != 0 || in.look_dy != 0) {
    fwd = glm::dvec3(glm::rotate(glm::dmat4(1.0), -in.look_dx * kRadiansPerPixel, up) * glm::dvec4(fwd, 0.0));
    const glm::dvec3 right = glm::normalize(glm::cross(fwd, up));
    const glm::dvec3 pitched = glm::dvec3(glm::rotate(glm::dmat4(1.0), -in.look_dy * kRadiansPerPixel, right) * glm::dvec4(fwd, 0.0));
    if (std::abs(glm::dot(glm::normalize(pitched), up)) < kMaxPitchCos) fwd = glm::normalize(pitched);
  }
  const glm::dvec3 right = glm::normalize(glm::cross(fwd, up));
  const double step = speed_ * (in.fast ? 4.0 : 1.0) * seconds;
  const glm::dvec3 new_eye = eye + step * (in.forward * fwd + in.right * right + in.up * up);
  camera_.eye = to_array(new_eye);
  camera_.target = to_array(new_eye + dist * fwd);
}

}  // namespace shview
