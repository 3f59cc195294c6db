// The 1/d^2 kernel at creases: with the default remedy (clamp plus Kollig-Keller compensation) the
// variance at the Cornell box's crease vertices is finite, so their standard error falls as
// 1/sqrt(paths), and their mean agrees with the forward estimator, which has no such kernel.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "test_util.h"

namespace shbake {

namespace {

/// Vertices within `radius` of a point whose normal differs by more than 60 degrees: the box's
/// edges and corners, the blocks' edges, and the floor beside the blocks' feet.
std::vector<size_t> crease_vertices(const SamplePoints& pts, double radius) {
  std::vector<size_t> out;
  for (size_t i = 0; i < pts.surface_count; ++i)
    for (size_t j = 0; j < pts.surface_count; ++j) {
      const Vec3 d = pts.position[i] - pts.position[j];
      if (glm::dot(d, d) < radius * radius && glm::dot(pts.normal[i], pts.normal[j]) < 0.5) {
        out.push_back(i);
        break;
      }
    }
  return out;
}

double luminance_c0(const BakeResult& r, const SamplePoints& pts, size_t i) {
  return r.mean[pts.slot(i, 0, 0, 0)] + r.mean[pts.slot(i, 0, 0, 1)] + r.mean[pts.slot(i, 0, 0, 2)];
}
double luminance_se(const BakeResult& r, const SamplePoints& pts, size_t i) {
  const double a = r.std_error[pts.slot(i, 0, 0, 0)], b = r.std_error[pts.slot(i, 0, 0, 1)], c = r.std_error[pts.slot(i, 0, 0, 2)];
  return std::sqrt(a * a + b * b + c * c);  // an upper bound of the sum's; the ratio below is what matters
}

}  // namespace

TEST(Singularity, CreaseErrorFallsAsOneOverSqrtPathsAndMatchesForward) {
  const std::string scene = test::source_dir() + "/scenes/cornell-box/cornell-box.obj";
  test::BakeSpec spec;
  spec.max_edge = 100;
  BakeParams params;
  params.order = 2;
  params.seed = 31;
  params.paths = 6400;
  const test::BakedScene small = test::bake_file(scene, spec, params);
  params.paths = 4 * 6400;
  params.seed = 32;
  const test::BakedScene large = test::bake_file(scene, spec, params);
  params.estimator = EstimatorKind::Forward;
  params.paths = 1024;
  params.seed = 33;
  const test::BakedScene fwd = test::bake_file(scene, spec, params);
  const SamplePoints& pts = *small.points;
  const std::vector<size_t> crease = crease_vertices(pts, 30.0);  // mm
  ASSERT_GT(crease.size(), 50u);
  // Four times the paths: the standard error halves where the variance is finite. With infinite
  // variance the estimated spread is dominated by the largest burst seen and does not halve.
  std::vector<double> ratios;
  for (size_t i : crease) {
    const double a = luminance_se(small.result, pts, i), b = luminance_se(large.result, pts, i);
    if (a > 0 && b > 0) ratios.push_back(a / b);
  }
  ASSERT_GT(ratios.size(), crease.size() / 2);
  std::sort(ratios.begin(), ratios.end());
  const double median = ratios[ratios.size() / 2];
  // The median over ~100 vertices of a ratio of two spreads from 64 batches each: each spread has a
  // relative error of about 1/sqrt(2 * 63) = 9%, the ratio about 13%, its median over 100 vertices
  // (correlated: the same paths) a few percent. 2 within 15%.
  constexpr double kRatioTolerance = 0.15;
  EXPECT_NEAR(median, 2.0, 2.0 * kRatioTolerance) << "median standard-error ratio over " << ratios.size() << " crease vertices";
  // The mean at every crease vertex agrees with the forward estimator within the combined error
  // (Sidak over the crease vertices, family false-alarm rate 1e-3).
  const double z = test::sidak_z(1e-3, crease.size());
  double worst = 0, bias_sum = 0, bias_w = 0;
  for (size_t i : crease) {
    const double a = luminance_c0(large.result, pts, i), b = luminance_c0(fwd.result, pts, i);
    const double se = std::hypot(luminance_se(large.result, pts, i), luminance_se(fwd.result, pts, i));
    if (!(b > 0) || !(se > 0)) continue;
    worst = std::max(worst, std::abs(a - b) / se);
    EXPECT_LT(std::abs(a - b), z * se) << "crease vertex " << i << " at " << pts.position[i].x << " " << pts.position[i].y << " "
                                       << pts.position[i].z << ": local " << a << ", forward " << b << ", combined se " << se;
    bias_sum += (a - b) / (se * se);
    bias_w += b / (se * se);
  }
  std::printf("  %zu crease vertices: median se ratio %.3f for 4x the paths (expected 2); worst |z| against forward %.2f "
              "(bound %.2f); weighted mean relative difference %.3f%%; compensation share %.1f%%\n",
              crease.size(), median, worst, z, 100 * bias_sum / bias_w, 100 * large.result.stats.counts.compensation_share());
}

}  // namespace shbake
