// The scene the baker works on: triangles, their materials, textures and emitters, loaded from OBJ + MTL.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "sampling.h"
#include "texture.h"

namespace shbake {

/// The reflection model at one surface point (DESIGN.md): Kd diffuse, Ks/Ns normalised modified
/// Phong, or a perfect mirror of reflectance Ks. bsdf.h evaluates and samples it.
struct Reflectance {
  Vec3 kd{0.0}, ks{0.0};
  double ns = 0.0;  // Phong exponent
  bool mirror = false;

  bool has_phong() const { return !mirror && (ks.x > 0 || ks.y > 0 || ks.z > 0); }
  bool reflects() const { return mirror ? (ks.x > 0 || ks.y > 0 || ks.z > 0) : (kd.x > 0 || kd.y > 0 || kd.z > 0 || has_phong()); }
};

/// Material semantics of DESIGN.md: Kd diffuse, Ks/Ns normalised modified Phong, illum 3/5 a
/// perfect mirror of reflectance Ks, Ke a one-sided Lambertian emitter on the normal's side.
/// With a diffuse texture (kd_texture >= 0, an index into Scene::textures) the diffuse albedo at a
/// point is Kd times the texture there (the MTL rule for map_Kd; glTF's baseColorFactor times
/// baseColorTexture); Kd alone is the texture-free factor.
struct Material : Reflectance {
  std::string name;
  Vec3 ke{0.0};
  int kd_texture = -1;

  bool is_emitter() const { return ke.x > 0 || ke.y > 0 || ke.z > 0; }
  bool textured() const { return kd_texture >= 0; }
  /// The reflectance with diffuse albedo kd (a textured point's).
  Reflectance with_kd(const Vec3& kd_at) const {
    Reflectance r = *this;
    r.kd = kd_at;
    return r;
  }
};

struct Bounds {
  Vec3 lo{1e300}, hi{-1e300};
  void extend(const Vec3& p) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  double diagonal() const { return glm::length(hi - lo); }
};

struct Scene {
  std::string path;
  std::vector<Vec3> positions;
  std::vector<std::array<uint32_t, 3>> triangles;
  std::vector<uint32_t> triangle_material;
  std::vector<Material> materials;
  std::vector<Texture> textures;
  /// Texture coordinates of each triangle's corners (texture.h's convention); empty when no
  /// material has a texture. (A face of a textured material without coordinates has the material
  /// of material_without_coordinates instead, untextured.)
  std::vector<std::array<Vec2, 3>> triangle_uv;
  Bounds bounds;
  /// Things the loader noticed but could go on with (skipped degenerate faces, default materials).
  std::vector<std::string> warnings;

  /// Unnormalised geometric normal (b - a) x (c - a), counter-clockwise winding: the emitting side.
  Vec3 triangle_cross(size_t t) const {
    const auto& tri = triangles[t];
    return glm::cross(positions[tri[1]] - positions[tri[0]], positions[tri[2]] - positions[tri[0]]);
  }
  const Material& material_of(size_t t) const { return materials[triangle_material[t]]; }

  /// The diffuse albedo at barycentrics (u, v) (of corners 1 and 2) of triangle t: Kd, times the
  /// material's texture at the interpolated texture coordinate.
  Vec3 albedo_at(size_t t, double u, double v) const {
    const Material& m = material_of(t);
    if (!m.textured() || triangle_uv.empty()) return m.kd;
    const auto& uv = triangle_uv[t];
    return m.kd * textures[size_t(m.kd_texture)].bilinear((1.0 - u - v) * uv[0] + u * uv[1] + v * uv[2]);
  }
  bool has_textures() const { return !triangle_uv.empty(); }
};

/// Whether a triangle has no area to speak of: |(b - a) x (c - a)| at most 1e-12 of its longest
/// edge squared. Every loader skips such triangles (with a warning).
inline bool is_degenerate_triangle(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double scale = std::max({glm::length(b - a), glm::length(c - a), glm::length(c - b)});
  return !(glm::length(glm::cross(b - a, c - a)) > 1e-12 * scale * scale);
}

/// The material of faces that name none, the same for every loader: diffuse, Kd = 0.5.
inline Material default_material() {
  Material d;
  d.name = "(default)";
  d.kd = Vec3(0.5);
  return d;
}

/// The material a face of textured material m takes where it lacks texture coordinates: m with Kd
/// times its texture's mean and no texture, named "<name> (no texture coordinates)", added to the
/// scene on first use. Bake, files and viewer then agree on such faces without a coordinate to
/// read the texture at.
uint32_t material_without_coordinates(Scene& scene, uint32_t m);

/// Loads an OBJ (and the MTL files it names) with tinyobjloader and checks it: every coordinate
/// finite, the MTL present, Kd + Ks <= 1 per channel. Throws InputError with the file and, where
/// known, the line. (That the scene has a light at all, emissive or given on the command line, is
/// LightSet's check.)
Scene load_obj_scene(const std::string& path);

/// The key of the undirected edge (a, b), the same for (b, a).
inline uint64_t edge_key(uint32_t a, uint32_t b) { return a < b ? (uint64_t(a) << 32 | b) : (uint64_t(b) << 32 | a); }

/// The squared length of the edge between positions a and b.
inline double edge_length2(const Scene& scene, uint32_t a, uint32_t b) {
  const Vec3 d = scene.positions[a] - scene.positions[b];
  return glm::dot(d, d);
}

/// Relative slack on edge lengths: an edge of exactly max_edge (a quarter of a wall at max-edge =
/// wall / 4) is not split for the last bit of its length, since halving in binary leaves it 1 ulp
/// longer or shorter at random scales (coordinates far from the origin round midpoints by more than 1e-9).
inline constexpr double kEdgeTolerance = 1e-6;

/// What split_edges did: per new triangle the index of the triangle it came from, and whether that
/// triangle was kept whole (none of its edges split); the count of edges split.
struct EdgeSplit {
  std::vector<uint32_t> parent;
  std::vector<uint8_t> kept;
  size_t edges = 0;
};

/// Splits every edge (a, b) for which split(a, b) holds at its midpoint, conformingly (the
/// midpoint is shared by both faces of the edge, so no cracks): a triangle with one split edge
/// becomes two, with two three (along the shorter diagonal), with three four similar ones.
/// Materials and texture coordinates follow. `split` must not depend on the order of a and b.
EdgeSplit split_edges(Scene& scene, const std::function<bool(uint32_t, uint32_t)>& split);

/// Splits triangles until no edge is longer than max_edge, by conforming edge-midpoint refinement
/// (an edge split in one triangle is split in its neighbour too, so the mesh stays crack-free).
void subdivide_scene(Scene& scene, double max_edge);

}  // namespace shbake
