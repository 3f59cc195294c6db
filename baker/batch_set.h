// A set of batch ids as sorted, disjoint ranges: which batches a partial, a checkpoint or a rank holds.
#pragma once

#include <algorithm>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace shbake {

/// Batch ids as half-open ranges [first, end), sorted and disjoint, adjacent ones joined. A plain
/// bake's batches are one range; a farm's partials each hold one; an MPI rank's are every n-th.
class BatchSet {
 public:
  using Range = std::pair<uint64_t, uint64_t>;  // [first, end)

  /// Adds the ids [first, end) (end > first).
  void add(uint64_t first, uint64_t end) {
    if (end <= first) return;
    auto it = std::lower_bound(ranges_.begin(), ranges_.end(), Range{first, 0});
    if (it != ranges_.begin() && std::prev(it)->second >= first) --it;
    uint64_t lo = first, hi = end;
    auto last = it;
    while (last != ranges_.end() && last->first <= hi) {
      lo = std::min(lo, last->first);
      hi = std::max(hi, last->second);
      ++last;
    }
    it = ranges_.erase(it, last);
    ranges_.insert(it, Range{lo, hi});
  }
  void add(uint64_t id) { add(id, id + 1); }
  void add(const BatchSet& other) {
    for (const Range& r : other.ranges_) add(r.first, r.second);
  }
  bool contains(uint64_t id) const {
    auto it = std::upper_bound(ranges_.begin(), ranges_.end(), Range{id, ~uint64_t(0)});
    return it != ranges_.begin() && std::prev(it)->second > id;
  }
  /// The ids both sets hold (empty when they are disjoint).
  BatchSet intersection(const BatchSet& other) const {
    BatchSet out;
    for (const Range& a : ranges_)
      for (const Range& b : other.ranges_) {
        const uint64_t lo = std::max(a.first, b.first), hi = std::min(a.second, b.second);
        if (lo < hi) out.add(lo, hi);
      }
    return out;
  }
  /// The ids of [0, end) the set does not hold.
  BatchSet missing(uint64_t end) const {
    BatchSet out;
    uint64_t at = 0;
    for (const Range& r : ranges_) {
      if (r.first >= end) break;
      if (r.first > at) out.add(at, r.first);
      at = std::max(at, r.second);
    }
    if (at < end) out.add(at, end);
    return out;
  }
  /// How many of the ids are below `end`.
  uint64_t count_below(uint64_t end) const {
    uint64_t n = 0;
    for (const Range& r : ranges_)
      if (r.first < end) n += std::min(r.second, end) - r.first;
    return n;
  }
  uint64_t size() const {
    uint64_t n = 0;
    for (const Range& r : ranges_) n += r.second - r.first;
    return n;
  }
  bool empty() const { return ranges_.empty(); }
  const std::vector<Range>& ranges() const { return ranges_; }
  /// As a user reads and writes them: "0-49,60,70-99" (inclusive ends), "" when empty.
  std::string to_string() const {
    std::string s;
    for (const Range& r : ranges_) {
      if (!s.empty()) s += ",";
      s += std::to_string(r.first);
      if (r.second - r.first > 1) s.append(1, '-').append(std::to_string(r.second - 1));
    }
    return s;
  }

 private:
  std::vector<Range> ranges_;
};

}  // namespace shbake
