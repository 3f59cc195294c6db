// Deringing: truncated sharp lobes ring negative; the projection removes it, beats simple fixes, is optimal, and leaves non-negative points alone.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include "rng.h"
#include "sh.h"
#include "sh_dering.h"
#include "sh_ply.h"
#include "sphere_lattice.h"
#include "test_util.h"

#include <unistd.h>  // getpid: a folder per test process, so that ctest -j runs do not collide

namespace shbake {

namespace {

namespace fs = std::filesystem;

/// The deringed function may dip below zero between the constraint directions. Measured worst
/// undershoot over 16 N random directions, for the two lobes below at orders 2..16 and the default
/// 8 directions per coefficient: 0.013 of the function's maximum (Phong n = 256 at order 12; 0.027
/// with 4 per coefficient, 0.009 with 16: the dip shrinks as the spacing squared, as it should for a
/// smooth function touching zero at a node; docs/DERINGING.md has the table). 0.02 leaves room for
/// other axes and lobes and still fails a solver that stops short (the input dips by 0.05 to 0.17).
constexpr double kUndershootTolerance = 0.02;
/// Relative slack when comparing L2 changes or optima: the solver stops at a KKT residual of 1e-9
/// of the scale (sh_dering.cpp), and the final constant shift adds at most that again.
constexpr double kOptimalitySlack = 1e-7;

std::vector<double> unit(double x, double y, double z) {
  const double r = std::sqrt(x * x + y * y + z * z);
  return {x / r, y / r, z / r};
}

/// SH of a zonal lobe with factors a_l about the axis: C_lm = a_l Y_lm(axis), times scale.
std::vector<double> zonal(const std::vector<double>& factors, int order, const std::vector<double>& axis, double scale) {
  const std::vector<double> y = sh_eval(order, axis[0], axis[1], axis[2]);
  std::vector<double> c(y.size());
  for (size_t k = 0; k < c.size(); ++k) c[k] = scale * factors[sh_band(int(k))] * y[k];
  return c;
}

struct Lobe {
  const char* name;
  std::vector<double> coeffs;
};

/// The clamped cosine (irradiance kernel) and a sharp normalised Phong lobe (n = 256), truncated.
std::vector<Lobe> lobes(int order) {
  const auto axis = unit(0.3, -0.5, 0.8);
  return {{"clamped cosine", zonal(clamped_cosine_factors(order), order, axis, 1.0)},
          {"Phong n=256", zonal(cosine_power_lobe_factors(256, order), order, axis, 3.0)}};
}

/// An independent, denser direction set: seeded uniform random directions.
std::vector<std::array<double, 3>> random_directions(size_t count, uint64_t seed) {
  Pcg32 rng(seed, 3);
  std::vector<std::array<double, 3>> d(count);
  for (auto& w : d) {
    const double z = 1 - 2 * rng.uniform(), phi = 2 * std::numbers::pi * rng.uniform(), r = std::sqrt(1 - z * z);
    w = {r * std::cos(phi), r * std::sin(phi), z};
  }
  return d;
}

struct Range {
  double min = 1e300, max = -1e300;
};
Range range_on(const std::vector<double>& c, int order, const std::vector<std::array<double, 3>>& dirs) {
  Range r;
  std::vector<double> y(c.size());
  for (const auto& w : dirs) {
    sh_eval(order, w[0], w[1], w[2], y);
    double f = 0;
    for (size_t k = 0; k < c.size(); ++k) f += c[k] * y[k];
    r.min = std::min(r.min, f);
    r.max = std::max(r.max, f);
  }
  return r;
}

double distance(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (size_t k = 0; k < a.size(); ++k) s += (a[k] - b[k]) * (a[k] - b[k]);
  return std::sqrt(s);
}

/// Adds the constant that lifts the minimum over the deringer's directions to zero.
std::vector<double> lift_to_non_negative(const ShDeringer& d, std::vector<double> c) {
  const double m = d.min_on_directions(c);
  if (m < 0) c[0] += -m / kY00;
  return c;
}

/// Hanning window over the bands, w_l = (1 + cos(pi l / (L + 1))) / 2 (Sloan 2017, section 3).
std::vector<double> hanning(std::vector<double> c, int order) {
  for (size_t k = 0; k < c.size(); ++k) c[k] *= 0.5 * (1 + std::cos(std::numbers::pi * sh_band(int(k)) / (order + 1)));
  return c;
}

/// Hildreth's method (Hildreth 1957; Censor and Zenios, "Parallel Optimization", 1997, alg. 5.3.2):
/// cyclic exact maximisation of the dual of min 1/2 |x - c|^2 s.t. a_j . x >= 0 one multiplier
/// at a time, keeping x = c + sum lambda_j a_j. Slow but simple and independent of Ceres.
std::vector<double> hildreth(const ShDeringer& d, const std::vector<double>& c, int sweeps) {
  const int n = d.coeff_count();
  const size_t nd = d.direction_count();
  const std::vector<double>& a = d.basis();
  std::vector<double> x = c, lambda(nd, 0.0);
  const double norm2 = double(n) / (4 * std::numbers::pi);
  for (int s = 0; s < sweeps; ++s)
    for (size_t j = 0; j < nd; ++j) {
      double g = 0;
      for (int k = 0; k < n; ++k) g += a[j * n + k] * x[k];
      const double step = std::max(-lambda[j], -g / norm2);
      lambda[j] += step;
      for (int k = 0; k < n; ++k) x[k] += step * a[j * n + k];
    }
  return x;
}

}  // namespace

TEST(Dering, FibonacciDirectionsAreUnitAndCoverTheSphere) {
  const size_t n = 400;
  const auto d = fibonacci_directions(n);
  shbake::Vec3 sum(0.0);
  for (const shbake::Vec3& v : d) {
    EXPECT_NEAR(glm::dot(v, v), 1.0, 1e-12);
    sum += v;
  }
  // Equal-area points: the centroid is near the origin (|mean| ~ 1/N for this lattice).
  EXPECT_LT(glm::length(sum) / double(n), 5.0 / n);
  // Covering radius: every random direction has a lattice point within 2.5 / sqrt(N) radians
  // (measured: 2.6 / sqrt(N); a set with a gap, e.g. one hemisphere, fails this).
  double worst = 0;
  for (const auto& w : random_directions(20000, 11)) {
    double best = -1;
    for (const shbake::Vec3& v : d) best = std::max(best, w[0] * v.x + w[1] * v.y + w[2] * v.z);
    worst = std::max(worst, std::acos(std::min(1.0, best)));
  }
  EXPECT_LT(worst, 3.0 / std::sqrt(double(n))) << "covering radius " << worst * std::sqrt(double(n)) << " / sqrt(N)";
}

TEST(Dering, TruncatedLobesRingAndTheProjectionRemovesIt) {
  for (int order : {2, 4, 6, 8, 12, 16}) {
    const ShDeringer d(order);
    const auto check = random_directions(16 * d.direction_count(), 100 + order);
    for (const Lobe& lobe : lobes(order)) {
      SCOPED_TRACE(std::string(lobe.name) + " at order " + std::to_string(order));
      const Range before = range_on(lobe.coeffs, order, check);
      ASSERT_LT(before.min, -1e-3 * before.max) << "the truncated lobe should ring negative";
      std::vector<double> out(lobe.coeffs.size());
      const DeringResult r = d.dering(lobe.coeffs, out);
      EXPECT_TRUE(r.changed);
      EXPECT_TRUE(r.converged) << "KKT residual " << r.kkt_residual;
      EXPECT_GE(r.min_after, -1e-12 * before.max) << "non-negative on the constraint directions";
      const Range after = range_on(out, order, check);
      EXPECT_GE(after.min, -kUndershootTolerance * after.max) << "undershoot between the directions";
      std::printf("  %-15s L=%2d: min %.4g -> %.3g on %zu random directions (%.2g of max), L2 change %.4g (%.3g%%), %d outer, "
                  "%d Ceres iterations, %zu active\n",
                  lobe.name, order, before.min, after.min, check.size(), -after.min / after.max, r.l2_change,
                  100 * r.l2_change / distance(lobe.coeffs, std::vector<double>(out.size(), 0.0)), r.outer_iterations,
                  r.ceres_iterations, r.active_directions);
      // The simple alternatives, each made non-negative on the same directions, change more.
      const double lift = distance(lift_to_non_negative(d, lobe.coeffs), lobe.coeffs);
      const double window = distance(lift_to_non_negative(d, hanning(lobe.coeffs, order)), lobe.coeffs);
      EXPECT_LE(r.l2_change, lift * (1 + kOptimalitySlack)) << "adding a constant";
      EXPECT_LE(r.l2_change, window * (1 + kOptimalitySlack)) << "Hanning window";
      EXPECT_LT(r.l2_change, 0.999 * std::min(lift, window)) << "a projection that only matches a simple fix is suspicious";
    }
  }
}

TEST(Dering, NonNegativeInputIsReturnedBitIdentical) {
  const int order = 4;
  const ShDeringer d(order);
  std::vector<double> c(sh_count(order), 0.0);
  c[0] = 1.0;
  c[sh_index(1, 1)] = 0.5;       // min 0.282 - 0.244 > 0
  c[sh_index(3, -2)] = 0.0123;   // small enough to stay positive
  ASSERT_GT(d.min_on_directions(c), 0);
  std::vector<double> out(c.size(), -7.0);
  const DeringResult r = d.dering(c, out);
  EXPECT_FALSE(r.changed);
  EXPECT_EQ(std::memcmp(c.data(), out.data(), c.size() * sizeof(double)), 0);
  // The all-zero function too (min = 0 is non-negative).
  std::vector<double> zero(c.size(), 0.0), zout(c.size(), 1.0);
  EXPECT_FALSE(d.dering(zero, zout).changed);
  EXPECT_EQ(zout, zero);
}

TEST(Dering, OptimumAgreesWithAnIndependentSolverAndKkt) {
  // Small cases Hildreth's method solves to full precision: orders 2 and 3 (64 directions).
  for (int order : {2, 3}) {
    const ShDeringer d(order);
    for (const Lobe& lobe : lobes(order)) {
      SCOPED_TRACE(std::string(lobe.name) + " at order " + std::to_string(order));
      std::vector<double> out(lobe.coeffs.size());
      const DeringResult r = d.dering(lobe.coeffs, out);
      ASSERT_TRUE(r.changed);
      const std::vector<double> ref = hildreth(d, lobe.coeffs, 200000);
      const double scale = distance(lobe.coeffs, std::vector<double>(out.size(), 0.0));
      EXPECT_LT(distance(out, ref), 1e-6 * scale) << "Ceres and Hildreth disagree";
      EXPECT_NEAR(r.l2_change, distance(ref, lobe.coeffs), kOptimalitySlack * scale);
      // KKT, checked from outside: x* - c must be a non-negative combination of the rows active
      // at x* (g_j ~ 0). Recover the multipliers by Hildreth-style NNLS on those rows only and
      // check the residual of the stationarity condition.
      const std::vector<double> g = d.values_on_directions(out);
      const Range range = range_on(out, order, random_directions(4096, 5));
      std::vector<size_t> active;
      for (size_t j = 0; j < g.size(); ++j)
        if (g[j] < 1e-6 * range.max) active.push_back(j);
      ASSERT_FALSE(active.empty());
      const int n = d.coeff_count();
      std::vector<double> diff(n), lambda(active.size(), 0.0), fit(n, 0.0);
      for (int k = 0; k < n; ++k) diff[k] = out[k] - lobe.coeffs[k];
      for (int sweep = 0; sweep < 20000; ++sweep)
        for (size_t i = 0; i < active.size(); ++i) {
          // Coordinate descent on 1/2 |sum lambda_i a_i - diff|^2 with lambda_i >= 0.
          const double* a = &d.basis()[active[i] * n];
          double dot = 0, aa = 0;
          for (int k = 0; k < n; ++k) dot += a[k] * (fit[k] - diff[k]), aa += a[k] * a[k];
          const double nl = std::max(0.0, lambda[i] - dot / aa);
          for (int k = 0; k < n; ++k) fit[k] += (nl - lambda[i]) * a[k];
          lambda[i] = nl;
        }
      EXPECT_LT(distance(fit, diff), 1e-5 * distance(diff, std::vector<double>(n, 0.0)))
          << "x* - c is not a non-negative combination of the active constraints: not optimal";
    }
  }
}

TEST(Dering, PointsArrayChangesOnlyTheRingingChannels) {
  const int order = 6;
  const int n = sh_count(order);
  const auto ring = lobes(order)[1].coeffs;
  std::vector<float> coeffs(3 * n * 3, 0.0f);
  // Point 0: every channel constant (untouched). Point 1: green rings. Point 2: all zero.
  for (int ch = 0; ch < 3; ++ch) coeffs[(0 * n + 0) * 3 + ch] = 1.0f + ch;
  for (int k = 0; k < n; ++k) coeffs[(1 * n + k) * 3 + 1] = static_cast<float>(ring[k]);
  coeffs[(1 * n + 0) * 3 + 0] = 2.0f;
  const std::vector<float> before = coeffs;
  DeringParams params;
  params.threads = 2;
  const DeringStats s = dering_points(order, coeffs, 3, params);
  EXPECT_EQ(s.points, 3u);
  EXPECT_EQ(s.points_changed, 1u);
  EXPECT_EQ(s.channels_changed, 1u);
  EXPECT_EQ(s.not_converged, 0u);
  EXPECT_LT(s.worst_before, 0);
  EXPECT_LT(s.worst_before_check, 0);
  // Float storage: the output is non-negative on the constraint set to float rounding of the
  // coefficients (sum of n terms of relative size 2^-24).
  EXPECT_GE(s.worst_after, -1e-6);
  EXPECT_GT(s.mean_l2_change, 0);
  EXPECT_NEAR(s.mean_l2_change * 3, s.mean_l2_change_changed, 1e-12);
  for (size_t i = 0; i < coeffs.size(); ++i) {
    const size_t p = i / (3 * n), ch = i % 3;
    if (!(p == 1 && ch == 1)) {
      EXPECT_EQ(std::memcmp(&coeffs[i], &before[i], sizeof(float)), 0) << "index " << i;
    }
  }
}

TEST(Dering, CostAtOrders2To16) {
  // Not a pass/fail figure, a measurement (docs/DERINGING.md): functions per second for the Phong
  // lobe about varied axes. Fails only if a solve does not converge.
  for (int order : {2, 4, 8, 16}) {
    const ShDeringer d(order);
    const int count = order <= 8 ? 20 : 2;
    Pcg32 rng(order, 1);
    std::vector<double> out(d.coeff_count());
    int not_converged = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < count; ++i) {
      const auto axis = unit(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5);
      const auto c = zonal(cosine_power_lobe_factors(256, order), order, axis, 1.0);
      not_converged += !d.dering(c, out).converged;
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("  order %2d: %zu directions, %.1f functions/s (one thread)\n", order, d.direction_count(), count / s);
    EXPECT_EQ(not_converged, 0);
  }
}

TEST(Dering, ToolDeringesAPlyAndRefusesBadInput) {
  const fs::path dir = test::scratch_dir("shbake-dering-tests");
  const int order = 4, n = sh_count(order);
  ShMesh mesh;
  mesh.order = order;
  const auto ring = lobes(order)[1].coeffs;
  for (int v = 0; v < 3; ++v) {
    mesh.positions.push_back({float(v), 0.f, 0.f});
    mesh.normals.push_back({0.f, 0.f, 1.f});
    mesh.kinds.push_back(v == 2 ? 1 : 0);
    mesh.rel_errors.push_back(0.01f);
    for (int k = 0; k < n; ++k)
      for (int ch = 0; ch < 3; ++ch) mesh.coeffs.push_back(v == 0 ? (k == 0 ? 1.0f : 0.0f) : static_cast<float>(ring[k] * (1 + ch)));
  }
  mesh.faces = {{0, 1, 2}};
  mesh.metadata = {{"sh_basis", kShBasisSentence}, {"sh_function", "outgoing radiance"}};
  const std::string in = (dir / "in.ply").string(), out = (dir / "out.ply").string(), log = (dir / "log.txt").string();
  write_sh_ply(in, mesh);
  fs::remove(out);
  auto run = [&](const std::string& args) {
    const test::CommandRun r = test::run_command(std::string(SHDERING_BINARY) + " " + args, log);
    return std::make_pair(r.code, r.output);
  };
  const auto [code, text] = run(in + " " + out + " --threads 2");
  ASSERT_EQ(code, 0) << text;
  EXPECT_NE(text.find("3 points, 2 changed (6 channels)"), std::string::npos) << text;
  const ShMesh r = read_sh_ply(out);
  EXPECT_EQ(r.faces, mesh.faces);
  EXPECT_EQ(r.kinds, mesh.kinds);
  EXPECT_NE(r.meta("sh_dering").find("Sloan 2017"), std::string::npos);
  for (int k = 0; k < n; ++k)
    for (int ch = 0; ch < 3; ++ch) EXPECT_EQ(r.coeff(0, k, ch), mesh.coeff(0, k, ch)) << "a non-negative vertex is untouched";
  const ShDeringer d(order);
  for (size_t v = 1; v < 3; ++v)
    for (int ch = 0; ch < 3; ++ch) {
      std::vector<double> c(n);
      for (int k = 0; k < n; ++k) c[k] = r.coeff(v, k, ch);
      EXPECT_GE(d.min_on_directions(c), -1e-6 * (1 + ch)) << "vertex " << v << " channel " << ch;  // float rounding
    }
  // Bad input: a message naming the file, a non-zero exit, no output.
  fs::remove(out);
  const auto [code2, text2] = run((dir / "missing.ply").string() + " " + out);
  EXPECT_NE(code2, 0);
  EXPECT_NE(text2.find("missing.ply: cannot open file"), std::string::npos) << text2;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_NE(run(in + " " + (dir / "out.vdb").string()).first, 0) << "the output must be of the input's kind";
  EXPECT_FALSE(fs::exists(dir / "out.vdb"));
}

}  // namespace shbake
