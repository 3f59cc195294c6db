// Furnace tests: closed boxes whose exact radiance is Le / (1 - rho) everywhere (DESIGN.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <ostream>
#include <string>

#include "number_format.h"
#include "sh.h"
#include "test_util.h"

namespace shbake {

namespace {

// Max edge 0.25 on the unit cube: 246 vertices, 24 of them corners and 72 on creases, where the
// 1/d^2 kernel is singular and the Kollig-Keller compensation has to carry the near field.
constexpr double kFurnaceMaxEdge = 0.25;
// Probe spacing where a case bakes probes too: 216 probes in the unit cube.
constexpr double kFurnaceVoxel = 0.2;
using test::kFamilyAlpha;
// The estimator and roulette threshold of a bake that sets neither.
const EstimatorKind kDefaultEstimator = BakeParams{}.estimator;
const double kDefaultRoulette = BakeParams{}.rr_threshold;

enum class FurnacePoints { Vertices, VerticesAndProbes };

/// One furnace bake: the estimator, the albedo of its walls (scenes/furnace/), the roulette
/// threshold and the points baked, with what the bake is held to.
struct FurnaceCase {
  EstimatorKind estimator;
  double rho;
  double rr_threshold;
  FurnacePoints points;
  const char* file;
  uint64_t paths;  // forward: per point
  uint64_t seed;
  double tolerance;  // the bound on |C_0 / exact - 1| at every point
  /// The z bound from Student's t at batches - 1 degrees of freedom (a bake of few batches) rather
  /// than the normal one.
  bool student_t;
};

const FurnaceCase kFurnaceCases[] = {
    // 200k paths give a per-vertex standard error of about 0.17% (measured), so the 1% bound is
    // about 6 standard errors away.
    {kDefaultEstimator, 0.5, kDefaultRoulette, FurnacePoints::Vertices, "furnace-050.obj", 200000, 3, 0.01, false},
    // Paths are ten bounces long on average. At 100k paths the noisiest corner had a standard
    // error of about 0.5% (measured); 200k paths bring that to about 0.37%, so 2% is over 5 sigma.
    {kDefaultEstimator, 0.9, kDefaultRoulette, FurnacePoints::Vertices, "furnace-090.obj", 200000, 3, 0.02, false},
    // Albedo near 1 (DESIGN.md: the Neumann series converges as rho^k). At rho = 0.999 a path is a
    // thousand bounces long; with Russian roulette from the first bounce (threshold 1) its length
    // is geometric, with a spread as large as its mean, and that spread is the whole error.
    // Roulette from throughput 0.01 on traces the first ln(0.01)/ln(0.999) = 4600 bounces
    // deterministically and leaves only the tail to chance. With that, the forward estimator (each
    // path from a point sees the uniform field) reaches 2% in seconds; the local estimator spends
    // its time in the compensation gathers at the creases, each a path as long
    // (docs/STABILITY.md gives the figures). Few batches (one path per point each): Student's t.
    {EstimatorKind::Forward, 0.999, 0.01, FurnacePoints::VerticesAndProbes, "furnace-0999.obj", 24, 9, 0.02, true},
};

/// "050" for 0.5 (at least two decimals), "0999" for 0.999, "1" for 1, "001" for 0.01: a number
/// in a test's name.
std::string name_digits(double x, size_t min_decimals) {
  std::string s = format_double(x);
  const size_t dot = s.find('.');
  if (dot == std::string::npos) return min_decimals ? s + std::string(min_decimals, '0') : s;
  if (s.size() - dot - 1 < min_decimals) s.append(min_decimals - (s.size() - dot - 1), '0');
  return s.erase(dot, 1);
}

/// E.g. LocalAlbedo050Roulette1Vertices: the case's part of its test's name.
std::string case_label(const FurnaceCase& fc) {
  return std::string(fc.estimator == EstimatorKind::Local ? "Local" : "Forward") + "Albedo" + name_digits(fc.rho, 2) + "Roulette" +
         name_digits(fc.rr_threshold, 0) + (fc.points == FurnacePoints::Vertices ? "Vertices" : "VerticesAndProbes");
}

std::string case_name(const ::testing::TestParamInfo<FurnaceCase>& info) { return case_label(info.param); }

/// How GoogleTest shows a failing case's parameter.
void PrintTo(const FurnaceCase& fc, std::ostream* os) {
  *os << case_label(fc) << " (" << fc.file << ", " << fc.paths << " paths, seed " << fc.seed << ")";
}

test::BakedScene bake_furnace(const FurnaceCase& fc) {
  BakeParams params;
  params.order = 2;
  params.paths = fc.paths;
  params.seed = fc.seed;
  params.estimator = fc.estimator;
  params.rr_threshold = fc.rr_threshold;
  test::BakeSpec spec;
  spec.max_edge = kFurnaceMaxEdge;
  spec.voxel = fc.points == FurnacePoints::VerticesAndProbes ? kFurnaceVoxel : 0.0;
  return test::bake_file(test::source_dir() + "/scenes/furnace/" + fc.file, spec, params);
}

/// The z bound for every coefficient a bake stores, Sidak-corrected over all of them.
double family_z_bound(const FurnaceCase& fc, const test::BakedScene& b) {
  const SamplePoints& pts = *b.points;
  size_t tests = 0;
  for (size_t i = 0; i < pts.size(); ++i) tests += 3 * pts.coeff_count[i];
  const double z = test::sidak_z(kFamilyAlpha, tests);
  return fc.student_t ? test::student_bound(z, double(b.result.stats.batches - 1)) : z;
}

struct WorstDeviations {
  double vertex = 0, probe = 0, z = 0;
};

/// Every coefficient every point stores against the exact field (C_0 = 2 sqrt(pi) / (1 - rho) from
/// Le = 1, nothing above it): C_0 within the case's bound, and every coefficient within z of its
/// standard error, so that the error estimate is honest too.
void expect_exact_field(const FurnaceCase& fc, const test::BakedScene& b, double z, WorstDeviations& worst) {
  const double exact_c0 = 2.0 * std::sqrt(std::numbers::pi) / (1.0 - fc.rho);
  const SamplePoints& pts = *b.points;
  for (size_t i = 0; i < pts.size(); ++i)
    for (uint32_t k = 0; k < pts.coeff_count[i]; ++k)
      for (int c = 0; c < 3; ++c) {
        const size_t j = pts.slot(i, 0, k, c);
        const double exact = k == 0 ? exact_c0 : 0.0, got = b.result.mean[j], se = b.result.std_error[j];
        ASSERT_TRUE(std::isfinite(got)) << "point " << i;
        if (k == 0) {
          const double rel = std::abs(got / exact_c0 - 1.0);
          double& worst_rel = pts.is_probe(i) ? worst.probe : worst.vertex;
          worst_rel = std::max(worst_rel, rel);
          EXPECT_LT(rel, fc.tolerance) << (pts.is_probe(i) ? "probe " : "vertex ") << i << " at " << pts.position[i].x << " "
                                       << pts.position[i].y << " " << pts.position[i].z << ": C_0 " << got << ", exact " << exact_c0;
        }
        ASSERT_GT(se, 0.0);
        worst.z = std::max(worst.z, std::abs(got - exact) / se);
        EXPECT_LT(std::abs(got - exact), z * se) << "point " << i << " coefficient " << k << ": " << got << " +- " << se;
      }
}

/// Every point is a Lambertian vertex: it stores band 0 only and the mesh holds zeros above it; and
/// inside a closed box the outer sides never receive light, so no back copies are written.
void expect_band0_vertices_without_back_copies(const test::BakedScene& b) {
  const SamplePoints& pts = *b.points;
  for (size_t i = 0; i < pts.size(); ++i) EXPECT_EQ(pts.coeff_count[i], 1u) << "point " << i;
  for (size_t v = 0; v < b.mesh.vertex_count(); ++v)
    for (int k = 1; k < b.mesh.coeff_count(); ++k)
      for (int c = 0; c < 3; ++c) ASSERT_EQ(b.mesh.coeff(v, k, c), 0.0f);
  EXPECT_EQ(b.mesh.vertex_count(), pts.size());
}

class Furnace : public ::testing::TestWithParam<FurnaceCase> {};

}  // namespace

// Closed boxes whose every wall emits Le = 1 with albedo rho: the exact radiance is 1 / (1 - rho)
// at every point and in every direction.
TEST_P(Furnace, EveryPointSeesLeOverOneMinusRho) {
  const FurnaceCase& fc = GetParam();
  const test::BakedScene b = bake_furnace(fc);
  const double z = family_z_bound(fc, b);
  WorstDeviations worst;
  expect_exact_field(fc, b, z, worst);
  if (HasFatalFailure()) return;
  if (fc.points == FurnacePoints::Vertices) expect_band0_vertices_without_back_copies(b);
  const SamplePoints& pts = *b.points;
  std::printf("  rho %.3f: %llu paths, %.1f s, %zu vertices, %zu probes: worst C_0 deviation %.3f%% (vertices), %.3f%% (probes), "
              "bound %.0f%%; worst |z| %.2f (bound %.2f)\n",
              fc.rho, static_cast<unsigned long long>(b.result.stats.counts.paths), b.result.stats.seconds, pts.surface_count,
              pts.size() - pts.surface_count, 100 * worst.vertex, 100 * worst.probe, 100 * fc.tolerance, worst.z, z);
}

INSTANTIATE_TEST_SUITE_P(ClosedBox, Furnace, ::testing::ValuesIn(kFurnaceCases), case_name);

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
