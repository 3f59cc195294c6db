// NodeDensity, the balance weights' estimate of the light paths' node density, against nodes of a
// known density on a cube.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "node_density.h"
#include "rng.h"

namespace shbake {

namespace {

/// The unit cube's six faces, wound so that their normals point inward.
Scene inward_cube() {
  Scene s;
  for (int i = 0; i < 8; ++i) s.positions.push_back(Vec3(i & 1, (i >> 1) & 1, (i >> 2) & 1));
  // Each face as two triangles (a, b, c), (a, c, d) with (b - a) x (d - a) pointing inward.
  const int faces[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1}, {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
  for (const auto& f : faces) {
    s.triangles.push_back({uint32_t(f[0]), uint32_t(f[1]), uint32_t(f[2])});
    s.triangles.push_back({uint32_t(f[0]), uint32_t(f[2]), uint32_t(f[3])});
  }
  for (const Vec3& p : s.positions) s.bounds.extend(p);
  return s;
}

/// A point uniform over the cube's surface (by area) and its inward unit normal.
NodePlace uniform_on_cube(const Scene& s, Pcg32& rng) {
  const size_t t = std::min<size_t>(11, size_t(rng.uniform() * 12));
  const auto& tri = s.triangles[t];
  double u = rng.uniform();
  double v = rng.uniform();
  if (u + v > 1) u = 1 - u, v = 1 - v;
  const Vec3 p = s.positions[tri[0]] + u * (s.positions[tri[1]] - s.positions[tri[0]]) + v * (s.positions[tri[2]] - s.positions[tri[0]]);
  return {p, glm::normalize(s.triangle_cross(t))};
}

}  // namespace

// Nodes uniform over the cube's inner sides at a known density rho: the estimate (N + 1) / (P (A +
// A0)) has the mean rho (n + 1) / (n + 2) in a cell of n = rho P A expected nodes, since A0 = 1 /
// (P mean) and the mean over both sides is rho / 2 (the prior pulls toward it). Averaged over the
// inner surface it must be that within 2.5%: a cell's count is Poisson, n about 28, a relative
// spread of 19% per cell, and the average over about 1,000 cells has 0.6%, so 2.5% is 4 standard
// errors. Every cell within a factor 2.5 of rho (4.5 standard deviations of a cell's count); the
// outer sides, which hold no node, at most a tenth of it; a point off every surface the mean.
TEST(NodeDensity, UniformNodesOnACubeGiveTheirDensity) {
  const Scene cube = inward_cube();
  constexpr uint64_t kPaths = 1000;
  constexpr int kNodes = 1 << 15;
  Pcg32 rng(11, 3);
  std::vector<NodePlace> nodes;
  for (int k = 0; k < kNodes; ++k) nodes.push_back(uniform_on_cube(cube, rng));
  const NodeDensity d(cube, nodes, kPaths);
  ASSERT_TRUE(d.valid());
  const double exact = double(kNodes) / (double(kPaths) * 6.0);  // on the inner sides
  EXPECT_NEAR(d.mean(), exact / 2, 1e-12 * exact);               // over both sides
  double sum = 0, lo = 1e300, hi = 0, outer = 0;
  constexpr int kProbes = 20000;
  for (int k = 0; k < kProbes; ++k) {
    const NodePlace q = uniform_on_cube(cube, rng);
    const double r = d.at(q.position, q.normal);
    sum += r, lo = std::min(lo, r), hi = std::max(hi, r);
    outer = std::max(outer, d.at(q.position, -q.normal));
  }
  const double mean = sum / kProbes;
  const double n = exact * double(kPaths) * d.cell_size() * d.cell_size();
  EXPECT_NEAR(mean / exact, (n + 1) / (n + 2), 0.025) << d.cells() << " cells of edge " << d.cell_size();
  EXPECT_GT(lo, exact / 2.5);
  EXPECT_LT(hi, exact * 2.5);
  EXPECT_LT(outer, exact / 10);
  EXPECT_DOUBLE_EQ(d.at(Vec3(0.5, 0.5, 0.5), Vec3(0, 0, 1)), d.mean());
  std::printf("  %zu cells of edge %.3f: inner sides' mean %.4f of the exact density (expected %.4f; range %.2f to %.2f), outer at most %.4f\n",
              d.cells(), d.cell_size(), mean / exact, (n + 1) / (n + 2), lo / exact, hi / exact, outer / exact);
}

// Nothing to estimate from: no nodes, or no paths.
TEST(NodeDensity, NoNodesIsInvalid) {
  const Scene cube = inward_cube();
  EXPECT_FALSE(NodeDensity(cube, {}, 100).valid());
  EXPECT_FALSE(NodeDensity(cube, {{Vec3(0.5, 0.5, 0.0), Vec3(0, 0, 1)}}, 0).valid());
}

}  // namespace shbake
