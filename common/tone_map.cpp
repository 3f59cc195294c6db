// The display transform. See tone_map.h; it must stay the formulas of shaders/tonemap.frag.
#include "tone_map.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace shbake {

const char* tone_name(ToneMap t) {
  switch (t) {
    case ToneMap::Clamp: return "clamp";
    case ToneMap::Reinhard: return "reinhard";
    case ToneMap::Aces: return "aces";
  }
  return "?";
}

ToneMap parse_tone(const std::string& s) {
  for (ToneMap t : kToneMaps)
    if (s == tone_name(t)) return t;
  throw std::invalid_argument("unknown tone map '" + s + "' (expected clamp, reinhard or aces)");
}

std::array<uint8_t, 3> tone_map_pixel(const float rgb[3], double exposure_stops, ToneMap tone) {
  const double exposure = std::exp2(exposure_stops);
  std::array<uint8_t, 3> out{};
  for (int c = 0; c < 3; ++c) {
    double x = exposure * rgb[c];
    if (!(x > 0)) x = 0;  // negative ringing and NaN display as black, as the shader's clamp does
    if (tone == ToneMap::Reinhard) x = x / (1.0 + x);
    else if (tone == ToneMap::Aces) x = (x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14);
    x = std::clamp(x, 0.0, 1.0);
    // The sRGB transfer function (IEC 61966-2-1).
    const double e = x < 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055;
    out[c] = static_cast<uint8_t>(std::lround(std::clamp(e, 0.0, 1.0) * 255.0));
  }
  return out;
}

std::vector<uint8_t> tone_map_rgba(const ImageRgb& image, double exposure_stops, ToneMap tone) {
  const size_t n = size_t(image.width) * size_t(image.height);
  std::vector<uint8_t> rgba(4 * n, 255);
  for (size_t i = 0; i < n; ++i) {
    const std::array<uint8_t, 3> p = tone_map_pixel(&image.rgb[3 * i], exposure_stops, tone);
    for (int c = 0; c < 3; ++c) rgba[4 * i + c] = p[c];
  }
  return rgba;
}

}  // namespace shbake
