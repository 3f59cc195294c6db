// Name tables and ringing windows. See view_settings.h.
#include "view_settings.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace shview {

const char* mode_name(Mode m) { return m == Mode::Vertex ? "vertex" : "volume"; }
const char* display_name(Display d) {
  switch (d) {
    case Display::Radiance: return "radiance";
    case Display::Irradiance: return "irradiance";
    case Display::Error: return "error";
    case Display::Validity: return "validity";
  }
  return "?";
}
const char* window_name(ShWindow w) {
  switch (w) {
    case ShWindow::None: return "none";
    case ShWindow::Hann: return "hann";
    case ShWindow::Lanczos: return "lanczos";
  }
  return "?";
}

ShWindow parse_window(const std::string& s) {
  for (ShWindow w : {ShWindow::None, ShWindow::Hann, ShWindow::Lanczos})
    if (s == window_name(w)) return w;
  throw std::invalid_argument("unknown window '" + s + "' (expected none, hann or lanczos)");
}

std::vector<float> window_factors(ShWindow w, int order) {
  std::vector<float> f(order + 1, 1.0f);
  for (int l = 1; l <= order; ++l) {
    const double x = std::numbers::pi * l / (order + 1.0);
    if (w == ShWindow::Hann) f[l] = static_cast<float>(0.5 * (1.0 + std::cos(x)));
    if (w == ShWindow::Lanczos) f[l] = static_cast<float>(std::sin(x) / x);
  }
  return f;
}

}  // namespace shview
