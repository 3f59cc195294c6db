// The local estimator's variance levers keep it unbiased: randomized quasi-Monte Carlo light paths
// (Owen-scrambled Sobol', KernelParams::sobol_light_paths), stratified gather directions
// (KernelParams::stratified_gathers) and the connection roulette (KernelParams::connection_roulette),
// each alone and together, against exact answers; and the unlit sides' share of connections and
// gathers (KernelParams::unlit_side_share), whose weights are tested on sides that are lit. (The furnace's field is the same in every
// direction, so it checks the gathers' weights; their directions' distribution is checked against
// direction-dependent closed forms by Probes.LoneEmitterMatchesQuadrature and
// Lights.ProbeOverAGroundUnderASkyMatchesItsClosedForm, which run with the defaults.)
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include "bake.h"
#include "local_estimator.h"
#include "test_util.h"

namespace shbake {

namespace {

using test::kFamilyAlpha;
// Independent bakes per configuration: their spread gives the standard error of their mean
// (Student's t at kBakes - 1 degrees of freedom), independent of the bake's own error estimate.
constexpr int kBakes = 24;

struct Lever {
  const char* name;
  bool sobol;
  bool stratified_gathers;
  double roulette;       // kappa; 0: off
  uint32_t batch_paths;  // 0: the bake's choice
};
// kappa 4 is well above any useful one, so that most connections are rouletted: a wrong weight
// would show. Batches of one path make a quarter of a gather per point and batch, so the
// randomized count of gathers (LocalEstimator::run_batch) is tested too.
const Lever kLevers[] = {{"sobol", true, false, 0.0, 0},
                         {"stratified gathers", false, true, 0.0, 0},
                         {"roulette", false, false, 4.0, 0},
                         {"sobol+stratified gathers+roulette (the defaults, roulette on)", true, true, 4.0, 0},
                         {"one-path batches (random gather counts), stratified gathers", true, true, 0.0, 1}};

/// Mean over the bakes, its standard error and its t statistic, per entry of `values` (bake-major).
struct Pooled {
  std::vector<double> mean, se, t;
};
Pooled pool(const std::vector<std::vector<double>>& values, const std::vector<double>& exact) {
  const size_t n = exact.size();
  Pooled p{std::vector<double>(n, 0.0), std::vector<double>(n, 0.0), std::vector<double>(n, 0.0)};
  for (size_t j = 0; j < n; ++j) {
    double s = 0, s2 = 0;
    for (const auto& v : values) s += v[j];
    const double m = s / double(values.size());
    for (const auto& v : values) s2 += (v[j] - m) * (v[j] - m);
    const double se = std::sqrt(s2 / double(values.size() - 1) / double(values.size()));
    p.mean[j] = m;
    p.se[j] = se;
    p.t[j] = se > 0 ? (m - exact[j]) / se : (m == exact[j] ? 0.0 : INFINITY);
  }
  return p;
}

/// The checks both tests make of kBakes bakes' C_0 per point (`c0`, bake-major) and of each bake's
/// mean relative deviation over the points (`global`): every point's mean within the Sidak-corrected
/// t bound of `exact`, and the deviations' mean within the t bound of a single test. Prints one line
/// that starts with `label` and ends with `tail`.
void expect_means_match(const std::vector<std::vector<double>>& c0, const std::vector<double>& global, double exact,
                        const std::string& label, const std::string& tail) {
  const Pooled p = pool(c0, std::vector<double>(c0[0].size(), exact));
  const double t_points = test::student_bound(test::sidak_z(kFamilyAlpha, p.t.size()), kBakes - 1);
  double worst = 0;
  for (size_t i = 0; i < p.t.size(); ++i) {
    worst = std::max(worst, std::abs(p.t[i]));
    EXPECT_LT(std::abs(p.t[i]), t_points) << "point " << i << ": mean C_0 " << p.mean[i] << ", exact " << exact;
  }
  // The bakes' mean deviations, one entry per bake, through the same t statistic.
  std::vector<std::vector<double>> per_bake;
  for (double d : global) per_bake.push_back({d});
  const Pooled g = pool(per_bake, {0.0});
  const double m = g.mean[0], se = g.se[0], t = g.t[0];
  const double t_global = test::student_bound(test::sidak_z(kFamilyAlpha, 1), kBakes - 1);
  EXPECT_LT(std::abs(t), t_global) << "mean relative deviation over all points " << m << " +- " << se;
  std::printf("  %s: worst |t| over %zu points %.2f (bound %.2f); mean deviation %+.4f%% +- %.4f%% (|t| %.2f, bound %.2f); %s\n",
              label.c_str(), p.t.size(), worst, t_points, 100 * m, 100 * se, std::abs(t), t_global, tail.c_str());
}

/// One bake's C_0 per point (appended to `c0`) and its mean relative deviation from `exact` over
/// the points (appended to `global`): what expect_means_match reads.
void add_bake(const std::vector<double>& mean, const SamplePoints& pts, double exact, std::vector<std::vector<double>>& c0,
              std::vector<double>& global) {
  std::vector<double> v(pts.size());
  double dev = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    v[i] = mean[pts.slot(i, 0, 0, 0)];
    dev += v[i] / exact - 1.0;
  }
  c0.push_back(std::move(v));
  global.push_back(dev / double(pts.size()));
}

/// kBakes independent bakes of `scene` (params.paths paths each, seeds seed0 + k), each with a
/// fresh LocalEstimator of params.kernel that `before` may set up and `after` may inspect; their
/// C_0 per point and mean deviations from `exact` appended to `c0` and `global` (add_bake).
void furnace_bakes(const test::BakedScene& scene, BakeParams params, uint64_t seed0, double exact,
                   const std::function<void(LocalEstimator&)>& before, const std::function<void(LocalEstimator&, const BakeResult&)>& after,
                   std::vector<std::vector<double>>& c0, std::vector<double>& global) {
  for (int k = 0; k < kBakes; ++k) {
    params.seed = seed0 + uint64_t(k);
    LocalEstimator estimator(*scene.ctx, *scene.points, params.kernel);
    if (before) before(estimator);
    const BakeResult r = bake(*scene.ctx, *scene.points, estimator, params, {});
    if (after) after(estimator, r);
    add_bake(r.mean, *scene.points, exact, c0, global);
  }
}

}  // namespace

// The furnace of albedo 0.5 (every wall emits Le = 1: C_0 = 2 sqrt(pi) / (1 - rho) everywhere, for
// vertices and probes; direct light, every bounce, the creases' compensation). Per point, the mean
// C_0 of kBakes independent bakes must match within the Sidak-corrected t bound; and the mean over
// all points of the relative deviation, per bake, a statistic that a small systematic bias shared
// by the points would move far more than any one point, must be zero within the t bound of a
// single test (the points' errors are correlated, as they share light paths, but the bakes are
// independent, so its spread over bakes is honest).
TEST(Unbiased, SobolAndConnectionRouletteInAFurnace) {
  const double exact_c0 = 2.0 * std::sqrt(std::numbers::pi) / (1.0 - 0.5);
  for (const Lever& lever : kLevers) {
    SCOPED_TRACE(lever.name);
    std::vector<std::vector<double>> c0;
    std::vector<double> global;
    size_t roulette_sides = 0;
    uint64_t skipped = 0;
    for (int k = 0; k < kBakes; ++k) {
      BakeParams params;
      params.order = 1;
      params.paths = 640;
      params.seed = 1000 + uint64_t(k);
      params.kernel.sobol_light_paths = lever.sobol;
      params.kernel.stratified_gathers = lever.stratified_gathers;
      params.kernel.connection_roulette = lever.roulette;
      params.batch_paths = lever.batch_paths;
      test::BakeSpec spec;
      spec.max_edge = 0.25;
      spec.voxel = 0.2;
      const test::BakedScene b = test::bake_file(test::source_dir() + "/scenes/furnace/furnace-050.obj", spec, params);
      add_bake(b.result.mean, *b.points, exact_c0, c0, global);
      roulette_sides = b.result.stats.adaptation.roulette_sides;
      skipped += b.result.stats.counts.roulette_skipped;
    }
    if (lever.roulette > 0) {
      EXPECT_GT(roulette_sides, 0u);
      EXPECT_GT(skipped, 0u) << "the roulette never acted: the test would not see a wrong weight";
    }
    expect_means_match(c0, global, exact_c0, lever.name, std::to_string(skipped) + " connections rouletted away");
  }
}

// The unlit sides' weights (LocalEstimator, KernelParams::unlit_side_share): a side given a share q
// takes each connection with probability q, weighted 1 / q, and its gathers at q times the rate.
// Tested where it would show: every side of every vertex of the furnace given q = 1/4, the lit
// inner sides included (set_side_shares, in place of the pilot's choice, which only ever thins
// sides that receive nothing). The mean C_0 of kBakes independent bakes must match the exact
// answer as in the test above.
TEST(Unbiased, UnlitSideSharesKeepTheMeanOnLitSides) {
  const double exact_c0 = 2.0 * std::sqrt(std::numbers::pi) / (1.0 - 0.5);
  BakeParams params;
  params.order = 1;
  params.paths = 1;
  test::BakeSpec spec;
  spec.max_edge = 0.25;
  const test::BakedScene scene = test::bake_file(test::source_dir() + "/scenes/furnace/furnace-050.obj", spec, params);
  const SamplePoints& pts = *scene.points;
  std::vector<std::vector<double>> c0;
  std::vector<double> global;
  uint64_t skipped = 0;
  params.paths = 640;
  furnace_bakes(
      scene, params, 3000, exact_c0, [&](LocalEstimator& e) { e.set_side_shares(std::vector<float>(2 * pts.size(), 0.25f)); },
      [&](LocalEstimator& e, const BakeResult& r) {
        EXPECT_EQ(e.unlit_sides(), 2 * pts.size()) << "the pilot must not undo the shares given";
        skipped += r.stats.counts.unlit_skipped;
      },
      c0, global);
  EXPECT_GT(skipped, 0u) << "no connection was left out: the test would not see a wrong weight";
  expect_means_match(c0, global, exact_c0, "every side at 1/4", std::to_string(skipped) + " connections left out");
}

// The pilot's choice of unlit sides (LocalEstimator::adapt): on the built-in Cornell box, the sides
// it thins are sides that receive nothing. Every side it takes as unlit must have received exactly
// nothing in a bake of 2,000 paths with the share off; and it must find some (the walls' outer
// sides face the void), or the share would never act.
TEST(Unbiased, PilotTakesAsUnlitOnlySidesThatReceiveNothing) {
  BakeParams params;
  params.order = 1;
  params.paths = 2000;
  params.seed = 7;
  params.kernel.unlit_side_share = 1;
  test::BakeSpec spec;
  spec.max_edge = 80;
  const test::BakedScene full = test::bake_file(test::source_dir() + "/scenes/cornell-box/cornell-box.obj", spec, params);
  const SamplePoints& pts = *full.points;
  params.paths = 256;
  params.kernel.unlit_side_share = 1.0 / 16;
  LocalEstimator estimator(*full.ctx, pts, params.kernel);
  const BakeResult r = bake(*full.ctx, pts, estimator, params, {});
  size_t unlit = 0, outer = 0;
  for (uint32_t i = 0; i < pts.surface_count; ++i)
    for (int side = 0; side < pts.sides[i]; ++side) {
      if (estimator.side_share(i, side) == 1) continue;
      ++unlit;
      EXPECT_DOUBLE_EQ(estimator.side_share(i, side), 1.0 / 16);
      double received = 0;
      for (int c = 0; c < 3; ++c) received += std::abs(full.result.mean[pts.slot(i, side, 0, c)] - full.result.emission[pts.slot(i, side, 0, c)]);
      EXPECT_EQ(received, 0.0) << "vertex " << i << " side " << side << " at (" << pts.sample_position[i].x << ", "
                               << pts.sample_position[i].y << ", " << pts.sample_position[i].z << ") was taken as unlit";
      // The box is 556 x 548.8 x 559.2: an outer side faces away from its centre.
      const Vec3 n_side = side == 0 ? pts.normal[i] : -pts.normal[i];
      outer += glm::dot(n_side, Vec3(278, 274.4, 279.6) - pts.sample_position[i]) < 0;
    }
  EXPECT_GT(unlit, pts.surface_count / 4) << "too few unlit sides found";
  EXPECT_EQ(r.stats.adaptation.unlit_sides, unlit);
  EXPECT_GT(r.stats.counts.unlit_skipped + r.stats.counts.gather_rays, 0u);
  std::printf("  %zu of %zu vertex sides taken as unlit, %zu of them facing away from the box's centre\n", unlit, 2 * size_t(pts.surface_count), outer);
}

// Converged points stop (BakeParams::point_target_error): each point's mean is over the batches its
// pilot gave it, so it stays unbiased, and its standard error is that of those batches. In the
// furnace (vertices and probes), with a target that stops most points between kMinPointBatches
// and the plan's 64 batches, the mean C_0 of kBakes independent bakes must match the exact answer
// as in the tests above (a mean divided by every batch instead of the point's own would be off by
// the share of the batches it skipped). And each bake's standard errors must be honest where the
// points stop: over those points and bakes, the mean of ((C_0 - exact) / se)^2 must be 1 within
// [0.6, 1.6] (each term a squared t of 15 degrees of freedom or more, mean 1 to 1.15; the points
// of one bake share light paths, so the spread is judged loosely).
TEST(Unbiased, ConvergedPointsStopWithoutBias) {
  const double exact_c0 = 2.0 * std::sqrt(std::numbers::pi) / (1.0 - 0.5);
  std::vector<std::vector<double>> c0;
  std::vector<double> global;
  double z2 = 0;
  size_t stopped = 0, terms = 0;
  uint64_t fewest = ~uint64_t(0), most = 0;
  for (int k = 0; k < kBakes; ++k) {
    BakeParams params;
    params.order = 1;
    params.paths = 640;
    params.seed = 5000 + uint64_t(k);
    params.point_target_error = 0.06;
    test::BakeSpec spec;
    spec.max_edge = 0.25;
    spec.voxel = 0.2;
    const test::BakedScene b = test::bake_file(test::source_dir() + "/scenes/furnace/furnace-050.obj", spec, params);
    const SamplePoints& pts = *b.points;
    ASSERT_EQ(b.result.point_batches.size(), pts.size());
    std::vector<double> v(pts.size());
    double dev = 0;
    for (size_t i = 0; i < pts.size(); ++i) {
      const size_t j = pts.slot(i, 0, 0, 0);
      v[i] = b.result.mean[j];
      dev += v[i] / exact_c0 - 1.0;
      const uint64_t n = b.result.point_batches[i];
      if (n < b.result.stats.batches) {
        ++stopped;
        fewest = std::min(fewest, n);
        most = std::max(most, n);
        ASSERT_GT(b.result.std_error[j], 0.0);
        z2 += std::pow((v[i] - exact_c0) / b.result.std_error[j], 2);
        ++terms;
      }
    }
    c0.push_back(std::move(v));
    global.push_back(dev / double(pts.size()));
  }
  const size_t points = c0[0].size();
  EXPECT_GT(stopped, kBakes * points / 2) << "too few points stopped: the test would not see a wrong count";
  EXPECT_GE(fewest, kMinPointBatches);
  EXPECT_LT(fewest, most) << "every point stopped at the same batch";
  const double mean_z2 = terms ? z2 / double(terms) : 0.0;
  EXPECT_GT(mean_z2, 0.6);
  EXPECT_LT(mean_z2, 1.6);
  char tail[160];
  std::snprintf(tail, sizeof tail, "%.0f%% of the points stop, after %llu to %llu of 64 batches; their mean squared t %.2f", 100.0 * double(stopped) / double(kBakes * points),
                (unsigned long long)fewest, (unsigned long long)most, mean_z2);
  expect_means_match(c0, global, exact_c0, "points stopping", tail);
}

}  // namespace shbake

namespace shbake {

// The balance weights (KernelParams::balance_weights, --weights balance) are unbiased for any node
// density: a connection takes min(1, b'_y / G) of what it carries and a gather's hit (1 - b'_y /
// G)^+, which sum to one at every y whatever b'_y = min(b, b_y) is. Tested where a wrong weight
// would show: the furnace (as above) with the pilot's density, and with a density made up to be far
// from the truth, nodes piled up in one corner (b_y there 200 times the rest's), so that the
// vertices' bound follows that corner. Both must match the exact answer as above.
TEST(Unbiased, BalanceWeightsKeepTheMeanForAnyDensity) {
  const double exact_c0 = 2.0 * std::sqrt(std::numbers::pi) / (1.0 - 0.5);
  BakeParams params;
  params.order = 1;
  params.paths = 1;
  params.kernel.balance_weights = true;
  test::BakeSpec spec;
  spec.max_edge = 0.25;
  spec.voxel = 0.2;
  const test::BakedScene scene = test::bake_file(test::source_dir() + "/scenes/furnace/furnace-050.obj", spec, params);
  const SamplePoints& pts = *scene.points;
  const Scene& geo = scene.ctx->scene;
  // The made-up density: 100 nodes on each side of every triangle within a fifth of the diagonal
  // of the box's low corner, as if from 1,000 paths.
  std::vector<NodePlace> piled;
  const double reach = 0.2 * geo.bounds.diagonal();
  for (size_t t = 0; t < geo.triangles.size(); ++t) {
    const auto& tri = geo.triangles[t];
    const Vec3 c = (geo.positions[tri[0]] + geo.positions[tri[1]] + geo.positions[tri[2]]) / 3.0;
    if (glm::length(c - geo.bounds.lo) > reach) continue;
    const Vec3 n = glm::normalize(geo.triangle_cross(t));
    for (int k = 0; k < 100; ++k) piled.push_back({c, k % 2 ? n : -n});
  }
  const NodeDensity skewed(geo, piled, 1000);
  ASSERT_TRUE(skewed.valid());
  const Vec3 far_corner = geo.bounds.hi - Vec3(1e-3);
  const double contrast = skewed.at(piled.front().position, piled.front().normal) / skewed.at(far_corner, Vec3(-1, 0, 0));
  EXPECT_GT(contrast, 100) << "the made-up density must be far from uniform";
  double lowered_share[2] = {0, 0};
  for (int variant = 0; variant < 2; ++variant) {
    const char* name = variant == 0 ? "the pilot's density" : "nodes piled in one corner";
    SCOPED_TRACE(name);
    std::vector<std::vector<double>> c0;
    std::vector<double> global;
    for (int k = 0; k < kBakes; ++k) {
      params.paths = 640;
      params.seed = 5000 + uint64_t(k);
      LocalEstimator estimator(*scene.ctx, pts, params.kernel);
      ASSERT_TRUE(estimator.balanced()) << "--weights balance must build its node density";
      if (variant == 1) estimator.set_node_density(skewed);
      if (k == 0) {
        // The share of vertices whose bound the balance lowers below the hard clamp's, on the side
        // that holds the nodes: most with either density, and with the piled one not all (the
        // corner keeps the hard clamp), or the test would not test the lowered bound.
        const double r = params.kernel.clamp_radius(geo.bounds.diagonal()), b = 1.0 / (r * r);
        size_t lowered = 0, vertices = 0;
        for (uint32_t i = 0; i < pts.surface_count; ++i) {
          if (pts.kind[i] != SampleKind::Outgoing) continue;
          const NodeDensity& d = estimator.node_density();
          const double rho = std::max(d.at(pts.sample_position[i], pts.normal[i]), d.at(pts.sample_position[i], -pts.normal[i]));
          ++vertices;
          lowered += std::numbers::pi * rho / (double(estimator.connection_stride()) * estimator.gather_rate(i)) < b;
        }
        lowered_share[variant] = double(lowered) / double(vertices);
        EXPECT_GT(lowered_share[variant], 0.5);
        if (variant == 1) EXPECT_LT(lowered_share[variant], 0.99);
      }
      add_bake(bake(*scene.ctx, pts, estimator, params, {}).mean, pts, exact_c0, c0, global);
    }
    expect_means_match(c0, global, exact_c0, name,
                       "density contrast " + std::to_string(contrast) + ", bound lowered at " + std::to_string(lowered_share[variant]) + " of the vertices");
  }
}

// The enclosed sides (KernelParams::near_gathers, LocalEstimator::set_near_boosts): a vertex side
// whose hemisphere is closed within 1% of the scene's diagonal is estimated by its gathers alone (no
// connection, every gather at weight 1 at any distance) at M times the rate, each weighted by its
// side's expected count. The furnace's box holds a solid slab whose base lies 3e-4 of the box's
// side above the floor (furnace-gap-050.obj), so that the sides in that gap are enclosed, and the
// mean C_0 of kBakes independent bakes must match the exact answer as above, at every point. Gathers
// left at the base weight while their count rises fail at |t| 425 (tried). An enclosed side that
// kept its connections as well would overcount only their clamped share, which in so thin a gap is
// below this test's resolution (tried: it passes): that is why those connections are worth leaving out.
TEST(Unbiased, EnclosedSidesKeepTheMean) {
  const double exact_c0 = 2.0 * std::sqrt(std::numbers::pi) / (1.0 - 0.5);
  BakeParams params;
  params.order = 1;
  params.paths = 1;
  params.kernel.near_gathers = 16;
  test::BakeSpec spec;
  spec.max_edge = 0.25;
  spec.voxel = 0.2;
  const test::BakedScene scene = test::bake_file(test::source_dir() + "/scenes/furnace/furnace-gap-050.obj", spec, params);
  std::vector<std::vector<double>> c0;
  std::vector<double> global;
  size_t enclosed = 0;
  params.paths = 640;
  furnace_bakes(scene, params, 7000, exact_c0, {}, [&](LocalEstimator& e, const BakeResult&) { enclosed = e.enclosed_sides(); }, c0, global);
  EXPECT_GT(enclosed, 0u) << "no side enclosed: the test would not see a wrong weight";
  expect_means_match(c0, global, exact_c0, "enclosed sides", std::to_string(enclosed) + " vertex sides enclosed");
}

}  // namespace shbake
