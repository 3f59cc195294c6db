// The probes' depth moments: per texel of each probe's octahedral map, the mean and mean square distance to the first surface.
#pragma once

#include <vector>

#include "probe_grid.h"
#include "probe_visibility.h"
#include "ray_tracer.h"

namespace shbake {

struct DepthParams {
  int resolution = kVisibilityResolution;     // texels per side of the map (0: none)
  int rays_per_side = kVisibilityRaysPerSide;  // a rays_per_side^2 stratified grid per texel
  double max_distance_voxels = kVisibilityMaxDistanceVoxels;
};

/// ShVolume::visibility for the probes (probe_visibility.h): per probe p and texel t = ty N + tx,
/// out[(p N^2 + t) * 2] the mean distance from the probe to the first surface over the texel's
/// directions and out[... + 1] its mean square, each distance capped at max_distance_voxels
/// voxels. The directions are the centres of a rays_per_side^2 grid over the texel's square of
/// the map (no random numbers: the same probes give the same moments). Parallel over probes.
std::vector<float> bake_probe_depth(const RayTracer& tracer, const ProbeSet& probes, const DepthParams& params);

}  // namespace shbake
