// Fixed-point batch statistics. See exact_statistics.h.
#include "exact_statistics.h"

#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace shbake {

namespace {

// 128-bit integers: a GCC and Clang extension (both have it on 64-bit targets).
__extension__ typedef unsigned __int128 u128;
__extension__ typedef __int128 i128;

/// Multi-limb unsigned integers, least significant limb first: what the sums and the exact variance need.
template <size_t N>
using Limbs = std::array<uint64_t, N>;

/// out = a * b (schoolbook; out has na + nb limbs, zeroed here).
void multiply(const uint64_t* a, size_t na, const uint64_t* b, size_t nb, uint64_t* out) {
  for (size_t i = 0; i < na + nb; ++i) out[i] = 0;
  for (size_t i = 0; i < na; ++i) {
    uint64_t carry = 0;
    for (size_t j = 0; j < nb; ++j) {
      const u128 t = u128(a[i]) * b[j] + out[i + j] + carry;
      out[i + j] = uint64_t(t);
      carry = uint64_t(t >> 64);
    }
    out[i + nb] = carry;
  }
}

/// a += b over n limbs (modulo 2^(64 n): two's complement sums wrap as they should).
void add_limbs(uint64_t* a, const uint64_t* b, size_t n) {
  uint64_t carry = 0;
  for (size_t i = 0; i < n; ++i) {
    const u128 t = u128(a[i]) + b[i] + carry;
    a[i] = uint64_t(t);
    carry = uint64_t(t >> 64);
  }
}

/// -1, 0 or 1 as a < b, a == b or a > b (unsigned, n limbs).
int compare(const uint64_t* a, const uint64_t* b, size_t n) {
  for (size_t i = n; i-- > 0;)
    if (a[i] != b[i]) return a[i] < b[i] ? -1 : 1;
  return 0;
}

/// a -= b over n limbs (a >= b).
void subtract(uint64_t* a, const uint64_t* b, size_t n) {
  uint64_t borrow = 0;
  for (size_t i = 0; i < n; ++i) {
    const u128 t = u128(a[i]) - b[i] - borrow;
    a[i] = uint64_t(t);
    borrow = uint64_t(t >> 64) ? 1 : 0;
  }
}

/// The unsigned integer as a double, from its top 128 bits (the lower ones are far below a
/// double's precision); deterministic, within 2^-64 relative of the value.
double to_double(const uint64_t* a, size_t n) {
  size_t h = n;
  while (h > 0 && a[h - 1] == 0) --h;
  if (h == 0) return 0.0;
  if (h == 1) return double(a[0]);
  const u128 top = (u128(a[h - 1]) << 64) | a[h - 2];
  return std::ldexp(double(top), int(64 * (h - 2)));
}

/// |S| of a 192-bit two's complement sum, and whether it was negative.
Limbs<3> magnitude(const uint64_t* s, bool& negative) {
  Limbs<3> m{s[0], s[1], s[2]};
  negative = (s[2] >> 63) != 0;
  if (negative) {
    for (auto& l : m) l = ~l;
    const Limbs<3> one{1, 0, 0};
    add_limbs(m.data(), one.data(), 3);
  }
  return m;
}

}  // namespace

ExactStatistics::ExactStatistics(size_t slots, int scale_exponent) : limbs_(slots * kLimbs, 0), scale_exponent_(scale_exponent) {}

void ExactStatistics::add_slot(const uint64_t* from, uint64_t* to) {
  add_limbs(to, from, 3);
  add_limbs(to + 3, from + 3, 3);
}

void ExactStatistics::add(const std::vector<double>& x) {
  if (x.size() != slots()) throw std::invalid_argument("ExactStatistics::add: " + std::to_string(x.size()) + " values for " + std::to_string(slots()) + " slots");
  const int shift = 64 - scale_exponent_;
  // x 2^shift by one multiplication where 2^shift is a normal double (-1022 < shift < 1023): a
  // product with a power of two rounds exactly as ldexp does (once, and only below the normal
  // range), and it is not a call into libm for every slot of every batch.
  const bool exact_power = shift > -1022 && shift < 1023;
  const double factor = exact_power ? std::ldexp(1.0, shift) : 0.0;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, x.size(), 4096), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t j = r.begin(); j != r.end(); ++j) {
      const double v = exact_power ? x[j] * factor : std::ldexp(x[j], shift);
      if (!(std::fabs(v) < 0x1p104))
        throw std::overflow_error("a batch estimate (" + std::to_string(x[j]) + " at slot " + std::to_string(j) +
                                  ") is out of the exact statistics' range: 2^40 times the scale 2^" + std::to_string(scale_exponent_));
      // Round to nearest (ties to even): the one rounding of the estimate.
      // An integer-valued double below 2^63 converts exactly through int64_t, one instruction;
      // the 128-bit conversion is a call into libgcc (1% of a Sponza bake's time).
      const double r = std::nearbyint(v);
      const i128 q = std::fabs(r) < 0x1p63 ? i128(static_cast<int64_t>(r)) : i128(r);
      uint64_t* s = &limbs_[j * kLimbs];
      const Limbs<3> sq{uint64_t(q), uint64_t(u128(q) >> 64), q < 0 ? ~uint64_t(0) : 0};
      add_limbs(s, sq.data(), 3);
      // Q += round(m^2 / 2^64), m = |q| < 2^104: m^2 = m1^2 2^128 + 2 m0 m1 2^64 + m0^2.
      const u128 m = q < 0 ? u128(-q) : u128(q);
      const uint64_t m0 = uint64_t(m), m1 = uint64_t(m >> 64);
      const u128 p00 = u128(m0) * m0, p01 = u128(m0) * m1, p11 = u128(m1) * m1;
      const uint64_t r0 = uint64_t(p00);
      const u128 mid = (p00 >> 64) + 2 * p01 + (r0 >> 63);  // + the rounding: 2^63 added to r0 carries when r0 >= 2^63
      const u128 top = p11 + (mid >> 64);
      const Limbs<3> qq{uint64_t(mid), uint64_t(top), uint64_t(top >> 64)};
      add_limbs(s + 3, qq.data(), 3);
    }
  });
  ++n_;
}

void ExactStatistics::merge(const ExactStatistics& other) {
  if (other.slots() != slots() || other.scale_exponent_ != scale_exponent_)
    throw std::invalid_argument("ExactStatistics::merge: different slots or scale");
  for (size_t j = 0; j < slots(); ++j) add_slot(&other.limbs_[j * kLimbs], &limbs_[j * kLimbs]);
  n_ += other.n_;
}

double ExactStatistics::mean(size_t j, uint64_t count) const {
  if (count == 0) return 0.0;
  bool negative = false;
  const Limbs<3> m = magnitude(&limbs_[j * kLimbs], negative);
  const double v = std::ldexp(to_double(m.data(), 3), scale_exponent_ - 64) / double(count);
  return negative ? -v : v;
}

double ExactStatistics::std_error(size_t j, uint64_t count) const {
  if (count < 2) return 0.0;
  const uint64_t* s = &limbs_[j * kLimbs];
  bool negative = false;
  const Limbs<3> m = magnitude(s, negative);
  Limbs<6> s2{}, nq{};
  multiply(m.data(), 3, m.data(), 3, s2.data());
  // n Q 2^64: Q times n, one limb up.
  const uint64_t n = count;
  Limbs<4> q_times_n{};
  multiply(s + 3, 3, &n, 1, q_times_n.data());
  for (size_t i = 0; i < 4; ++i) nq[i + 1] = q_times_n[i];
  if (compare(nq.data(), s2.data(), 6) <= 0) return 0.0;
  subtract(nq.data(), s2.data(), 6);
  const double d = std::ldexp(to_double(nq.data(), 6), 2 * scale_exponent_ - 128);
  const double nd = double(count);
  return std::sqrt(d / (nd * nd * (nd - 1)));
}

}  // namespace shbake
