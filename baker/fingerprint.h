// What a bake's result depends on, hashed: its settings, its scene and its points, so that partials of different bakes are never added.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "run_bake.h"

namespace shbake {

/// Every setting that changes a bake's sums, by name, and hashes of the loaded scene (geometry and
/// materials, after --max-edge) and of the sample points (positions, normals, kinds, slots). The
/// run's limits that only say when to stop (--time, --target-error) and where the files go are not
/// in it: partials that differ only in those add up to a valid bake.
struct BakeFingerprint {
  std::vector<std::pair<std::string, std::string>> settings;
  std::string scene_hash, points_hash;  // 16 hex digits each
  /// One 16-hex-digit hash of all of it.
  std::string digest() const;
};

/// `voxel` is the probe spacing the bake used (BakeSetup::voxel; the job's 0 means a default);
/// `lights` what the scene is lit by (BakeSetup::lights).
BakeFingerprint make_fingerprint(const BakeJob& job, const Scene& scene, const SamplePoints& points, double voxel, const std::string& lights);

/// What differs, in words ("--order: 2 in a.part, 4 in b.part"; "the scene's geometry or materials"),
/// or "" when they are the same bake.
std::string fingerprint_difference(const BakeFingerprint& a, const std::string& name_a, const BakeFingerprint& b,
                                   const std::string& name_b);

}  // namespace shbake
