// Albedo textures. See texture.h.
#include "texture.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <stb/stb_image.h>

#include "error.h"

namespace shbake {

namespace {

/// IEC 61966-2-1: c <= 0.04045 ? c / 12.92 : ((c + 0.055) / 1.055)^2.4, c = code / 255.
std::array<float, 256> make_srgb_table() {
  std::array<float, 256> t{};
  for (int i = 0; i < 256; ++i) {
    const double c = i / 255.0;
    t[size_t(i)] = float(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
  }
  return t;
}

/// Texel index of coordinate x (in texels, any integer) under a wrap mode, for n texels.
int wrap_index(int x, int n, TextureWrap mode) {
  switch (mode) {
    case TextureWrap::Clamp: return x < 0 ? 0 : x >= n ? n - 1 : x;
    case TextureWrap::Mirror: {
      const int period = 2 * n;
      int m = x % period;
      if (m < 0) m += period;
      return m < n ? m : period - 1 - m;
    }
    case TextureWrap::Repeat:
    default: {
      int m = x % n;
      return m < 0 ? m + n : m;
    }
  }
}

}  // namespace

float srgb8_to_linear(uint8_t code) {
  static const std::array<float, 256> table = make_srgb_table();
  return table[code];
}

Texture Texture::from_srgb8(std::string name, int width, int height, int channels, const unsigned char* pixels) {
  if (width <= 0 || height <= 0 || channels < 1 || channels > 4) throw InputError(name, "an image of no pixels");
  Texture t;
  t.name_ = std::move(name);
  t.width_ = width;
  t.height_ = height;
  const size_t n = size_t(width) * size_t(height);
  t.srgb8_.resize(3 * n);
  Vec3 sum(0.0);
  for (size_t p = 0; p < n; ++p) {
    const unsigned char* px = pixels + p * size_t(channels);
    for (int c = 0; c < 3; ++c) {
      const uint8_t code = channels >= 3 ? px[c] : px[0];  // grey images: one value for R, G and B
      t.srgb8_[3 * p + size_t(c)] = code;
      sum[c] += srgb8_to_linear(code);
    }
  }
  t.mean_ = sum / double(n);
  return t;
}

Texture Texture::decode(const std::string& name, const unsigned char* bytes, size_t size) {
  if (size == 0 || size > size_t(INT32_MAX)) throw InputError(name, "cannot decode the image (empty or too large)");
  int w = 0, h = 0, channels = 0;
  // The size first: a small file can declare a huge image, which would be allocated whole.
  if (stbi_info_from_memory(bytes, int(size), &w, &h, &channels) && uint64_t(w) * uint64_t(h) > kMaxTexels)
    throw InputError(name, "the image is " + std::to_string(w) + " x " + std::to_string(h) + " texels, more than the " + std::to_string(kMaxTexels) +
                               " shbake reads");
  unsigned char* pixels = stbi_load_from_memory(bytes, int(size), &w, &h, &channels, 0);
  if (!pixels) {
    const char* why = stbi_failure_reason();
    throw InputError(name, std::string("cannot decode the image (expected PNG, JPEG or TGA): ") + (why ? why : "unknown reason"));
  }
  try {
    Texture t = from_srgb8(name, w, h, channels, pixels);
    stbi_image_free(pixels);
    return t;
  } catch (...) {
    stbi_image_free(pixels);
    throw;
  }
}

Texture Texture::load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open the image");
  const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  Texture t = decode(path, bytes.data(), bytes.size());
  t.file = path;
  return t;
}

Vec3 Texture::bilinear(const Vec2& uv) const {
  // Continuous texel coordinates with texel centres at integers + 0.5; y from the top row.
  const double x = uv.x * width_ - 0.5, y = (1.0 - uv.y) * height_ - 0.5;
  if (!std::isfinite(x) || !std::isfinite(y)) return mean_;
  const double fx = std::floor(x), fy = std::floor(y);
  const double ax = x - fx, ay = y - fy;
  // Reduce first, so that coordinates beyond int's range wrap too: repeat and mirror have period
  // 2n, and clamp reads the same texels anywhere beyond [-1, n].
  auto reduce = [](double f, int n, TextureWrap mode) {
    return mode == TextureWrap::Clamp ? int(std::clamp(f, -1.0, double(n))) : int(std::fmod(f, 2.0 * n));
  };
  const int x0 = reduce(fx, width_, wrap_u), y0 = reduce(fy, height_, wrap_v);
  const int i0 = wrap_index(x0, width_, wrap_u), i1 = wrap_index(x0 + 1, width_, wrap_u);
  const int j0 = wrap_index(y0, height_, wrap_v), j1 = wrap_index(y0 + 1, height_, wrap_v);
  return (1 - ay) * ((1 - ax) * texel(i0, j0) + ax * texel(i1, j0)) + ay * ((1 - ax) * texel(i0, j1) + ax * texel(i1, j1));
}

}  // namespace shbake
