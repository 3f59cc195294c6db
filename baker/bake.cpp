// Batches, threads and statistics of a bake. See bake.h.
#include "bake.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include <tbb/task_arena.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>

#include "collective.h"
#include "exact_statistics.h"
#include "forward_estimator.h"
#include "lobe_projector.h"
#include "rng.h"
#include "sh.h"

namespace shbake {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// A side's signal is taken as at least this share of its measured sum of squares (see
/// point_side_errors): where the means are no more than their own noise, the figure reads about
/// 1 / sqrt(kMinSignalShare) = 10 (1000%), "noise alone", instead of dividing by zero or less.
constexpr double kMinSignalShare = 1e-2;

/// Relative standard error of every point side, sqrt(sum_k,c se^2 / (S + eps)) (by Parseval, the
/// relative RMS standard error of its radiance over directions); index 2 i + side; -1 where the
/// side is dark. Emission is exact and counts in the means.
///
/// S estimates the side's true sum of squares sum_k,c C^2. The bake's mean m of a coefficient is
/// C + d, with d its error: E[d] = 0 and E[d^2] = sigma^2 / n, which se^2 = s^2 / n estimates
/// without bias (s^2 the sample variance of the n batch means). So E[m^2] = C^2 + sigma^2 / n, and
/// sum m^2 overstates sum C^2 by the side's own error: sqrt(sum se^2 / sum m^2) reads e / sqrt(1 + e^2)
/// for a true e (71% for 100%, never above 100%), worst at high orders, whose upper bands are
/// mostly noise. S = sum m^2 - sum se^2 is unbiased; it is floored at kMinSignalShare sum m^2, for
/// the sides where the difference is lost in its own noise (or negative).
///
/// eps (DESIGN.md's regulariser of the relative MSE) is kErrorFloor^2 times the median S over lit
/// sides: a side darker than 1% of the median is judged against that 1%, so a faint leak of light
/// into a closed solid does not read as a 100% error.
///
/// `counts`: the batches each point took part in (empty: all of them; BakeParams::point_target_error).
std::vector<double> point_side_errors(const ExactStatistics& s, const std::vector<double>& emission, const SamplePoints& points,
                                      const std::vector<uint64_t>& counts = {}) {
  std::vector<double> out(points.size() * 2, -1.0), val2(points.size() * 2, 0.0), err2(points.size() * 2, 0.0),
      recv2(points.size() * 2, 0.0);
  for (size_t i = 0; i < points.size(); ++i)
    for (int side = 0; side < points.sides[i]; ++side) {
      const uint64_t n = counts.empty() ? s.count() : counts[i];
      double e2 = 0, v2 = 0, r2 = 0;
      for (uint32_t k = 0; k < points.coeff_count[i]; ++k)
        for (int c = 0; c < 3; ++c) {
          const size_t j = points.slot(i, side, k, c);
          const double e = s.std_error(j, n), received = s.mean(j, n), m = received + emission[j];
          e2 += e * e;
          v2 += m * m;
          r2 += received * received;
        }
      val2[2 * i + side] = std::max(v2 - e2, kMinSignalShare * v2);
      err2[2 * i + side] = e2;
      recv2[2 * i + side] = r2;
    }
  // Vertices (outgoing radiance) and probes (incident radiance) are judged each on their own scale.
  for (const auto& [begin, end] : {std::pair<size_t, size_t>{0, points.surface_count}, {points.surface_count, points.size()}}) {
    // Lit means: received light (recv2 leaves a side's own emission out: a lamp's, a tiny one's
    // huge Ke, must not make every reflector look dark next to it; lit_sides, estimator.h).
    const LitSides sides = lit_sides(recv2, val2, begin, end);
    for (size_t j = 2 * begin; j < 2 * end; ++j)
      if (sides.lit[j]) out[j] = std::sqrt(err2[j] / (val2[j] + sides.eps));
  }
  return out;
}

/// The bake's error figure: the RMS over lit point sides of their relative standard errors.
double relative_error(const std::vector<double>& side_errors, size_t begin = 0, size_t end = ~size_t(0)) {
  double sum = 0;
  size_t count = 0;
  end = std::min(end, side_errors.size() / 2);
  for (size_t j = 2 * begin; j < 2 * end; ++j)
    if (const double e = side_errors[j]; e >= 0) {
      sum += e * e;
      ++count;
    }
  return count ? std::sqrt(sum / double(count)) : 0.0;
}

}  // namespace

/// The exponent e of the exact statistics' scale 2^e (exact_statistics.h): a power of two near the
/// scene's typical radiance, its emitted power spread over its whole area, Phi / (pi A) (the
/// brightest channel), so that the fixed point's resolution, 2^(e-64), and its range, 2^(e+40),
/// sit on the scene's own scale whatever its units: 1e-19 and 1e12 times that radiance. A tiny
/// lamp of huge Ke has the power of any other, so its Ke does not move the scale.
int statistics_scale_exponent(const TraceContext& ctx) {
  double area = 0;
  for (size_t t = 0; t < ctx.scene.triangles.size(); ++t) area += 0.5 * glm::length(ctx.scene.triangle_cross(t));
  const Vec3 phi = ctx.lights.total_power();
  const double typical = std::max({phi.x, phi.y, phi.z}) / (3.141592653589793 * area);
  return std::isfinite(typical) && typical > 0 ? std::ilogb(typical) : 0;
}

namespace {

/// The collectives of a bake that is one process.
const Collective kOneProcess;

/// Seconds between the ranks' meetings in a distributed bake (progress, the stop rule, Ctrl-C),
/// and the most windows between two (docs/DISTRIBUTED.md).
constexpr double kSyncSeconds = 1.0;
constexpr long long kMaxSyncWindows = 4096;

/// The most of a bake's time that measuring its estimated error between checkpoints may take.
/// Measured on the built-in Cornell box (`--max-edge 20 --voxel 50`, one thread, 250 paths in
/// batches of 12, callgrind): measuring after every window took about 5% of the bake's instructions.
constexpr double kMeasureShare = 0.02;

/// One bake, in named stages: choose the batch size, run an adaptive estimator's pilots, run the
/// batches until the stop rule holds, and summarise. Batches run `window` at a time in parallel;
/// their sums are exact (exact_statistics.h), so the result does not depend on which thread ran
/// which, nor on how the batches are split between partials, ranks or a resumed run.
class BakeRun {
 public:
  /// `estimator`: the caller's (not owned); null: the one params.estimator names, over the points.
  BakeRun(const TraceContext& ctx, const SamplePoints& points, const BakeParams& params, const ProgressCallback& progress,
          const StateCallback& on_state, int threads, Estimator* estimator = nullptr)
      : ctx_(ctx), points_(points), params_(params), progress_(progress), on_state_(on_state), threads_(threads),
        coll_(params.collective ? *params.collective : kOneProcess), distributed_(coll_.size() > 1),
        slots_(points.slot_count), emission_(slots_, 0.0), current_(slots_), scale_exponent_(statistics_scale_exponent(ctx)),
        window_(static_cast<size_t>(threads) * 2), buffers_(window_, std::vector<double>(slots_)), counts_(window_) {
    if (estimator)
      estimator_ = estimator;
    else if (params.estimator == EstimatorKind::Forward)
      estimator_ = (owned_ = std::make_unique<ForwardEstimator>(ctx, points)).get();
    else
      estimator_ = (owned_ = std::make_unique<LocalEstimator>(ctx, points, params.kernel)).get();
    add_point_emission(ctx.scene, points, emission_);
    state_.stats = ExactStatistics(slots_, scale_exponent_);
  }

  BakeResult run() {
    t0_ = Clock::now();
    if (params_.resume) start_from(*params_.resume);
    // The gathers' rate, from a cost pilot of the scene and the settings alone (alike on every
    // rank and in a resumed run), before the batch size is measured at that rate.
    const auto tr = Clock::now();
    result_.stats.gather_rate = estimator_->choose_gather_rate(buffers_[0]);
    result_.stats.gather_rate.seconds = seconds_since(tr);
    // A time budget's batch size is measured; rank 0's measure is every rank's.
    const uint32_t batch_paths =
        state_.batch_paths != 0 ? state_.batch_paths : static_cast<uint32_t>(from_rank0({choose_batch_paths()})[0]);
    state_.batch_paths = batch_paths;
    if (const uint64_t plan = plan_batches(params_.paths, batch_paths); plan > 0 && params_.first_batch > 0) {
      if (params_.first_batch >= plan)
        throw std::invalid_argument("--batches from " + std::to_string(params_.first_batch) + ": the plan has " + std::to_string(plan) +
                                    " (0-" + std::to_string(plan - 1) + ")");
    }
    BakeStats& st = result_.stats;
    st.batch_paths = batch_paths;
    st.threads = threads_;
    st.ranks = coll_.size();
    st.max_depth = ctx_.max_depth;
    st.rr_threshold = ctx_.rr_threshold;
    if (params_.estimator == EstimatorKind::Local) {
      st.clamp_radius = params_.kernel.clamp_radius(ctx_.scene.bounds.diagonal());
      st.probe_clamp_radius = params_.kernel.probe_clamp_radius(ctx_.scene.bounds.diagonal());
    }
    if (params_.point_target_error > 0) check_point_stops();
    if ((estimator_->adapts() || params_.point_target_error > 0) && !run_pilots(batch_paths)) return interrupted();
    if (params_.point_target_error > 0) decide_point_stops(batch_paths);
    run_batches(batch_paths);
    if (st.interrupted) return interrupted();
    summarise(seconds_since(t0_));
    return std::move(result_);
  }

  /// The result of a state accumulated elsewhere (merged partials): summarise() alone.
  BakeResult summarise_only(BakeState state) {
    check_fits(state, "the merged partials");
    state_ = std::move(state);
    result_.stats.batch_paths = state_.batch_paths;
    result_.stats.threads = threads_;
    result_.stats.stopped_by = "merge";
    summarise(state_.seconds);  // the partials' seconds, summed
    return std::move(result_);
  }

 private:
  void check_fits(const BakeState& s, const std::string& what) const {
    if (s.stats.slots() != slots_ || s.stats.scale_exponent() != scale_exponent_)
      throw std::invalid_argument(what + " hold " + std::to_string(s.stats.slots()) + " slots at scale 2^" +
                                  std::to_string(s.stats.scale_exponent()) + ", this bake " + std::to_string(slots_) + " at 2^" +
                                  std::to_string(scale_exponent_));
  }

  /// Continues from a checkpoint: its sums, counts and batches, and its clock.
  void start_from(const BakeState& s) {
    check_fits(s, "the checkpoint");
    state_ = s;
    if (coll_.rank() != 0) {  // rank 0 carries the checkpoint's sums; every rank skips its batches
      state_.stats = ExactStatistics(slots_, scale_exponent_);
      state_.counts = BatchCounts{};
    }
    t0_ -= std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s.seconds));
  }

  /// An interrupted bake: its state goes to the caller (a checkpoint to resume from), no summary.
  BakeResult interrupted() {
    if (on_state_) {
      state_.seconds = seconds_since(t0_);
      const BakeState& all = global_state();
      if (coll_.rank() == 0) on_state_(all);
    }
    return std::move(result_);
  }

  /// Every rank's statistics summed into global_.stats (the rank's own when it is the only one):
  /// collective.
  const ExactStatistics& global_stats() {
    if (!distributed_) return state_.stats;
    global_.stats = state_.stats;
    CollectiveTimer timer(*this, true);
    coll_.sum(global_.stats);
    return global_.stats;
  }

  /// Every rank's state summed (the rank's own when it is the only one): collective.
  const BakeState& global_state() {
    if (!distributed_) return state_;
    global_stats();
    global_.counts = summed(state_.counts);
    global_.batch_paths = state_.batch_paths;
    global_.seconds = state_.seconds;
    global_.done = state_.done;
    coll_.join(global_.done);
    return global_;
  }

  /// Times a collective call (distributed runs only) into the stats.
  class CollectiveTimer {
   public:
    /// `reduction`: a sum of the full statistics (counted apart: it scales with the slots).
    explicit CollectiveTimer(BakeRun& run, bool reduction = false) : run_(run), reduction_(reduction), t0_(Clock::now()) {}
    ~CollectiveTimer() {
      if (!run_.distributed_) return;
      BakeStats& st = run_.result_.stats;
      const double s = seconds_since(t0_);
      st.collective_seconds += s;
      ++st.collectives;
      if (reduction_) {
        st.reduction_seconds += s;
        ++st.reductions;
        st.reduction_bytes = run_.slots_ * ExactStatistics::kLimbs * sizeof(uint64_t);
      }
    }

   private:
    BakeRun& run_;
    const bool reduction_;
    Clock::time_point t0_;
  };

  /// Counts summed over the ranks: collective.
  BatchCounts summed(const BatchCounts& c) {
    std::vector<uint64_t> n{c.paths, c.nodes, c.path_rays, c.shadow_rays, c.gather_rays, c.roulette_skipped, c.unlit_skipped};
    std::vector<double> x{c.connected_c0, c.compensated_c0};
    CollectiveTimer timer(*this);
    coll_.sum(n);
    coll_.sum(x);
    BatchCounts out;
    out.paths = n[0], out.nodes = n[1], out.path_rays = n[2], out.shadow_rays = n[3], out.gather_rays = n[4];
    out.roulette_skipped = n[5];
    out.unlit_skipped = n[6];
    out.connected_c0 = x[0], out.compensated_c0 = x[1];
    return out;
  }

  /// Rank 0's flags, given to every rank: collective.
  std::vector<uint64_t> from_rank0(std::vector<uint64_t> flags) {
    CollectiveTimer timer(*this);
    coll_.broadcast(flags);
    return flags;
  }

  /// Batch size. With a path budget it depends on the budget alone (never on the thread count), so
  /// the result is reproducible: about 64 batches, at most 1024 paths each. With a time budget, a
  /// short pilot measures the cost of a path, and a batch is made to take about 1/64 of the run
  /// (at most half a second), so the spread of batch means is measured on enough batches.
  uint32_t choose_batch_paths() {
    if (params_.batch_paths != 0) return params_.batch_paths;
    if (params_.paths > 0) return static_cast<uint32_t>(std::clamp<uint64_t>((params_.paths + 63) / 64, 1, 1024));
    std::vector<double> pilot(slots_, 0.0);
    const auto tp = Clock::now();
    constexpr uint32_t kPilotPaths = 8;
    estimator_->run_batch(params_.seed ^ 0xA5A5A5A5ULL, ~0ULL, kPilotPaths, pilot);
    const double per_path = std::max(1e-7, seconds_since(tp) / kPilotPaths);
    const double budget = params_.seconds > 0 ? params_.seconds : 10.0;  // a target error alone: as for 10 s
    const double target = std::min(0.5, budget * threads_ * coll_.size() / 64.0);  // every rank's threads
    return static_cast<uint32_t>(std::clamp(target / per_path, 1.0, 65536.0));
  }

  /// The batches `ids` in parallel, added to `st` and `total` (and their ids to `done`).
  void run_window(uint64_t seed, const std::vector<uint64_t>& ids, uint32_t paths, ExactStatistics& st, BatchCounts& total,
                  BatchSet* done) {
    tbb::parallel_for(size_t(0), ids.size(), [&](size_t j) {
      std::fill(buffers_[j].begin(), buffers_[j].end(), 0.0);
      counts_[j] = estimator_->run_batch(seed, ids[j], paths, buffers_[j]);
    });
    for (size_t j = 0; j < ids.size(); ++j) {
      st.add(buffers_[j]);
      total += counts_[j];
      if (done) done->add(ids[j]);
    }
  }

  /// Tells the caller (rank 0's); false when it asks to stop (the result is then flagged as
  /// interrupted). Collective: every rank stops when rank 0's caller says so.
  bool report(const BakeProgress& p) {
    const bool go_on = coll_.rank() != 0 || !progress_ || progress_(p);
    if (from_rank0({go_on ? 1u : 0u})[0]) return true;
    result_.stats.interrupted = true;
    result_.stats.stopped_by = "interrupted";
    return false;
  }

  /// What the estimator's adapt() is told of a pilot.
  PilotSummary pilot_summary(const ExactStatistics& pilot) const {
    PilotSummary ps;
    ps.point_side_error = point_side_errors(pilot, emission_, points_);
    ps.received_c0.assign(2 * points_.size(), 0.0);
    for (uint32_t i = 0; i < points_.size(); ++i)
      for (int side = 0; side < points_.sides[i]; ++side)
        for (int c = 0; c < 3; ++c) ps.received_c0[2 * i + side] += pilot.mean(points_.slot(i, side, 0, c));
    return ps;
  }

  /// Pilot of an adaptive estimator: pilot_rounds() rounds of kPilotBatches batches of half the size
  /// (each round 1/16 of a 64-batch bake), from their own random streams. Only the per-point
  /// errors they measure are used: the first round's under the plain allocation, the second's
  /// under the first's (which corrects the first's noise and its model of what more effort buys).
  /// Their estimates are thrown away, so that every kept batch has the same distribution (a
  /// pilot's weight depending on its own values would bias the mean). They depend only on the
  /// seed and the batch size, so every partial and every resumed run adapts alike. False when
  /// interrupted.
  bool run_pilots(uint32_t batch_paths) {
    constexpr uint64_t kPilotBatches = 8;
    const int rounds = std::max(estimator_->pilot_rounds(), params_.point_target_error > 0 ? 1 : 0);
    const uint32_t pilot_paths = std::max<uint32_t>(1, batch_paths / 2);
    const uint64_t pilot_seed = splitmix64(params_.seed ^ 0x0D1CE5EEDULL);
    std::vector<uint64_t> ids;
    // Only the points whose pilot figures are read take part (Estimator::set_pilot_mode): the
    // point stops read every point's.
    estimator_->set_pilot_mode(true, params_.point_target_error > 0);
    struct PilotModeOff {
      Estimator& e;
      ~PilotModeOff() { e.set_pilot_mode(false, false); }
    } off{*estimator_};
    for (int round = 0; round < rounds; ++round) {
      ExactStatistics pilot(slots_, scale_exponent_);
      for (uint64_t b = 0; b < kPilotBatches; b += window_ * coll_.size()) {
        ids.clear();
        for (uint64_t k = b; k < std::min<uint64_t>(b + window_ * coll_.size(), kPilotBatches); ++k)
          if (mine(k)) ids.push_back(round * kPilotBatches + k);
        run_window(pilot_seed, ids, pilot_paths, pilot, result_.stats.pilot, nullptr);
        BakeProgress p;
        p.paths = result_.stats.pilot.paths * coll_.size();
        p.target_paths = uint64_t(rounds) * kPilotBatches * pilot_paths;
        p.elapsed = seconds_since(t0_);
        p.pilot_round = round + 1;
        if (!report(p)) return false;
      }
      {
        CollectiveTimer timer(*this, true);
        coll_.sum(pilot);  // every rank adapts from all the pilot's batches, alike
      }
      PilotSummary summary = pilot_summary(pilot);
      result_.stats.adaptation = estimator_->adapt(summary);
      last_pilot_errors_ = std::move(summary.point_side_error);
      last_pilot_paths_ = kPilotBatches * uint64_t(pilot_paths);
    }
    return true;
  }

  /// BakeParams::point_target_error's conditions, or std::invalid_argument.
  void check_point_stops() {
    const char* what = distributed_                        ? "a bake over several processes"
                       : params_.first_batch > 0 || params_.last_batch != ~uint64_t(0) ? "a partial (--batches)"
                       : params_.resume                    ? "a resumed bake"
                       : params_.checkpoint_every > 0      ? "checkpoints (--checkpoint)"
                                                           : nullptr;
    if (what) throw std::invalid_argument(std::string("--point-target-error does not work with ") + what + " yet");
    if (!estimator_->stops_points()) throw std::invalid_argument("--point-target-error: only the local estimator stops points");
  }

  /// Converged points stop (BakeParams::point_target_error). From the last pilot round's relative
  /// error e_p of each lit side, over P pilot paths: a side's error after n batches of B paths is
  /// predicted as e_p sqrt(P / (n B)) (the error of a mean falls as 1 / sqrt(paths)), so it
  /// reaches the target E after n = P / B (e_p / E)^2 batches. A point takes part in
  /// max(kMinPointBatches, ceil(safety n)) batches for its worst lit side; a point with no lit side
  /// in the pilot (nothing to judge it by), or whose count reaches the path budget's plan, takes
  /// part in every batch. The counts depend on the pilot alone, which is not among the kept
  /// batches: each point's mean is over a number of independent batches fixed beforehand, so it
  /// stays unbiased; a side the pilot misjudges only ends with more or less error than E.
  void decide_point_stops(uint32_t batch_paths) {
    PointStops& ps = result_.stats.point_stops;
    ps.target = params_.point_target_error;
    ps.safety = params_.point_stop_safety;
    const uint64_t planned = plan_batches(params_.paths, batch_paths);
    stop_.assign(points_.size(), ~uint64_t(0));
    std::vector<uint64_t> finite;
    for (size_t i = 0; i < points_.size(); ++i) {
      double worst = -1;
      for (int side = 0; side < points_.sides[i]; ++side) worst = std::max(worst, last_pilot_errors_[2 * i + side]);
      if (!(worst > 0)) continue;  // no lit side in the pilot: every batch
      const double ratio = worst / ps.target;
      const double n = ps.safety * double(last_pilot_paths_) / double(batch_paths) * ratio * ratio;
      if (n >= 1e15) continue;  // beyond any plan: every batch
      const uint64_t batches = std::max<uint64_t>(kMinPointBatches, static_cast<uint64_t>(std::ceil(n)));
      if (planned > 0 && batches >= planned) continue;  // the whole plan: every batch
      stop_[i] = batches;
      finite.push_back(batches);
    }
    ps.points = finite.size();
    if (!finite.empty()) {
      std::nth_element(finite.begin(), finite.begin() + finite.size() / 2, finite.end());
      ps.median_batches = finite[finite.size() / 2];
      ps.max_batches = *std::max_element(finite.begin(), finite.end());
    }
    stop_end_ = !finite.empty() && finite.size() == points_.size() ? ps.max_batches : 0;  // 0: some never stop
    if (finite.empty()) stop_.clear();
    estimator_->set_point_stops(stop_);
  }

  /// The batches each point took part in so far (empty when no point stops).
  std::vector<uint64_t> point_counts(const BatchSet& done, uint64_t count) const {
    if (stop_.empty()) return {};
    std::vector<uint64_t> n(stop_.size(), count);
    for (size_t i = 0; i < stop_.size(); ++i)
      if (stop_[i] != ~uint64_t(0)) n[i] = done.count_below(stop_[i]);
    return n;
  }

  /// The state of the means now (of every rank's batches), against the reference if there is one.
  Checkpoint checkpoint(double now, const ExactStatistics& stats, uint64_t paths, uint64_t rays, const std::vector<double>& side_errors,
                        const std::vector<uint64_t>& counts) {
    Checkpoint c;
    c.seconds = now;
    c.paths = paths;
    c.rays = rays;
    c.batches = stats.count();
    c.relative_error = relative_error(side_errors);
    if (params_.reference) {
      means(stats, counts, current_);
      c.truth = true_error(*params_.reference, points_, current_, side_errors);
      c.has_true_error = true;
    }
    return c;
  }

  /// Every slot's mean over the batches its point took part in, its emission added.
  void means(const ExactStatistics& stats, const std::vector<uint64_t>& counts, std::vector<double>& out) const {
    out.resize(slots_);
    for (size_t j = 0; j < slots_; ++j) out[j] = stats.mean(j) + emission_[j];
    each_stopped_slot(counts, stats.count(), [&](size_t j, uint64_t n) { out[j] = stats.mean(j, n) + emission_[j]; });
  }

  /// Calls f(j, n) for every slot j of a point that took part in n batches of the `count` run (n < count).
  template <class F>
  void each_stopped_slot(const std::vector<uint64_t>& counts, uint64_t count, F&& f) const {
    for (size_t i = 0; i < counts.size(); ++i)
      if (counts[i] != count)
        for (size_t j = points_.offset[i], e = j + size_t(points_.sides[i]) * points_.coeff_count[i] * 3; j < e; ++j) f(j, counts[i]);
  }

  /// Whether batch `id` is this rank's: every size()-th of the plan (all of them for one process).
  bool mine(uint64_t id) const { return distributed_ ? int(id % uint64_t(coll_.size())) == coll_.rank() : true; }

  /// The next batch ids this rank runs, at most w: the plan's from `next` on, within the partial's
  /// range, its own share, skipping those a resumed state holds. Empty when none is left.
  std::vector<uint64_t> next_ids(size_t w, uint64_t& next, uint64_t end) const {
    std::vector<uint64_t> ids;
    for (; ids.size() < w && next < end; ++next)
      if (mine(next) && !state_.done.contains(next)) ids.push_back(next);
    return ids;
  }
  bool more_ids(uint64_t next, uint64_t end) const {
    for (; next < end; ++next)
      if (mine(next) && !state_.done.contains(next)) return true;
    return false;
  }

  /// What every rank has done after a window, and rank 0's decisions on it (one of each per window).
  struct WindowSums {
    bool more = false;        // some rank has batches left
    uint64_t batches = 0, paths = 0, rays = 0;
  };
  WindowSums window_sums(uint64_t next, uint64_t end) {
    std::vector<uint64_t> v{more_ids(next, end) ? 1u : 0u, state_.stats.count(), state_.counts.paths, state_.counts.rays()};
    CollectiveTimer timer(*this);
    coll_.sum(v);
    return {v[0] > 0, v[1], v[2], v[3]};
  }

  /// Where the batch loop stands between meetings (run_batches).
  struct Loop {
    double next_checkpoint = 0;  // 0: the first meeting gives the first checkpoint
    double next_state = 0;       // when the state callback is next due (0: never)
    double rel = 0, truth = -1;  // the last error figures measured
    // Ranks meet every `sync_windows` windows (one process: after every window), about
    // kSyncSeconds apart: rank 0 rescales the count from the wall time of the last interval, which
    // includes waiting for the slowest rank, so that waiting is paid once a second, not per window.
    uint64_t sync_windows = 1, until_sync = 1;
    double last_sync = 0;
    double measure_seconds = 0;  // spent in measure() so far
  };

  /// Rank 0's decisions at a meeting, the same on every rank.
  struct Decisions {
    bool time_up = false, checkpoint_due = false, state_due = false;
  };
  Decisions decide(double now, const WindowSums& sums) {
    const bool time_up = params_.seconds > 0 && now >= params_.seconds && sums.batches >= 2;
    const double scaled = double(loop_.sync_windows) * kSyncSeconds / std::max(1e-6, now - loop_.last_sync);
    const uint64_t next_sync = static_cast<uint64_t>(std::clamp(std::llround(scaled), 1LL, kMaxSyncWindows));
    const std::vector<uint64_t> d = from_rank0(
        {time_up, now >= loop_.next_checkpoint, loop_.next_state > 0 && now >= loop_.next_state, distributed_ ? next_sync : 1});
    loop_.until_sync = loop_.sync_windows = d[3];
    loop_.last_sync = now;
    return {d[0] != 0, d[1] != 0, d[2] != 0};
  }

  /// The error of every rank's batches (one process: its own), with a history checkpoint when
  /// one is due or the bake ends; true when the target error is reached.
  bool measure(double now, const WindowSums& sums, bool checkpoint_due, bool last) {
    const ExactStatistics* stats = &global_stats();
    const std::vector<uint64_t> counts = point_counts(state_.done, stats->count());
    const std::vector<double> side_errors = point_side_errors(*stats, emission_, points_, counts);
    loop_.rel = relative_error(side_errors);
    // The estimate of the error is itself uncertain, by about 1 / sqrt(2 (n - 1)) of its value
    // from n batches: stop once the error is below the target by that margin, so that the true
    // error is (measured on the furnace: true / estimated within 0.88 to 1.09 over six seeds) too.
    const double n = double(sums.batches);
    const double margin = sums.batches >= 2 ? 1.0 + 1.0 / std::sqrt(2.0 * (n - 1)) : 2.0;
    const bool reached = params_.target_error > 0 && sums.batches >= kMinBatchesForTarget && loop_.rel > 0 &&
                         loop_.rel * margin <= params_.target_error;
    const bool at_checkpoint = checkpoint_due || last || reached;
    if (at_checkpoint || (params_.reference && progress_)) {
      const Checkpoint c = checkpoint(now, *stats, sums.paths, sums.rays, side_errors, counts);
      if (c.has_true_error) loop_.truth = c.truth.relative_error;
      if (at_checkpoint) result_.stats.history.push_back(c);
    }
    if (at_checkpoint) {
      if (loop_.next_checkpoint == 0) loop_.next_checkpoint = now;
      while (loop_.next_checkpoint <= now) loop_.next_checkpoint *= params_.checkpoint_ratio;
    }
    return reached;
  }

  /// Hands every rank's state to the state callback (rank 0's), and sets when it is next due.
  void save_state(double now) {
    state_.seconds = now;
    const BakeState& all = global_state();
    if (on_state_ && coll_.rank() == 0) on_state_(all);
    loop_.next_state = seconds_since(t0_) + params_.checkpoint_every;
  }

  /// The kept batches, until the path budget, the time or the target error ends them (or the
  /// caller does), with a checkpoint at times spaced by params.checkpoint_ratio. With several
  /// ranks, they meet about once a second, rank 0's clock and caller decide for all, and the error
  /// (which needs every rank's sums) is measured at the checkpoints only (docs/DISTRIBUTED.md).
  void run_batches(uint32_t batch_paths) {
    const uint64_t planned = plan_batches(params_.paths, batch_paths);
    const uint64_t plan = planned > 0 ? planned : ~0ULL;
    uint64_t end = params_.last_batch < plan ? params_.last_batch + 1 : plan;
    const bool ends_at_stops = stop_end_ > 0 && stop_end_ < end;  // every point has stopped by then
    if (ends_at_stops) end = stop_end_;
    uint64_t next = params_.first_batch;
    loop_ = Loop{};
    loop_.next_state = params_.checkpoint_every > 0 ? seconds_since(t0_) + params_.checkpoint_every : 0;
    loop_.last_sync = seconds_since(t0_);
    BakeStats& st = result_.stats;
    st.stopped_by = ends_at_stops ? "point targets" : "paths";
    if (!more_ids(next, end) && !distributed_) return;
    while (true) {
      const std::vector<uint64_t> ids = next_ids(window_, next, end);
      run_window(params_.seed, ids, batch_paths, state_.stats, state_.counts, &state_.done);
      if (distributed_ && --loop_.until_sync > 0) continue;
      const WindowSums sums = window_sums(next, end);
      const double now = seconds_since(t0_);
      const Decisions d = decide(now, sums);
      bool last = !sums.more || d.time_up;
      // One process measures its error after a window while measuring has taken at most
      // kMeasureShare of the time so far (every window on a small scene; on a large one the
      // statistics of every slot cost as much as a window's paths); ranks, at the checkpoints.
      // Checkpoints and the end are always measured.
      const bool measure_now = distributed_ ? d.checkpoint_due || last
                                            : d.checkpoint_due || last || loop_.measure_seconds <= kMeasureShare * now;
      bool reached = false;
      if (measure_now) {
        reached = measure(now, sums, d.checkpoint_due, last);
        loop_.measure_seconds += seconds_since(t0_) - now;
      }
      last = last || reached;
      if (d.state_due && !last) save_state(now);
      BakeProgress p;
      p.paths = sums.paths;
      p.target_paths = params_.paths;
      p.elapsed = now;
      p.time_limit = params_.seconds;
      p.relative_error = loop_.rel;
      p.true_error = loop_.truth;
      p.target_error = params_.target_error;
      p.batches = sums.batches;
      if (!report(p)) break;
      if (d.time_up) st.stopped_by = "time";
      if (reached) st.stopped_by = "target error";
      if (last) break;
    }
  }

  /// Means (emission added), standard errors, the error figures and the truth at the end, for a
  /// bake that took `seconds`.
  void summarise(double seconds) {
    BakeStats& st = result_.stats;
    if (distributed_) {
      state_ = BakeState(global_state());
      st.pilot = summed(st.pilot);
    }
    const ExactStatistics& stats = state_.stats;
    st.seconds = seconds;
    state_.seconds = seconds;
    st.batches = stats.count();
    st.counts = state_.counts;
    const std::vector<uint64_t> counts = point_counts(state_.done, stats.count());
    means(stats, counts, result_.mean);
    result_.std_error.resize(slots_);
    for (size_t j = 0; j < slots_; ++j) result_.std_error[j] = stats.std_error(j);
    each_stopped_slot(counts, stats.count(), [&](size_t j, uint64_t n) { result_.std_error[j] = stats.std_error(j, n); });
    if (!counts.empty()) {
      double run = 0;
      for (uint64_t n : counts) run += double(n);
      st.point_stops.share = stats.count() ? run / (double(stats.count()) * double(counts.size())) : 1.0;
    }
    result_.point_side_error = point_side_errors(stats, emission_, points_, counts);
    result_.point_batches = counts;
    result_.emission = std::move(emission_);  // summarise is the last stage: the run needs it no more
    st.relative_error = relative_error(result_.point_side_error);
    st.vertex_error = relative_error(result_.point_side_error, 0, points_.surface_count);
    st.probe_error = relative_error(result_.point_side_error, points_.surface_count, points_.size());
    if (params_.reference) {
      st.truth = true_error(*params_.reference, points_, result_.mean, result_.point_side_error);
      st.has_true_error = true;
    }
    std::vector<double> lit;
    for (double e : result_.point_side_error)
      if (e >= 0) lit.push_back(e);
    if (!lit.empty()) {
      std::sort(lit.begin(), lit.end());
      st.point_error_median = lit[lit.size() / 2];
      st.point_error_p95 = lit[std::min(lit.size() - 1, lit.size() * 95 / 100)];
    }
    result_.state = std::move(state_);
  }

  const TraceContext& ctx_;
  const SamplePoints& points_;
  const BakeParams& params_;
  const ProgressCallback& progress_;
  const StateCallback& on_state_;
  const int threads_;
  const Collective& coll_;
  const bool distributed_;
  const size_t slots_;
  std::unique_ptr<Estimator> owned_;
  Estimator* estimator_ = nullptr;
  std::vector<double> emission_, current_;
  const int scale_exponent_;
  BakeState state_;
  BakeState global_;  // every rank's sums (distributed only): at checkpoints, for the state callback, at the end
  Loop loop_;
  const size_t window_;
  std::vector<std::vector<double>> buffers_;
  std::vector<BatchCounts> counts_;
  BakeResult result_;
  Clock::time_point t0_;
  // Converged points stop (BakeParams::point_target_error): the last pilot round's errors and its
  // paths, each point's first batch it takes no part in (~0: none; empty: no point stops), and
  // the batch by which every point has stopped (0: some never stop).
  std::vector<double> last_pilot_errors_;
  uint64_t last_pilot_paths_ = 0;
  std::vector<uint64_t> stop_;
  uint64_t stop_end_ = 0;
};

int bake_threads(const BakeParams& params) { return params.threads > 0 ? params.threads : tbb::info::default_concurrency(); }

}  // namespace

BakeResult bake(const TraceContext& ctx, const SamplePoints& points, const BakeParams& params, const ProgressCallback& progress,
                const StateCallback& on_state) {
  const int threads = bake_threads(params);
  // The bake's workers run in an arena of their own: a limit on them, not a process-wide setting
  // (the library leaves tbb::global_control to its caller).
  tbb::task_arena arena(threads);
  return arena.execute([&] { return BakeRun(ctx, points, params, progress, on_state, threads).run(); });
}

BakeResult bake(const TraceContext& ctx, const SamplePoints& points, Estimator& estimator, const BakeParams& params,
                const ProgressCallback& progress) {
  const int threads = bake_threads(params);
  tbb::task_arena arena(threads);
  return arena.execute([&] { return BakeRun(ctx, points, params, progress, {}, threads, &estimator).run(); });
}

BakeResult summarise_state(const TraceContext& ctx, const SamplePoints& points, const BakeParams& params, BakeState state) {
  const int threads = bake_threads(params);
  tbb::task_arena arena(threads);
  const ProgressCallback none;
  const StateCallback no_state;
  return arena.execute([&] { return BakeRun(ctx, points, params, none, no_state, threads).summarise_only(std::move(state)); });
}

ShMesh make_sh_mesh(const SamplePoints& points, const BakeResult& result, const Scene* scene) {
  ShMesh mesh;
  const bool textured = scene && scene->has_textures();
  // The texture-free diffuse radiance of a textured point's side. Its SH hold the outgoing
  // radiance with the texture white: the diffuse part deposits Kd (2 / sqrt(pi)) S on C_0 and the
  // Phong lobe Ks a_0 Y_00 S (lobe_projector.cpp), S the side's received flux per channel, and
  // nothing else reaches C_0 but the point's own Ke. So S = (C_0 - Ke part) / band0_weight, and the
  // diffuse radiance Kd S / pi; the file holds it as D.
  std::unique_ptr<LobeProjector> lobes;
  if (textured) lobes = std::make_unique<LobeProjector>(*scene, points);
  auto diffuse_of = [&](size_t i, int side) {
    Vec3 d(0.0);
    if (points.kind[i] != SampleKind::Outgoing || !scene->materials[points.material[i]].textured()) return d;
    const Material& m = scene->materials[points.material[i]];
    const Vec3 w = lobes->band0_weight(uint32_t(i));
    for (int c = 0; c < 3; ++c) {
      const size_t j = points.slot(i, side, 0, c);
      const double received = result.mean[j] - (result.emission.empty() ? 0.0 : result.emission[j]);
      if (w[c] > 0) d[c] = m.kd[c] * (received / w[c]) / std::numbers::pi;
    }
    return d;
  };
  mesh.order = points.order;
  const int nk = sh_count(points.order);
  const size_t n = points.surface_count;
  // A point's back side is kept when it is lit (see point_side_errors). A mirror point has one
  // side in the bake: its incident field over the whole sphere, which holds what reaches its back
  // as well as its front. Its back copy holds the same coefficients, since a mirror vertex is looked
  // up in the direction reflected about the face's normal (sh_mesh_query, the viewer), the same for
  // either sign of the normal; seen from behind, that direction lies in the back hemisphere. So a
  // lit mirror gets its back copy, as every reflector is two-sided (where nothing reaches its back,
  // the copy shows the field's band-limited dark there).
  std::vector<bool> back_lit(n, false);
  for (size_t i = 0; i < n; ++i)
    back_lit[i] = points.sides[i] == 2 ? result.point_side_error[2 * i + 1] >= 0
                                       : points.kind[i] == SampleKind::Mirror && result.point_side_error[2 * i] >= 0;
  auto add_vertex = [&](size_t i, bool back) {
    // A mirror point has one (incident) field for both sides; a reflector has one per side.
    const int side = (back && points.sides[i] == 2) ? 1 : 0;
    const Vec3 p = points.position[i], nn = back ? -points.normal[i] : points.normal[i];
    mesh.positions.push_back({float(p.x), float(p.y), float(p.z)});
    mesh.normals.push_back({float(nn.x), float(nn.y), float(nn.z)});
    mesh.kinds.push_back(static_cast<uint8_t>(points.kind[i]));
    mesh.rel_errors.push_back(static_cast<float>(std::max(0.0, result.point_side_error[2 * i + side])));
    const size_t base = mesh.coeffs.size();
    mesh.coeffs.resize(base + size_t(nk) * 3, 0.0f);
    // An emissive mirror emits on its front only: its back copy holds the field without its Ke.
    const bool drop_emission = back && points.sides[i] == 1 && !result.emission.empty();
    for (uint32_t k = 0; k < points.coeff_count[i]; ++k)
      for (int c = 0; c < 3; ++c) {
        const size_t j = points.slot(i, side, k, c);
        mesh.coeffs[base + 3 * k + c] = static_cast<float>(result.mean[j] - (drop_emission ? result.emission[j] : 0.0));
      }
    if (textured) {
      const Vec3 d = diffuse_of(i, side);
      for (int c = 0; c < 3; ++c) mesh.diffuse.push_back(static_cast<float>(d[c]));
    }
  };
  // A face's texture coordinates (corners in the order given) and its texture.
  auto add_face_texture = [&](size_t t, std::array<int, 3> order) {
    if (!textured) return;
    std::array<float, 6> uv{};
    for (int j = 0; j < 3; ++j) {
      const Vec2 c = scene->triangle_uv[t][size_t(order[size_t(j)])];
      uv[size_t(2 * j)] = float(c.x);
      uv[size_t(2 * j + 1)] = float(c.y);
    }
    mesh.face_uv.push_back(uv);
    mesh.face_texture.push_back(scene->material_of(t).kd_texture);
  };
  for (size_t i = 0; i < n; ++i) add_vertex(i, false);
  for (size_t t = 0; t < points.faces.size(); ++t) {
    const auto& f = points.faces[t];
    mesh.faces.push_back({int32_t(f[0]), int32_t(f[1]), int32_t(f[2])});
    add_face_texture(t, {0, 1, 2});
  }
  std::vector<int32_t> back_index(n, -1);
  for (size_t t = 0; t < points.faces.size(); ++t) {
    const auto& f = points.faces[t];
    if (!(back_lit[f[0]] || back_lit[f[1]] || back_lit[f[2]])) continue;
    std::array<int32_t, 3> g{};
    for (int j = 0; j < 3; ++j) {
      const uint32_t i = f[j];
      if (back_index[i] < 0) {
        back_index[i] = static_cast<int32_t>(mesh.positions.size());
        add_vertex(i, true);
      }
      g[j] = back_index[i];
    }
    mesh.faces.push_back({g[0], g[2], g[1]});  // reversed winding: the back copy faces the other way
    add_face_texture(t, {0, 2, 1});
  }
  return mesh;
}

ShVolume make_sh_volume(const SamplePoints& points, const ProbeSet& probes, const BakeResult& result, BandRule rule) {
  ShVolume v;
  v.order = points.order;
  v.voxel = probes.voxel;
  const int nk = sh_count(points.order);
  const bool significance = rule == BandRule::Significant && result.std_error.size() == result.mean.size();
  for (size_t p = 0; p < probes.position.size(); ++p) {
    const size_t i = points.surface_count + p;
    v.coords.push_back(probes.coord[p]);
    const size_t first = points.slot(i, 0, 0, 0);  // a probe's slots are contiguous, k * 3 + c
    const int kept = significance ? probe_significant_order(points.order, std::span(result.mean).subspan(first, size_t(nk) * 3),
                                                            std::span(result.std_error).subspan(first, size_t(nk) * 3), result.stats.batches)
                                  : points.order;
    for (int k = 0; k < nk; ++k)
      for (int c = 0; c < 3; ++c) v.coeffs.push_back(k < sh_count(kept) ? static_cast<float>(result.mean[points.slot(i, 0, k, c)]) : 0.0f);
    v.rel_errors.push_back(static_cast<float>(std::max(0.0, result.point_side_error[2 * i])));
    const Vec3 offset = probes.position[p] - probes.voxel * Vec3(probes.coord[p][0], probes.coord[p][1], probes.coord[p][2]);
    v.offsets.push_back({float(offset.x), float(offset.y), float(offset.z)});
    v.moved.push_back(probes.moved[p]);
  }
  return v;
}

}  // namespace shbake
