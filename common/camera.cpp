// Camera parsing and primary rays. See camera.h.
#include "camera.h"

#include <cctype>
#include <cmath>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <vector>

#include "number_format.h"
#include "vec3.h"

namespace shbake {

Camera parse_camera(const std::string& text) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    // Spaces around a number are what people type ("278, 273, -800"); parse_double reads the rest
    // exactly, subnormals included, which std::stod refuses although format_camera can write them.
    size_t first = 0, last = item.size();
    while (first < last && std::isspace(static_cast<unsigned char>(item[first]))) ++first;
    while (last > first && std::isspace(static_cast<unsigned char>(item[last - 1]))) --last;
    const std::optional<double> x = parse_double(std::string_view(item).substr(first, last - first));
    if (!x || !std::isfinite(*x))
      throw std::invalid_argument("'" + item + "' is not a number (expected ex,ey,ez,tx,ty,tz,ux,uy,uz,fovy_degrees)");
    v.push_back(*x);
  }
  if (v.size() != 10)
    throw std::invalid_argument("expected 10 numbers ex,ey,ez,tx,ty,tz,ux,uy,uz,fovy_degrees, got " + std::to_string(v.size()));
  Camera c;
  c.eye = {v[0], v[1], v[2]};
  c.target = {v[3], v[4], v[5]};
  c.up = {v[6], v[7], v[8]};
  c.fovy_degrees = v[9];
  if (!(c.fovy_degrees > 0 && c.fovy_degrees < 180)) throw std::invalid_argument("fovy_degrees must lie in (0, 180)");
  const Vec3 f = to_vec3(c.target) - to_vec3(c.eye);
  if (glm::length(f) == 0) throw std::invalid_argument("the eye and the target are the same point");
  if (glm::length(glm::cross(glm::normalize(f), to_vec3(c.up))) < 1e-9)
    throw std::invalid_argument("the up vector is zero or parallel to the view direction");
  return c;
}

std::string format_camera(const Camera& c) {
  // The shortest text that reads back bit for bit: "%.9g" kept 9 of the 17 digits a double needs,
  // so a camera copied from the viewer (key H) came back a little elsewhere.
  std::string s;
  for (const double x : {c.eye[0], c.eye[1], c.eye[2], c.target[0], c.target[1], c.target[2], c.up[0], c.up[1], c.up[2], c.fovy_degrees}) {
    if (!s.empty()) s += ',';
    s += format_double(x);
  }
  return s;
}

CameraFrame camera_frame(const Camera& c) {
  const Vec3 forward = glm::normalize(to_vec3(c.target) - to_vec3(c.eye));
  const Vec3 right = glm::normalize(glm::cross(forward, to_vec3(c.up)));
  return {to_array(forward), to_array(right), to_array(glm::cross(right, forward))};
}

std::array<double, 3> camera_ray(const Camera& c, int width, int height, double px, double py) {
  const CameraFrame fr = camera_frame(c);
  const double t = std::tan(0.5 * c.fovy_degrees * std::numbers::pi / 180.0);
  const double aspect = double(width) / double(height);
  const double sx = (2.0 * px / width - 1.0) * t * aspect;
  const double sy = (1.0 - 2.0 * py / height) * t;
  return to_array(glm::normalize(to_vec3(fr.forward) + sx * to_vec3(fr.right) + sy * to_vec3(fr.up)));
}

}  // namespace shbake
