// McGuire's Cornell box against Mitsuba 3's surface radiances (../shared/reference/cornell-box).
#include <gtest/gtest.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include "sh_mesh_query.h"
#include "test_util.h"

namespace shbake {

// The acceptance bound. It has to hold the reference's own error (about 0.3%), our Monte
// Carlo error and the linear interpolation across triangles of at most kMaxEdge. At kPaths the
// bake's median per-vertex standard error is about 0.8% (measured at the default 20% clamp: 0.68%
// at 40k paths, so 0.78% at 30k), so 3% is about 3.7 sigma:
// over the 24 comparisons (8 points x RGB) a false alarm has odds of about 0.5%.
// The seed is fixed, so a given build gives the same verdict every run.
constexpr double kReferenceTolerance = 0.03;
constexpr double kMaxEdge = 0.1;    // scene units (the box is about 2 wide)
constexpr uint64_t kPaths = 30000;  // about 80 s on 2 cores

TEST(Cornell, SurfaceRadianceMatchesMitsuba) {
  const std::string shared = test::shared_dir();
  if (shared.empty()) GTEST_SKIP() << "../shared is absent; this test needs its Cornell box and reference";
  const std::string scene = shared + "/scenes/cornell-box/CornellBox-Original.obj";
  std::ifstream ref_in(shared + "/reference/cornell-box/reference.json");
  ASSERT_TRUE(ref_in) << "cannot read the reference";
  const nlohmann::json ref = nlohmann::json::parse(ref_in);
  BakeParams params;
  params.order = 2;
  params.paths = kPaths;
  params.seed = 11;
  test::BakedScene b = test::bake_file(scene, kMaxEdge, params);
  const auto& items = ref.at("surface").at("items");
  ASSERT_EQ(items.size(), 8u);
  for (const auto& item : items) {
    std::array<double, 3> pos, n;
    for (int i = 0; i < 3; ++i) {
      pos[i] = item["position"][i].get<double>();
      n[i] = item["normal"][i].get<double>();
    }
    const std::array<double, 3> org = {pos[0] + 1e-3 * n[0], pos[1] + 1e-3 * n[1], pos[2] + 1e-3 * n[2]};
    const auto q = query_radiance(b.mesh, org, {-n[0], -n[1], -n[2]});
    ASSERT_TRUE(q.has_value()) << "no baked face under " << item["position"];
    for (int c = 0; c < 3; ++c) {
      const double want = item["radiance_rgb"][c].get<double>();
      const double got = q->radiance[c];
      EXPECT_NEAR(got / want, 1.0, kReferenceTolerance)
          << "at " << item["position"] << " channel " << "RGB"[c] << ": baked " << got << ", Mitsuba " << want;
    }
    std::printf("  at (%5.2f %5.2f %5.2f): baked %.4f %.4f %.4f  Mitsuba %.4f %.4f %.4f\n", pos[0], pos[1], pos[2], q->radiance[0],
                q->radiance[1], q->radiance[2], item["radiance_rgb"][0].get<double>(), item["radiance_rgb"][1].get<double>(),
                item["radiance_rgb"][2].get<double>());
  }
  std::printf("  %llu paths in %.1f s, estimated error %.3f%%, median point error %.3f%%\n",
              static_cast<unsigned long long>(b.result.stats.counts.paths), b.result.stats.seconds,
              100 * b.result.stats.relative_error, 100 * b.result.stats.point_error_median);
}

}  // namespace shbake
