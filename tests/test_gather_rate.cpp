// The gathers' rate per scene (KernelParams::auto_gathers, LocalEstimator::choose_gather_rate):
// its cost pilot predicts the rays a bake then traces, the rate follows its rule, it depends on
// the scene and the settings alone, and it moves the way the rule says where the costs differ.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "test_util.h"

namespace shbake {
namespace {

namespace fs = std::filesystem;

const std::string kBox = test::source_dir() + "/scenes/cornell-box/cornell-box.obj";

test::BakedScene bake_box(uint64_t seed, int threads, bool auto_gathers = true, uint64_t paths = 2048) {
  BakeParams params = test::bake_params(paths, EstimatorKind::Local, seed);
  params.batch_paths = 32;
  params.threads = threads;
  params.kernel.auto_gathers = auto_gathers;
  test::BakeSpec spec;
  spec.max_edge = 40;
  return test::bake_file(kBox, spec, params);
}

// The pilot's two counts are estimates of the rays per light path a bake traces: the connections'
// shadow rays (from 256 pseudo-random light paths on a third of the box's vertices) and the gathers'
// rays at the base rate (one gather per side of those vertices). The bake's own counts, over 2,048
// Sobol' light paths and every vertex at the chosen rate, must agree within 15%: the pilot's
// count of nodes alone has a relative standard deviation of about 5% on 256 paths (box albedo
// about 0.6: 2.5 nodes per path, spread about as much), so 15% is 3 of them; the gathers' rays per
// gather, over 5,000 gathers, are known to about 2%.
TEST(GatherRate, PilotPredictsTheRaysOfTheBakeAndTheRateFollowsItsRule) {
  const test::BakedScene b = bake_box(3, 2);
  const GatherRate& r = b.result.stats.gather_rate;
  ASSERT_TRUE(r.chosen);
  EXPECT_EQ(r.base, KernelParams{}.gathers_per_path);
  EXPECT_EQ(r.probes.points, 0u);
  const GatherRate::Kind& g = r.surfaces;
  ASSERT_GT(g.connection_rays_per_path, 0);
  ASSERT_GT(g.gather_rays_per_path, 0);
  const double rule = std::clamp(r.base * std::sqrt(g.connection_rays_per_path / g.gather_rays_per_path), r.base / 16, r.base);
  EXPECT_DOUBLE_EQ(g.rate, rule);
  const BatchCounts& c = b.result.stats.counts;
  const double paths = double(c.paths);
  const double shadow = double(c.shadow_rays) / paths, gathers = double(c.gather_rays) / paths;
  const double predicted_gathers = g.gather_rays_per_path * g.rate / r.base;
  std::printf("  rate %.4g (base %.4g): shadow rays per path %.1f, predicted %.1f; gather rays per path %.1f, predicted %.1f\n",
              g.rate, r.base, shadow, g.connection_rays_per_path, gathers, predicted_gathers);
  EXPECT_NEAR(shadow / g.connection_rays_per_path, 1.0, 0.15);
  EXPECT_NEAR(gathers / predicted_gathers, 1.0, 0.15);
}

// With probes the vertices take the rule's rate and the probes keep the base (their gathers are
// allocated probe by probe after the pilots). The box's vertices and probes at voxel 100, the
// probes' adaptive boost off (so that each gathers at its kind's rate): the bake's rays per path
// are the two kinds' predictions, summed, within 15% (as above).
TEST(GatherRate, PilotPredictsTheRaysOfVerticesAndProbes) {
  BakeParams params = test::bake_params(2048, EstimatorKind::Local, 5);
  params.batch_paths = 32;
  test::BakeSpec spec;
  spec.max_edge = 40;
  spec.voxel = 100;
  spec.max_gather_boost = 1;
  const test::BakedScene b = test::bake_file(kBox, spec, params);
  const GatherRate& r = b.result.stats.gather_rate;
  ASSERT_TRUE(r.chosen);
  ASSERT_GT(r.probes.points, 0u);
  double shadow = 0, gathers = 0;
  EXPECT_DOUBLE_EQ(r.surfaces.rate, std::clamp(r.base * std::sqrt(r.surfaces.connection_rays_per_path / r.surfaces.gather_rays_per_path),
                                                r.base / 16, r.base));
  EXPECT_EQ(r.probes.rate, r.base);
  for (const GatherRate::Kind* k : {&r.surfaces, &r.probes}) {
    shadow += k->connection_rays_per_path;
    gathers += k->gather_rays_per_path * k->rate / r.base;
  }
  std::printf("  rates: vertices %.4g, probes %.4g (%zu probes)\n", r.surfaces.rate, r.probes.rate, r.probes.points);
  const BatchCounts& c = b.result.stats.counts;
  EXPECT_NEAR(double(c.shadow_rays) / double(c.paths) / shadow, 1.0, 0.15);
  EXPECT_NEAR(double(c.gather_rays) / double(c.paths) / gathers, 1.0, 0.15);
}

// The choice depends on the scene and the settings alone: another seed, another thread count and
// another path budget choose the same rate, bit for bit (so every rank of a distributed bake and every resumed run
// does). With --gathers X (auto off) the rate is X and nothing is chosen.
TEST(GatherRate, DependsOnTheSceneAloneAndAFixedRateStaysFixed) {
  const GatherRate::Kind a = bake_box(3, 2).result.stats.gather_rate.surfaces;
  const GatherRate::Kind b = bake_box(11, 1, true, 256).result.stats.gather_rate.surfaces;
  EXPECT_EQ(a.rate, b.rate);
  EXPECT_EQ(a.connection_rays_per_path, b.connection_rays_per_path);
  EXPECT_EQ(a.gather_rays_per_path, b.gather_rays_per_path);
  const test::BakedScene fixed = bake_box(3, 2, false);
  EXPECT_FALSE(fixed.result.stats.gather_rate.chosen);
  // At the base rate the bake's gathers cost what the auto bake's pilot predicted for it (15%, as above).
  const double per_path = double(fixed.result.stats.counts.gather_rays) / double(fixed.result.stats.counts.paths);
  EXPECT_NEAR(per_path / a.gather_rays_per_path, 1.0, 0.15);
}

// Where the connections cost nothing the rate falls to its floor: a lone plane under a uniform sky,
// whose light paths' nodes all lie in the plane, so no node can be connected to any of its vertices
// (cos_x = 0 toward every one of them), while every vertex gathers the sky. Where they cost more
// than the gathers (the built-in box, the test above: 79 M shadow rays against 36 M gather rays at
// 2,000 paths, 2026-12-25) it stays at the base: the rule only lowers it.
TEST(GatherRate, FallsWhereGathersAreTheCostAndStaysWhereConnectionsAre) {
  const fs::path dir = test::fresh_dir("gather-rate", "plane");
  std::ofstream(dir / "plane.mtl") << "newmtl grey\nKd 0.5 0.5 0.5\n";
  std::ofstream(dir / "plane.obj") << "mtllib plane.mtl\nv -5 0 -5\nv 5 0 -5\nv 5 0 5\nv -5 0 5\nusemtl grey\nf 1 3 2\nf 1 4 3\n";
  BakeJob job;
  job.scene = (dir / "plane.obj").string();
  job.max_edge = 2.0;
  job.lights.sky = SkyLight{Vec3(0.8), "", 0.0, 1.0};
  job.params = test::bake_params(64, EstimatorKind::Local, 7);
  const GatherRate sky_rate = run_bake(job).result.stats.gather_rate;
  ASSERT_TRUE(sky_rate.chosen);
  const GatherRate::Kind& sky = sky_rate.surfaces;
  EXPECT_EQ(sky.connection_rays_per_path, 0.0);
  EXPECT_GT(sky.gather_rays_per_path, 0.0);
  EXPECT_DOUBLE_EQ(sky.rate, sky_rate.base / 16);
  const GatherRate box_rate = bake_box(3, 2).result.stats.gather_rate;
  const GatherRate::Kind& box = box_rate.surfaces;
  EXPECT_GT(box.connection_rays_per_path, box.gather_rays_per_path);
  EXPECT_EQ(box.rate, box_rate.base);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace shbake
