// Sobol' points with Joe and Kuo's direction numbers, and Owen's scramble. See sobol.h.
//
// Direction numbers (Sobol' 1967; Bratley and Fox 1988): dimension d >= 1 has a primitive
// polynomial x^s + a_1 x^(s-1) + ... + a_(s-1) x + 1 over GF(2), coded as (s, a) with the bits of a
// the inner coefficients, and initial odd integers m_1..m_s (m_k < 2^k). Then v_k = m_k / 2^k and
//     m_k = 2 a_1 m_(k-1) ^ 4 a_2 m_(k-2) ^ ... ^ 2^(s-1) a_(s-1) m_(k-s+1) ^ 2^s m_(k-s) ^ m_(k-s)
// for k > s. Point i's coordinate is the XOR of the v_k for the set bits k of i. Dimension 0 is
// van der Corput's (all m_k = 1, the identity matrix). The (s, a, m) below are the first rows of
// Joe and Kuo's "new-joe-kuo-6.21201" (Joe and Kuo 2008, "Constructing Sobol sequences with better
// two-dimensional projections"): published data, checked against SciPy's generator (tests).
#include "sobol.h"

#include <array>

#include "rng.h"

namespace shbake {

namespace {

struct Polynomial {
  int s;
  uint32_t a;
  std::array<uint32_t, 6> m;
};

// Dimensions 1 to 15 (dimension 0 is van der Corput's).
constexpr std::array<Polynomial, kSobolDimensions - 1> kJoeKuo = {{
    {1, 0, {1}},
    {2, 1, {1, 3}},
    {3, 1, {1, 3, 1}},
    {3, 2, {1, 1, 1}},
    {4, 1, {1, 1, 3, 3}},
    {4, 4, {1, 3, 5, 13}},
    {5, 2, {1, 1, 5, 5, 17}},
    {5, 4, {1, 1, 5, 5, 5}},
    {5, 7, {1, 1, 7, 11, 19}},
    {5, 11, {1, 1, 5, 1, 1}},
    {5, 13, {1, 1, 1, 3, 11}},
    {5, 14, {1, 3, 5, 5, 31}},
    {6, 1, {1, 3, 3, 9, 7, 49}},
    {6, 13, {1, 1, 1, 15, 21, 21}},
    {6, 16, {1, 3, 1, 13, 27, 49}},
}};

using Matrix = std::array<uint32_t, 32>;  // v_k scaled by 2^32, k = 1..32 at [k - 1]

Matrix direction_numbers(int dim) {
  Matrix v{};
  if (dim == 0) {
    for (int k = 0; k < 32; ++k) v[k] = 1u << (31 - k);
    return v;
  }
  const Polynomial& p = kJoeKuo[dim - 1];
  std::array<uint64_t, 33> m{};  // m_k at [k], k = 1..32
  for (int k = 1; k <= 32; ++k) {
    if (k <= p.s) {
      m[k] = p.m[k - 1];
      continue;
    }
    uint64_t x = m[k - p.s] ^ (m[k - p.s] << p.s);
    for (int i = 1; i < p.s; ++i)
      if ((p.a >> (p.s - 1 - i)) & 1u) x ^= m[k - i] << i;
    m[k] = x;
  }
  // v_k = m_k / 2^k, as a 32-bit fraction: m_k << (32 - k) (m_k < 2^k, so it fits).
  for (int k = 1; k <= 32; ++k) v[k - 1] = static_cast<uint32_t>(m[k] << (32 - k));
  return v;
}

const std::array<Matrix, kSobolDimensions>& matrices() {
  static const std::array<Matrix, kSobolDimensions> all = [] {
    std::array<Matrix, kSobolDimensions> a;
    for (int d = 0; d < kSobolDimensions; ++d) a[d] = direction_numbers(d);
    return a;
  }();
  return all;
}

}  // namespace

uint32_t sobol_u32(uint64_t index, int dim) {
  const Matrix& v = matrices()[dim];
  uint32_t x = 0;
  for (int k = 0; index != 0 && k < 32; ++k, index >>= 1)
    if (index & 1u) x ^= v[k];
  return x;
}

uint32_t owen_scramble(uint32_t value, uint64_t seed) {
  // Depth t (0 = the most significant digit): the flip of digit t is a hash of the seed, t and
  // the t digits above it (already output: the scramble maps prefixes to prefixes one to one, so
  // hashing the input's prefix is the same nested permutation).
  uint32_t out = value;
  for (int t = 0; t < 32; ++t) {
    const uint32_t prefix = t == 0 ? 0u : value >> (32 - t);
    const uint64_t h = splitmix64(seed ^ splitmix64((uint64_t(t) << 32) | prefix));
    out ^= static_cast<uint32_t>(h >> 63) << (31 - t);
  }
  return out;
}

ScrambledSobol::ScrambledSobol(uint64_t seed) {
  for (int d = 0; d < kSobolDimensions; ++d) seeds_[d] = splitmix64(seed + 0x632BE59BD9B4E019ULL * uint64_t(d + 1));
}

double ScrambledSobol::sample(uint64_t index, int dim) const {
  return owen_scramble(sobol_u32(index, dim), seeds_[dim]) * (1.0 / 4294967296.0);
}

}  // namespace shbake
