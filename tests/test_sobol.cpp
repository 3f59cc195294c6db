// Sobol' points and Owen's scramble (baker/sobol.h): the generator against SciPy's, the net
// property the light paths rely on, and the scramble's uniformity and stratification.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "sobol.h"

namespace shbake {

// SciPy 1.10's qmc.Sobol(d=16, scramble=False) (Joe and Kuo's new-joe-kuo-6.21201, the same
// table), points 1, 100, 517 and 1023 times 2^32. SciPy emits the sequence in Gray-code order:
// its point i is point i ^ (i >> 1) of the sequence in natural order, which sobol_u32 indexes.
TEST(Sobol, MatchesSciPysJoeKuoGenerator) {
  struct Row { uint64_t i; std::array<uint32_t, 16> x; };
  const Row rows[] = {
      {1, {2147483648u, 2147483648u, 2147483648u, 2147483648u, 2147483648u, 2147483648u, 2147483648u, 2147483648u,
           2147483648u, 2147483648u, 2147483648u, 2147483648u, 2147483648u, 2147483648u, 2147483648u, 2147483648u}},
      {100, {1778384896u, 1107296256u, 3321888768u, 3120562176u, 3791650816u, 3187671040u, 100663296u, 2046820352u,
             2717908992u, 2986344448u, 1979711488u, 2919235584u, 2046820352u, 3657433088u, 1375731712u, 2113929216u}},
      {517, {3770679296u, 2688548864u, 3560964096u, 2646605824u, 2503999488u, 817889280u, 2101346304u, 2294284288u,
             12582912u, 3393191936u, 2587885568u, 1035993088u, 3468689408u, 2076180480u, 2722103296u, 3007315968u}},
      {1023, {4194304u, 3233808384u, 2629828608u, 624951296u, 801112064u, 1883242496u, 599785472u, 2654994432u,
              1480589312u, 3653238784u, 2915041280u, 155189248u, 557842432u, 2856321024u, 1556086784u, 1992294400u}},
  };
  static_assert(kSobolDimensions == 16);
  for (const Row& r : rows)
    for (int d = 0; d < kSobolDimensions; ++d) EXPECT_EQ(sobol_u32(r.i ^ (r.i >> 1), d), r.x[d]) << "point " << r.i << ", dimension " << d;
}

// Counts of the first 2^m points in the 2^m elementary intervals of shape 2^-a x 2^-(m-a).
std::vector<int> interval_counts(int m, int a, auto&& coord0, auto&& coord1) {
  std::vector<int> count(size_t(1) << m, 0);
  for (uint64_t i = 0; i < (uint64_t(1) << m); ++i) {
    const uint32_t x = coord0(i), y = coord1(i);
    const uint32_t cx = a == 0 ? 0 : x >> (32 - a), cy = m - a == 0 ? 0 : y >> (32 - (m - a));
    ++count[(size_t(cx) << (m - a)) | cy];
  }
  return count;
}

// Every 1D projection of 2^m Sobol' points is stratified (one point per interval of 2^-m), and
// dimensions 0 and 1 form a (0, m, 2)-net (one point in every 2^-a x 2^-(m-a) box): the property
// that makes the emitter's point (dimensions 0 and 1, light_path.h) stratified for every sample
// point at once.
// The scramble keeps both exactly (it permutes the intervals at every depth).
TEST(Sobol, NetPropertyHoldsBeforeAndAfterTheScramble) {
  const ScrambledSobol scrambled(42);
  auto raw = [](int d) { return [d](uint64_t i) { return sobol_u32(i, d); }; };
  auto scr = [&](int d) { return [&, d](uint64_t i) { return uint32_t(scrambled.sample(i, d) * 4294967296.0); }; };
  for (int m : {4, 8, 10}) {
    for (int d = 0; d < kSobolDimensions; ++d) {
      for (const auto& c : {interval_counts(m, m, raw(d), raw(d)), interval_counts(m, m, scr(d), scr(d))})
        EXPECT_EQ(*std::max_element(c.begin(), c.end()), 1) << "dimension " << d << ", 2^" << m << " points";
    }
    for (int a = 0; a <= m; ++a) {
      for (const auto& c : {interval_counts(m, a, raw(0), raw(1)), interval_counts(m, a, scr(0), scr(1))})
        EXPECT_EQ(*std::max_element(c.begin(), c.end()), 1) << "dimensions 0, 1: 2^" << m << " points, boxes 2^-" << a;
      // Dimensions 1 and 2 (Joe and Kuo's first polynomials) form a (1, m, 2)-net: at most two
      // points in each such box.
      const auto c = interval_counts(m, a, scr(1), scr(2));
      EXPECT_LE(*std::max_element(c.begin(), c.end()), 2) << "dimensions 1, 2: 2^" << m << " points, boxes 2^-" << a;
    }
  }
}

// Uniformity of a scrambled point over independent scrambles: the mean of point 5's coordinate
// over 20,000 seeds is 1/2 within 5 sigma (sigma = sqrt(1/12 / 20,000) = 0.0020), and its variance
// is 1/12 within 5%. An unscrambled (or badly scrambled) point would sit at one value.
TEST(Sobol, ScrambledPointIsUniform) {
  constexpr int kSeeds = 20000;
  for (int d = 0; d < kSobolDimensions; ++d) {
    double sum = 0, sum2 = 0;
    for (int s = 0; s < kSeeds; ++s) {
      const double u = ScrambledSobol(uint64_t(s)).sample(5, d);
      ASSERT_GE(u, 0.0);
      ASSERT_LT(u, 1.0);
      sum += u, sum2 += u * u;
    }
    const double mean = sum / kSeeds, var = sum2 / kSeeds - mean * mean;
    EXPECT_NEAR(mean, 0.5, 5 * std::sqrt(1.0 / 12 / kSeeds)) << "dimension " << d;
    EXPECT_NEAR(var, 1.0 / 12, 0.05 / 12) << "dimension " << d;
  }
}

}  // namespace shbake
