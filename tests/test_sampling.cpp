// Tests of common/sampling.h (the power heuristic at every magnitude a pdf can take) and common/guided_cdf.h.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "guided_cdf.h"
#include "rng.h"
#include "sampling.h"

namespace shbake {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A pdf squared overflows above ~1.3e154 and underflows below ~1.5e-162; the weight must not
// notice, since it depends only on the ratio of the two densities.
TEST(Sampling, PowerHeuristicOfHugePdfs) {
  EXPECT_DOUBLE_EQ(power_heuristic(1e200, 1e200), 0.5);
  EXPECT_DOUBLE_EQ(power_heuristic(2e200, 1e200), 0.8);  // 4 / (4 + 1)
  EXPECT_DOUBLE_EQ(power_heuristic(1e200, 2e200), 0.2);
  EXPECT_DOUBLE_EQ(power_heuristic(1e300, 1e299), 1.0 / 1.01);
  EXPECT_DOUBLE_EQ(power_heuristic(1e200, 1.0), 1.0);
  EXPECT_EQ(power_heuristic(1.0, 1e200), 0.0);  // 1e-400: below the smallest double
}

TEST(Sampling, PowerHeuristicOfTinyPdfs) {
  EXPECT_DOUBLE_EQ(power_heuristic(1e-200, 1e-200), 0.5);
  EXPECT_DOUBLE_EQ(power_heuristic(3e-200, 4e-200), 9.0 / 25.0);
  EXPECT_DOUBLE_EQ(power_heuristic(4e-200, 3e-200), 16.0 / 25.0);
  EXPECT_DOUBLE_EQ(power_heuristic(1e-200, 1.0), 0.0);
  EXPECT_DOUBLE_EQ(power_heuristic(1.0, 1e-200), 1.0);
  EXPECT_DOUBLE_EQ(power_heuristic(1e-200, 1e200), 0.0);
}

// A zero density: that strategy cannot have made the sample, so it gets nothing and the other all.
TEST(Sampling, PowerHeuristicWithAZeroPdf) {
  EXPECT_EQ(power_heuristic(0.0, 0.0), 0.0);
  EXPECT_EQ(power_heuristic(0.0, 1.0), 0.0);
  EXPECT_EQ(power_heuristic(0.0, 1e-300), 0.0);
  EXPECT_EQ(power_heuristic(1.0, 0.0), 1.0);
  EXPECT_EQ(power_heuristic(1e-300, 0.0), 1.0);
  EXPECT_EQ(power_heuristic(1e300, 0.0), 1.0);
  EXPECT_EQ(power_heuristic(0.0, kInf), 0.0);
  EXPECT_EQ(power_heuristic(kInf, 0.0), 1.0);
}

// An infinite density beats any finite one; two infinite ones share the sample (the limit of
// a = b). A NaN pdf gives 0, as the squared form did, so that one bad sample cannot poison a bake.
TEST(Sampling, PowerHeuristicWithInfiniteOrNanPdfs) {
  EXPECT_EQ(power_heuristic(kInf, 1.0), 1.0);
  EXPECT_EQ(power_heuristic(kInf, 1e300), 1.0);
  EXPECT_EQ(power_heuristic(1.0, kInf), 0.0);
  EXPECT_EQ(power_heuristic(1e300, kInf), 0.0);
  EXPECT_EQ(power_heuristic(kInf, kInf), 0.5);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(power_heuristic(nan, 1.0), 0.0);
  EXPECT_EQ(power_heuristic(1.0, nan), 0.0);
  EXPECT_EQ(power_heuristic(nan, nan), 0.0);
}

// Over every pair of magnitudes, the two strategies' weights are in [0, 1] and sum to 1 (what
// keeps multiple importance sampling unbiased), and they agree with the textbook a^2 / (a^2 + b^2)
// wherever that is computable.
TEST(Sampling, PowerHeuristicWeightsSumToOneAtEveryScale) {
  const std::vector<double> pdfs = {1e-320, 1e-300, 1e-200, 3e-163, 1e-100, 1e-10, 0.3, 1.0, 7.0, 1e10, 1e100, 2e154, 1e200, 1e300, 1.7e308, kInf};
  for (double a : pdfs)
    for (double b : pdfs) {
      const double wa = power_heuristic(a, b), wb = power_heuristic(b, a);
      ASSERT_TRUE(wa >= 0.0 && wa <= 1.0) << "a = " << a << ", b = " << b << ": weight " << wa;
      EXPECT_NEAR(wa + wb, 1.0, 2e-16) << "a = " << a << ", b = " << b;
      const double a2 = a * a, b2 = b * b;
      if (std::isfinite(a2 + b2) && a2 > 1e-300 && b2 > 1e-300) {
        EXPECT_NEAR(wa, a2 / (a2 + b2), 1e-15) << "a = " << a << ", b = " << b;
      }
    }
}

// GuidedCdf::index must be exactly min(upper_bound, n - 1) for every u, since emitter sampling
// moved to it from std::upper_bound with the promise of bit-identical bakes. The CDFs are the
// hard cases: uneven steps, runs of zero probability (repeated values), one entry, values that
// fall exactly on the guide table's cell starts k/n, and u at, just below and just above every
// CDF value and cell start, plus 0, 1 and beyond. No tolerance: the indices must be equal.
TEST(GuidedCdf, IndexIsUpperBoundExactly) {
  Pcg32 rng(42, 7);
  std::vector<std::vector<double>> cdfs = {{1.0}, {0.5, 1.0}, {0.25, 0.5, 0.75, 1.0}, {0.0, 0.0, 1.0}, {0.3, 0.3, 0.3, 1.0, 1.0}};
  // Entries on the cell starts themselves, c_i = (i + 1) / n: just below one, u n can round up
  // into the next cell, whose guide entry then lies past the answer.
  for (int n : {3, 5, 6, 7, 10, 11, 13, 49, 100, 255, 256, 257}) {
    std::vector<double> c(n);
    for (int i = 0; i < n; ++i) c[i] = double(i + 1) / double(n);
    cdfs.push_back(c);
  }
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 1 + int(rng.uniform() * 300);
    std::vector<double> c(n);
    double sum = 0;
    for (int i = 0; i < n; ++i) {
      const double r = rng.uniform();
      sum += r < 0.2 ? 0.0 : r < 0.3 ? 50 * r : r;  // zero steps, large steps, ordinary ones
      c[i] = sum;
    }
    if (!(sum > 0)) continue;
    for (double& x : c) x /= sum;
    c.back() = 1.0;
    cdfs.push_back(c);
  }
  size_t checked = 0;
  for (const auto& c : cdfs) {
    const GuidedCdf g(c);
    std::vector<double> us = {0.0, 1.0, 1.5, std::nextafter(1.0, 0.0), -0.0};
    for (double x : c) us.insert(us.end(), {x, std::nextafter(x, 0.0), std::nextafter(x, 2.0)});
    for (size_t k = 0; k <= c.size(); ++k) {
      const double start = double(k) / double(c.size());
      us.insert(us.end(), {start, std::nextafter(start, 0.0), std::nextafter(start, 2.0)});
    }
    for (int r = 0; r < 100; ++r) us.push_back(rng.uniform());
    for (double u : us) {
      if (u < 0) continue;
      const size_t expected = std::min<size_t>(std::upper_bound(c.begin(), c.end(), u) - c.begin(), c.size() - 1);
      ASSERT_EQ(g.index(u), expected) << "u = " << u << " over " << c.size() << " entries";
      ++checked;
    }
  }
  EXPECT_GT(checked, 100000u);
}

}  // namespace
}  // namespace shbake
