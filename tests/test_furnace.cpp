// Furnace tests: closed boxes whose exact radiance is Le / (1 - rho) everywhere (DESIGN.md).
#include <gtest/gtest.h>

#include <cmath>

#include "sh.h"
#include "test_util.h"

namespace shbake {

namespace {

// Max edge 0.25 on the unit cube: 246 vertices, 24 of them corners and 72 on creases, where the
// 1/d^2 kernel is singular and the Kollig-Keller compensation has to carry the near field.
constexpr double kFurnaceMaxEdge = 0.25;
// Overall false-alarm rate of the per-vertex z-tests (Sidak-corrected over all vertices).
constexpr double kFamilyAlpha = 1e-3;

struct FurnaceCase {
  const char* file;
  double rho;
  uint64_t paths;
  double tolerance;  // the bound on |radiance / exact - 1| at every vertex
};

void run_furnace(const FurnaceCase& fc) {
  BakeParams params;
  params.order = 2;
  params.paths = fc.paths;
  params.seed = 3;
  test::BakedScene b = test::bake_file(test::source_dir() + "/scenes/furnace/" + fc.file, kFurnaceMaxEdge, params);
  const double exact = 1.0 / (1.0 - fc.rho);
  const double exact_c0 = 2.0 * std::sqrt(std::numbers::pi) * exact;
  const SamplePoints& pts = *b.points;
  const double z = test::sidak_z(kFamilyAlpha, pts.size() * 3);
  double worst = 0, worst_z = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      const size_t j = pts.slot(i, 0, 0, c);
      const double got = b.result.mean[j], se = b.result.std_error[j];
      const double rel = got / exact_c0 - 1.0;
      worst = std::max(worst, std::abs(rel));
      EXPECT_LT(std::abs(rel), fc.tolerance) << "vertex " << i << " at " << pts.position[i].x << " " << pts.position[i].y << " "
                                             << pts.position[i].z << ": C_0 " << got << ", exact " << exact_c0;
      // The error estimate must be honest too: the deviation within z standard errors.
      ASSERT_GT(se, 0.0);
      worst_z = std::max(worst_z, std::abs(got - exact_c0) / se);
      EXPECT_LT(std::abs(got - exact_c0), z * se) << "vertex " << i << ": deviation " << (got - exact_c0) << " vs standard error " << se;
    }
    // A Lambertian vertex stores band 0 only: nothing above it can be non-zero.
    EXPECT_EQ(pts.coeff_count[i], 1u);
  }
  for (size_t v = 0; v < b.mesh.vertex_count(); ++v)
    for (int k = 1; k < b.mesh.coeff_count(); ++k)
      for (int c = 0; c < 3; ++c) ASSERT_EQ(b.mesh.coeff(v, k, c), 0.0f);
  // Inside a closed box the outer sides never receive light: no back copies are written.
  EXPECT_EQ(b.mesh.vertex_count(), pts.size());
  std::printf("  rho %.2f: %llu paths, %.1f s, worst deviation %.3f%% (bound %.1f%%), worst |z| %.2f (bound %.2f)\n", fc.rho,
              static_cast<unsigned long long>(b.result.stats.counts.paths), b.result.stats.seconds, 100 * worst,
              100 * fc.tolerance, worst_z, z);
}

}  // namespace

// 200k paths give a per-vertex standard error of about 0.17% (measured), so the 1% bound is
// about 6 standard errors away.
TEST(Furnace, Albedo050GivesRadiance2) { run_furnace({"furnace-050.obj", 0.5, 200000, 0.01}); }

// Paths are ten bounces long on average. At 100k paths the noisiest corner had a standard error
// of about 0.5% (measured); 200k paths bring that to about 0.37%, so 2% is over 5 sigma.
TEST(Furnace, Albedo090GivesRadiance10) { run_furnace({"furnace-090.obj", 0.9, 200000, 0.02}); }

// Albedo near 1 (DESIGN.md: the Neumann series converges as rho^k). At rho = 0.999 a path is a
// thousand bounces long; with Russian roulette from the first bounce (threshold 1) its length is
// geometric, with a spread as large as its mean, and that spread is the whole error. Roulette from
// throughput 0.01 on traces the first ln(0.01)/ln(0.999) = 4600 bounces deterministically and
// leaves only the tail to chance. With that, the forward estimator (each path from a point sees
// the uniform field) reaches 2% in seconds; the local estimator spends its time in the
// compensation gathers at the creases, each a path as long (docs/STABILITY.md gives the figures).
// Every vertex and probe: C_0 within the bound and within a Sidak z of its standard error; every
// higher coefficient of the probes within z of 0.
struct HighAlbedoCase {
  const char* file;
  double rho;
  EstimatorKind estimator;
  double rr_threshold;
  uint64_t paths;
  double tolerance;
};

void run_high_albedo(const HighAlbedoCase& hc) {
  BakeParams params;
  params.order = 2;
  params.paths = hc.paths;
  params.seed = 9;
  params.estimator = hc.estimator;
  params.rr_threshold = hc.rr_threshold;
  test::BakeSpec spec;
  spec.max_edge = kFurnaceMaxEdge;
  spec.voxel = 0.2;
  const test::BakedScene b = test::bake_file(test::source_dir() + "/scenes/furnace/" + hc.file, spec, params);
  const double exact_c0 = 2.0 * std::sqrt(std::numbers::pi) / (1.0 - hc.rho);
  const SamplePoints& pts = *b.points;
  size_t tests = 0;
  for (size_t i = 0; i < pts.size(); ++i) tests += 3 * pts.coeff_count[i];
  // Few batches (one path per point each): the bound of Student's t with batches - 1 degrees.
  const double z = test::student_bound(test::sidak_z(kFamilyAlpha, tests), double(b.result.stats.batches - 1));
  double worst_vertex = 0, worst_probe = 0, worst_z = 0;
  for (size_t i = 0; i < pts.size(); ++i)
    for (uint32_t k = 0; k < pts.coeff_count[i]; ++k)
      for (int c = 0; c < 3; ++c) {
        const size_t j = pts.slot(i, 0, k, c);
        const double exact = k == 0 ? exact_c0 : 0.0, got = b.result.mean[j], se = b.result.std_error[j];
        ASSERT_TRUE(std::isfinite(got)) << "point " << i;
        if (k == 0) {
          const double rel = std::abs(got / exact_c0 - 1.0);
          (pts.is_probe(i) ? worst_probe : worst_vertex) = std::max(pts.is_probe(i) ? worst_probe : worst_vertex, rel);
          EXPECT_LT(rel, hc.tolerance) << (pts.is_probe(i) ? "probe " : "vertex ") << i << " at " << pts.position[i].x << " "
                                       << pts.position[i].y << " " << pts.position[i].z << ": C_0 " << got << ", exact " << exact_c0;
        }
        ASSERT_GT(se, 0.0);
        worst_z = std::max(worst_z, std::abs(got - exact) / se);
        EXPECT_LT(std::abs(got - exact), z * se) << "point " << i << " coefficient " << k << ": " << got << " +- " << se;
      }
  std::printf("  rho %.3f: %llu paths, %.1f s, %zu vertices, %zu probes: worst C_0 deviation %.3f%% (vertices), %.3f%% (probes), "
              "bound %.0f%%; worst |z| %.2f (bound %.2f)\n",
              hc.rho, static_cast<unsigned long long>(b.result.stats.counts.paths), b.result.stats.seconds, pts.surface_count,
              pts.size() - pts.surface_count, 100 * worst_vertex, 100 * worst_probe, 100 * hc.tolerance, worst_z, z);
}

TEST(Furnace, Albedo0999ForwardGivesRadiance1000) {
  run_high_albedo({"furnace-0999.obj", 0.999, EstimatorKind::Forward, 0.01, 24, 0.02});
}

TEST(Determinism, SameResultForAnyThreadCount) {
  BakeParams params;
  params.order = 2;
  params.paths = 3200;  // 64 batches of 50: whole batches, so exactly this many paths
  params.seed = 5;
  const std::string scene = test::source_dir() + "/scenes/cornell-box/cornell-box.obj";
  params.threads = 1;
  test::BakedScene one = test::bake_file(scene, 100.0, params);
  params.threads = 2;
  test::BakedScene two = test::bake_file(scene, 100.0, params);
  params.threads = 7;  // more threads than cores, and windows of a different size
  test::BakedScene seven = test::bake_file(scene, 100.0, params);
  ASSERT_EQ(one.result.mean.size(), two.result.mean.size());
  EXPECT_EQ(one.result.stats.counts.paths, 3200u);
  EXPECT_TRUE(one.result.mean == two.result.mean) << "1 and 2 threads differ";
  EXPECT_TRUE(one.result.mean == seven.result.mean) << "1 and 7 threads differ";
  EXPECT_TRUE(one.result.std_error == seven.result.std_error);
  // And a different seed gives a different (independent) result.
  params.seed = 6;
  test::BakedScene other = test::bake_file(scene, 100.0, params);
  EXPECT_FALSE(one.result.mean == other.result.mean);
}

}  // namespace shbake
