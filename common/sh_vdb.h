// The probe volume file (OpenVDB): SH of incident radiance per active voxel, read by shview, Blender, Houdini and pyopenvdb.
//
// Layout (DESIGN.md, "Files"), format version kShVdbVersion:
//   grids  sh_0 .. sh_<(L+1)^2 - 1>   Vec3SGrid, RGB coefficient k of the incident radiance; sh_0
//                                     is active at every probe, sh_k (k > 0) only at the probes that
//                                     store band l(k) (a probe stores up to its highest nonzero band,
//                                     band_rule.h says which a bake keeps); inactive means exactly 0
//          rel_error                  FloatGrid, each probe's estimated relative standard error
//          probe_offset               Vec3SGrid, active only where a probe was moved off a surface:
//                                     baked position minus voxel centre (world units)
//          probe_interpolated         FloatGrid, active only at voxels that were not baked but
//                                     interpolated trilinearly from a coarser lattice of probes
//                                     (--probe-levels): the lattice's stride in voxels (2, 4, 8)
//          visibility_mean,           FloatGrids (with visibility_resolution N > 0): atlases of the
//          visibility_mean2           mean and the mean square of the distance from each probe to
//                                     the first surface over the directions of each texel (tx, ty)
//                                     of its octahedral map (probe_visibility.h), for the viewer's
//                                     Chebyshev test against light through walls: the probe at index
//                                     (i, j, k) has texel (tx, ty) at voxel (N i + tx, N j + ty, k),
//                                     under a transform of scale (voxel / N, voxel / N, voxel). Each
//                                     distance is capped at kVisibilityMaxDistanceVoxels voxels, and
//                                     the background is the value of a texel whose every distance
//                                     reached the cap (the cap, and its square), so a texel is active
//                                     only where it differs (read it with getValue or a sampler,
//                                     which give the background at inactive voxels). Format 1 had a
//                                     grid per texel t = ty N + tx instead, visibility_mean_<t> and
//                                     visibility_mean2_<t> at the probes' own voxels; read_sh_vdb
//                                     reads both
//   every other grid: linear transform of voxel size `voxel` (probe (i,j,k) at voxel * (i,j,k)),
//   active voxels only where a probe is valid, background 0;
//   metadata on the file and on every grid: sh_order (int), sh_basis, sh_function ("incident
//   radiance"), units, scene, paths, estimated_relative_error, shbake_format (int),
//   visibility_resolution (int, 0 or absent: no visibility grids) and any extra.
// OpenVDB's headers stay inside sh_vdb.cpp (they dominate compile time).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace shbake {

inline constexpr int kShVdbVersion = 2;

struct ShVolume {
  int order = 0;
  double voxel = 0;
  std::vector<std::array<int32_t, 3>> coords;  // index coordinates of the active probes
  /// coeffs[(p * count + k) * 3 + c]: coefficient k, channel c of probe p.
  std::vector<float> coeffs;
  std::vector<float> rel_errors;
  std::vector<std::array<float, 3>> offsets;  // zero unless moved
  std::vector<uint8_t> moved;
  /// Per probe: 0 where baked, else the stride of the lattice it was interpolated from
  /// (probe_levels.h). Empty: every probe baked.
  std::vector<uint8_t> interpolated;
  /// Depth moments (probe_visibility.h): N x N texels per probe, N = visibility_resolution (0:
  /// none), visibility[((p * N * N) + t) * 2 + i], i = 0 the mean distance, 1 its mean square.
  int visibility_resolution = 0;
  std::vector<float> visibility;
  std::vector<std::pair<std::string, std::string>> metadata;  // string metadata (sh_order is separate)

  int coeff_count() const { return (order + 1) * (order + 1); }
  size_t probe_count() const { return coords.size(); }
  float coeff(size_t p, int k, int c) const { return coeffs[(p * coeff_count() + k) * 3 + c]; }
  int visibility_texels() const { return visibility_resolution * visibility_resolution; }
  /// Moment i of texel (tx, ty) of probe p's map.
  float visibility_moment(size_t p, int tx, int ty, int i) const {
    return visibility[((p * visibility_texels()) + size_t(ty) * visibility_resolution + tx) * 2 + i];
  }
  std::string meta(const std::string& key, const std::string& fallback = "") const;
  bool is_interpolated(size_t p) const { return !interpolated.empty() && interpolated[p] != 0; }
};

/// The highest band of probe p holding a nonzero coefficient (0 if none): what the file stores.
int probe_max_band(const ShVolume& v, size_t p);

struct VdbWriteStats {
  uint64_t bytes = 0;
  double seconds = 0;
};

/// Writes atomically (AtomicFile: a temporary file, then a rename); Blosc compression if
/// `compress` (where the library has it). Throws InputError on a non-finite value, a voxel too
/// small for OpenVDB's transform (under about 1.45e-5) or an I/O failure.
VdbWriteStats write_sh_vdb(const std::string& path, const ShVolume& volume, bool compress = true);

/// Reads a file written by write_sh_vdb. Throws InputError naming the file when it is missing,
/// not a VDB, or lacks the sh_* grids or their metadata, and naming the grid and the voxel where an
/// active probe's coefficient, rel_error or probe_offset is not finite.
ShVolume read_sh_vdb(const std::string& path);

}  // namespace shbake
