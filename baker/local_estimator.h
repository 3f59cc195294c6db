// The local estimate (paper eq. 13-14): every light-path node connected to every sample point, projected onto SH.
#pragma once

#include <cstdint>
#include <vector>

#include "estimator.h"
#include "light_path.h"
#include "lobe_projector.h"
#include "sample_points.h"

namespace shbake {

/// Default clamp radii as fractions of the scene's diagonal (KernelParams's defaults, and so the
/// command line's --clamp-radius and --probe-clamp-radius). 20% for vertices is the measured best
/// (docs/bench-clamp-radius.md: the figure of merit on the Cornell box rises from 2% to 20% and is
/// flat to 40%, where the gathers' share of the energy triples); probes, which see the near field
/// over a whole sphere, likewise.
inline constexpr double kDefaultClampFraction = 0.2;
inline constexpr double kDefaultProbeClampFraction = 0.2;

/// The gather boost that turns the adaptive allocation of probes on (--max-gather-boost's suggested
/// value): a probe may get up to 64 times the gathers, 8 times the error reduction.
inline constexpr double kAdaptiveGatherBoost = 64;

/// Settings of the connection kernel. Its defaults are the bake's defaults (the command line binds
/// its options to these fields); the clamp radii are fractions of the scene's diagonal, which the
/// estimator resolves against its scene (clamp_radius()).
struct KernelParams {
  /// The geometric kernel G = cos_x cos_p / d^2 (mirror vertices and probes: cos_x / d^2) is clamped at
  /// b = 1 / r^2, r the clamp radius, and the clamped part is added back by short gather rays
  /// (Kollig and Keller 2004), which keeps the variance finite at creases without bias. r as a
  /// fraction of the scene's diagonal; 0 turns both off (the plain, unclamped estimator).
  double clamp_fraction = kDefaultClampFraction;
  /// The same for probes, which see the near field over a whole sphere: a larger radius moves
  /// more of it onto the gathers (measured on the furnace with a solid cube, 20k paths: a probe
  /// 0.05 from a face had 4.5% error at 5% of the diagonal, 2.7% at 20%, for 7% more time).
  double probe_clamp_fraction = kDefaultProbeClampFraction;
  /// Gather rays per point and side, per light path of the batch (at least one per batch). A
  /// gather costs a few rays for one point, a light path about one shadow ray per point and node,
  /// so a ratio well below 1 keeps the compensation's share of the cost small.
  double gathers_per_path = 0.25;
  /// Where light paths are long (albedo near 1), each node is connected to every m-th point only
  /// (from a random offset, weight m: unbiased), with m chosen so that a path makes about this many
  /// connections per point: the nodes of one long path are dense in the scene, so a share of them
  /// carries nearly all of its information at a fraction of the cost. m = 1 (all) for short paths.
  /// 0 turns it off.
  double connected_nodes_per_path = 32;
  /// Adaptive compensation of probes (LocalEstimator::adapt): a probe whose relative error after
  /// the pilots is e times the median gets min(e^2, this) times the gathers, and from kForwardBoost
  /// on it is estimated by its gathers alone. 1 (the default) turns it off; kAdaptiveGatherBoost
  /// turns it on. Off by default because it trades the mean error for the worst: measured
  /// (docs/bench-adaptive-probes.md), it evens the probes out on a large grid (McGuire's box at
  /// 0.1: 95th percentile 2.9% against 5.6%, and a lower mean) but costs a small grid (the built-in
  /// box at 100 mm: 1.4 to 3.6 times the relative MSE at 10 to 30 s).
  double max_gather_boost = 1;
  /// Light paths take their emission and first bounce from an Owen-scrambled Sobol' set, one
  /// scramble per batch (randomized quasi-Monte Carlo, sobol.h): every batch stays an independent,
  /// unbiased estimate, and its emitter points are stratified for every sample point at once.
  /// false: every number from the batch's PCG32 stream (the plain Monte Carlo estimator).
  bool sobol_light_paths = true;
  /// Connection roulette (kappa): after a pilot, a connection whose unoccluded band-0 value c
  /// (what it would add to the point's C_0, channels summed) is below t = kappa times the mean C_0
  /// that point side received per path is traced with probability c / t and weighted t / c
  /// (unbiased; local_estimator.cpp). The shadow rays go where the light is. 0 turns it off.
  double connection_roulette = 0;

  /// The clamp radii in scene units, for a scene of this diagonal.
  double clamp_radius(double diagonal) const { return clamp_fraction * diagonal; }
  double probe_clamp_radius(double diagonal) const { return probe_clamp_fraction * diagonal; }
};


class LocalEstimator final : public Estimator {
 public:
  LocalEstimator(const TraceContext& ctx, const SamplePoints& points, const KernelParams& kernel);

  /// One independent batch: `paths` light paths and the gather rays, with its own random stream.
  /// Adds into `accum` (size points.slot_count, zeroed by the caller) the batch's estimate of every
  /// coefficient, the mean over its paths, without the points' own emission.
  BatchCounts run_batch(uint64_t seed, uint64_t batch, uint32_t paths, std::vector<double>& accum) const override;

  /// Spends more gathers on the probes that the light paths reach poorly (dark, occluded, or in a
  /// near field): see KernelParams::max_gather_boost and the .cpp.
  Adaptation adapt(const PilotSummary& pilot) override;
  /// Two rounds for the adaptive probes (the second corrects the first's noise), one for the
  /// connection roulette alone.
  int pilot_rounds() const override { return boosts_probes() ? 2 : kernel_.connection_roulette > 0 ? 1 : 0; }
  bool boosts_probes() const {
    return kernel_.max_gather_boost > 1 && kernel_.gathers_per_path > 0 && pts_.size() > pts_.surface_count;
  }
  /// The boost of a point's gathers (1 before adapt), and whether it is estimated by gathers alone.
  double gather_boost(uint32_t i) const { return boost_.empty() ? 1.0 : boost_[i]; }
  bool gathers_only(uint32_t i) const { return !boost_.empty() && boost_[i] >= kForwardBoost; }
  /// From this boost on a point's connections are dropped (its clamp radius becomes infinite).
  static constexpr double kForwardBoost = 4.0;

  /// m of KernelParams::connected_nodes_per_path, from a pilot of light paths.
  uint32_t connection_stride() const { return stride_; }
  double mean_nodes_per_path() const { return mean_nodes_; }

 private:
  struct Pending {
    uint32_t point;
    uint8_t side;
    Vec3 value;  // beta f G (clamped), RGB
    Vec3 w;      // unit, from the point toward the node
  };
  void connect(const PathNode& node, Pcg32& rng, std::vector<ShadowRay>& rays, std::vector<Pending>& pending, std::vector<double>& accum,
               std::vector<double>& sh_scratch, BatchCounts& counts) const;
  void flush(std::vector<ShadowRay>& rays, std::vector<Pending>& pending, std::vector<double>& accum,
             std::vector<double>& sh_scratch, BatchCounts& counts) const;
  void gather(uint32_t point, int side, Pcg32& rng, double scale, std::vector<double>& accum, std::vector<double>& sh_scratch,
              BatchCounts& counts) const;

  const TraceContext& ctx_;
  const SamplePoints& pts_;
  KernelParams kernel_;
  double clamp_b_, probe_clamp_b_;  // b = 1 / radius^2, or +inf
  bool has_mirrors_ = false;        // some material is a reflecting mirror: gathers also carry what reaches a point off one
  uint32_t stride_ = 1;
  double mean_nodes_ = 0;
  std::vector<float> boost_;        // per point; empty: 1 everywhere
  std::vector<float> roulette_;     // connection roulette threshold t per point side (2 i + side); empty or 0: off
  std::vector<Vec3> band0_weight_;  // per point: C_0 added per unit of a connection's value, per channel
  void set_roulette_thresholds(const std::vector<double>& received_c0);
  double clamp_b(uint32_t i) const { return gathers_only(i) ? 0.0 : pts_.is_probe(i) ? probe_clamp_b_ : clamp_b_; }
  LobeProjector lobes_;
};

}  // namespace shbake
