// Albedo textures for the shaders. See albedo_textures.h.
#include "albedo_textures.h"

#include <array>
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

AlbedoTextures::AlbedoTextures(const std::vector<const shbake::Texture*>& textures) : count_(textures.size()) {
  std::vector<uint32_t> texels;
  std::vector<std::array<int32_t, 4>> table;
  for (const shbake::Texture* t : textures) {
    table.push_back({int32_t(texels.size()), t->width(), t->height(), int32_t(t->wrap_u) + 4 * int32_t(t->wrap_v)});
    const std::vector<uint8_t>& s = t->srgb8();
    for (size_t p = 0; p + 2 < s.size(); p += 3) texels.push_back(uint32_t(s[p]) | uint32_t(s[p + 1]) << 8 | uint32_t(s[p + 2]) << 16);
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
