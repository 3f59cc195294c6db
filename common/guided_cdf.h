// A discrete distribution's inverse CDF by a guide table: std::upper_bound's answer in about one comparison.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace shbake {

/// Inverts a nondecreasing CDF c_0 <= c_1 <= ... <= c_{n-1} (normalised: c_{n-1} = 1): index(u) is
/// the first i with c_i > u, at most n - 1, exactly what min(std::upper_bound(c, u), n - 1) gives.
/// A binary search over a few hundred entries is a chain of dependent loads; the guide table of
/// Chen and Asau (1974, "On generating random variates from an empirical distribution") stores for
/// each of n equal cells [k/n, (k+1)/n) the answer at the cell's start, so that a search starts at
/// or next to its answer: on average about one comparison per cell boundary that the entries cross.
/// The search then steps down and up until it stands on the answer, so the result is exact even
/// where rounding of u n puts u in a neighbouring cell.
class GuidedCdf {
 public:
  GuidedCdf() = default;
  explicit GuidedCdf(std::vector<double> cdf) : cdf_(std::move(cdf)), guide_(cdf_.size()) {
    for (size_t k = 0, i = 0; k < guide_.size(); ++k) {
      const double start = double(k) / double(guide_.size());
      while (i + 1 < cdf_.size() && cdf_[i] <= start) ++i;
      guide_[k] = static_cast<uint32_t>(i);
    }
  }

  size_t size() const { return cdf_.size(); }
  const std::vector<double>& cdf() const { return cdf_; }

  /// The first index whose CDF exceeds u, at most size() - 1; 0 for an empty CDF.
  size_t index(double u) const {
    if (cdf_.empty()) return 0;
    const size_t n = guide_.size();
    const double scaled = u * double(n);
    size_t i = guide_[scaled > 0 ? std::min(n - 1, static_cast<size_t>(std::min(scaled, double(n)))) : 0];
    while (i > 0 && cdf_[i - 1] > u) --i;
    while (i + 1 < cdf_.size() && cdf_[i] <= u) ++i;
    return i;
  }

 private:
  std::vector<double> cdf_;
  std::vector<uint32_t> guide_;
};

}  // namespace shbake
