// The bake: independent batches of light paths run in parallel, reduced in order, with their statistics.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "bake_state.h"
#include "local_estimator.h"
#include "probe_grid.h"
#include "reference.h"
#include "sh_ply.h"
#include "sh_vdb.h"

namespace shbake {

enum class EstimatorKind { Local, Forward };

struct BakeParams {
  EstimatorKind estimator = EstimatorKind::Local;
  int order = 2;
  uint64_t paths = 0;     // stop after this many paths (0: no limit); forward: paths per point
  double seconds = 0;     // stop after this much time (0: no limit)
  /// Stop once the estimated relative error (docs/ERROR.md), raised by its own uncertainty
  /// 1 / sqrt(2 (batches - 1)), is at most this (0: off), judged only after kMinBatchesForTarget
  /// batches, so that the spread of batch means is itself trustworthy.
  double target_error = 0;
  /// Converged points stop (0: off): after a pilot (its paths not kept), each point is given the
  /// batches that its pilot error predicts it needs for every lit side to reach this relative
  /// error (times point_stop_safety, at least kMinPointBatches), and takes no part in the batches
  /// after those; the time goes to the points that still need it. A point's estimate is the mean
  /// of its own batches, unbiased since the pilot that fixed their number is not among them
  /// (bake.cpp, docs/LEAVE-OUT.md). Local estimator, one process, no partials or checkpoints.
  double point_target_error = 0;
  /// The factor on each point's predicted batches, against the pilot's noise.
  double point_stop_safety = 2;
  /// When set, the true error against it is measured at every checkpoint (not owned).
  const Reference* reference = nullptr;
  /// Checkpoints of the history are spaced by this factor in time, from the first window on.
  double checkpoint_ratio = 1.4142135623730951;
  uint64_t seed = 1;
  int threads = 0;        // 0: all cores
  uint32_t batch_paths = 0;  // 0: chosen from the budget (see bake.cpp)
  KernelParams kernel;
  /// The path limits a caller builds its TraceContext from (trace_context.h; the command line's
  /// --max-depth and --rr-threshold). bake() reads the TraceContext's, and BakeStats says what they were.
  int max_depth = 100000;   // safety net only
  double rr_threshold = 1.0;  // russian_roulette
  /// Only batch ids in [first_batch, last_batch] run (a farm partial's share); the plan, and so
  /// each batch's seed and size, are those of the whole bake.
  uint64_t first_batch = 0, last_batch = ~uint64_t(0);
  /// A checkpoint to continue from (not owned; null: start afresh): its batches are not run again,
  /// its batch size is kept, and its seconds count towards --time.
  const BakeState* resume = nullptr;
  /// Seconds between calls of the state callback (0: none but the one when interrupted).
  double checkpoint_every = 0;
  /// The ranks of a bake split over processes (collective.h; not owned); null: one process.
  const class Collective* collective = nullptr;
};

/// What the library tells its caller while it runs; the caller draws the progress bar.
struct BakeProgress {
  uint64_t paths = 0, target_paths = 0;
  double elapsed = 0, time_limit = 0;
  double relative_error = 0;
  double true_error = -1;  // against the reference, -1 without one
  double target_error = 0;
  uint64_t batches = 0;
  /// 1 or 2 while an adaptive estimator's pilots run (their paths are `paths`, not kept), else 0.
  int pilot_round = 0;
};
/// Return false to stop the bake early (the result is then flagged as interrupted).
using ProgressCallback = std::function<bool(const BakeProgress&)>;
/// Given the bake's state every BakeParams::checkpoint_every seconds and once more when it is
/// interrupted (between windows of batches, on the thread that called bake()).
using StateCallback = std::function<void(const BakeState&)>;

/// Batches whose spread the --target-error stop needs before it trusts the estimated error: the
/// relative standard error of a standard deviation from n samples is about 1 / sqrt(2 (n - 1)),
/// 18% at 16.
inline constexpr uint64_t kMinBatchesForTarget = 16;

/// The fewest batches a stopping point is given (BakeParams::point_target_error), so that its own
/// error estimate rests on as many batch means as the --target-error stop asks for.
inline constexpr uint64_t kMinPointBatches = kMinBatchesForTarget;

/// What the stop of converged points decided (BakeParams::point_target_error).
struct PointStops {
  double target = 0, safety = 0;  // 0: off
  /// Points given a last batch before the end (the others take part in every batch), and the
  /// median and the largest of those last batches.
  size_t points = 0;
  uint64_t median_batches = 0, max_batches = 0;
  /// Of the point-batches a bake without stops would have run (points x batches), the share run.
  double share = 1;
};

/// The state of the bake at one moment: what a bake with that time budget would have given.
struct Checkpoint {
  double seconds = 0;
  uint64_t paths = 0, rays = 0, batches = 0;
  double relative_error = 0;  // estimated
  bool has_true_error = false;
  TrueError truth;            // against the reference, when there is one
};

struct BakeStats {
  uint64_t batches = 0;
  uint32_t batch_paths = 0;
  BatchCounts counts;
  double seconds = 0;
  int threads = 1;
  /// Processes the bake ran as (MPI ranks; 1 for one process), and the time and number of the
  /// collectives this rank called (waiting for the other ranks included; 0 for one process).
  int ranks = 1;
  double collective_seconds = 0;
  uint64_t collectives = 0;
  /// The part of those that summed the full statistics (pilots, checkpoints of the error, state
  /// saves, the end): its seconds, calls, and bytes this rank sent in each (48 per slot).
  double reduction_seconds = 0;
  uint64_t reductions = 0, reduction_bytes = 0;
  bool interrupted = false;
  /// What ended the bake: "paths", "time", "target error" or "interrupted".
  std::string stopped_by;
  /// Estimated relative error: the RMS over lit sample points (and sides) of each point's relative
  /// standard error sqrt(sum_k,c se_kc^2 / (sum_k,c C_kc^2 - sum_k,c se_kc^2)) (floored: bake.cpp,
  /// docs/ERROR.md), which by Parseval is the relative RMS standard error of its radiance over
  /// directions. se comes from the spread of batch means.
  double relative_error = 0;
  /// The same over the vertices alone and over the probes alone (0 where there are none).
  double vertex_error = 0, probe_error = 0;
  /// Median and 95th percentile over lit point sides of their relative standard errors.
  double point_error_median = 0, point_error_p95 = 0;
  std::vector<Checkpoint> history;
  bool has_true_error = false;
  TrueError truth;  // at the end, against the reference
  /// The pilot that decides an adaptive estimator's allocation (bake.cpp): its paths and rays,
  /// counted apart from `counts` (its estimates are thrown away), and what it changed.
  BatchCounts pilot;
  Adaptation adaptation;
  GatherRate gather_rate;  // the gathers' rate, when the estimator chose it (KernelParams::auto_gathers)
  PointStops point_stops;
  /// What the bake used: its TraceContext's path limits, and the clamp radii in scene units
  /// (KernelParams resolved against the scene; 0 for the forward estimator, which has no clamp).
  int max_depth = 0;
  double rr_threshold = 0;
  double clamp_radius = 0, probe_clamp_radius = 0;
};

struct BakeResult {
  std::vector<double> mean;     // per slot of SamplePoints, emission included
  std::vector<double> emission;  // the points' own emission in `mean` (exact, add_point_emission)
  std::vector<double> std_error;  // standard error of each mean (0 when fewer than 2 batches)
  std::vector<double> point_side_error;  // relative standard error of point i's side s at 2 i + s; -1 if unlit
  /// The batches each point took part in (BakeParams::point_target_error; empty when no point stops).
  std::vector<uint64_t> point_batches;
  BakeStats stats;
  /// The sums the means come from, with the batches they hold: what a partial file stores.
  BakeState state;
};

/// Bakes every sample point (vertices and probes) from the same light paths.
BakeResult bake(const TraceContext& ctx, const SamplePoints& points, const BakeParams& params, const ProgressCallback& progress = {},
                const StateCallback& on_state = {});

/// The same machinery (batches, stop rules, statistics, checkpoints of the error) for an estimator
/// of the caller's over points of the caller's, e.g. the pixels of `shbake render`
/// (run_render.h): params.estimator and params.kernel are then the estimator's business.
BakeResult bake(const TraceContext& ctx, const SamplePoints& points, Estimator& estimator, const BakeParams& params,
                const ProgressCallback& progress = {});

/// The result of an accumulated state (merged partials), as bake() would have summarised it; no
/// batch is run. Throws std::invalid_argument when the state does not fit the points.
BakeResult summarise_state(const TraceContext& ctx, const SamplePoints& points, const BakeParams& params, BakeState state);

/// Batches in the plan of a bake of `paths` light paths (0: open-ended, a time or error budget)
/// in batches of `batch_paths`.
inline uint64_t plan_batches(uint64_t paths, uint32_t batch_paths) { return paths > 0 ? (paths + batch_paths - 1) / batch_paths : 0; }

/// The exponent e of the exact statistics' scale 2^e for a scene (bake.cpp).
int statistics_scale_exponent(const TraceContext& ctx);

/// Fills the file contract: vertices (with a flipped copy of every face whose back received
/// light, and of every lit mirror face: bake.cpp), coefficients up to the order with zeros past
/// what each material shows, and metadata. With a scene that has albedo textures, also the
/// texture layer of sh_ply.h: per vertex the texture-free diffuse radiance D, per face its corners'
/// texture coordinates and texture index (the scene's; the caller fills texture_files).
ShMesh make_sh_mesh(const SamplePoints& points, const BakeResult& result, const Scene* scene = nullptr);

/// The probe part of a bake as a volume: one active voxel per valid probe, moved ones flagged.
/// Under BandRule::Significant each probe's bands above probe_significant_order are zero.
ShVolume make_sh_volume(const SamplePoints& points, const ProbeSet& probes, const BakeResult& result,
                        BandRule rule = BandRule::All);

}  // namespace shbake
