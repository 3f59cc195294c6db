// The per-vertex SH file (PLY, binary little endian): the contract between shbake, shview and other tools.
//
// Layout (DESIGN.md, "Files"). Format version 2 (PlyLayout::Sparse, the default) stores each vertex
// up to its highest band holding a nonzero coefficient (band_rule.h says which bands a bake keeps):
//   comment shbake_format 2                comment sh_order <L> (the bake's order)
//   comment sh_basis <sentence>            comment sh_function <outgoing radiance>
//   comment <key> <value> ...              (units, scene, paths, sh_bands, estimated_relative_error, ...)
//   element vertex N: float x y z nx ny nz, float sh_r_0 sh_g_0 sh_b_0, uchar sample_kind
//                     (0: outgoing radiance, 1: mirror, stores incident), float rel_error (the
//                     vertex's estimated relative standard error), uchar sh_max_band (l_v, 0..L);
//                     with albedo textures also float diffuse_r diffuse_g diffuse_b (below)
//   element face F:   list uchar int vertex_indices; with albedo textures also
//                     list uchar float texcoord (u0 v0 u1 v1 u2 v2) and int texnumber (MeshLab's
//                     names: the index of the face's `comment TextureFile <file>`, -1 for none)
//   element sh_order_<l> M_l, for each l = 1..L that some vertex has as l_v, ascending: one row
//                     per such vertex, uint vertex (its index), then float sh_r_k sh_g_k sh_b_k for
//                     k = 1 .. (l + 1)^2 - 1.
//   A coefficient a vertex does not store is exactly zero. Every element has fixed-size rows but
//   the faces, so plyfile, trimesh and numpy read it directly.
// Format version 1 (PlyLayout::Dense) has no sh_max_band and no sh_order_<l> elements: the vertex
// element holds sh_r_k sh_g_k sh_b_k for every k < (L + 1)^2 (zeros included). Both are read.
// Readers must not depend on the comment order; unknown comments are kept as metadata.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace shbake {

/// The sparse layout's format version; the dense one is version 1.
inline constexpr int kShPlyVersion = 2;
inline constexpr int kShPlyDenseVersion = 1;

/// How write_sh_ply lays the coefficients out (the header comment above).
enum class PlyLayout { Sparse, Dense };
/// The sentence written as sh_basis in every file we produce.
inline constexpr const char* kShBasisSentence =
    "real orthonormal SH, k=l(l+1)+m, no Condon-Shortley phase, theta from +z, phi from +x to +y, "
    "Y_1-1=c*y Y_10=c*z Y_11=c*x";

/// The sh_function of a vertex file with albedo textures (the layout above says what it means);
/// without textures it is "outgoing radiance".
inline constexpr const char* kShFunctionTextured = "outgoing radiance, albedo textures as white";

/// What a sample point stores: outgoing radiance (surface vertex), incident radiance at a mirror
/// vertex (looked up in the reflected direction), or incident radiance at a probe in free space.
enum class SampleKind : uint8_t { Outgoing = 0, Mirror = 1, Probe = 2 };

struct ShMesh {
  int order = 0;
  std::vector<std::array<float, 3>> positions, normals;
  /// coeffs[v * 3 * count + 3 * k + c]: coefficient k, channel c (RGB) of vertex v.
  std::vector<float> coeffs;
  std::vector<uint8_t> kinds;
  /// Estimated relative standard error per vertex (docs/ERROR.md); optional when reading.
  std::vector<float> rel_errors;
  std::vector<std::array<int32_t, 3>> faces;
  /// Albedo textures (all empty in a file without): per vertex the texture-free diffuse radiance D
  /// (RGB, 3 floats per vertex); per face its corners' texture coordinates and its texture's index
  /// in texture_files (-1: untextured); the texture files, as written (relative to the PLY's folder
  /// unless absolute).
  std::vector<float> diffuse;
  std::vector<std::array<float, 6>> face_uv;
  std::vector<int32_t> face_texture;
  std::vector<std::string> texture_files;
  bool textured() const { return !face_uv.empty(); }
  /// The layout the file was read in (a tool that rewrites it keeps it).
  PlyLayout layout = PlyLayout::Sparse;
  /// Comment metadata other than shbake_format and sh_order, in file order.
  std::vector<std::pair<std::string, std::string>> metadata;

  int coeff_count() const { return (order + 1) * (order + 1); }
  size_t vertex_count() const { return positions.size(); }
  float coeff(size_t v, int k, int c) const { return coeffs[(v * coeff_count() + k) * 3 + c]; }
  std::string meta(const std::string& key, const std::string& fallback = "") const;
};

/// The highest band of vertex v holding a nonzero coefficient (0 if none): what the sparse layout stores.
int vertex_max_band(const ShMesh& mesh, size_t v);

/// The size in bytes of the file write_sh_ply would write for `mesh` in `layout`, without writing it
/// (what a bake's report compares: the sparse file against the dense one of the same bake).
uint64_t sh_ply_bytes(const ShMesh& mesh, PlyLayout layout);

/// Writes atomically (temporary file plus rename). Throws InputError on I/O failure or on a
/// non-finite value anywhere in the mesh: no writer lets NaN or Inf out.
void write_sh_ply(const std::string& path, const ShMesh& mesh, PlyLayout layout = PlyLayout::Sparse);

/// Reads a file written by write_sh_ply in either layout (or any binary little endian PLY with the
/// same properties, in any order), into the dense coeffs (zero where a vertex stores nothing). Throws InputError naming the file on anything unexpected.
ShMesh read_sh_ply(const std::string& path);

}  // namespace shbake
