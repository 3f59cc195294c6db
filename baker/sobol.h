// Owen-scrambled Sobol' points: randomized quasi-Monte Carlo for the first dimensions of light paths.
#pragma once

#include <cstdint>

namespace shbake {

/// Dimensions the Sobol' generator holds (Joe and Kuo's direction numbers, sobol.cpp).
inline constexpr int kSobolDimensions = 16;

/// Coordinate `dim` (0 <= dim < kSobolDimensions) of point `index` of the unscrambled Sobol'
/// sequence, as a 32-bit binary fraction (the value is sobol_u32 / 2^32).
uint32_t sobol_u32(uint64_t index, int dim);

/// Owen's nested uniform scramble (Owen 1995, "Randomly permuted (t,m,s)-nets and
/// (t,s)-sequences") of a 32-bit binary fraction: the digit at every depth of the binary tree is
/// flipped by a random bit that depends on `seed` and on the digits above it only. Every scrambled
/// point is uniform on [0, 1), and the scrambled set keeps the net's stratification.
uint32_t owen_scramble(uint32_t value, uint64_t seed);

/// Points of one randomized Sobol' set: point j, coordinate d is owen_scramble(sobol(j, d),
/// seed_d), with seed_d drawn from `seed` per dimension. Independent seeds give independent
/// randomizations, so batches that each use their own stay independent, unbiased estimates, and
/// batch means still measure the error.
class ScrambledSobol {
 public:
  explicit ScrambledSobol(uint64_t seed);
  /// Coordinate `dim` of point `index`, in [0, 1).
  double sample(uint64_t index, int dim) const;

 private:
  uint64_t seeds_[kSobolDimensions];
};

}  // namespace shbake
