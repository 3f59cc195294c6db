// The viewer's display transform on the CPU: exposure, a tone curve and the sRGB encoding, for previews written without OpenGL.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "image_file.h"

namespace shbake {

/// Clamp; Reinhard x / (1 + x); ACES filmic (Narkowicz 2015 fit). The viewer's shaders get the
/// values as TONE_<NAME>.
enum class ToneMap { Clamp = 0, Reinhard = 1, Aces = 2 };
inline constexpr ToneMap kToneMaps[] = {ToneMap::Clamp, ToneMap::Reinhard, ToneMap::Aces};

const char* tone_name(ToneMap t);
/// Parses a name of kToneMaps; throws std::invalid_argument listing the choices.
ToneMap parse_tone(const std::string& s);

/// One pixel as shaders/tonemap.frag displays it (the same formulas, in double): radiance times
/// 2^stops, the curve, then the sRGB transfer function, rounded to 8 bits.
std::array<uint8_t, 3> tone_map_pixel(const float rgb[3], double exposure_stops, ToneMap tone);
/// The image as 8-bit RGBA (alpha 255), top row first: what write_png takes.
std::vector<uint8_t> tone_map_rgba(const ImageRgb& image, double exposure_stops, ToneMap tone);

}  // namespace shbake
