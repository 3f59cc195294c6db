// The per-vertex SH file (PLY, binary little endian): the contract between shbake, shview and other tools.
//
// Layout (DESIGN.md, "Files"), format version kShPlyVersion:
//   comment shbake_format <version>        comment sh_order <L>
//   comment sh_basis <sentence>            comment sh_function <outgoing radiance>
//   comment <key> <value> ...              (units, scene, paths, estimated_relative_error, ...)
//   element vertex N: float x y z nx ny nz, then float sh_r_k sh_g_k sh_b_k for k < (L+1)^2,
//                     then uchar sample_kind (0: outgoing radiance, 1: mirror, stores incident)
//                     and float rel_error (the vertex's estimated relative standard error)
//   element face F:   list uchar int vertex_indices
// Readers must not depend on the comment order; unknown comments are kept as metadata.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace shbake {

inline constexpr int kShPlyVersion = 1;
/// The sentence written as sh_basis in every file we produce.
inline constexpr const char* kShBasisSentence =
    "real orthonormal SH, k=l(l+1)+m, no Condon-Shortley phase, theta from +z, phi from +x to +y, "
    "Y_1-1=c*y Y_10=c*z Y_11=c*x";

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
  /// Comment metadata other than shbake_format and sh_order, in file order.
  std::vector<std::pair<std::string, std::string>> metadata;

  int coeff_count() const { return (order + 1) * (order + 1); }
  size_t vertex_count() const { return positions.size(); }
  float coeff(size_t v, int k, int c) const { return coeffs[(v * coeff_count() + k) * 3 + c]; }
  std::string meta(const std::string& key, const std::string& fallback = "") const;
};

/// Writes atomically (temporary file plus rename). Throws InputError on I/O failure or on a
/// non-finite value anywhere in the mesh: no writer lets NaN or Inf out.
void write_sh_ply(const std::string& path, const ShMesh& mesh);

/// Reads a file written by write_sh_ply (or any binary little endian PLY with the same
/// properties, in any order). Throws InputError naming the file on anything unexpected.
ShMesh read_sh_ply(const std::string& path);

}  // namespace shbake
