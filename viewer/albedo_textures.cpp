// Albedo textures for the shaders. See albedo_textures.h.
#include "albedo_textures.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>

namespace shview {

std::vector<shbake::Texture> load_mesh_textures(const std::vector<std::string>& files, const std::string& ply_path, std::vector<std::string>& warnings) {
  std::vector<shbake::Texture> out;
  const std::filesystem::path folder = std::filesystem::path(ply_path).parent_path();
  for (const std::string& f : files) {
    const std::filesystem::path p = std::filesystem::path(f).is_absolute() ? std::filesystem::path(f) : folder / f;
    try {
      out.push_back(shbake::Texture::load(p.string()));
    } catch (const std::exception& e) {
      warnings.push_back(std::string(e.what()) + "; drawn without that texture");
      const uint8_t white[3] = {255, 255, 255};
      out.push_back(shbake::Texture::from_srgb8(p.string(), 1, 1, 3, white));
    }
  }
  return out;
}

namespace {

/// One texture's texels as the buffer holds them (R | G << 8 | B << 16), and its size.
struct Packed {
  int width = 0, height = 0;
  std::vector<uint32_t> texels;
};

Packed pack(const shbake::Texture& t) {
  Packed p{t.width(), t.height(), {}};
  const std::vector<uint8_t>& s = t.srgb8();
  p.texels.reserve(s.size() / 3);
  for (size_t i = 0; i + 2 < s.size(); i += 3) p.texels.push_back(uint32_t(s[i]) | uint32_t(s[i + 1]) << 8 | uint32_t(s[i + 2]) << 16);
  return p;
}

/// Half the size in each axis (an odd last row or column folded into its neighbour), each texel the
/// linear mean of the 2 x 2 (or fewer) it covers, encoded back to sRGB.
Packed halve(const Packed& p) {
  Packed h{std::max(1, p.width / 2), std::max(1, p.height / 2), {}};
  h.texels.resize(size_t(h.width) * size_t(h.height));
  auto encode = [](double c) {
    const double s = c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
    return uint32_t(std::lround(std::clamp(s, 0.0, 1.0) * 255.0));
  };
  for (int y = 0; y < h.height; ++y)
    for (int x = 0; x < h.width; ++x) {
      double sum[3] = {0, 0, 0};
      int n = 0;
      for (int sy = 2 * y; sy < std::min(p.height, y + 1 == h.height ? p.height : 2 * y + 2); ++sy)
        for (int sx = 2 * x; sx < std::min(p.width, x + 1 == h.width ? p.width : 2 * x + 2); ++sx, ++n) {
          const uint32_t t = p.texels[size_t(sy) * size_t(p.width) + size_t(sx)];
          for (int c = 0; c < 3; ++c) sum[c] += shbake::srgb8_to_linear(uint8_t((t >> (8 * c)) & 255u));
        }
      h.texels[size_t(y) * size_t(h.width) + size_t(x)] = encode(sum[0] / n) | encode(sum[1] / n) << 8 | encode(sum[2] / n) << 16;
    }
  return h;
}

}  // namespace

AlbedoTextures::AlbedoTextures(const std::vector<shbake::Texture>& textures, std::vector<std::string>& warnings) : count_(textures.size()) {
  std::vector<Packed> packed;
  size_t total = 0;
  for (const shbake::Texture& t : textures) {
    packed.push_back(pack(t));
    total += packed.back().texels.size();
  }
  // The buffer's int32 indices and this GL's block size bound the texels it can hold.
  const int64_t limit = std::min<int64_t>(gl::context_info().max_storage_block_bytes, int64_t(INT32_MAX)) / 4;
  int halvings = 0;
  while (int64_t(total) > limit && !packed.empty()) {
    auto largest = std::max_element(packed.begin(), packed.end(), [](const Packed& a, const Packed& b) { return a.texels.size() < b.texels.size(); });
    if (largest->texels.size() <= 1) break;
    total -= largest->texels.size();
    *largest = halve(*largest);
    total += largest->texels.size();
    ++halvings;
  }
  if (halvings > 0)
    warnings.push_back("the albedo textures exceed this GL's largest storage block (" + std::to_string(limit * 4) + " bytes); " + std::to_string(halvings) +
                       " halvings of the largest brought them under it");
  std::vector<uint32_t> texels;
  std::vector<std::array<int32_t, 4>> table;
  for (size_t i = 0; i < packed.size(); ++i) {
    const shbake::Texture& t = textures[i];
    table.push_back({int32_t(texels.size()), packed[i].width, packed[i].height, int32_t(t.wrap_u) + 4 * int32_t(t.wrap_v)});
    texels.insert(texels.end(), packed[i].texels.begin(), packed[i].texels.end());
  }
  if (texels.empty()) texels.push_back(0xffffffu);
  if (table.empty()) table.push_back({0, 1, 1, 0});
  texels_ = gl::StorageBuffer(texels.data(), texels.size() * sizeof(uint32_t));
  table_ = gl::StorageBuffer(table.data(), table.size() * sizeof(table[0]));
}

void AlbedoTextures::bind() const {
  texels_.bind(6);
  table_.bind(7);
}

}  // namespace shview
