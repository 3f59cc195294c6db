// Sharp lobes and high orders: what a truncated SH keeps of a Phong lobe (energy, L2 error,
// ringing), measured from the closed-form zonal factors, exponents 1 to 10^4, orders up to 32.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "sh.h"

namespace shbake {

namespace {

// The stored Phong lobe (lobe_projector.h) without Ks: h(t) = (n + 2) / (2 pi) max(0, t)^n, t the
// cosine to the mirror direction. Its zonal factors g_l = (n + 2) / (n + 1) a_l(n) (sh.h); its
// reconstruction from bands 0..L along the axis is f_L(t) = sum_l g_l (2l + 1) / (4 pi) P_l(t)
// (addition theorem), and by Parseval the energy it keeps is sum_l g_l^2 (2l + 1) / (4 pi), of the
// lobe's exact  integral h^2 dw = 2 pi ((n + 2) / (2 pi))^2 / (2n + 1).
struct Truncation {
  double l2_error;    // ||f_L - h|| / ||h||
  double min_over_max;  // of f_L over the sphere: negative where it rings
  double integral;    // of f_L over the sphere, against the exact (n + 2) / (n + 1)
};

Truncation truncate(double n, int order) {
  const std::vector<double> a = cosine_power_lobe_factors(n, order);
  std::vector<long double> g(order + 1);
  long double kept = 0;
  for (int l = 0; l <= order; ++l) {
    g[l] = (n + 2.0L) / (n + 1.0L) * a[l];
    kept += g[l] * g[l] * (2 * l + 1) / (4 * std::numbers::pi_v<long double>);
  }
  const long double c = (n + 2.0L) / (2 * std::numbers::pi_v<long double>);
  const long double exact = 2 * std::numbers::pi_v<long double> * c * c / (2 * n + 1);
  Truncation t;
  t.l2_error = double(std::sqrt(std::max(0.0L, 1.0L - kept / exact)));
  // f_L on a dense set of t, by the Legendre recurrence.
  constexpr int kSamples = 40001;
  double lo = 1e300, hi = -1e300;
  for (int s = 0; s < kSamples; ++s) {
    const double x = -1.0 + 2.0 * s / (kSamples - 1);
    double p0 = 1, p1 = x, f = double(g[0]) / (4 * std::numbers::pi);
    if (order >= 1) f += double(g[1]) * 3 / (4 * std::numbers::pi) * x;
    for (int l = 2; l <= order; ++l) {
      const double p2 = ((2 * l - 1) * x * p1 - (l - 1) * p0) / l;
      f += double(g[l]) * (2 * l + 1) / (4 * std::numbers::pi) * p2;
      p0 = p1;
      p1 = p2;
    }
    lo = std::min(lo, f);
    hi = std::max(hi, f);
  }
  t.min_over_max = lo / hi;
  t.integral = double(g[0]) * (2 * std::sqrt(std::numbers::pi)) * (1 / (2 * std::sqrt(std::numbers::pi)));
  return t;
}

}  // namespace

// Projection conserves energy at any order: only band 0 integrates to non-zero over the sphere, and
// g_0 = (n + 2) / (n + 1) is exact, so the truncated lobe reflects exactly what the full one does.
TEST(Lobes, ProjectionConservesEnergyAtEveryOrder) {
  for (double n : {1.0, 10.0, 100.0, 1000.0, 10000.0})
    for (int order : {0, 2, 8, 32}) EXPECT_NEAR(truncate(n, order).integral, (n + 2) / (n + 1), 1e-12) << n << " " << order;
}

// DESIGN.md: a Phong lobe of exponent n needs about 3 sqrt(n) bands for 1% L2 error and 2.1 sqrt(n)
// for 10%. Measured here exactly; the rule is held to within 30% of the order.
TEST(Lobes, TruncationErrorFollowsTheSqrtRule) {
  for (double n : {10.0, 30.0, 100.0}) {
    int order1 = 0, order10 = 0;
    while (truncate(n, order1).l2_error > 0.01) ++order1;
    while (truncate(n, order10).l2_error > 0.10) ++order10;
    EXPECT_NEAR(order1 / std::sqrt(n), 3.0, 0.9) << "n " << n << ": " << order1 << " bands for 1%";
    EXPECT_NEAR(order10 / std::sqrt(n), 2.1, 0.63) << "n " << n << ": " << order10 << " bands for 10%";
    std::printf("  n %5.0f: %2d bands for 1%% L2 error (%.2f sqrt(n)), %2d for 10%% (%.2f sqrt(n))\n", n, order1,
                order1 / std::sqrt(n), order10, order10 / std::sqrt(n));
  }
}

// The table of docs/STABILITY.md: L2 truncation error and ringing (the most negative radiance over
// the maximum) for exponents 1 to 10^4 and orders 2 to 32. The error falls with the order at every
// exponent; the ringing is what deringing (shdering) removes.
TEST(Lobes, TruncationAndRingingTable) {
  std::printf("  | n \\ L | 2 | 4 | 8 | 16 | 32 |\n  |---|---|---|---|---|---|\n");
  for (double n : {1.0, 10.0, 100.0, 1000.0, 10000.0}) {
    std::printf("  | %.0f |", n);
    double previous = 2;
    for (int order : {2, 4, 8, 16, 32}) {
      const Truncation t = truncate(n, order);
      EXPECT_LE(t.l2_error, previous + 1e-12) << "n " << n << " order " << order;
      EXPECT_TRUE(std::isfinite(t.min_over_max));
      previous = t.l2_error;
      std::printf(" %.3g / %.3g |", t.l2_error, t.min_over_max);
    }
    std::printf("\n");
  }
}

}  // namespace shbake
