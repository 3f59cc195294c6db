// Tests of common/sampling.h: the power heuristic at every magnitude a pdf can take.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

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

}  // namespace
}  // namespace shbake
