// Probe levels (--probe-levels): the voxels left unbaked far from surfaces, filled in from a coarser lattice.
#pragma once

#include <string>
#include <vector>

#include "probe_grid.h"
#include "sh_vdb.h"

namespace shbake {

/// Appends to `volume` (the baked probes of `probes`, deringed or not) every voxel of
/// probes.filled_coord, in that order: each coefficient and relative error is the trilinear
/// interpolation, at stride probes.filled_stride, of the corners of its cell, which are baked or
/// were filled before it. `visibility` holds the filled voxels' own depth moments (bake_probe_depth
/// at their centres), or is empty where the volume has none. Marks them in volume.interpolated.
/// The result is one grid at the fine voxel size whose trilinear interpolation is continuous
/// everywhere: there is no seam between levels to hide. Throws std::logic_error if a corner is
/// missing (place_probes guarantees them).
void fill_interpolated_probes(ShVolume& volume, const ProbeSet& probes, const std::vector<float>& visibility);

/// The filled voxels as a ProbeSet of their centres (for bake_probe_depth).
ProbeSet filled_probe_centres(const ProbeSet& probes);

/// The setting in words for the file's metadata, e.g. "3: voxels at least 3.71 from every surface ...".
std::string probe_levels_sentence(const ProbeSet& probes);

}  // namespace shbake
