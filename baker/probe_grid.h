// Probe placement: voxel centres of a grid over the scene, kept only where they lie in free space inside it.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "ray_tracer.h"
#include "scene.h"

namespace shbake {

struct ProbeParams {
  /// Voxel size: probe (i, j, k) sits at world position voxel * (i, j, k), the index points of
  /// OpenVDB's linear transform, so probes of grids of the same voxel size line up across bakes.
  double voxel = 0;
  /// A probe nearer than this to a surface is moved off it (or left out): the 1/d^2 kernel of
  /// the local estimate would make it noisy. As a fraction of the voxel size.
  double clearance_fraction = 0.25;
  /// Test rays per probe (a spherical Fibonacci set, the same for every probe).
  int test_rays = 96;
  /// A probe whose test rays hit back faces more often than this share of its hits lies inside a
  /// solid, or outside a closed scene.
  double back_face_share = 0.5;
  /// Keep a probe whose test rays all leave the scene (it sees the sun or the sky); without
  /// lights at infinity it would see nothing and is left out.
  bool keep_open = false;
  /// Boxes (world units) to place probes in: only voxel centres inside one of them (bounds
  /// included, to within 1e-5 voxel), and inside the scene's bounds, are candidates (e.g. the
  /// playable part of a level). Empty: the whole scene.
  std::vector<Bounds> regions;
};

struct ProbeSet {
  double voxel = 0, clearance = 0;
  std::vector<std::array<int32_t, 3>> coord;  // index coordinates of the valid probes
  std::vector<Vec3> position;                 // where each was baked (the voxel centre, or moved)
  std::vector<uint8_t> moved;                 // 1 where position differs from the voxel centre
  // Why candidates were left out.
  uint64_t candidates = 0, no_geometry = 0, inside_solid = 0, too_close = 0, moved_count = 0;
};

/// Tests every voxel centre within the scene's bounds with test rays and keeps the valid ones.
/// Throws std::invalid_argument on a non-positive voxel size or one that gives over 2^27 candidates.
ProbeSet place_probes(const Scene& scene, const RayTracer& tracer, const ProbeParams& params);

}  // namespace shbake
