// Tests of the real spherical-harmonic basis (common/sh.h) against the convention of DESIGN.md:
// orthonormality by exact quadrature, closed forms for l <= 3, an independent evaluation through
// libstdc++'s std::sph_legendre for every supported band, the projection of a constant, the zonal
// lobe factors against direct integration, and the argument checks.
#include <gtest/gtest.h>

#include "quadrature.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "rng.h"
#include "sh.h"
#include "test_constants.h"

namespace shbake {
namespace {

using test::kPi;

// ---------------------------------------------------------------------------------------------
// Quadrature helpers, written here so that nothing in the test relies on the code under test.

using test::Rule;
using test::gauss_legendre;

/// Legendre polynomial P_l(t) by the Bonnet recurrence.
double legendre(int l, double t) {
  if (l == 0) return 1.0;
  double p0 = 1.0, p1 = t;
  for (int k = 2; k <= l; ++k) {
    const double p2 = ((2.0 * k - 1.0) * t * p1 - (k - 1.0) * p0) / k;
    p0 = p1;
    p1 = p2;
  }
  return p1;
}

/// A product rule on the sphere: Gauss-Legendre in z = cos(theta) times uniform phi. With
/// nz nodes it is exact for polynomials in z of degree <= 2 nz - 1, and the uniform rule with
/// nphi points is exact for trigonometric polynomials in phi of degree < nphi.
struct SphereRule {
  std::vector<std::array<double, 3>> dir;
  std::vector<double> w;
};

SphereRule sphere_rule(int nz, int nphi) {
  const Rule gz = gauss_legendre(nz);
  SphereRule s;
  for (int i = 0; i < nz; ++i) {
    const double z = gz.x[i], r = std::sqrt(std::max(0.0, 1.0 - z * z));
    for (int j = 0; j < nphi; ++j) {
      const double phi = 2.0 * kPi * (j + 0.5) / nphi;  // offset: no node on the x axis
      s.dir.push_back({r * std::cos(phi), r * std::sin(phi), z});
      s.w.push_back(gz.w[i] * 2.0 * kPi / nphi);
    }
  }
  return s;
}

/// Exact rule for the product of two band-<=L functions (polynomials of degree <= 2L in x, y, z):
/// L + 2 nodes in z (exact to degree 2L + 3) and 2L + 2 in phi (exact to frequency 2L + 1).
SphereRule exact_rule_for_order(int order) { return sphere_rule(order + 2, 2 * order + 2); }

std::array<double, 3> random_direction(Pcg32& rng) {
  const double z = 1.0 - 2.0 * rng.uniform();
  const double phi = 2.0 * kPi * rng.uniform();
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  return {r * std::cos(phi), r * std::sin(phi), z};
}

std::string sci(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

/// Dot product of two contiguous rows with four independent accumulators (a plain loop is
/// latency-bound: the compiler may not reorder a floating-point reduction).
double dot_rows(const double* a, const double* b, size_t n) {
  double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
  size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    s0 += a[i] * b[i];
    s1 += a[i + 1] * b[i + 1];
    s2 += a[i + 2] * b[i + 2];
    s3 += a[i + 3] * b[i + 3];
  }
  for (; i < n; ++i) s0 += a[i] * b[i];
  return (s0 + s1) + (s2 + s3);
}

/// Y_k at every node of the rule, stored basis-function major: table[k * nodes + p].
struct BasisTable {
  int count = 0;
  size_t nodes = 0;
  std::vector<double> y, wy;  // Y_k(p) and w_p Y_k(p)
};

BasisTable tabulate(int order, const SphereRule& rule) {
  BasisTable t;
  t.count = sh_count(order);
  t.nodes = rule.w.size();
  t.y.assign(size_t(t.count) * t.nodes, 0.0);
  t.wy.assign(size_t(t.count) * t.nodes, 0.0);
  std::vector<double> v(t.count);
  for (size_t p = 0; p < t.nodes; ++p) {
    sh_eval(order, rule.dir[p][0], rule.dir[p][1], rule.dir[p][2], v);
    for (int k = 0; k < t.count; ++k) {
      t.y[size_t(k) * t.nodes + p] = v[k];
      t.wy[size_t(k) * t.nodes + p] = rule.w[p] * v[k];
    }
  }
  return t;
}

double gram(const BasisTable& t, int i, int j) {
  return dot_rows(&t.y[size_t(i) * t.nodes], &t.wy[size_t(j) * t.nodes], t.nodes);
}

// Tolerance of a Gram-matrix entry computed by an exact rule: each entry sums a few thousand
// products of O(1)..O(10) values in double, so the rounding is ~1e-13; 1e-10 leaves room for the
// recurrence's own rounding at l = 64 while still catching any wrong coefficient (which is O(1e-3+)).
constexpr double kGramTol = 1e-10;

// ---------------------------------------------------------------------------------------------

TEST(ShQuadrature, GaussLegendreRuleIsExactForItsDegree) {
  // Sanity check of the helper that every other test leans on.
  for (int count : {1, 2, 5, 34, 66, 600}) {
    const Rule r = gauss_legendre(count);
    for (int d = 0; d <= 2 * count - 1; d += (count > 50 ? 7 : 1)) {
      double s = 0;
      for (int i = 0; i < count; ++i) s += r.w[i] * std::pow(r.x[i], d);
      const double exact = (d % 2) ? 0.0 : 2.0 / (d + 1.0);
      EXPECT_NEAR(s, exact, 1e-13) << "count " << count << " degree " << d;
    }
  }
}

TEST(ShIndexing, IndexBandAndCountAgree) {
  EXPECT_EQ(sh_count(0), 1);
  EXPECT_EQ(sh_count(kMaxShOrder), (kMaxShOrder + 1) * (kMaxShOrder + 1));
  int k = 0;
  for (int l = 0; l <= kMaxShOrder; ++l)
    for (int m = -l; m <= l; ++m, ++k) {
      ASSERT_EQ(sh_index(l, m), k);
      ASSERT_EQ(sh_band(k), l);
    }
  EXPECT_EQ(k, sh_count(kMaxShOrder));
}

TEST(ShOrthonormality, FullGramMatrixUpToOrder16) {
  // Every pair for order 8 and order 16 (each band <= 16 is checked against every other).
  for (int order : {8, 16}) {
    const BasisTable t = tabulate(order, exact_rule_for_order(order));
    double worst = 0;
    for (int i = 0; i < t.count; ++i)
      for (int j = i; j < t.count; ++j) {
        const double g = gram(t, i, j) - (i == j ? 1.0 : 0.0);
        worst = std::max(worst, std::abs(g));
        ASSERT_LE(std::abs(g), kGramTol) << "order " << order << " (" << sh_band(i) << "," << i - sh_index(sh_band(i), 0)
                                         << ") x (" << sh_band(j) << "," << j - sh_index(sh_band(j), 0) << ")";
      }
    RecordProperty("worst_gram_error_order_" + std::to_string(order), sci(worst));
  }
}

TEST(ShOrthonormality, EveryBandUpToOrder32) {
  // Order 32: all 1089 norms, every pair with the same |m| (the pairs whose orthogonality rests on
  // the Legendre functions rather than on the phi integral), and a random sample of the other pairs.
  constexpr int kOrder = 32;
  const BasisTable t = tabulate(kOrder, exact_rule_for_order(kOrder));
  auto lm = [](int k) {
    const int l = sh_band(k);
    return std::pair<int, int>(l, k - sh_index(l, 0));
  };
  size_t checked = 0;
  for (int i = 0; i < t.count; ++i)
    for (int j = i; j < t.count; ++j) {
      if (std::abs(lm(i).second) != std::abs(lm(j).second)) continue;
      const double g = gram(t, i, j) - (i == j ? 1.0 : 0.0);
      ++checked;
      ASSERT_LE(std::abs(g), kGramTol) << "(" << lm(i).first << "," << lm(i).second << ") x (" << lm(j).first << ","
                                       << lm(j).second << ")";
    }
  Pcg32 rng(32, 1);
  const size_t same_m_pairs = checked;
  constexpr int kRandomPairs = 20000;
  for (int s = 0; s < kRandomPairs; ++s) {
    const int i = int(rng.next_u32() % t.count), j = int(rng.next_u32() % t.count);
    const double g = gram(t, i, j) - (i == j ? 1.0 : 0.0);
    ++checked;
    ASSERT_LE(std::abs(g), kGramTol) << "(" << lm(i).first << "," << lm(i).second << ") x (" << lm(j).first << ","
                                     << lm(j).second << ")";
  }
  EXPECT_GT(same_m_pairs, 20000u);  // 23969 pairs with equal |m| at order 32
  EXPECT_EQ(checked, same_m_pairs + kRandomPairs);
}

TEST(ShOrthonormality, NormsAndNeighboursAtMaxOrder) {
  // Order 64 (kMaxShOrder): every norm, and each Y_lm against Y_{l+1,m}, Y_{l+2,m} and Y_{l,-m},
  // accumulated point by point (a 4225 x 8580 table would be 290 MB).
  constexpr int kOrder = kMaxShOrder;
  const SphereRule rule = exact_rule_for_order(kOrder);
  const int count = sh_count(kOrder);
  std::vector<double> norm(count, 0.0), next1(count, 0.0), next2(count, 0.0), mirror(count, 0.0), v(count);
  for (size_t p = 0; p < rule.w.size(); ++p) {
    sh_eval(kOrder, rule.dir[p][0], rule.dir[p][1], rule.dir[p][2], v);
    const double w = rule.w[p];
    for (int l = 0; l <= kOrder; ++l)
      for (int m = -l; m <= l; ++m) {
        const int k = sh_index(l, m);
        norm[k] += w * v[k] * v[k];
        if (l + 1 <= kOrder) next1[k] += w * v[k] * v[sh_index(l + 1, m)];
        if (l + 2 <= kOrder) next2[k] += w * v[k] * v[sh_index(l + 2, m)];
        mirror[k] += w * v[k] * v[sh_index(l, -m)];
      }
  }
  for (int l = 0; l <= kOrder; ++l)
    for (int m = -l; m <= l; ++m) {
      const int k = sh_index(l, m);
      ASSERT_NEAR(norm[k], 1.0, kGramTol) << "norm of (" << l << "," << m << ")";
      ASSERT_NEAR(next1[k], 0.0, kGramTol) << "(" << l << "," << m << ") x (" << l + 1 << "," << m << ")";
      ASSERT_NEAR(next2[k], 0.0, kGramTol) << "(" << l << "," << m << ") x (" << l + 2 << "," << m << ")";
      if (m != 0) {
        ASSERT_NEAR(mirror[k], 0.0, kGramTol) << "(" << l << "," << m << ") x (" << l << "," << -m << ")";
      }
    }
}

// ---------------------------------------------------------------------------------------------

/// The real basis for l <= 3 written out (no Condon-Shortley phase; m < 0 ~ sin(|m| phi)).
std::array<double, 16> closed_form_l3(double x, double y, double z) {
  const double c1 = std::sqrt(3.0 / (4.0 * kPi));
  const double c2a = 0.5 * std::sqrt(15.0 / kPi), c2b = 0.25 * std::sqrt(5.0 / kPi), c2c = 0.25 * std::sqrt(15.0 / kPi);
  const double c3a = 0.25 * std::sqrt(35.0 / (2.0 * kPi)), c3b = 0.5 * std::sqrt(105.0 / kPi);
  const double c3c = 0.25 * std::sqrt(21.0 / (2.0 * kPi)), c3d = 0.25 * std::sqrt(7.0 / kPi);
  const double c3e = 0.25 * std::sqrt(105.0 / kPi);
  return {
      0.5 / std::sqrt(kPi),                  // Y_0,0
      c1 * y,                                // Y_1,-1
      c1 * z,                                // Y_1,0
      c1 * x,                                // Y_1,1
      c2a * x * y,                           // Y_2,-2
      c2a * y * z,                           // Y_2,-1
      c2b * (3.0 * z * z - 1.0),             // Y_2,0
      c2a * x * z,                           // Y_2,1
      c2c * (x * x - y * y),                 // Y_2,2
      c3a * y * (3.0 * x * x - y * y),       // Y_3,-3
      c3b * x * y * z,                       // Y_3,-2
      c3c * y * (5.0 * z * z - 1.0),         // Y_3,-1
      c3d * (5.0 * z * z * z - 3.0 * z),     // Y_3,0
      c3c * x * (5.0 * z * z - 1.0),         // Y_3,1
      c3e * (x * x - y * y) * z,             // Y_3,2
      c3a * x * (x * x - 3.0 * y * y),       // Y_3,3
  };
}

// Closed forms and recurrence are both a handful of flops from the same unit vector: agreement to
// a few ulp of O(1) values is expected; 1e-14 absolute is ~50 ulp.
constexpr double kClosedFormTol = 1e-14;

TEST(ShClosedForm, BandsUpToThreeMatchTheConvention) {
  EXPECT_NEAR(kY00, 0.5 / std::sqrt(kPi), 1e-17);
  std::vector<std::array<double, 3>> dirs = {{0, 0, 1}, {0, 0, -1}, {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}};
  Pcg32 rng(3, 3);
  for (int i = 0; i < 2000; ++i) dirs.push_back(random_direction(rng));
  for (const auto& d : dirs) {
    const std::vector<double> y = sh_eval(3, d[0], d[1], d[2]);
    ASSERT_EQ(y.size(), 16u);
    const std::array<double, 16> ref = closed_form_l3(d[0], d[1], d[2]);
    for (int k = 0; k < 16; ++k)
      ASSERT_NEAR(y[k], ref[k], kClosedFormTol) << "k " << k << " at (" << d[0] << ", " << d[1] << ", " << d[2] << ")";
  }
  // The design's headline values, literally: +x, +y, +z pick Y_1,1, Y_1,-1, Y_1,0.
  const double c = std::sqrt(3.0 / (4.0 * kPi));
  EXPECT_NEAR(sh_eval(1, 1, 0, 0)[sh_index(1, 1)], c, kClosedFormTol);
  EXPECT_NEAR(sh_eval(1, 0, 1, 0)[sh_index(1, -1)], c, kClosedFormTol);
  EXPECT_NEAR(sh_eval(1, 0, 0, 1)[sh_index(1, 0)], c, kClosedFormTol);
}

// ---------------------------------------------------------------------------------------------

// Independent evaluation, error relative to the band scale sqrt((2l + 1) / (4 pi)) (~2.3 at l = 64).
// Measured worst: 8.6e-13 at l = 64, m = 1, theta = 1e-3, and there it is libstdc++ that is off
// (its value is 1.9e-11 low relative to the exact one; ours agrees to 1e-16, see the exact-reference
// test below); elsewhere ~1e-14. 1e-11 leaves margin for that while any convention or coefficient
// error is O(1e-3) or more.
constexpr double kIndependentTol = 1e-11;

TEST(ShIndependent, MatchesStdSphLegendreForEveryBand) {
  Pcg32 rng(64, 7);
  std::vector<std::array<double, 3>> dirs;
  for (int i = 0; i < 150; ++i) dirs.push_back(random_direction(rng));
  // Near (not at) the poles and the equator too.
  dirs.push_back({std::sin(1e-3), 0.0, std::cos(1e-3)});
  dirs.push_back({0.0, -std::sin(2e-3), -std::cos(2e-3)});
  dirs.push_back({std::cos(0.3), std::sin(0.3), 0.0});
  double worst = 0;
  for (const auto& d : dirs) {
    const std::vector<double> y = sh_eval(kMaxShOrder, d[0], d[1], d[2]);
    const double theta = std::atan2(std::hypot(d[0], d[1]), d[2]);
    const double phi = std::atan2(d[1], d[0]);
    for (int l = 0; l <= kMaxShOrder; ++l) {
      const double scale = std::sqrt((2.0 * l + 1.0) / (4.0 * kPi));
      for (int am = 0; am <= l; ++am) {
        // sph_legendre includes the Condon-Shortley phase (-1)^m; the convention has none.
        const double cs = (am % 2) ? -1.0 : 1.0;
        const double p = cs * std::sph_legendre(unsigned(l), unsigned(am), theta);
        if (am == 0) {
          const double err = std::abs(y[sh_index(l, 0)] - p);
          worst = std::max(worst, err / scale);
          ASSERT_LE(err, kIndependentTol * scale) << "(" << l << ",0)";
        } else {
          const double pos = std::numbers::sqrt2 * p * std::cos(am * phi);
          const double neg = std::numbers::sqrt2 * p * std::sin(am * phi);
          const double e1 = std::abs(y[sh_index(l, am)] - pos), e2 = std::abs(y[sh_index(l, -am)] - neg);
          worst = std::max({worst, e1 / scale, e2 / scale});
          ASSERT_LE(e1, kIndependentTol * scale) << "(" << l << "," << am << ") theta " << theta << " phi " << phi;
          ASSERT_LE(e2, kIndependentTol * scale) << "(" << l << "," << -am << ") theta " << theta << " phi " << phi;
        }
      }
    }
  }
  RecordProperty("worst_relative_to_band_scale", sci(worst));
}

TEST(ShIndependent, LowerOrdersArePrefixesOfMaxOrder) {
  // The table for order L must be the first (L + 1)^2 entries of the order-64 table.
  Pcg32 rng(5, 5);
  for (int i = 0; i < 20; ++i) {
    const auto d = random_direction(rng);
    const std::vector<double> full = sh_eval(kMaxShOrder, d[0], d[1], d[2]);
    for (int order = 0; order < kMaxShOrder; order += 7) {
      const std::vector<double> part = sh_eval(order, d[0], d[1], d[2]);
      for (int k = 0; k < sh_count(order); ++k) ASSERT_EQ(part[k], full[k]) << "order " << order << " k " << k;
    }
  }
}

// Reference values computed exactly (Python fractions: d^|m| P_l / dz^|m| from Rodrigues' formula,
// evaluated at the very doubles below, times Re or Im of (x + i y)^|m|, then sqrt(2) N_l|m| at 50
// digits): Y_lm = sqrt(2) N_l|m| P_l^(|m|)(z) Re/Im (x + i y)^|m|, the convention's polynomial form.
struct ExactValue {
  int l, m;
  double x, y, z, value;
};
constexpr ExactValue kExactValues[] = {
    {64, 0, 0.36, 0.48, 0.8, -0.40782152373948880717},
    {64, 1, 0.36, 0.48, 0.8, 0.039160766821980764123},
    {64, -1, 0.36, 0.48, 0.8, 0.05221435576264101883},
    {64, 7, 0.36, 0.48, 0.8, 0.21575253791087148435},
    {64, -32, 0.36, 0.48, 0.8, 0.55718134815677190725},
    {64, 64, 0.36, 0.48, 0.8, -7.1698012180111481694e-15},
    {64, -63, 0.36, 0.48, 0.8, 1.0972620710331877348e-13},
    {33, 20, 0.36, 0.48, 0.8, 0.55324181376834060192},
    {50, -49, 0.36, 0.48, 0.8, 1.2108475725465039007e-10},
    {10, 3, 0.36, 0.48, 0.8, 0.14493799942413632292},
    {64, 0, 0.0009999998333333417, 0.0, 0.9999995000000417, 3.2006496605685261023},
    {64, 1, 0.0009999998333333417, 0.0, 0.9999995000000417, 0.14604805381916282233},
    {64, -1, 0.0009999998333333417, 0.0, 0.9999995000000417, 0.0},
    {64, 7, 0.0009999998333333417, 0.0, 0.9999995000000417, 3.2171262539257201679e-14},
    {64, -32, 0.0009999998333333417, 0.0, 0.9999995000000417, 0.0},
    {64, 64, 0.0009999998333333417, 0.0, 0.9999995000000417, 1.2021086312438412508e-192},
    {64, -63, 0.0009999998333333417, 0.0, 0.9999995000000417, 0.0},
    {33, 20, 0.0009999998333333417, 0.0, 0.9999995000000417, 1.0605712073575845401e-54},
    {50, -49, 0.0009999998333333417, 0.0, 0.9999995000000417, 0.0},
    {10, 3, 0.0009999998333333417, 0.0, 0.9999995000000417, 4.2335090117739538867e-8},
    {64, 0, 0.6, 0.0, -0.8, -0.40782152373948880717},
    {64, 1, 0.6, 0.0, -0.8, -0.065267944703301273538},
    {64, -1, 0.6, 0.0, -0.8, 0.0},
    {64, 7, 0.6, 0.0, -0.8, -0.22049981063389498993},
    {64, -32, 0.6, 0.0, -0.8, 0.0},
    {64, 64, 0.6, 0.0, -0.8, 7.6142717487701034795e-15},
    {64, -63, 0.6, 0.0, -0.8, 0.0},
    {33, 20, 0.6, 0.0, -0.8, -0.57976549852279222192},
    {50, -49, 0.6, 0.0, -0.8, 0.0},
    {10, 3, 0.6, 0.0, -0.8, 0.15484828998305162705},
    {64, 0, -0.48, 0.6, -0.64, 0.24919789135697153153},
    {64, 1, -0.48, 0.6, -0.64, -0.23193251719034804145},
    {64, -1, -0.48, 0.6, -0.64, 0.28991564648793505181},
    {64, 7, -0.48, 0.6, -0.64, 0.24606624627461608879},
    {64, -32, -0.48, 0.6, -0.64, 0.22711368687137525022},
    {64, 64, -0.48, 0.6, -0.64, 3.9827511779133338396e-8},
    {64, -63, -0.48, 0.6, -0.64, 5.2207137120806858373e-8},
    {33, 20, -0.48, 0.6, -0.64, 0.36857194666046243878},
    {50, -49, -0.48, 0.6, -0.64, 1.3513745699970530392e-6},
    {10, 3, -0.48, 0.6, -0.64, 0.29182011535286310675},
};

// Against exact values: only the recurrence's own rounding, ~l ulp of the band scale; 1e-13.
constexpr double kExactRefTol = 1e-13;

TEST(ShIndependent, MatchesExactRationalReference) {
  for (const ExactValue& e : kExactValues) {
    const std::vector<double> y = sh_eval(e.l, e.x, e.y, e.z);
    const double scale = std::sqrt((2.0 * e.l + 1.0) / (4.0 * kPi));
    EXPECT_NEAR(y[sh_index(e.l, e.m)], e.value, kExactRefTol * scale)
        << "(" << e.l << "," << e.m << ") at (" << e.x << ", " << e.y << ", " << e.z << ")";
  }
}

// ---------------------------------------------------------------------------------------------

// Projection by an exact rule: rounding of ~1e3-term sums of O(1) values.
constexpr double kProjectionTol = 1e-12;

TEST(ShProjection, ConstantRadianceHasOnlyTheDcTerm) {
  constexpr double kRadiance = 1.7;
  for (int order : {4, 32}) {
    const SphereRule rule = exact_rule_for_order(order);
    std::vector<double> c(sh_count(order), 0.0), v(sh_count(order));
    for (size_t p = 0; p < rule.w.size(); ++p) {
      sh_eval(order, rule.dir[p][0], rule.dir[p][1], rule.dir[p][2], v);
      for (size_t k = 0; k < c.size(); ++k) c[k] += rule.w[p] * kRadiance * v[k];
    }
    EXPECT_NEAR(c[0], 2.0 * std::sqrt(kPi) * kRadiance, kProjectionTol);
    for (size_t k = 1; k < c.size(); ++k) ASSERT_NEAR(c[k], 0.0, kProjectionTol) << "order " << order << " k " << k;
  }
}

// ---------------------------------------------------------------------------------------------

// a_l by a 600-node Gauss-Legendre rule on [0, 1]: exact for t^n P_l(t) up to degree 1199
// (n <= 1000, l <= 32), so only rounding is left: ~1e-15 per term, ~1e-13 summed; 1e-12 absolute
// plus 1e-10 relative for the recurrence's product of up to 16 ratios.
constexpr double kLobeAbsTol = 1e-12;
constexpr double kLobeRelTol = 1e-10;

TEST(ShLobe, CosinePowerFactorsMatchFunkHeckeIntegral) {
  constexpr int kOrder = 32;
  const Rule r = gauss_legendre(600, 0.0, 1.0);
  for (int n : {1, 10, 100, 1000}) {
    const std::vector<double> a = cosine_power_lobe_factors(double(n), kOrder);
    ASSERT_EQ(a.size(), size_t(kOrder + 1));
    for (int l = 0; l <= kOrder; ++l) {
      double q = 0;
      for (size_t i = 0; i < r.x.size(); ++i) {
        const double h = (n + 1.0) / (2.0 * kPi) * std::pow(r.x[i], n);  // h(t) = 0 for t < 0
        q += r.w[i] * h * legendre(l, r.x[i]);
      }
      q *= 2.0 * kPi;
      EXPECT_NEAR(a[l], q, kLobeAbsTol + kLobeRelTol * std::abs(q)) << "n " << n << " l " << l;
    }
    EXPECT_NEAR(a[0], 1.0, kLobeAbsTol) << "the lobe is normalised";
  }
}

// The odd bands of an odd-integer Phong lobe vanish above its exponent, exactly (the quadrature
// above finds |a_l| < 1e-12 for them), so a reader may skip them: even_bands_above says where.
TEST(ShLobe, EvenBandsAboveFindsExactZeros) {
  constexpr int kOrder = 8;
  // n odd: the odd bands above n vanish, so from n + 1 (at least 2) on only even bands count.
  EXPECT_EQ(even_bands_above(cosine_power_lobe_factors(1, kOrder)), 2);
  EXPECT_EQ(even_bands_above(cosine_power_lobe_factors(3, kOrder)), 4);
  EXPECT_EQ(even_bands_above(cosine_power_lobe_factors(5, kOrder)), 6);
  EXPECT_EQ(even_bands_above(cosine_power_lobe_factors(7, kOrder)), kOrder);
  EXPECT_EQ(even_bands_above(clamped_cosine_factors(kOrder)), 2);
  // Even or non-integer exponents keep every odd band: nothing may be skipped.
  for (double n : {2.0, 20.0, 50.0, 1.5, 0.0}) EXPECT_EQ(even_bands_above(cosine_power_lobe_factors(n, kOrder)), kOrder) << "n " << n;
  // What it skips is exactly zero, and what it keeps is not (the lobe of n = 3).
  const std::vector<double> a = cosine_power_lobe_factors(3, 16);
  const int d = even_bands_above(a);
  for (int l = d + 1; l <= 16; l += 2) EXPECT_EQ(a[size_t(l)], 0.0) << "l " << l;
  for (int l = 0; l <= d; ++l) EXPECT_NE(a[size_t(l)], 0.0) << "l " << l;
  // Low orders: every band is visited.
  EXPECT_EQ(even_bands_above(cosine_power_lobe_factors(1, 2)), 2);
  EXPECT_EQ(even_bands_above(cosine_power_lobe_factors(1, 1)), 1);
  EXPECT_EQ(even_bands_above(cosine_power_lobe_factors(1, 0)), 0);
}

TEST(ShLobe, ClampedCosineFactors) {
  const std::vector<double> a = clamped_cosine_factors(32);
  ASSERT_EQ(a.size(), 33u);
  EXPECT_NEAR(a[0], kPi, 1e-15);
  EXPECT_NEAR(a[1], 2.0 * kPi / 3.0, 1e-15);
  EXPECT_NEAR(a[2], kPi / 4.0, 1e-15);
  for (int l = 3; l <= 32; l += 2) EXPECT_EQ(a[l], 0.0) << "odd l " << l;
  // Even l: A_l = 2 pi (-1)^(l/2 - 1) l! / (2^l (l - 1)(l + 2) ((l/2)!)^2) (Ramamoorthi and Hanrahan 2001).
  for (int l = 2; l <= 32; l += 2) {
    const double lf = std::lgamma(l + 1.0), hf = std::lgamma(l / 2 + 1.0);
    const double mag = 2.0 * kPi * std::exp(lf - l * std::log(2.0) - 2.0 * hf) / ((l - 1.0) * (l + 2.0));
    const double ref = ((l / 2 - 1) % 2 ? -1.0 : 1.0) * mag;
    EXPECT_NEAR(a[l], ref, 1e-12 * std::abs(ref)) << "l " << l;
  }
}

TEST(ShLobe, ProjectionAboutAnArbitraryAxisIsZonal) {
  // C_lm = integral over the sphere of h(a . w) Y_lm(w) dw, by direct quadrature in coordinates
  // about a (t = a . w, psi around a) over the cap t > 0 where h lives. For integer n the integrand
  // is a polynomial of degree n + order in t (after the psi integral) and of frequency <= order in
  // psi, so Gauss-Legendre in t and uniform psi are exact; compare with a_l Y_lm(a) (Funk-Hecke).
  struct Case {
    int n, order;
  };
  Pcg32 rng(11, 2);
  for (const Case c : {Case{5, 6}, Case{40, 10}}) {
    const Rule rt = gauss_legendre((c.n + c.order) / 2 + 4, 0.0, 1.0);
    const int npsi = 2 * c.order + 3;
    const std::vector<double> a_l = cosine_power_lobe_factors(double(c.n), c.order);
    for (int trial = 0; trial < 4; ++trial) {
      const auto a = random_direction(rng);
      // Orthonormal t1, t2 perpendicular to a (Gram-Schmidt on the least aligned axis).
      std::array<double, 3> e{0, 0, 0};
      const int least = std::abs(a[0]) < std::abs(a[1]) ? (std::abs(a[0]) < std::abs(a[2]) ? 0 : 2)
                                                        : (std::abs(a[1]) < std::abs(a[2]) ? 1 : 2);
      e[least] = 1.0;
      const double ea = e[0] * a[0] + e[1] * a[1] + e[2] * a[2];
      std::array<double, 3> t1{e[0] - ea * a[0], e[1] - ea * a[1], e[2] - ea * a[2]};
      const double len = std::sqrt(t1[0] * t1[0] + t1[1] * t1[1] + t1[2] * t1[2]);
      for (double& v : t1) v /= len;
      const std::array<double, 3> t2{a[1] * t1[2] - a[2] * t1[1], a[2] * t1[0] - a[0] * t1[2],
                                     a[0] * t1[1] - a[1] * t1[0]};
      std::vector<double> coef(sh_count(c.order), 0.0), v(sh_count(c.order));
      for (size_t i = 0; i < rt.x.size(); ++i) {
        const double t = rt.x[i], s = std::sqrt(1.0 - t * t);
        const double h = (c.n + 1.0) / (2.0 * kPi) * std::pow(t, c.n);
        for (int j = 0; j < npsi; ++j) {
          const double psi = 2.0 * kPi * j / npsi;
          const double cp = s * std::cos(psi), sp = s * std::sin(psi);
          sh_eval(c.order, t * a[0] + cp * t1[0] + sp * t2[0], t * a[1] + cp * t1[1] + sp * t2[1],
                  t * a[2] + cp * t1[2] + sp * t2[2], v);
          const double w = rt.w[i] * (2.0 * kPi / npsi) * h;
          for (size_t k = 0; k < coef.size(); ++k) coef[k] += w * v[k];
        }
      }
      const std::vector<double> ya = sh_eval(c.order, a[0], a[1], a[2]);
      for (int l = 0; l <= c.order; ++l)
        for (int m = -l; m <= l; ++m) {
          const int k = sh_index(l, m);
          ASSERT_NEAR(coef[k], a_l[l] * ya[k], kProjectionTol) << "n " << c.n << " (" << l << "," << m << ")";
        }
    }
  }
}

// ---------------------------------------------------------------------------------------------

TEST(ShEval, RejectsOrdersOutOfRange) {
  std::vector<double> out(sh_count(kMaxShOrder + 1));
  EXPECT_THROW(sh_eval(-1, 0.0, 0.0, 1.0, out), std::invalid_argument);
  EXPECT_THROW(sh_eval(kMaxShOrder + 1, 0.0, 0.0, 1.0, out), std::invalid_argument);
  EXPECT_THROW(sh_eval(-5, 0.0, 0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(sh_eval(kMaxShOrder + 1, 0.0, 0.0, 1.0), std::invalid_argument);
  EXPECT_NO_THROW(sh_eval(kMaxShOrder, 0.0, 0.0, 1.0, out));
  EXPECT_NO_THROW(sh_eval(0, 0.0, 0.0, 1.0, std::span<double>(out.data(), 1)));
  // An output span shorter than (order + 1)^2 is refused too.
  EXPECT_THROW(sh_eval(3, 0.0, 0.0, 1.0, std::span<double>(out.data(), 15)), std::invalid_argument);
}

TEST(ShEval, FiniteAndExactAtThePolesAtMaxOrder) {
  // At z = +-1 only the zonal terms survive: Y_l0 = (+-1)^l sqrt((2l + 1) / (4 pi)).
  for (double sz : {1.0, -1.0}) {
    const std::vector<double> y = sh_eval(kMaxShOrder, 0.0, 0.0, sz);
    for (int l = 0; l <= kMaxShOrder; ++l)
      for (int m = -l; m <= l; ++m) {
        const double v = y[sh_index(l, m)];
        ASSERT_TRUE(std::isfinite(v));
        if (m != 0) {
          ASSERT_EQ(v, 0.0) << "(" << l << "," << m << ") at z = " << sz;
        } else {
          const double ref = (sz < 0 && l % 2 ? -1.0 : 1.0) * std::sqrt((2.0 * l + 1.0) / (4.0 * kPi));
          ASSERT_NEAR(v, ref, 1e-13 * std::abs(ref)) << "l " << l << " at z = " << sz;
        }
      }
  }
  // Just off the poles: finite, and within O(l^2 eps) of the pole values (Y is smooth there).
  for (double eps : {1e-300, 1e-150, 1e-12, 1e-8}) {
    for (double sz : {1.0, -1.0}) {
      const double x = eps * 0.6, yv = -eps * 0.8, z = sz * std::sqrt(1.0 - eps * eps);
      const std::vector<double> near = sh_eval(kMaxShOrder, x, yv, z);
      const std::vector<double> pole = sh_eval(kMaxShOrder, 0.0, 0.0, sz);
      for (size_t k = 0; k < near.size(); ++k) {
        ASSERT_TRUE(std::isfinite(near[k])) << "k " << k << " eps " << eps;
        ASSERT_NEAR(near[k], pole[k], 1e-12 + 1e4 * eps) << "k " << k << " eps " << eps;
      }
    }
  }
}

}  // namespace
}  // namespace shbake
