// Gauss-Legendre quadrature for the tests: written here so that no test relies on the code under test.
#pragma once

#include <cmath>
#include <numbers>
#include <vector>

namespace shbake::test {

struct Rule {
  std::vector<double> x, w;
};

/// Gauss-Legendre rule with `count` nodes on [-1, 1], by Newton iteration on P_count from the
/// three-term recurrence (initial guesses cos(pi (i + 3/4) / (count + 1/2))). It integrates
/// polynomials of degree <= 2 count - 1 exactly.
inline Rule gauss_legendre(int count) {
  Rule r;
  r.x.resize(count);
  r.w.resize(count);
  for (int i = 0; i < (count + 1) / 2; ++i) {
    double z = std::cos(std::numbers::pi * (i + 0.75) / (count + 0.5));
    double dp = 1.0;
    for (int iter = 0; iter < 100; ++iter) {
      double p0 = 1.0, p1 = z;  // P_0, P_1
      for (int k = 2; k <= count; ++k) {
        const double p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      // p1 = P_count(z), p0 = P_{count-1}(z).
      dp = count * (z * p1 - p0) / (z * z - 1.0);
      const double dz = p1 / dp;
      z -= dz;
      if (std::abs(dz) < 1e-16) break;
    }
    r.x[i] = -z;
    r.x[count - 1 - i] = z;
    r.w[i] = r.w[count - 1 - i] = 2.0 / ((1.0 - z * z) * dp * dp);
  }
  return r;
}

/// Gauss-Legendre rule mapped to [a, b].
inline Rule gauss_legendre(int count, double a, double b) {
  Rule r = gauss_legendre(count);
  for (int i = 0; i < count; ++i) {
    r.x[i] = 0.5 * (a + b) + 0.5 * (b - a) * r.x[i];
    r.w[i] *= 0.5 * (b - a);
  }
  return r;
}

}  // namespace shbake::test
