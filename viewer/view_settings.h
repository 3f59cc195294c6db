// What the viewer shows and how: mode, display, ringing window, exposure and tone map, with one name table each for the CLI, the HUD and --help.
#pragma once

#include <string>
#include <vector>

#include "tone_map.h"

namespace shview {

enum class Mode { Vertex, Volume };
/// Radiance toward the camera; irradiance (the cosine lobe about the normal, over pi); the bake's
/// estimated relative error; probe validity. The shaders get the values as DISPLAY_<NAME>
/// (shader_library.cpp).
enum class Display { Radiance = 0, Irradiance = 1, Error = 2, Validity = 3 };
/// Per-band window against ringing (Sloan, "Stupid spherical harmonics tricks", 2008).
enum class ShWindow { None, Hann, Lanczos };
/// The tone maps are the CPU previews' too (common/tone_map.h); the shaders get their values as
/// TONE_<NAME> (shader_library.cpp).
using shbake::ToneMap;
using shbake::kToneMaps;
using shbake::parse_tone;
using shbake::tone_name;

/// Every value of the two enums the shaders see, in order: for the name lookups and the shaders' #defines.
inline constexpr Display kDisplays[] = {Display::Radiance, Display::Irradiance, Display::Error, Display::Validity};

struct ViewSettings {
  Mode mode = Mode::Vertex;
  Display display = Display::Radiance;
  ShWindow window = ShWindow::None;
  ToneMap tone = ToneMap::Aces;
  double exposure_stops = 0;  // the picture is radiance * 2^stops before the tone map
  bool probes = false;         // draw the probe spheres (volume files)
  double error_scale = 0.1;    // relative error shown as full red
};

const char* mode_name(Mode m);
const char* display_name(Display d);
const char* window_name(ShWindow w);
/// Parses a name from the tables above; throws std::invalid_argument listing the choices.
ShWindow parse_window(const std::string& s);

/// The window's factor for each band l = 0..order: 1 for None; Hann 0.5 (1 + cos(pi l / (order + 1)));
/// Lanczos sinc(pi l / (order + 1)). Band 0 is always 1, so a constant field is untouched.
std::vector<float> window_factors(ShWindow w, int order);

}  // namespace shview
