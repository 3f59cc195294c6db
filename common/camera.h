// A pinhole camera as shview's --camera gives it (gluLookAt + gluPerspective), and its primary rays.
//
// Convention (DESIGN.md, "Command line"): eye, the point looked at, the up vector and the vertical
// field of view in degrees; the image's right is forward x up. Images are stored top row first, so
// pixel (px, py) with py = 0 at the top looks through the point
//   forward + ((2 (px + 0.5) / W - 1) tan(fovy / 2) aspect) right + ((1 - 2 (py + 0.5) / H) tan(fovy / 2)) up'
// where up' = right x forward and aspect = W / H: the same rays an OpenGL rasteriser samples at the
// pixel centres of glm::lookAt and glm::perspective.
#pragma once

#include <array>
#include <string>

namespace shbake {

struct Camera {
  std::array<double, 3> eye{0, 0, 1}, target{0, 0, 0}, up{0, 1, 0};
  double fovy_degrees = 40;
};

/// Parses "ex,ey,ez,tx,ty,tz,ux,uy,uz,fovy_degrees". Throws std::invalid_argument saying what is
/// wrong (count, a non-number, eye == target, up parallel to the view, fovy outside (0, 180)).
Camera parse_camera(const std::string& text);

/// The inverse of parse_camera: each number in its shortest form that parses back bit for bit
/// (format_double), so parse_camera(format_camera(c)) == c exactly.
std::string format_camera(const Camera& camera);

/// Orthonormal camera frame: forward (eye toward target), right = forward x up, true up = right x forward.
struct CameraFrame {
  std::array<double, 3> forward, right, up;
};
CameraFrame camera_frame(const Camera& camera);

/// Unit direction of the ray through pixel (px, py) (continuous pixel coordinates: the centre of the
/// top-left pixel is (0.5, 0.5)) of a width x height image.
std::array<double, 3> camera_ray(const Camera& camera, int width, int height, double px, double py);

}  // namespace shbake
