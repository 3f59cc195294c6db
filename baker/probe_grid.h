// Probe placement: voxel centres of a grid over the scene, kept only where they lie in free space inside it.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "lights.h"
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
  /// Probe levels (1: every voxel is baked). With L > 1, a voxel far enough from every surface is
  /// not baked but interpolated from the probes of a coarser lattice, stride s = 2 .. 2^(L-1)
  /// voxels (place_probes says where); the viewer and the file see one grid at `voxel` either way.
  int levels = 1;
  /// With lights given to place_probes, a voxel is filled only where the direct light's incident
  /// field (bands 0-2, from level_light_samples samples shared by every voxel) departs from the
  /// interpolation of its corners' by at most this share of its own (plus a floor of 1e-3 of the
  /// 99th percentile over the voxels the test reads, for the dark): so the voxels near an emitter
  /// or across a sun's shadow in open space are baked. The direct field is computed only at the
  /// voxels that may be filled and their cells' corners. 0: distance alone.
  double level_tolerance = 0.02;
  int level_light_samples = 64;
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
  /// Valid voxels that are not baked (levels > 1): each is interpolated trilinearly from the 8
  /// corners of its cell of the lattice of stride filled_stride (the corners' indices multiples of
  /// it), the corners baked or themselves filled at a larger stride. Sorted by stride, largest first,
  /// so that filling them in this order finds every corner's value already there.
  std::vector<std::array<int32_t, 3>> filled_coord;
  std::vector<int32_t> filled_stride;
  int levels = 1;
  /// Voxels far enough from the surfaces to be filled that the light test kept finer (at a
  /// smaller stride, or baked; each counted once), and the shadow rays it traced.
  uint64_t kept_for_light = 0, light_test_rays = 0;
  // Why candidates were left out.
  uint64_t candidates = 0, no_geometry = 0, inside_solid = 0, too_close = 0, moved_count = 0;
};

/// One corner of a voxel's cell at some stride, and its trilinear weight in that voxel.
struct CellCorner {
  std::array<int32_t, 3> coord;
  double weight;
};

/// The corners of voxel c's cell on the lattice of stride s (indices multiples of s) that its
/// trilinear weights read, those of nonzero weight (1 where c is on the lattice, 2 per axis where
/// it is off it: up to 8); returns their number. Weights sum to 1.
int cell_corners(const std::array<int32_t, 3>& c, int32_t s, std::array<CellCorner, 8>& out);

/// The distance from every surface beyond which a voxel may be interpolated at stride s: the
/// farthest corner of its cell that it reads lies (s - 1) sqrt(3) voxels away, so no surface lies
/// between them (no light through walls) and none within sqrt(3) voxels of the voxel itself (so a
/// shaded surface point, which reads the 8 voxels around it, never reads an interpolated one);
/// plus the clearance, so the corners are probes in free space too.
double level_distance(int stride, double voxel, double clearance);

/// Tests every voxel centre within the scene's bounds with test rays and keeps the valid ones.
/// With params.levels > 1, a valid voxel whose distance to every surface (an exact point query) is
/// at least level_distance(s) for some stride s > 1 and whose cell corners at that stride are all
/// valid is filled rather than baked (the largest such s; one on the lattice of s is baked), and,
/// with `lights`, only where the direct light varies across its cell no more than
/// params.level_tolerance allows (else at a finer stride, or baked). Deterministic for any thread
/// count. Throws std::invalid_argument on a non-positive voxel size or one that gives over 2^27
/// candidates.
ProbeSet place_probes(const Scene& scene, const RayTracer& tracer, const ProbeParams& params, const LightSet* lights = nullptr);

}  // namespace shbake
