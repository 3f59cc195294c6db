// BatchStatistics (baker/batch_statistics.h): the mean of the batch estimates and its standard error.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "batch_statistics.h"

namespace shbake {

// Batch estimates whose spread is 1e-8 of their mean: x_b = M + d_b, M = 1e8, d_b cycling through
// -1.5, -0.5, 0.5, 1.5 (all exactly representable, as is every x_b). The exact sample variance is
// (n / 4) (2.25 + 0.25 + 0.25 + 2.25) / (n - 1), so the standard error of the mean is
// sqrt(1.25 / (n - 1)). With sum_sq / n - mean^2 both terms are ~1e16, whose spacing in a double
// is 2, so the variance (~1.3) is lost to round-off. Welford's update works on deviations of the
// spread's size; its error is the running mean's rounding (ulp(1e8) = 1.5e-8) against a spread of
// 1, a few times 1e-8 over 64 batches, hence kRelTolerance. A second slot holds d_b alone (mean 0),
// which any method gets right, and the two must agree.
TEST(BatchStatistics, StandardErrorHoldsWhenTheSpreadIsTinyAgainstTheMean) {
  constexpr double kMean = 1e8, kRelTolerance = 1e-6;
  constexpr int kBatches = 64;
  BatchStatistics s(2);
  EXPECT_EQ(s.std_error(0), 0.0);
  for (int b = 0; b < kBatches; ++b) {
    const double d = (b % 4) - 1.5;
    s.add({kMean + d, d});
  }
  ASSERT_EQ(s.count(), uint64_t(kBatches));
  const double exact = std::sqrt(1.25 / (kBatches - 1));
  EXPECT_NEAR(s.mean(0), kMean, kRelTolerance);
  EXPECT_NEAR(s.mean(1), 0.0, 1e-15);
  EXPECT_NEAR(s.std_error(1), exact, kRelTolerance * exact);
  EXPECT_NEAR(s.std_error(0), exact, kRelTolerance * exact) << "mean " << kMean << ", spread " << exact * std::sqrt(double(kBatches));
}

// Fewer than two batches have no spread to measure: the standard error is 0, the mean the batch's.
TEST(BatchStatistics, OneBatchHasNoStandardError) {
  BatchStatistics s(1);
  s.add({3.25});
  EXPECT_EQ(s.mean(0), 3.25);
  EXPECT_EQ(s.std_error(0), 0.0);
}

}  // namespace shbake
