// Error against run time: the estimated error against the true one, the --target-error stop, and
// the forward estimator against the local one.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "test_util.h"

namespace shbake {

namespace {

// The furnace at albedo 0.9 has radiance Le / (1 - rho) = 10 everywhere (DESIGN.md).
const std::string kFurnace090 = "/scenes/furnace/furnace-090.obj";
constexpr const char* kFurnace090Radiance = "uniform:10";
// Max edge 0.25: 246 vertices, corners and creases included; voxel 0.2: 64 probes in the box.
constexpr double kErrorMaxEdge = 0.25, kErrorVoxel = 0.2;

// The estimated error is the RMS over point sides of each side's standard error over its norm; the
// true error the RMS of the actual deviation over the same norm. Over ~550 sides the two agree to a
// few percent (measured on this furnace, seeds 1 to 6 per estimator: true / estimated within 0.88
// to 1.09 (local) and 0.97 to 1.08 (forward) at every checkpoint); the issue allows a factor 1.5.
constexpr double kTrueOverEstimatedBound = 1.5;

void check_estimated_against_true(EstimatorKind kind, uint64_t paths, double max_gather_boost = 1.0) {
  BakeParams params;
  params.estimator = kind;
  params.order = 2;
  params.paths = paths;
  params.seed = 11;
  test::BakeSpec spec;
  spec.max_edge = kErrorMaxEdge;
  spec.voxel = kErrorVoxel;
  spec.references = {kFurnace090Radiance};
  spec.max_gather_boost = max_gather_boost;
  const test::BakedScene b = test::bake_file(test::source_dir() + kFurnace090, spec, params);
  if (max_gather_boost > 1) {
    const Adaptation& a = b.result.stats.adaptation;
    EXPECT_GT(a.boosted, 0u) << "the pilot changed nothing: the test would not test the adaptive allocation";
    std::printf("  adaptive: %zu of %zu probes boosted, %zu by gathers alone, mean boost %.2f\n", a.boosted,
                b.probes.position.size(), a.gathers_only, a.mean_boost);
  }
  const auto& history = b.result.stats.history;
  ASSERT_GE(history.size(), 3u) << "too few checkpoints to say anything";
  double lo = 1e300, hi = 0;
  for (const Checkpoint& c : history) {
    ASSERT_TRUE(c.has_true_error);
    ASSERT_GT(c.relative_error, 0.0);
    const double ratio = c.truth.relative_error / c.relative_error;
    lo = std::min(lo, ratio);
    hi = std::max(hi, ratio);
    EXPECT_LT(ratio, kTrueOverEstimatedBound) << "at " << c.seconds << " s, " << c.batches << " batches: true "
                                              << c.truth.relative_error << ", estimated " << c.relative_error;
    EXPECT_GT(ratio, 1.0 / kTrueOverEstimatedBound) << "at " << c.seconds << " s, " << c.batches << " batches: true "
                                                    << c.truth.relative_error << ", estimated " << c.relative_error;
  }
  // Every vertex and every probe was compared (the uniform reference takes the lit sides: the
  // inner side of every wall, and every probe).
  EXPECT_EQ(history.back().truth.sides, b.probes.position.size() + b.points->surface_count);
  std::printf("  %s: %zu checkpoints, %.1f s, final estimated %.3f%%, true %.3f%%, true/estimated in [%.3f, %.3f]\n",
              kind == EstimatorKind::Local ? (max_gather_boost > 1 ? "local, adaptive" : "local") : "forward", history.size(), b.result.stats.seconds,
              100 * b.result.stats.relative_error, 100 * b.result.stats.truth.relative_error, lo, hi);
}

}  // namespace

TEST(ErrorReport, LocalEstimateMatchesTrueErrorOnFurnace) { check_estimated_against_true(EstimatorKind::Local, 30000); }
TEST(ErrorReport, ForwardEstimateMatchesTrueErrorOnFurnace) { check_estimated_against_true(EstimatorKind::Forward, 4000); }
// The adaptive allocation of probes' gathers (LocalEstimator::adapt) keeps the estimate unbiased and
// its error figure honest: the batches after the pilot are identically distributed, so the same
// bound holds. A bias would show as a true error above the estimated one.
TEST(ErrorReport, AdaptiveLocalEstimateMatchesTrueErrorOnFurnace) {
  check_estimated_against_true(EstimatorKind::Local, 30000, kAdaptiveGatherBoost);
}

// The pilot of the adaptive probes measures the probes alone (LocalEstimator::set_pilot_mode): the
// vertices' figures from it are never read, so their connections and gathers in it could change
// nothing. A bake of vertices and probes then runs the very pilot a bake of its probes alone runs,
// ray for ray, with the same allocation (the points are independent, and the vertices draw no
// random number in it). Where the pilot is read at every point (--point-target-error), the
// vertices do take part: 1.9x the rays here.
TEST(ErrorReport, ThePilotMeasuresOnlyThePointsItAdapts) {
  BakeParams params;
  params.order = 2;
  params.paths = 2000;
  params.seed = 5;
  test::BakeSpec spec;
  spec.max_edge = kErrorMaxEdge;
  spec.voxel = kErrorVoxel;
  spec.max_gather_boost = kAdaptiveGatherBoost;
  const std::string furnace = test::source_dir() + kFurnace090;
  const test::BakedScene both = test::bake_file(furnace, spec, params);
  spec.vertices = false;
  const test::BakedScene probes = test::bake_file(furnace, spec, params);
  ASSERT_GT(both.points->surface_count, 0u);
  ASSERT_EQ(probes.points->surface_count, 0u);
  const BakeStats &a = both.result.stats, &b = probes.result.stats;
  ASSERT_GT(b.pilot.paths, 0u) << "no pilot ran: the test would test nothing";
  EXPECT_EQ(a.pilot.paths, b.pilot.paths);
  EXPECT_EQ(a.pilot.shadow_rays, b.pilot.shadow_rays);
  EXPECT_EQ(a.pilot.gather_rays, b.pilot.gather_rays);
  EXPECT_EQ(a.adaptation.boosted, b.adaptation.boosted);
  EXPECT_EQ(a.adaptation.gathers_only, b.adaptation.gathers_only);
  EXPECT_DOUBLE_EQ(a.adaptation.mean_boost, b.adaptation.mean_boost);
  // The kept batches still bake every vertex.
  EXPECT_GT(a.counts.shadow_rays + a.counts.gather_rays, b.counts.shadow_rays + b.counts.gather_rays);
  // Point stops read every point's pilot error: the vertices take part.
  BakeParams stops = params;
  stops.point_target_error = 0.5;
  spec.vertices = true;
  const test::BakedScene read_all = test::bake_file(furnace, spec, stops);
  EXPECT_EQ(read_all.result.stats.pilot.paths, b.pilot.paths);
  EXPECT_GT(read_all.result.stats.pilot.shadow_rays + read_all.result.stats.pilot.gather_rays, 3 * (b.pilot.shadow_rays + b.pilot.gather_rays) / 2);
  std::printf("  pilot rays: %llu with the vertices and probes, %llu with the probes alone, %llu when every point's error is read\n",
              (unsigned long long)(a.pilot.rays()), (unsigned long long)(b.pilot.rays()),
              (unsigned long long)(read_all.result.stats.pilot.rays()));
}

namespace {
// Per point side of a bake against an exact uniform reference: its estimated relative error
// (point_side_error) and its true one, sqrt(sum_kc (x - r)^2 / (sum_kc r^2 + eps)).
struct SideErrors {
  std::vector<double> estimated, truth;
};
SideErrors side_errors(const test::BakedScene& b) {
  SideErrors out;
  const SamplePoints& pts = *b.points;
  for (size_t i = 0; i < pts.size(); ++i)
    for (int s = 0; s < pts.sides[i]; ++s) {
      const size_t j = 2 * i + s;
      if (!b.reference.compared[j] || b.result.point_side_error[j] < 0) continue;
      double e2 = 0, r2 = 0;
      for (uint32_t k = 0; k < pts.coeff_count[i]; ++k)
        for (int c = 0; c < 3; ++c) {
          const size_t slot = pts.slot(i, s, k, c);
          const double d = b.result.mean[slot] - b.reference.value[slot];
          e2 += d * d;
          r2 += b.reference.value[slot] * b.reference.value[slot];
        }
      out.estimated.push_back(b.result.point_side_error[j]);
      out.truth.push_back(std::sqrt(e2 / (r2 + b.reference.eps[j])));
    }
  return out;
}
}  // namespace

// Where a side's noise is as large as its signal the estimated error must read the true one, not
// e / sqrt(1 + e^2) (docs/ERROR.md: the sum of squared means overstates the signal by the noise).
// Probes of order 12 in the furnace at albedo 0.5 after 320 paths: the exact field is band 0 only,
// so the 168 higher coefficients of every probe are pure noise and every probe's error is near
// 100%. Over the probes whose estimated error is above kLargeError, the RMS of the true error over
// the RMS of the estimated one must be within a factor kLargeErrorRatioBound of 1. Measured over
// seeds 1 to 40: 0.934 to 1.030 (mean 0.982, sd 0.020), so the bound's near side, 0.870, is 5.6 sd
// away (a false alarm for another seed near 1e-8 under the normal approximation); without the
// correction the ratio is about 1.5 (see the commit), far outside.
TEST(ErrorReport, LargeErrorsReadAtTheirSize) {
  constexpr double kLargeError = 0.3, kLargeErrorRatioBound = 1.15;
  BakeParams params;
  params.order = 12;
  params.paths = 320;
  params.seed = 3;
  test::BakeSpec spec;
  spec.vertices = false;
  spec.voxel = kErrorVoxel;
  spec.references = {"uniform:2"};
  const test::BakedScene b = test::bake_file(test::source_dir() + "/scenes/furnace/furnace-050.obj", spec, params);
  const SideErrors e = side_errors(b);
  ASSERT_EQ(e.estimated.size(), b.probes.position.size());
  double est2 = 0, true2 = 0;
  size_t large = 0;
  for (size_t q = 0; q < e.estimated.size(); ++q)
    if (e.estimated[q] > kLargeError) {
      est2 += e.estimated[q] * e.estimated[q];
      true2 += e.truth[q] * e.truth[q];
      ++large;
    }
  // Most probes must be in the regime the test is about, or it would test nothing.
  ASSERT_GE(4 * large, 3 * e.estimated.size()) << large << " of " << e.estimated.size() << " probes above " << kLargeError;
  const double ratio = std::sqrt(true2 / est2);
  EXPECT_LT(ratio, kLargeErrorRatioBound);
  EXPECT_GT(ratio, 1.0 / kLargeErrorRatioBound);
  std::printf("  %zu of %zu probes above %.0f%%: RMS estimated %.1f%%, true %.1f%%, true/estimated %.3f\n", large,
              e.estimated.size(), 100 * kLargeError, 100 * std::sqrt(est2 / double(large)), 100 * std::sqrt(true2 / double(large)), ratio);
}

}  // namespace shbake

namespace shbake {

// --target-error: the bake stops once its estimated error is at most the target, and the true error
// then is at or below the target too. Albedo 0.9 and 64 probes make 2% take more batches than the
// minimum (kMinBatchesForTarget), so the stop is the rule's doing, not the minimum's.
TEST(ErrorReport, TargetErrorStopsAtOrBelowTrueTarget) {
  constexpr double kTarget = 0.02;
  BakeParams params;
  params.order = 2;
  params.target_error = kTarget;
  params.seconds = 120;  // a bound that must not be the one that stops it
  params.seed = 5;
  test::BakeSpec spec;
  spec.max_edge = kErrorMaxEdge;
  spec.voxel = kErrorVoxel;
  spec.references = {kFurnace090Radiance};
  const test::BakedScene b = test::bake_file(test::source_dir() + kFurnace090, spec, params);
  const BakeStats& st = b.result.stats;
  EXPECT_EQ(st.stopped_by, "target error");
  EXPECT_LE(st.relative_error, kTarget);
  ASSERT_TRUE(st.has_true_error);
  EXPECT_LE(st.truth.relative_error, kTarget);
  // The rule's doing: at the checkpoint before the stop it did not hold yet (too few batches, or
  // the estimated error with its margin still above the target).
  ASSERT_GE(st.history.size(), 2u);
  const Checkpoint& before = st.history[st.history.size() - 2];
  const double margin = 1.0 + 1.0 / std::sqrt(2.0 * double(before.batches - 1));
  EXPECT_TRUE(before.batches < kMinBatchesForTarget || before.relative_error * margin > kTarget)
      << before.batches << " batches, estimated " << before.relative_error;
  EXPECT_LE(st.relative_error * (1.0 + 1.0 / std::sqrt(2.0 * double(st.batches - 1))), kTarget);
  std::printf("  stopped after %llu batches, %.1f s: estimated %.3f%%, true %.3f%% (target %.1f%%)\n",
              static_cast<unsigned long long>(st.batches), st.seconds, 100 * st.relative_error, 100 * st.truth.relative_error,
              100 * kTarget);
}

// The two estimators compute the same integral by different paths, so on the same points their
// means must agree within their combined standard errors: coefficient by coefficient (every band,
// every channel) at every vertex side and every probe of McGuire's Cornell box, Sidak-corrected so
// that the whole family of comparisons has a false-alarm rate of kFamilyAlpha under the normal
// approximation of 64 batch means.
TEST(Forward, AgreesWithLocalOnCornellBox) {
  constexpr double kFamilyAlpha = 1e-3;
  test::BakeSpec spec;
  spec.max_edge = 100;  // mm: the built-in box is 556 mm wide
  spec.voxel = 100;
  BakeParams params;
  params.order = 2;
  params.seed = 21;
  params.paths = 20000;
  const std::string scene = test::source_dir() + "/scenes/cornell-box/cornell-box.obj";
  const test::BakedScene local = test::bake_file(scene, spec, params);
  params.estimator = EstimatorKind::Forward;
  params.paths = 1024;  // per point: at 128 a ceiling vertex beside the light was 6 standard errors off
  // (batches of 2 paths per point are too skewed for the normal approximation of their mean)
  const test::BakedScene fwd = test::bake_file(scene, spec, params);
  const SamplePoints& pts = *local.points;
  ASSERT_EQ(pts.slot_count, fwd.points->slot_count);
  // A side is compared where both estimators found it lit. The back of the light, lit only through
  // its 0.5 mm gap below the ceiling (~1e-5 of the ceiling's radiance), is found by the local
  // estimator's light paths but not by 1024 paths from the point: the forward side stays dark,
  // with no spread to judge it by. The count of such sides is printed.
  auto both_lit = [&](size_t i, int s) {
    return local.result.point_side_error[2 * i + s] >= 0 && fwd.result.point_side_error[2 * i + s] >= 0;
  };
  auto norm = [&](const BakeResult& r, size_t i, int s) {
    double n2 = 0;
    for (uint32_t k = 0; k < pts.coeff_count[i]; ++k)
      for (int c = 0; c < 3; ++c) n2 += r.mean[pts.slot(i, s, k, c)] * r.mean[pts.slot(i, s, k, c)];
    return std::sqrt(n2);
  };
  std::vector<double> lit_norms;
  for (size_t i = 0; i < pts.surface_count; ++i)
    for (int s = 0; s < pts.sides[i]; ++s)
      if (both_lit(i, s)) lit_norms.push_back(norm(local.result, i, s));
  std::nth_element(lit_norms.begin(), lit_norms.begin() + lit_norms.size() / 2, lit_norms.end());
  const double median_norm = lit_norms[lit_norms.size() / 2];
  // A side lit by one estimator only must be dark next to the others: below the share of the
  // median vertex side under which the error figure judges a side against that floor rather than
  // its own value (docs/ERROR.md). Such sides are the back of the light (~1e-5, lit through its
  // gap) and the inner sides of the blocks at their seams, where the published geometry leaks.
  constexpr double kOneSidedDarkShare = 1e-2;
  size_t compared = 0, skipped = 0;
  for (size_t i = 0; i < pts.size(); ++i)
    for (int s = 0; s < pts.sides[i]; ++s) {
      if (both_lit(i, s)) {
        compared += pts.coeff_count[i] * 3;
      } else if (local.result.point_side_error[2 * i + s] >= 0 || fwd.result.point_side_error[2 * i + s] >= 0) {
        ++skipped;
        const double n = std::max(norm(local.result, i, s), norm(fwd.result, i, s));
        EXPECT_LT(n, kOneSidedDarkShare * median_norm) << "point " << i << " side " << s << " at " << pts.position[i].x << " "
                                                       << pts.position[i].y << " " << pts.position[i].z
                                                       << " is lit by one estimator only, at " << n / median_norm
                                                       << " of the median side";
      }
    }
  const double z = test::sidak_z(kFamilyAlpha, compared);
  double worst = 0;
  size_t worst_point = 0;
  for (size_t i = 0; i < pts.size(); ++i)
    for (int s = 0; s < pts.sides[i]; ++s) {
      if (!both_lit(i, s)) continue;
      for (uint32_t k = 0; k < pts.coeff_count[i]; ++k)
        for (int c = 0; c < 3; ++c) {
          const size_t j = pts.slot(i, s, k, c);
          const double a = local.result.mean[j], b = fwd.result.mean[j];
          const double se = std::hypot(local.result.std_error[j], fwd.result.std_error[j]);
          const double zz = se > 0 ? std::abs(a - b) / se : (a == b ? 0.0 : 1e300);
          if (zz > worst) worst = zz, worst_point = i;
          EXPECT_LT(zz, z) << (pts.is_probe(i) ? "probe" : "vertex") << " " << i << " side " << s << " at " << pts.position[i].x
                           << " " << pts.position[i].y << " " << pts.position[i].z << ", coefficient " << k << " channel " << c
                           << ": local " << a << " +- " << local.result.std_error[j] << ", forward " << b << " +- "
                           << fwd.result.std_error[j];
        }
    }
  std::printf("  %zu vertices, %zu probes, %zu coefficients compared (%zu sides lit by one only): worst |z| %.2f at point %zu (bound %.2f); local %.1f s, "
              "forward %.1f s; estimated error local %.2f%%, forward %.2f%%\n",
              pts.surface_count, pts.size() - pts.surface_count, compared, skipped, worst, worst_point, z, local.result.stats.seconds,
              fwd.result.stats.seconds, 100 * local.result.stats.relative_error, 100 * fwd.result.stats.relative_error);
}

}  // namespace shbake
