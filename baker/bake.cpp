// Batches, threads and statistics of a bake. See bake.h.
#include "bake.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

#include <tbb/task_arena.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>

#include "batch_statistics.h"
#include "forward_estimator.h"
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
std::vector<double> point_side_errors(const BatchStatistics& s, const std::vector<double>& emission, const SamplePoints& points) {
  std::vector<double> out(points.size() * 2, -1.0), val2(points.size() * 2, 0.0), err2(points.size() * 2, 0.0),
      recv2(points.size() * 2, 0.0);
  for (size_t i = 0; i < points.size(); ++i)
    for (int side = 0; side < points.sides[i]; ++side) {
      double e2 = 0, v2 = 0, r2 = 0;
      for (uint32_t k = 0; k < points.coeff_count[i]; ++k)
        for (int c = 0; c < 3; ++c) {
          const size_t j = points.slot(i, side, k, c);
          const double e = s.std_error(j), m = s.mean(j) + emission[j];
          e2 += e * e;
          v2 += m * m;
          r2 += s.mean(j) * s.mean(j);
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

namespace {

/// One bake, in named stages: choose the batch size, run an adaptive estimator's pilots, run the
/// batches until the stop rule holds, and summarise. Batches run `window` at a time in parallel
/// and are added in batch order, so the result does not depend on which thread ran which.
class BakeRun {
 public:
  BakeRun(const TraceContext& ctx, const SamplePoints& points, const BakeParams& params, const ProgressCallback& progress, int threads)
      : ctx_(ctx), points_(points), params_(params), progress_(progress), threads_(threads), slots_(points.slot_count),
        emission_(slots_, 0.0), current_(slots_), stats_(slots_), window_(static_cast<size_t>(threads) * 2),
        buffers_(window_, std::vector<double>(slots_)), counts_(window_) {
    if (params.estimator == EstimatorKind::Forward)
      estimator_ = std::make_unique<ForwardEstimator>(ctx, points);
    else
      estimator_ = std::make_unique<LocalEstimator>(ctx, points, params.kernel);
    add_point_emission(ctx.scene, points, emission_);
  }

  BakeResult run() {
    t0_ = Clock::now();
    const uint32_t batch_paths = choose_batch_paths();
    BakeStats& st = result_.stats;
    st.batch_paths = batch_paths;
    st.threads = threads_;
    st.max_depth = ctx_.max_depth;
    st.rr_threshold = ctx_.rr_threshold;
    if (params_.estimator == EstimatorKind::Local) {
      st.clamp_radius = params_.kernel.clamp_radius(ctx_.scene.bounds.diagonal());
      st.probe_clamp_radius = params_.kernel.probe_clamp_radius(ctx_.scene.bounds.diagonal());
    }
    if (estimator_->adapts() && !run_pilots(batch_paths)) return std::move(result_);
    run_batches(batch_paths);
    summarise();
    return std::move(result_);
  }

 private:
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
    const double target = std::min(0.5, budget * threads_ / 64.0);
    return static_cast<uint32_t>(std::clamp(target / per_path, 1.0, 65536.0));
  }

  /// w batches in parallel from `first` on, added to `st` and `total` in batch order.
  void run_window(uint64_t seed, uint64_t first, size_t w, uint32_t paths, BatchStatistics& st, BatchCounts& total) {
    tbb::parallel_for(size_t(0), w, [&](size_t j) {
      std::fill(buffers_[j].begin(), buffers_[j].end(), 0.0);
      counts_[j] = estimator_->run_batch(seed, first + j, paths, buffers_[j]);
    });
    for (size_t j = 0; j < w; ++j) {
      st.add(buffers_[j]);
      total += counts_[j];
    }
  }

  /// Tells the caller; false when it asks to stop (the result is then flagged as interrupted).
  bool report(const BakeProgress& p) {
    if (!progress_ || progress_(p)) return true;
    result_.stats.interrupted = true;
    result_.stats.stopped_by = "interrupted";
    return false;
  }

  /// What the estimator's adapt() is told of a pilot.
  PilotSummary pilot_summary(const BatchStatistics& pilot) const {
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
  /// pilot's weight depending on its own values would bias the mean). False when interrupted.
  bool run_pilots(uint32_t batch_paths) {
    constexpr uint64_t kPilotBatches = 8;
    const int rounds = estimator_->pilot_rounds();
    const uint32_t pilot_paths = std::max<uint32_t>(1, batch_paths / 2);
    const uint64_t pilot_seed = splitmix64(params_.seed ^ 0x0D1CE5EEDULL);
    for (int round = 0; round < rounds; ++round) {
      BatchStatistics pilot(slots_);
      for (uint64_t b = 0; b < kPilotBatches; b += window_) {
        const size_t w = static_cast<size_t>(std::min<uint64_t>(window_, kPilotBatches - b));
        run_window(pilot_seed, round * kPilotBatches + b, w, pilot_paths, pilot, result_.stats.pilot);
        BakeProgress p;
        p.paths = result_.stats.pilot.paths;
        p.target_paths = uint64_t(rounds) * kPilotBatches * pilot_paths;
        p.elapsed = seconds_since(t0_);
        p.pilot_round = round + 1;
        if (!report(p)) return false;
      }
      result_.stats.adaptation = estimator_->adapt(pilot_summary(pilot));
    }
    return true;
  }

  /// The state of the means now, against the reference if there is one.
  Checkpoint checkpoint(double now, const std::vector<double>& side_errors) {
    Checkpoint c;
    c.seconds = now;
    c.paths = result_.stats.counts.paths;
    c.rays = result_.stats.counts.rays();
    c.batches = stats_.count();
    c.relative_error = relative_error(side_errors);
    if (params_.reference) {
      for (size_t j = 0; j < slots_; ++j) current_[j] = stats_.mean(j) + emission_[j];
      c.truth = true_error(*params_.reference, points_, current_, side_errors);
      c.has_true_error = true;
    }
    return c;
  }

  /// The kept batches, until the path budget, the time or the target error ends them (or the
  /// caller does), with a checkpoint at times spaced by params.checkpoint_ratio.
  void run_batches(uint32_t batch_paths) {
    const uint64_t total_batches = params_.paths > 0 ? (params_.paths + batch_paths - 1) / batch_paths : ~0ULL;
    double next_checkpoint = 0;  // the first window gives the first checkpoint
    uint64_t batch = 0;
    BakeStats& st = result_.stats;
    st.stopped_by = "paths";
    while (batch < total_batches) {
      if (params_.seconds > 0 && seconds_since(t0_) >= params_.seconds && stats_.count() >= 2) {
        st.stopped_by = "time";
        break;
      }
      const size_t w = static_cast<size_t>(std::min<uint64_t>(window_, total_batches - batch));
      run_window(params_.seed, batch, w, batch_paths, stats_, st.counts);
      batch += w;
      const double now = seconds_since(t0_);
      const std::vector<double> side_errors = point_side_errors(stats_, emission_, points_);
      const double rel = relative_error(side_errors);
      // The estimate of the error is itself uncertain, by about 1 / sqrt(2 (n - 1)) of its value
      // from n batches: stop once the error is below the target by that margin, so that the true
      // error is (measured on the furnace: true / estimated within 0.88 to 1.09 over six seeds) too.
      const double margin = stats_.count() >= 2 ? 1.0 + 1.0 / std::sqrt(2.0 * double(stats_.count() - 1)) : 2.0;
      const bool reached =
          params_.target_error > 0 && stats_.count() >= kMinBatchesForTarget && rel > 0 && rel * margin <= params_.target_error;
      const bool last = batch >= total_batches || reached || (params_.seconds > 0 && now >= params_.seconds);
      const bool at_checkpoint = now >= next_checkpoint || last;
      double truth = -1;
      if (at_checkpoint || (params_.reference && progress_)) {
        const Checkpoint c = checkpoint(now, side_errors);
        if (c.has_true_error) truth = c.truth.relative_error;
        if (at_checkpoint) st.history.push_back(c);
      }
      if (at_checkpoint) {
        if (next_checkpoint == 0) next_checkpoint = now;
        while (next_checkpoint <= now) next_checkpoint *= params_.checkpoint_ratio;
      }
      BakeProgress p;
      p.paths = st.counts.paths;
      p.target_paths = params_.paths;
      p.elapsed = now;
      p.time_limit = params_.seconds;
      p.relative_error = rel;
      p.true_error = truth;
      p.target_error = params_.target_error;
      p.batches = stats_.count();
      if (!report(p)) break;
      if (reached) {
        st.stopped_by = "target error";
        break;
      }
    }
  }

  /// Means (emission added), standard errors, the error figures and the truth at the end.
  void summarise() {
    BakeStats& st = result_.stats;
    st.seconds = seconds_since(t0_);
    st.batches = stats_.count();
    result_.mean.resize(slots_);
    result_.std_error.resize(slots_);
    for (size_t j = 0; j < slots_; ++j) {
      result_.mean[j] = stats_.mean(j) + emission_[j];
      result_.std_error[j] = stats_.std_error(j);
    }
    result_.point_side_error = point_side_errors(stats_, emission_, points_);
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
  }

  const TraceContext& ctx_;
  const SamplePoints& points_;
  const BakeParams& params_;
  const ProgressCallback& progress_;
  const int threads_;
  const size_t slots_;
  std::unique_ptr<Estimator> estimator_;
  std::vector<double> emission_, current_;
  BatchStatistics stats_;
  const size_t window_;
  std::vector<std::vector<double>> buffers_;
  std::vector<BatchCounts> counts_;
  BakeResult result_;
  Clock::time_point t0_;
};

}  // namespace

BakeResult bake(const TraceContext& ctx, const SamplePoints& points, const BakeParams& params, const ProgressCallback& progress) {
  const int threads = params.threads > 0 ? params.threads : tbb::info::default_concurrency();
  // The bake's workers run in an arena of their own: a limit on them, not a process-wide setting
  // (the library leaves tbb::global_control to its caller).
  tbb::task_arena arena(threads);
  return arena.execute([&] { return BakeRun(ctx, points, params, progress, threads).run(); });
}

ShMesh make_sh_mesh(const SamplePoints& points, const BakeResult& result) {
  ShMesh mesh;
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
  };
  for (size_t i = 0; i < n; ++i) add_vertex(i, false);
  for (const auto& f : points.faces) mesh.faces.push_back({int32_t(f[0]), int32_t(f[1]), int32_t(f[2])});
  std::vector<int32_t> back_index(n, -1);
  for (const auto& f : points.faces) {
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
  }
  return mesh;
}

ShVolume make_sh_volume(const SamplePoints& points, const ProbeSet& probes, const BakeResult& result) {
  ShVolume v;
  v.order = points.order;
  v.voxel = probes.voxel;
  const int nk = sh_count(points.order);
  for (size_t p = 0; p < probes.position.size(); ++p) {
    const size_t i = points.surface_count + p;
    v.coords.push_back(probes.coord[p]);
    for (int k = 0; k < nk; ++k)
      for (int c = 0; c < 3; ++c) v.coeffs.push_back(static_cast<float>(result.mean[points.slot(i, 0, k, c)]));
    v.rel_errors.push_back(static_cast<float>(std::max(0.0, result.point_side_error[2 * i])));
    const Vec3 offset = probes.position[p] - probes.voxel * Vec3(probes.coord[p][0], probes.coord[p][1], probes.coord[p][2]);
    v.offsets.push_back({float(offset.x), float(offset.y), float(offset.z)});
    v.moved.push_back(probes.moved[p]);
  }
  return v;
}

}  // namespace shbake
