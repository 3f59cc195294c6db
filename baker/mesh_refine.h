// Refinement of the mesh where the light varies (--max-edge auto): direct light and its first bounce.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "lights.h"
#include "scene.h"

namespace shbake {

/// What `--max-edge auto[:COARSE[:FINE]]` does: subdivide every edge to at most `coarse`, then, round
/// by round, split the triangles across which the light (direct, and after one bounce) departs from
/// what the viewer's linear interpolation of their corners shows (with `cover`, also those on which
/// something stands that the interpolation would show lit), down to edges of `fine`.
struct RefineParams {
  bool enabled = false;
  double coarse = 0;  // 0: 1/8 of the scene's longest side
  double fine = 0;    // 0: coarse / 16
  /// A triangle is split where, at one of its test points, the irradiance departs from the
  /// linear interpolation of its corners by more than this share of the largest value it shows.
  double tolerance = 0.1;
  /// Light samples per test point, the same ones at every point (common random numbers).
  int light_samples = 32;
  /// Gathers per side of each test point for the light that arrives after one bounce (0: direct
  /// light alone), the same directions at every point.
  int gathers = 16;
  /// Split also where something stands on a face (a segment between test points, traced just off
  /// the face, meets another surface): the covered part is dark. Off by default: what it refines is
  /// hidden under what stands there, and the dark vertices it adds there can darken the visible
  /// face around them (docs/LEAVE-OUT.md).
  bool cover = false;
  /// The samples' scramble. Not the bake's --seed: bakes of other seeds (a --reference, the
  /// partials of a farm) must refine to the same mesh.
  uint64_t seed = 0;
};

/// What the refinement did, for the report and the log.
struct RefineStats {
  bool ran = false;
  double coarse = 0, fine = 0;    // the edge lengths used
  int rounds = 0;                 // rounds that split something
  size_t coarse_triangles = 0;    // after the uniform subdivision to `coarse`
  size_t coarse_vertices = 0;
  size_t triangles = 0, vertices = 0;  // at the end
  size_t tested = 0, split_for_light = 0;  // triangle tests, and those that split
  size_t split_for_cover = 0;     // of those, split only for something standing on them
  uint64_t shadow_rays = 0;
  double floor = 0;               // the irradiance below which departures never split
  double seconds = 0;
};

/// After each round: its number (from 0), the triangles it tested and split, and the mesh's size; the
/// last call has split 0.
using RefineProgress = std::function<void(int round, size_t tested, size_t split, size_t triangles)>;

/// Refines `scene` in place (crack-free, materials and texture coordinates kept: split_edges). The
/// lights are those of the bake (emissive triangles and `specs`). Deterministic for any thread
/// count: every test uses the same light samples and no shared state.
RefineStats refine_mesh(Scene& scene, const LightSpecs& specs, const RefineParams& params, int threads = 0,
                        const RefineProgress& progress = {});

/// The setting as given (0 for a default length), e.g. "auto:0:0, tolerance 0.1, 32 light samples".
std::string refine_setting(const RefineParams& params);

/// The setting in words for the files' metadata and the fingerprint, e.g. "auto: coarse 1.25,
/// fine 0.078, tolerance 0.1, 32 light samples, 16 gathers per side".
std::string refine_description(const RefineParams& params, const RefineStats& stats);

}  // namespace shbake
