// An albedo texture: an 8-bit sRGB image decoded to linear RGB, looked up bilinearly at a texture coordinate.
//
// Convention: texture coordinates (u, v) have their origin at the image's bottom-left corner, u to
// the right and v up (OBJ's `vt`; glTF's v, which points down, is flipped by its loader). Texel
// (i, j), j counted from the top row of the file, covers u in [i, i+1] / W and v in
// [H-1-j, H-j] / H, and its value sits at its centre. The sRGB transfer function is undone per
// texel before filtering (IEC 61966-2-1), so filtering happens in linear light, as GPUs filter
// sRGB textures. Alpha is ignored: there are no cut-outs.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "vec3.h"

namespace shbake {

using Vec2 = glm::dvec2;

/// What a coordinate outside [0, 1] reads (glTF's sampler wrap modes; OBJ textures repeat).
enum class TextureWrap : uint8_t { Repeat, Clamp, Mirror };

/// The linear value of an 8-bit sRGB code (exact to float: a table of the 256 values).
float srgb8_to_linear(uint8_t code);

class Texture {
 public:
  /// The largest image read: 2^28 texels (16384 x 16384), 768 MB as kept (3 bytes a texel).
  static constexpr uint64_t kMaxTexels = uint64_t(1) << 28;
  /// Decodes an image file (PNG, JPEG, TGA, BMP; anything stb_image reads). Throws InputError
  /// naming the file when it cannot be read or decoded, or holds more than kMaxTexels texels.
  static Texture load(const std::string& path);
  /// Decodes an image held in memory (a glTF buffer view or data: URI); `name` is for messages.
  static Texture decode(const std::string& name, const unsigned char* bytes, size_t size);
  /// From 8-bit sRGB pixels, `channels` per pixel (1 grey, 2 grey + alpha, 3 RGB, 4 RGBA), rows
  /// from the top.
  static Texture from_srgb8(std::string name, int width, int height, int channels, const unsigned char* pixels);

  /// The bilinear interpolation of the four texels around (u, v), in linear RGB.
  Vec3 bilinear(const Vec2& uv) const;
  /// The linear value of texel (i, j), j from the top row.
  Vec3 texel(int i, int j) const {
    const uint8_t* p = &srgb8_[3 * (size_t(j) * size_t(width_) + size_t(i))];
    return Vec3(srgb8_to_linear(p[0]), srgb8_to_linear(p[1]), srgb8_to_linear(p[2]));
  }
  /// The mean over every texel (what a face without texture coordinates gets).
  Vec3 mean() const { return mean_; }

  int width() const { return width_; }
  int height() const { return height_; }
  const std::string& name() const { return name_; }
  /// The 8-bit sRGB RGB pixels as decoded, rows from the top (for the viewer's GL texture).
  const std::vector<uint8_t>& srgb8() const { return srgb8_; }
  TextureWrap wrap_u = TextureWrap::Repeat, wrap_v = TextureWrap::Repeat;
  /// The image file it was read from; empty for an image held inside a glTF file.
  std::string file;

 private:
  std::string name_;
  int width_ = 0, height_ = 0;
  std::vector<uint8_t> srgb8_;
  Vec3 mean_{0.0};
};

}  // namespace shbake
