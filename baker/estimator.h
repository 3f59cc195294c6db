// What the bake needs of an estimator: independent batches that add into an accumulator of SH coefficients.
#pragma once

#include <cstdint>
#include <vector>

#include "sample_points.h"

namespace shbake {

/// Rays and work of a batch, summed over batches for the report.
struct BatchCounts {
  /// Local estimator: light paths. Forward estimator: paths per sample point and side (every point
  /// traced this many), so that --paths means "samples per point" there.
  uint64_t paths = 0;
  uint64_t nodes = 0, path_rays = 0, shadow_rays = 0, gather_rays = 0;
  /// Connections the connection roulette skipped (each would have cost a shadow ray).
  uint64_t roulette_skipped = 0;
  /// Connections to unlit point sides left out by their share (KernelParams::unlit_side_share).
  uint64_t unlit_skipped = 0;
  /// What the connections and the compensation gathers added to the C_0 of all points (channels
  /// summed, per path of the batch): the compensation's share of the energy is the second over
  /// their sum. 0 for the forward estimator.
  double connected_c0 = 0, compensated_c0 = 0;
  BatchCounts& operator+=(const BatchCounts& o) {
    connected_c0 += o.connected_c0;
    compensated_c0 += o.compensated_c0;
    paths += o.paths;
    nodes += o.nodes;
    path_rays += o.path_rays;
    shadow_rays += o.shadow_rays;
    gather_rays += o.gather_rays;
    roulette_skipped += o.roulette_skipped;
    unlit_skipped += o.unlit_skipped;
    return *this;
  }
  uint64_t rays() const { return path_rays + shadow_rays + gather_rays; }
  double compensation_share() const {
    return connected_c0 + compensated_c0 > 0 ? compensated_c0 / (connected_c0 + compensated_c0) : 0.0;
  }
};

/// What Estimator::adapt changed: how many points get more effort, how many of those are
/// estimated from their own side alone, and the mean multiplier of the effort over the points it
/// adapts (the probes, for the local estimator); and how many point sides got a connection
/// roulette threshold (LocalEstimator, KernelParams::connection_roulette).
struct Adaptation {
  size_t boosted = 0, gathers_only = 0;
  double mean_boost = 1.0;
  size_t roulette_sides = 0;
  size_t unlit_sides = 0;  // surface point sides that received no light in the pilot
};

/// What a pilot measured, per point side (index 2 i + side): the relative standard error (-1
/// where dark; bake.cpp's point_side_errors), and the mean C_0 the side received per path, summed
/// over the channels, its own emission left out.
struct PilotSummary {
  std::vector<double> point_side_error;
  std::vector<double> received_c0;
};

/// What LocalEstimator::choose_gather_rate decided (KernelParams::auto_gathers): the base rate it
/// started from, the rate it chose, and the two costs per light path it weighed, in rays at the
/// base rate (estimated from a fixed pilot stream on a subset of the points, scaled to all).
struct GatherRate {
  bool chosen = false;  // false: the rate was not chosen (as given, or not a local bake)
  double base = 0;
  /// One kind of point: the rate it got and the costs per light path it was chosen from (0 where
  /// the bake has no point of the kind).
  struct Kind {
    size_t points = 0;
    double rate = 0, connection_rays_per_path = 0, gather_rays_per_path = 0;
  };
  Kind surfaces, probes;  // vertices (surface points), probes
  double seconds = 0;     // the cost pilot's wall time (set by the bake)
  /// Enclosed vertex sides (--near-gathers M): estimated by their gathers alone, at M times the rate.
  size_t enclosed_sides = 0;
};

class Estimator {
 public:
  virtual ~Estimator() = default;
  /// One independent batch of `paths` paths with its own random stream (seeded by seed and batch
  /// alone). Adds into `accum` (size points.slot_count, zeroed by the caller) the batch's estimate
  /// of every coefficient, without the points' own emission.
  virtual BatchCounts run_batch(uint64_t seed, uint64_t batch, uint32_t paths, std::vector<double>& accum) const = 0;
  /// Told, before the bake proper, what a pilot measured at each point side: an estimator may
  /// spend its effort unevenly on that basis. The pilot's paths are not used in the estimate, so
  /// every batch after it has the same distribution and the mean and its standard error stay as
  /// for a fixed allocation.
  virtual Adaptation adapt(const PilotSummary& /*pilot*/) { return {}; }
  /// Before any batch (the pilots' included): an estimator may set the rate of a part of its work
  /// from a cost pilot that depends on the scene and the settings alone, never on the seed or the
  /// threads, so that every rank and every resumed run chooses alike. `scratch`: a zeroed buffer
  /// of slot_count values it may write into (and leaves dirty).
  virtual GatherRate choose_gather_rate(std::vector<double>& /*scratch*/) { return {}; }
  /// Whether set_point_stops acts (the bake refuses BakeParams::point_target_error otherwise).
  virtual bool stops_points() const { return false; }
  /// Point i takes part only in the batches whose id is below stop[i] (empty: every batch): in the
  /// others it adds exactly 0 to its slots and costs nothing (BakeParams::point_target_error).
  virtual void set_point_stops(std::vector<uint64_t> /*stop*/) {}
  /// Pilot rounds adapt() wants before the bake (0: none); each round's adapt() sees the pilot run
  /// under the previous round's allocation.
  virtual int pilot_rounds() const { return 0; }
  /// While on, the batches run are a pilot's: an estimator may leave out the points whose pilot
  /// figures its adapt() never reads (they add exactly 0 to their slots and cost nothing), unless
  /// `every_point`, when the caller reads every point's (BakeParams::point_target_error).
  virtual void set_pilot_mode(bool /*on*/, bool /*every_point*/) {}
  bool adapts() const { return pilot_rounds() > 0; }
};

/// The floors of the error figures (docs/ERROR.md), shared by the estimated error (bake.cpp) and
/// the true one (reference.cpp) so that the two measure the same quantity.
/// A point side counts as lit when the squared norm of what it received exceeds this fraction of
/// the largest in the scene: float round-off at the seams of a mesh lets ~1e-38 through to the
/// outer sides of a closed box; such sides are dark, not "lit with 100% error".
inline constexpr double kLitFraction = 1e-14;  // in squared norm: 1e-7 in radiance
/// A side darker than this share of the median lit side is judged against that share.
inline constexpr double kErrorFloor = 1e-2;

/// The point sides an error figure counts, and its regulariser eps, over the points [begin, end)
/// (the vertices, or the probes: each kind is judged on its own scale). Indices are 2 i + side.
struct LitSides {
  /// Per point side (the size of received2): 1 where side j of a point in the range is lit, that
  /// is received2[j] > kLitFraction times the largest received2 of the range.
  std::vector<uint8_t> lit;
  /// kErrorFloor^2 times the median of norm2 over the lit sides (0 where none is lit).
  double eps = 0;
};

/// received2[j]: the squared norm of what side j received, its own emission left out (a lamp's
/// Ke, huge for a tiny one, must not make every reflector look dark next to it); norm2[j]: the
/// squared norm its error is taken relative to. Both as long as 2 * (number of points).
LitSides lit_sides(const std::vector<double>& received2, const std::vector<double>& norm2, size_t begin, size_t end);

/// Adds every emitter point's own Le (C_0 = 2 sqrt(pi) Le on its front side; an emissive mirror's
/// to its one incident field); exact, no sampling.
void add_point_emission(const Scene& scene, const SamplePoints& points, std::vector<double>& coeffs);

}  // namespace shbake
