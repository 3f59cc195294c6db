// Running statistics of a bake's batch estimates: per slot, their mean and the standard error of that mean.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace shbake {

/// Per slot, the mean of the batch estimates x_1 .. x_n and the sum of their squared deviations
/// from it, by Welford's update: with d = x - mean_(n-1),
///     mean_n = mean_(n-1) + d / n,    M2_n = M2_(n-1) + d (x - mean_n),
/// so that the sample variance is M2 / (n - 1). Every term is a deviation, of the size of the
/// spread: sum_sq / n - mean^2 subtracts two numbers of the size of mean^2 and loses the variance
/// to round-off once the spread is below about 1e-7 of the mean (test_statistics.cpp). The bake
/// adds the batches in batch order, whatever thread ran them, so the result does not depend on the
/// thread count.
class BatchStatistics {
 public:
  explicit BatchStatistics(size_t slots) : mean_(slots, 0.0), m2_(slots, 0.0) {}
  /// Adds one batch's estimate of every slot (x.size() == slots).
  void add(const std::vector<double>& x) {
    ++n_;
    const double n = double(n_);
    for (size_t j = 0; j < x.size(); ++j) {
      const double d = x[j] - mean_[j];
      mean_[j] += d / n;
      m2_[j] += d * (x[j] - mean_[j]);
    }
  }
  uint64_t count() const { return n_; }
  double mean(size_t j) const { return mean_[j]; }
  /// Standard error of the mean of the batch estimates, sqrt(s^2 / n) with s^2 = M2 / (n - 1) the
  /// sample variance; 0 below two batches.
  double std_error(size_t j) const {
    if (n_ < 2) return 0.0;
    return std::sqrt(std::max(0.0, m2_[j]) / (double(n_ - 1) * double(n_)));
  }

 private:
  std::vector<double> mean_, m2_;
  uint64_t n_ = 0;
};

}  // namespace shbake
