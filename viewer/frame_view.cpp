// Camera matrices. See frame_view.h.
#include "frame_view.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

namespace shview {

FrameView make_frame_view(const shbake::Camera& c, int width, int height, const std::array<float, 3>& lo,
                          const std::array<float, 3>& hi, const ViewSettings& settings) {
  const glm::dvec3 eye(c.eye[0], c.eye[1], c.eye[2]), target(c.target[0], c.target[1], c.target[2]), up(c.up[0], c.up[1], c.up[2]);
  const glm::dvec3 blo(lo[0], lo[1], lo[2]), bhi(hi[0], hi[1], hi[2]);
  const double diag = std::max(glm::length(bhi - blo), 1e-6);
  const double near = diag * 1e-5;
  // Reversed, infinite perspective for [0, 1] clip depth (gl.cpp's glClipControl): depth = near / distance.
  const double f = 1.0 / std::tan(0.5 * glm::radians(c.fovy_degrees));
  glm::dmat4 proj(0.0);
  proj[0][0] = f * height / width;
  proj[1][1] = f;
  proj[2][3] = -1.0;
  proj[3][2] = near;
  const glm::dmat4 m = proj * glm::lookAt(eye, target, up);
  FrameView v;
  const glm::mat4 mf(m);
  std::copy(glm::value_ptr(mf), glm::value_ptr(mf) + 16, v.view_proj.begin());
  v.eye = {float(eye.x), float(eye.y), float(eye.z)};
  v.settings = settings;
  // lookAt's basis: x_ndc = proj[0][0] x_view / -z_view and y_ndc = f y_view / -z_view, so the
  // view-space ray through (x_ndc, y_ndc) is (x_ndc / proj[0][0], y_ndc / f, -1).
  const glm::dvec3 forward = glm::normalize(target - eye), right = glm::normalize(glm::cross(forward, up));
  const glm::dvec3 true_up = glm::cross(right, forward);
  const glm::dvec3 rx = right / proj[0][0], uy = true_up / f;
  v.ray_forward = {float(forward.x), float(forward.y), float(forward.z)};
  v.ray_right = {float(rx.x), float(rx.y), float(rx.z)};
  v.ray_up = {float(uy.x), float(uy.y), float(uy.z)};
  v.viewport_size = {float(width), float(height)};
  return v;
}

void FrameView::set_pixel_rays(const gl::Program& p) const {
  p.set_vec3("ray_origin", eye.data());
  p.set_vec3("ray_forward", ray_forward.data());
  p.set_vec3("ray_right", ray_right.data());
  p.set_vec3("ray_up", ray_up.data());
  p.set_vec2("viewport_size", viewport_size.data());
}

}  // namespace shview
