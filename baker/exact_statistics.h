// Batch statistics that add exactly, in any order: per slot, fixed-point sums of the batch estimates and their squares.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace shbake {

/// Per slot, the mean of the batch estimates x_1 .. x_n and the standard error of that mean, from
/// sums that are exact integers, so that adding batches, or merging the statistics of disjoint
/// sets of batches (threads, MPI ranks, farm partials, a resumed bake), gives the same bits in
/// any order and grouping. Floating-point sums depend on their order; these do not.
///
/// Each estimate is rounded once, to the nearest multiple of 2^(e - 64), where 2^e is the bake's
/// scale (bake.cpp: a power of two near the scene's typical radiance): q = round(x 2^(64 - e)),
/// a signed integer below 2^104 in magnitude (|x| < 2^40 2^e; beyond it add() throws). The slot
/// holds S = sum q (192-bit two's complement) and Q = sum round(q^2 / 2^64) (192-bit unsigned),
/// so that sum x = S 2^(e-64) and sum x^2 = Q 2^(2e-64) to within that rounding. Both stay below
/// 2^191 for fewer than 2^46 batches.
///
/// The variance is computed from them without the cancellation that ruins sum_sq / n - mean^2 in
/// floating point: n (n - 1) s^2 = 2^(2e-128) (n Q 2^64 - S^2), and the bracket is evaluated in
/// exact 320-bit integer arithmetic before it becomes a double. What is left is the rounding of
/// each estimate: 2^(e-65) in the mean, and about 2^(2e-64) in a batch's square, so spreads down
/// to about 1e-10 of the typical radiance are resolved (test_statistics.cpp).
class ExactStatistics {
 public:
  /// Limbs per slot: S (3, least significant first) then Q (3).
  static constexpr size_t kLimbs = 6;
  /// add() refuses an estimate of magnitude 2^kMaxExponent times the scale or more (or not finite).
  static constexpr int kMaxExponent = 40;

  ExactStatistics(size_t slots, int scale_exponent);
  /// Adds one batch's estimate of every slot (x.size() == slots). Runs in parallel over the slots
  /// (in the caller's TBB arena). Throws std::overflow_error for a value out of range.
  void add(const std::vector<double>& x);
  /// Adds another's sums and count (the same slots and scale, else std::invalid_argument).
  void merge(const ExactStatistics& other);

  uint64_t count() const { return n_; }
  size_t slots() const { return limbs_.size() / kLimbs; }
  int scale_exponent() const { return scale_exponent_; }
  double mean(size_t j) const { return mean(j, n_); }
  /// Standard error of the mean, sqrt(s^2 / n) with s^2 the sample variance; 0 below two batches.
  double std_error(size_t j) const { return std_error(j, n_); }
  /// The same for a slot that took part in only `count` of the batches (count <= count()): the
  /// others added exactly 0 to it, so its sums are those of its own batches (a point that stopped
  /// taking light paths: BakeParams::point_target_error).
  double mean(size_t j, uint64_t count) const;
  double std_error(size_t j, uint64_t count) const;

  /// The raw sums, kLimbs per slot, for files and messages (partial_file.h, the MPI reduction).
  const std::vector<uint64_t>& limbs() const { return limbs_; }
  std::vector<uint64_t>& mutable_limbs() { return limbs_; }
  void set_count(uint64_t n) { n_ = n; }

  /// Adds one slot's raw sums into another's (what merge() does per slot; the MPI reduction's op).
  static void add_slot(const uint64_t* from, uint64_t* to);

 private:
  std::vector<uint64_t> limbs_;
  uint64_t n_ = 0;
  int scale_exponent_ = 0;
};

}  // namespace shbake
