// The local estimate (paper eq. 13-14): every light-path node connected to every sample point, projected onto SH.
#pragma once

#include <cstdint>
#include <vector>

#include "estimator.h"
#include "light_path.h"
#include "lobe_projector.h"
#include "node_density.h"
#include "sample_points.h"

namespace shbake {

/// Default clamp radii as fractions of the scene's diagonal (KernelParams's defaults, and so the
/// command line's --clamp-radius and --probe-clamp-radius). 20% for vertices is the measured best
/// (docs/bench-clamp-radius.md: the figure of merit on the Cornell box rises from 2% to 20% and is
/// flat to 40%, where the gathers' share of the energy triples); probes, which see the near field
/// over a whole sphere, likewise.
inline constexpr double kDefaultClampFraction = 0.2;
inline constexpr double kDefaultProbeClampFraction = 0.2;

/// The gather boost of the adaptive allocation of probes (--max-gather-boost's default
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
  /// The gathers' rate chosen per scene (--gathers auto, the default): gathers_per_path is then the
  /// base rate G0, scaled before the bake by the rule of LocalEstimator::choose_gather_rate, which
  /// weighs the connections' rays per light path against the gathers' at G0. False: G0 as given.
  bool auto_gathers = true;
  /// Where light paths are long (albedo near 1), each node is connected to every m-th point only
  /// (from a random offset, weight m: unbiased), with m chosen so that a path makes about this many
  /// connections per point: the nodes of one long path are dense in the scene, so a share of them
  /// carries nearly all of its information at a fraction of the cost. m = 1 (all) for short paths.
  /// 0 turns it off.
  double connected_nodes_per_path = 32;
  /// Adaptive compensation (LocalEstimator::adapt): after two pilots, a probe whose relative error
  /// is e times the median gets min(e^a, this) times the gathers (a = gather_boost_exponent), and
  /// from kForwardBoost on it is estimated by its gathers alone. 1 turns it off. On by default
  /// (kAdaptiveGatherBoost) since the Neyman rule a = 1 (local_estimator.cpp): on the built-in box
  /// it lowers the probes' relative MSE 1.85x in a bake of vertices and probes (voxel 50, 30 s;
  /// the vertices' 4% higher) and 1.13x in a bake of the 194 probes at voxel 100 alone (20 s),
  /// where a = 2 was 1.3x worse than no boost (docs/PERFORMANCE.md).
  double max_gather_boost = kAdaptiveGatherBoost;
  /// The exponent a of the boost rule (e / e_median)^a: 1 is Neyman's allocation (least mean
  /// relative MSE), 2 equalises the points' relative errors (local_estimator.cpp).
  double gather_boost_exponent = 1;
  /// The same adaptive allocation for the vertices (against their own median error), not only
  /// the probes.
  bool boost_vertices = false;
  /// Vertices are boosted against this multiple of their median error (the tail only).
  double vertex_boost_tail = 4;
  /// Enclosed sides (LocalEstimator::set_near_boosts, --near-gathers M): a vertex side whose
  /// hemisphere is closed within a hundredth of the scene's diagonal (a thin gap, a deep crease) is
  /// estimated by its gathers alone, at this many times the rate. 1 (the default) turns it off.
  double near_gathers = 1;
  /// Light paths take their emission and first bounces (sobol_bounces) from an Owen-scrambled Sobol' set, one
  /// scramble per batch (randomized quasi-Monte Carlo, sobol.h): every batch stays an independent,
  /// unbiased estimate, and its emitter points are stratified for every sample point at once.
  /// false: every number from the batch's PCG32 stream (the plain Monte Carlo estimator).
  bool sobol_light_paths = true;
  /// Of a light path's bounces, the first this many take their BSDF numbers from the same Sobol'
  /// point as its emission (0 to LightPathDims::kMaxBounces, Sobol' dimensions 5 to 13), the rest
  /// from the batch's stream. Measured on the built-in box (--max-edge 20 --voxel 50, 1,500 paths,
  /// 20 seeds each): the vertices' estimated relative MSE 3.67e-3 +- 0.07e-3 at 1, 3.42e-3 +-
  /// 0.06e-3 at 3 (7% lower), the probes' the same (1.88e-3), the time within 2%.
  int sobol_bounces = 3;
  /// The direction strategy of each point side's gathers in a batch takes the first points of a
  /// digitally shifted 2D Sobol' sequence (one shift per batch and side: unbiased, stratified;
  /// local_estimator.cpp) instead of independent numbers.
  bool stratified_gathers = true;
  /// Every point side's g-th gather in a batch takes the same numbers (the same digital shift of
  /// the Sobol' directions, the same rounding of the count, and one stream per g and side for the
  /// light sample and the path traced on): neighbouring points with the same normal then trace
  /// nearly the same gathers, so their errors are alike and the viewer's interpolation between them
  /// shows a smooth error rather than streaks along long triangles. Each point's gathers are
  /// distributed exactly as with numbers of its own, so every mean, variance and error estimate of a
  /// point is unchanged (local_estimator.cpp). false: each point side draws its own.
  bool shared_gather_numbers = true;
  /// Connection roulette (kappa): after a pilot, a connection whose unoccluded band-0 value c
  /// (what it would add to the point's C_0, channels summed) is below t = kappa times the mean C_0
  /// that point side received per path is traced with probability c / t and weighted t / c
  /// (unbiased; local_estimator.cpp). The shadow rays go where the light is. 0 turns it off.
  double connection_roulette = 0;
  /// Unlit sides: after a pilot, a surface point side that received no light while its other side
  /// did, and that sees no surface's front (a face's side inside a closed solid, the back of a wall
  /// that faces the void), takes each connection and each gather with this probability, weighted
  /// by its inverse (unbiased; local_estimator.cpp). 1 (the default) turns it off: at 1/16 the
  /// sides it takes for unlit on Sponza do receive light, rarely, and their 16-fold hits raised
  /// the vertices' true relative MSE over all lit sides 5.8x at 60 s (local_estimator.cpp).
  double unlit_side_share = 1;
  /// Balance weights (local_estimator.cpp, --weights balance): a vertex's clamp bound at a
  /// reflected node's place y is min(b, b_y), b_y from the balance heuristic between the light
  /// paths' node density at y (NodeDensity, from a pilot) and the gathers' density of hitting y, so
  /// that where few nodes land (a crevice, a slit, the deep bounces behind a block) the gathers carry
  /// more of the near field. Unbiased for any density; off by default: on the built-in box it
  /// halved the vertices' relative MSE at equal paths but cost 26% more time per path, so that at
  /// equal time the vertices were within the seeds' spread (1.23x better and 1.03x worse in two
  /// sets of eight pairs) and the probes 1.3x worse (docs/PERFORMANCE.md). Probes, mirror vertices and the emitters' own points keep the hard clamp.
  bool balance_weights = false;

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
  GatherRate choose_gather_rate(std::vector<double>& scratch) override;
  /// Two rounds for the adaptive probes (the second corrects the first's noise), one for the
  /// connection roulette alone.
  int pilot_rounds() const override {
    return boosts_gathers() ? 2 : kernel_.connection_roulette > 0 || (kernel_.unlit_side_share < 1 && pts_.surface_count > 0) ? 1 : 0;
  }
  /// Whether adapt() spends gathers unevenly: on the probes, and on the vertices too with
  /// KernelParams::boost_vertices.
  bool boosts_gathers() const {
    return kernel_.max_gather_boost > 1 && kernel_.gathers_per_path > 0 &&
           (pts_.size() > pts_.surface_count || (kernel_.boost_vertices && pts_.surface_count > 0));
  }
  /// The boost of a point's gathers (1 before adapt), and whether it is estimated by gathers alone.
  double gather_boost(uint32_t i) const { return boost_.empty() ? 1.0 : boost_[i]; }
  /// Point i's gathers per side and light path before its boost: its kind's (choose_gather_rate;
  /// a mirror vertex's is the probes').
  double gather_rate(uint32_t i) const { return rate_[pts_.kind[i] == SampleKind::Outgoing ? 0 : 1]; }
  bool gathers_only(uint32_t i) const { return !boost_.empty() && boost_[i] >= kForwardBoost; }
  /// From this boost on a point's connections are dropped (its clamp radius becomes infinite).
  static constexpr double kForwardBoost = 4.0;

  /// The share of point i's side's connections and gathers that are traced (1 but for unlit sides,
  /// KernelParams::unlit_side_share), and how many sides have a share below 1.
  double side_share(uint32_t i, int side) const { return side_share_.empty() ? 1.0 : side_share_[2 * size_t(i) + side]; }
  size_t unlit_sides() const { return unlit_sides_; }
  /// Vertex sides estimated by their gathers alone, at KernelParams::near_gathers times the rate.
  size_t enclosed_sides() const { return enclosed_sides_; }
  /// A side is enclosed when the RMS over its hemisphere of (1 - b_e / G)^+, b_e = 1 / (this
  /// fraction of the diagonal)^2, is at least kEnclosedShare (local_estimator.cpp).
  static constexpr double kEnclosureFraction = 0.01;
  static constexpr double kEnclosedShare = 0.9;
  /// Fixes every point side's share (index 2 i + side, each in (0, 1]) in place of adapt()'s
  /// choice of unlit sides: for tests of the weights on sides that are lit.
  void set_side_shares(std::vector<float> shares);

  /// A pilot of the default settings measures the probes alone: adapt() boosts only their gathers,
  /// so the vertices' connections and gathers in it could change nothing (on Dabrovic Sponza under
  /// sun and sky, 600 paths, they were 12% of the bake's rays). The vertices take part where
  /// adapt() reads them: boost_vertices, connection_roulette, unlit_side_share.
  void set_pilot_mode(bool on, bool every_point) override {
    const bool vertices_read = kernel_.boost_vertices || kernel_.connection_roulette > 0 || kernel_.unlit_side_share < 1;
    first_point_ = on && !every_point && !vertices_read ? pts_.surface_count : 0;
  }

  bool stops_points() const override { return true; }
  void set_point_stops(std::vector<uint64_t> stop) override { stop_ = std::move(stop); }

  /// m of KernelParams::connected_nodes_per_path, from a pilot of light paths.
  uint32_t connection_stride() const { return stride_; }
  /// The node density of the balance weights; invalid (and the hard clamp used) when they are off.
  const NodeDensity& node_density() const { return density_; }
  bool balanced() const { return balanced_; }
  /// Replaces the pilot's node density (any valid one keeps the weights unbiased): for tests.
  void set_node_density(NodeDensity density);
  double mean_nodes_per_path() const { return mean_nodes_; }

 private:
  struct Pending {
    uint32_t point;
    uint8_t side;
    Vec3 value;  // beta f G (clamped), RGB
    Vec3 w;      // unit, from the point toward the node
  };
  /// Whether node `toward` (at `node`) connects to point i: what connect() tests before it spends
  /// a shadow ray. On true: the unit direction w from the point to the node, d^2, the node's cos_x
  /// and f toward the point, and n_p . w (its sign is the side a probe's or a mirror vertex's shadow
  /// ray leaves from; such a point takes no cosine).
  bool connects(const NodeConnector& toward, const PathNode& node, uint32_t i, Vec3& w, double& d2, double& cos_x, Vec3& f,
                double& cos_p) const;
  bool gathers_at(uint32_t i) const;  // whether point i's sides take compensation gathers in a batch
  bool sees_no_front(uint32_t point, int side) const;  // only the backs of surfaces, or nothing, in 16 directions
  static constexpr int kHemisphereRays = 16;  // directions per side of sees_no_front and set_near_boosts
  template <class Visit>
  void for_each_hemisphere_ray(uint32_t point, int side, const uint32_t shift[2], double reach, Visit&& visit) const;
  /// `active`: the points this batch connects to, in order (null: every point).
  void connect(const PathNode& node, const std::vector<uint32_t>* active, Pcg32& rng, std::vector<ShadowRay>& rays,
               std::vector<Pending>& pending, std::vector<double>& accum, std::vector<double>& sh_scratch, BatchCounts& counts) const;
  void flush(std::vector<ShadowRay>& rays, std::vector<Pending>& pending, std::vector<double>& accum,
             std::vector<double>& sh_scratch, BatchCounts& counts) const;
  void gather(uint32_t point, int side, Pcg32& rng, double scale, std::vector<double>& accum, std::vector<double>& sh_scratch,
              BatchCounts& counts, const double* ud = nullptr) const;  // ud: the direction's two numbers (else from rng)

  const TraceContext& ctx_;
  const SamplePoints& pts_;
  KernelParams kernel_;
  double clamp_b_, probe_clamp_b_;  // b = 1 / radius^2, or +inf
  bool has_mirrors_ = false;        // some material is a reflecting mirror: gathers also carry what reaches a point off one
  uint32_t stride_ = 1;
  double rate_[2];                  // gathers per side and path: outgoing surface points, probes and mirror vertices (choose_gather_rate)
  double mean_nodes_ = 0;
  std::vector<float> boost_;        // per point; empty: 1 everywhere
  std::vector<float> near_boost_;   // per point side (2 i + side): an enclosed side's gather multiplier, else 1; empty: none
  size_t enclosed_sides_ = 0;
  void set_near_boosts();           // near_boost_ and enclosed_sides_ from the geometry (KernelParams::near_gathers)
  double near_boost(uint32_t i, int side) const { return near_boost_.empty() ? 1.0 : near_boost_[2 * size_t(i) + side]; }
  /// Whether side `side` of point i is enclosed: estimated by its gathers alone (set_near_boosts).
  bool enclosed(uint32_t i, int side) const { return near_boost(i, side) > 1; }
  bool unlit_decided_ = false;
  size_t unlit_sides_ = 0;
  uint32_t first_point_ = 0;        // points below it take no part in a batch (set_pilot_mode)
  std::vector<uint64_t> stop_;      // per point: the first batch id it takes no part in; empty: none stop
  std::vector<float> side_share_;   // per point side (2 i + side): the share of its connections and gathers traced; empty: 1
  std::vector<float> roulette_;     // connection roulette threshold t per point side (2 i + side); empty or 0: off
  std::vector<Vec3> band0_weight_;  // per point: C_0 added per unit of a connection's value, per channel (with the roulette only)
  void set_roulette_thresholds(const std::vector<double>& received_c0);
  /// The gather boosts of points [begin, end) from their pilot errors, against their median; adds
  /// the boosts to sum and returns the number of points the range holds (0 when it has no median).
  size_t boost_range(const std::vector<double>& point_side_error, size_t begin, size_t end, double tail, std::vector<float>& boost,
                     double& sum) const;
  double clamp_b(uint32_t i) const { return gathers_only(i) ? 0.0 : pts_.is_probe(i) ? probe_clamp_b_ : clamp_b_; }
  /// The balance weights' bound b_y at point i for a node density rho at y (local_estimator.cpp).
  double balance_b(uint32_t i, double rho) const { return balance_k_[i] * rho; }
  void update_balance();  // balance_k_ from the rates and boosts of now
  std::vector<double> balance_k_;  // per point: b_y / rho(y), +inf where the hard clamp alone applies
  /// The node density of triangle t's side that `facing` (a unit normal, either way) points out of,
  /// read at its centroid (tri_rho_): a node and a gather's hit on the same triangle read the same.
  double rho_at(uint32_t t, const Vec3& facing) const {
    return tri_rho_[2 * size_t(t) + (glm::dot(facing, ctx_.scene.triangle_cross(t)) < 0 ? 1 : 0)];
  }
  std::vector<float> tri_rho_;  // per triangle: its front side's density, its back side's
  NodeDensity density_;
  bool balanced_ = false;
  LobeProjector lobes_;
};

}  // namespace shbake
