// A small, fast, seedable random number generator (PCG32, O'Neill 2014) for reproducible batches.
#pragma once

#include <cstdint>

namespace shbake {

/// PCG32 (XSH RR output on a 64-bit LCG). Each bake batch seeds its own stream from (seed, batch),
/// so results do not depend on which thread ran a batch.
class Pcg32 {
 public:
  Pcg32(uint64_t seed, uint64_t stream) {
    inc_ = (stream << 1u) | 1u;
    state_ = 0;
    next_u32();
    state_ += seed;
    next_u32();
  }

  uint32_t next_u32() {
    const uint64_t old = state_;
    state_ = old * 6364136223846793005ULL + inc_;
    const uint32_t xorshifted = static_cast<uint32_t>(((old >> 18u) ^ old) >> 27u);
    const uint32_t rot = static_cast<uint32_t>(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
  }

  /// Uniform double in [0, 1), 53 random bits would need two draws; 32 are plenty here.
  double uniform() { return next_u32() * (1.0 / 4294967296.0); }

  /// Two and three draws in a fixed order, for call sites that need several at once. C++ leaves
  /// the order in which function arguments are evaluated unspecified, so `f(rng.uniform(),
  /// rng.uniform())` gives GCC and Clang builds different bakes for one seed; these are the only
  /// way shbake draws several numbers for one call. The LAST element is drawn first: that is the
  /// order GCC (right to left on x86-64) gave the argument lists they replaced, so bakes made by
  /// earlier GCC builds stay bit-identical.
  struct Draw2 { double u1, u2; };
  struct Draw3 { double u1, u2, u3; };
  Draw2 uniform2() {
    const double u2 = uniform();
    const double u1 = uniform();
    return {u1, u2};
  }
  Draw3 uniform3() {
    const double u3 = uniform();
    const double u2 = uniform();
    const double u1 = uniform();
    return {u1, u2, u3};
  }

 private:
  uint64_t state_ = 0;
  uint64_t inc_ = 1;
};

/// SplitMix64 step, used to derive well-separated seeds from (user seed, batch index).
inline uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

}  // namespace shbake
