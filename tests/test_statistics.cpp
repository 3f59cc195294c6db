// ExactStatistics (baker/exact_statistics.h): the mean of the batch estimates and its standard error, from exact sums.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "exact_statistics.h"

namespace shbake {

// Batch estimates whose spread is 1e-8 of their mean: x_b = M + d_b, M = 1e8, d_b cycling through
// -1.5, -0.5, 0.5, 1.5. With sum_sq / n - mean^2 in doubles both terms are ~1e16, whose spacing is
// 2, so the variance (~1.3) is lost to round-off. At scale 2^0 every x_b is a multiple of 2^-64,
// so ExactStatistics holds the sums exactly and the variance is exact up to the final conversion
// to double (relative 2^-52 or so): kRelTolerance 1e-12 leaves room for that and nothing else. A
// second slot holds d_b alone (mean 0); the two must agree.
TEST(ExactStatistics, StandardErrorHoldsWhenTheSpreadIsTinyAgainstTheMean) {
  constexpr double kMean = 1e8, kRelTolerance = 1e-12;
  constexpr int kBatches = 64;
  ExactStatistics s(2, 0);
  EXPECT_EQ(s.std_error(0), 0.0);
  for (int b = 0; b < kBatches; ++b) {
    const double d = (b % 4) - 1.5;
    s.add({kMean + d, d});
  }
  ASSERT_EQ(s.count(), uint64_t(kBatches));
  const double exact = std::sqrt(1.25 / (kBatches - 1));
  EXPECT_DOUBLE_EQ(s.mean(0), kMean);
  EXPECT_EQ(s.mean(1), 0.0);
  EXPECT_NEAR(s.std_error(1), exact, kRelTolerance * exact);
  EXPECT_NEAR(s.std_error(0), exact, kRelTolerance * exact);
}

// Fewer than two batches have no spread to measure: the standard error is 0, the mean the batch's.
TEST(ExactStatistics, OneBatchHasNoStandardError) {
  ExactStatistics s(1, 3);
  s.add({-3.25});
  EXPECT_EQ(s.mean(0), -3.25);
  EXPECT_EQ(s.std_error(0), 0.0);
}

/// Heavy-tailed, signed batch estimates over many magnitudes (what a bake's slots see).
std::vector<std::vector<double>> random_batches(size_t batches, size_t slots, uint32_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<std::vector<double>> out(batches, std::vector<double>(slots));
  for (auto& b : out)
    for (size_t j = 0; j < slots; ++j) {
      const double magnitude = std::pow(10.0, double(j % 9) - 4.0);  // 1e-4 .. 1e4 by slot
      const double heavy = 1.0 / std::max(1e-6, u(rng));                // a Pareto tail
      b[j] = magnitude * (u(rng) < 0.3 ? -1.0 : 1.0) * heavy;
    }
  return out;
}

// The point of the class: the same batches in any order and any grouping (threads, ranks, farm
// partials merged in any order) give the same bits. Floating-point sums would differ in their
// last bits between these orders; exact integer sums cannot.
TEST(ExactStatistics, AnyOrderAndGroupingGivesTheSameBits) {
  constexpr size_t kSlots = 27, kBatches = 200;
  const auto batches = random_batches(kBatches, kSlots, 7);
  ExactStatistics in_order(kSlots, -2);
  for (const auto& b : batches) in_order.add(b);

  std::vector<size_t> perm(kBatches);
  for (size_t i = 0; i < kBatches; ++i) perm[i] = i;
  std::shuffle(perm.begin(), perm.end(), std::mt19937_64(3));
  std::vector<ExactStatistics> parts(3, ExactStatistics(kSlots, -2));
  for (size_t i = 0; i < kBatches; ++i) parts[perm[i] % 3].add(batches[perm[i]]);
  ExactStatistics merged(kSlots, -2);
  for (int p : {2, 0, 1}) merged.merge(parts[p]);

  ASSERT_EQ(merged.count(), in_order.count());
  EXPECT_EQ(merged.limbs(), in_order.limbs());
  for (size_t j = 0; j < kSlots; ++j) {
    EXPECT_EQ(merged.mean(j), in_order.mean(j));
    EXPECT_EQ(merged.std_error(j), in_order.std_error(j));
  }
}

// Against a two-pass computation in long double (mean first, then squared deviations: no
// cancellation). The fixed point rounds each estimate to 2^(e-64), 2^-66 here, far below a
// double's precision for these magnitudes (>= 1e-4), so the two agree to double round-off:
// kRelTolerance 1e-12 (the long double's own sums carry ~1e-16 relative over 200 terms).
TEST(ExactStatistics, AgreesWithATwoPassComputation) {
  constexpr size_t kSlots = 27, kBatches = 200;
  constexpr double kRelTolerance = 1e-12;
  const auto batches = random_batches(kBatches, kSlots, 11);
  ExactStatistics s(kSlots, -2);
  for (const auto& b : batches) s.add(b);
  for (size_t j = 0; j < kSlots; ++j) {
    long double mean = 0, m2 = 0;
    for (const auto& b : batches) mean += b[j];
    mean /= kBatches;
    for (const auto& b : batches) m2 += (b[j] - mean) * (b[j] - mean);
    const double se = double(std::sqrt(m2 / ((kBatches - 1) * (long double)kBatches)));
    EXPECT_NEAR(s.mean(j), double(mean), kRelTolerance * std::fabs(double(mean)) + 1e-300) << "slot " << j;
    EXPECT_NEAR(s.std_error(j), se, kRelTolerance * se) << "slot " << j;
  }
}

// An estimate beyond 2^40 times the scale, or not finite, cannot be held exactly: add() says so
// instead of wrapping around.
TEST(ExactStatistics, RefusesValuesOutOfRange) {
  ExactStatistics s(2, 0);
  EXPECT_NO_THROW(s.add({0x1p39, -0x1p39}));
  EXPECT_THROW(s.add({1.0, 0x1p40}), std::overflow_error);
  EXPECT_THROW(s.add({std::nan(""), 1.0}), std::overflow_error);
  ExactStatistics scaled(1, 20);  // the range moves with the scale
  EXPECT_NO_THROW(scaled.add({0x1p59}));
  EXPECT_THROW(scaled.merge(s), std::invalid_argument);
}

}  // namespace shbake
