// Image files: linear float RGB OpenEXR and tone-mapped 8-bit sRGB PNG, written atomically; EXR reading (references, tests).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace shbake {

/// An RGB float image, top row first: rgb[(y * width + x) * 3 + c].
struct ImageRgb {
  int width = 0, height = 0;
  std::vector<float> rgb;
};

/// Writes RGB float channels (RGBA input, alpha dropped) through a temporary file and a rename.
/// Throws InputError naming the file on failure.
void write_exr(const std::string& path, int width, int height, const std::vector<float>& rgba);
/// The same from an RGB image.
void write_exr(const std::string& path, const ImageRgb& image);
/// Writes 8-bit RGB (RGBA input, alpha dropped), top row first, atomically.
void write_png(const std::string& path, int width, int height, const std::vector<uint8_t>& rgba);
/// Reads an 8-bit PNG as RGBA (any colour type libpng can expand to it), top row first. Throws InputError.
std::vector<uint8_t> read_png(const std::string& path, int& width, int& height);
/// Reads the R, G, B channels of an EXR (any pixel type) as float. Throws InputError.
ImageRgb read_exr(const std::string& path);

}  // namespace shbake
