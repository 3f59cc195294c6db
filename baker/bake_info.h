// What a baked file holds (shbake info): its kind, SH order and function, points, paths, estimated error, scene, settings and size.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace shbake {

/// The two kinds of file shbake writes (common/sh_ply.h, common/sh_vdb.h).
enum class BakeFileKind { Vertices, Probes };

/// "vertices" or "probes": the name used in the text and the JSON.
const char* bake_file_kind_name(BakeFileKind kind);

/// Everything describe_bake_file read from one file. Metadata the file lacks is left empty.
struct BakeFileInfo {
  std::string path;
  BakeFileKind kind = BakeFileKind::Vertices;
  uint64_t file_bytes = 0;

  int sh_order = 0;
  int coefficients = 1;  // (sh_order + 1)^2 per channel
  std::optional<std::string> sh_function, sh_basis, units, scene;
  std::optional<uint64_t> paths;
  std::optional<double> estimated_relative_error;

  /// Vertices (PLY): all of them, and of those the mirror vertices (sample_kind 1) and the back
  /// copies. shbake writes a lit back side as copies appended after every front vertex, each at its
  /// front vertex's position with the exactly opposite normal; a vertex that repeats an earlier one
  /// that way is counted as a back copy (a mesh whose own surfaces coincide back to back would count
  /// too).
  size_t vertices = 0, mirror_vertices = 0, back_copies = 0, faces = 0;

  /// Probes (VDB): the active voxels, how many of them were moved off a surface, and the voxel
  /// size of the grids' transform.
  size_t probes = 0, moved_probes = 0;
  size_t interpolated_probes = 0;  // voxels filled from a coarser lattice (--probe-levels)
  double voxel_size = 0;
  /// Points (vertices or probes) by the highest band they store, l = 0 .. sh_order (band_rule.h).
  std::vector<uint64_t> points_by_max_band;

  /// Every other metadata entry (estimator, max_edge, voxel_size, probe_clearance, sh_dering, and
  /// any the file carries), in the reader's order: a PLY's comment order, a VDB's by name (OpenVDB
  /// keeps its metadata sorted).
  std::vector<std::pair<std::string, std::string>> settings;
};

/// Reads `path` (a .ply of vertices or a .vdb of probes, chosen by the extension) through the
/// readers of common/ and says what it holds. The VDB reader has no metadata-only mode, so a .vdb is
/// read whole. Throws InputError naming the file when it is missing, not one of the two kinds, not
/// readable by its reader, or when its `paths` or `estimated_relative_error` metadata is not a number.
BakeFileInfo describe_bake_file(const std::string& path);

/// One "name  value" line per field, the values aligned in one column; settings last, indented.
std::string format_bake_info_text(const BakeFileInfo& info);

/// The same as a JSON object; metadata the file lacks is null, settings an object (the first entry
/// wins where a key repeats, as ShMesh::meta reads it).
nlohmann::json bake_info_json(const BakeFileInfo& info);

}  // namespace shbake
