// Non-negative SH reconstruction by an augmented Lagrangian whose inner problems Ceres solves. See sh_dering.h.
//
// Problem (one function, order L, n = (L+1)^2 coefficients, N directions w_j, a_j = (Y_k(w_j))_k):
//
//     minimise  1/2 ||x - c||^2   subject to   g_j(x) = a_j . x >= 0,   j = 1..N.
//
// It is the Euclidean projection of c onto a polyhedral cone: convex, with a unique minimiser, and
// x* is optimal if and only if the KKT conditions hold for some multipliers lambda_j:
//     x* - c = sum_j lambda_j a_j,   lambda_j >= 0,   g_j(x*) >= 0,   lambda_j g_j(x*) = 0.
//
// Formulation. Ceres minimises sums of squares and has bounds, but no general inequalities. Three
// options were weighed:
//   - a quadratic penalty rho/2 sum max(0, -g_j)^2: a least-squares problem, but its minimiser is
//     infeasible by O(lambda / rho) for every finite rho (it needs rho -> infinity and the
//     ill-conditioning that comes with it);
//   - the dual, min_{lambda >= 0} 1/2 ||c + A^T lambda||^2, a bounds-only least-squares problem
//     Ceres takes directly, but with N (thousands) unknowns instead of n and a Jacobian that is
//     n x N dense: the normal equations are N x N, far slower, and lambda is not unique;
//   - the augmented Lagrangian (Hestenes 1969, Powell 1969; Rockafellar 1973 for inequalities;
//     Nocedal and Wright, "Numerical Optimization", 2nd ed., section 17.4), chosen here. For fixed
//     multipliers mu and penalty rho, x minimises
//         1/2 ||x - c||^2 + rho/2 sum_j max(0, mu_j / rho - g_j(x))^2,
//     a sum of squares with residuals (x - c) and sqrt(rho) max(0, mu_j / rho - g_j(x)), which is
//     what Ceres solves; then mu_j <- max(0, mu_j - rho g_j(x)). The inner optimum satisfies
//     x - c = sum_j mu_j(new) a_j exactly (its gradient is zero), so stationarity and mu >= 0 hold
//     at every outer step, and the iteration drives feasibility and complementarity to zero at a
//     finite rho (it is the proximal point method on the dual), so there is no ill-conditioning.
// Working set: only directions that have been violated at some iterate enter the Ceres problem
// (the rest have mu = 0 and a zero residual); after each solve every one of the N directions is
// checked and the new violators join. This is exact (a direction never violated has mu = 0 and
// contributes nothing) and makes the inner problems much smaller than N.
// Finish: the iteration stops when the violation and the complementarity are below
// kKktTolerance (relative to the function's scale); the remaining violation v, if any, is removed
// by adding v / Y_00 to c_0 (a constant v everywhere), so the output is non-negative on the set to
// round-off, at an extra L2 change of at most v sqrt(4 pi) (kKktTolerance of the scale).
#include "sh_dering.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <ceres/ceres.h>
#include <tbb/blocked_range.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "rng.h"
#include "sh.h"
#include "sphere_lattice.h"

namespace shbake {

namespace {

/// Fewest constraint directions at any order: order 0 or 1 would otherwise get 4 or 16.
constexpr size_t kMinDeringDirections = 64;
// kMaxDeringOrder (sh_dering.h): the inner problems are dense n x n (n = 1089 at 32), and the
// basis tables grow as n N = 4 n^2 doubles.
/// Feasibility and complementarity at which the multiplier iteration stops, relative to the
/// function's scale (its largest |value| on the directions). 1e-9 is far below float precision
/// (6e-8), which is what the files store, and still well above the ~1e-13 to which Ceres solves
/// the inner problems, so it is reached.
constexpr double kKktTolerance = 1e-9;
/// Penalty at the start, as rho |a_j|^2 (|a_j|^2 = (L+1)^2 / (4 pi) by the addition theorem): the
/// curvature along a constrained direction is then 1000 times that of the objective, and the method
/// of multipliers contracts the multiplier error faster the larger that ratio; the penalty grows
/// tenfold whenever the violation falls by less than 4x in a step.
/// Measured (test Dering.CostAtOrders2To16): 1e2 needs 6-9 outer steps, 1e3 3-6, 1e4 and 1e5 fewer
/// steps but more (and slower, worse-conditioned) Ceres iterations; 1e3 was fastest.
constexpr double kInitialPenalty = 1e3;
/// Cap on rho |a_j|^2: the normal equations' condition number is about this, and 1e8 keeps their
/// Cholesky factor accurate to ~1e-8 in double (the tests converge in 3 to 10 outer steps).
constexpr double kMaxPenalty = 1e8;
/// A point that has not met kKktTolerance by then is returned (lifted to feasibility) and counted
/// as not converged in DeringStats.
constexpr int kMaxOuterIterations = 60;

/// Residuals x - c: the objective 1/2 ||x - c||^2.
class ProximityCost : public ceres::CostFunction {
 public:
  explicit ProximityCost(const std::vector<double>& c) : c_(c) {
    set_num_residuals(static_cast<int>(c.size()));
    mutable_parameter_block_sizes()->push_back(static_cast<int32_t>(c.size()));
  }
  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    const size_t n = c_.size();
    for (size_t k = 0; k < n; ++k) residuals[k] = x[0][k] - c_[k];
    if (jacobians && jacobians[0]) {
      std::fill(jacobians[0], jacobians[0] + n * n, 0.0);
      for (size_t k = 0; k < n; ++k) jacobians[0][k * n + k] = 1.0;
    }
    return true;
  }

 private:
  const std::vector<double>& c_;
};

/// Residuals sqrt(rho) max(0, mu_j / rho - a_j . x) over the working set: the augmented
/// Lagrangian's constraint terms. Piecewise linear; Ceres sees the Jacobian of the active piece.
class MultiplierCost : public ceres::CostFunction {
 public:
  MultiplierCost(const double* basis, int n, const std::vector<size_t>& rows, const std::vector<double>& mu, double rho)
      : basis_(basis), n_(n), rows_(rows), mu_(mu), rho_(rho), sqrt_rho_(std::sqrt(rho)) {
    set_num_residuals(static_cast<int>(rows.size()));
    mutable_parameter_block_sizes()->push_back(n);
  }
  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    for (size_t i = 0; i < rows_.size(); ++i) {
      const double* a = basis_ + rows_[i] * n_;
      double g = 0;
      for (int k = 0; k < n_; ++k) g += a[k] * x[0][k];
      const double t = mu_[i] / rho_ - g;
      residuals[i] = t > 0 ? sqrt_rho_ * t : 0.0;
      if (jacobians && jacobians[0]) {
        double* row = jacobians[0] + i * n_;
        for (int k = 0; k < n_; ++k) row[k] = t > 0 ? -sqrt_rho_ * a[k] : 0.0;
      }
    }
    return true;
  }

 private:
  const double* basis_;
  int n_;
  const std::vector<size_t>& rows_;
  const std::vector<double>& mu_;
  double rho_, sqrt_rho_;
};

void eval_all(const std::vector<double>& basis, int n, std::span<const double> c, std::vector<double>& g) {
  const size_t nd = basis.size() / n;
  g.resize(nd);
  for (size_t j = 0; j < nd; ++j) {
    const double* a = basis.data() + j * n;
    double s = 0;
    for (int k = 0; k < n; ++k) s += a[k] * c[k];
    g[j] = s;
  }
}

std::vector<double> basis_table(int order, const std::vector<double>& dirs) {
  const int n = sh_count(order);
  const size_t nd = dirs.size() / 3;
  std::vector<double> b(nd * n);
  for (size_t j = 0; j < nd; ++j)
    sh_eval(order, dirs[3 * j], dirs[3 * j + 1], dirs[3 * j + 2], std::span<double>(b.data() + j * n, n));
  return b;
}

/// Directions as x y z triples, the layout of the basis tables.
std::vector<double> flatten(const std::vector<Vec3>& dirs) {
  std::vector<double> d;
  d.reserve(3 * dirs.size());
  for (const Vec3& v : dirs) d.insert(d.end(), {v.x, v.y, v.z});
  return d;
}

/// Seeded uniform directions on the sphere (z uniform in [-1, 1], phi uniform: Archimedes).
std::vector<double> random_directions(size_t count, uint64_t seed) {
  Pcg32 rng(seed, 7);
  std::vector<double> d(3 * count);
  for (size_t j = 0; j < count; ++j) {
    const double z = 1.0 - 2.0 * rng.uniform(), phi = 2.0 * std::numbers::pi * rng.uniform();
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    d[3 * j] = r * std::cos(phi);
    d[3 * j + 1] = r * std::sin(phi);
    d[3 * j + 2] = z;
  }
  return d;
}

}  // namespace

ShDeringer::ShDeringer(int order, const DeringParams& params) : order_(order), count_(sh_count(order)) {
  if (order < 0 || order > kMaxDeringOrder) throw std::invalid_argument("ShDeringer: order must be in 0.." + std::to_string(kMaxDeringOrder));
  if (!(params.directions_per_coefficient > 0)) throw std::invalid_argument("ShDeringer: directions_per_coefficient must be positive");
  const size_t nd = std::max(kMinDeringDirections, static_cast<size_t>(std::ceil(params.directions_per_coefficient * count_)));
  directions_ = flatten(fibonacci_directions(nd));
  basis_ = basis_table(order, directions_);
}

std::vector<double> ShDeringer::values_on_directions(std::span<const double> c) const {
  std::vector<double> g;
  eval_all(basis_, count_, c, g);
  return g;
}

double ShDeringer::min_on_directions(std::span<const double> c) const {
  const std::vector<double> g = values_on_directions(c);
  return *std::min_element(g.begin(), g.end());
}

namespace {

/// Ceres settings for the inner problems. The scaled problem has values of order 1; these stop
/// the inner solves near 1e-12 of that, well inside kKktTolerance. The inner problem is piecewise
/// quadratic, so a wide trust region (nearly Gauss-Newton steps, that is semismooth Newton on the
/// active piece) converges fastest.
ceres::Solver::Options inner_solver_options() {
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  options.num_threads = 1;
  options.max_num_iterations = 200;
  options.function_tolerance = 1e-12;
  options.gradient_tolerance = 1e-13;
  options.parameter_tolerance = 1e-12;
  options.initial_trust_region_radius = 1e12;
  options.max_trust_region_radius = 1e32;
  return options;
}

/// The method of multipliers on the working set (see the header comment), in units of the
/// function's scale: g holds a_j . x for every direction, and the working set's rows and mu grow
/// with the violators and shrink with the satisfied directions that carry no multiplier.
class MultiplierIteration {
 public:
  MultiplierIteration(const std::vector<double>& basis, int n, size_t directions)
      : basis_(basis), n_(n), in_set_(directions, 0),
        row_norm2_(double(n) / (4.0 * std::numbers::pi)),  // |a_j|^2, addition theorem
        row_norm_(std::sqrt(row_norm2_)), rho_(kInitialPenalty / row_norm2_) {}

  /// Directions violated at g join the working set with a zero multiplier.
  void add_violators(const std::vector<double>& g) {
    for (size_t j = 0; j < g.size(); ++j)
      if (g[j] < 0 && !in_set_[j]) {
        in_set_[j] = 1;
        rows_.push_back(j);
        mu_.push_back(0.0);
      }
  }

  /// Minimises the augmented Lagrangian for the current mu and rho from x (in place); returns the
  /// number of Ceres iterations.
  int solve_inner(const ceres::Solver::Options& options, const std::vector<double>& c, std::vector<double>& x) const {
    ceres::Problem::Options popts;
    popts.cost_function_ownership = ceres::TAKE_OWNERSHIP;
    ceres::Problem problem(popts);
    problem.AddResidualBlock(new ProximityCost(c), nullptr, x.data());
    problem.AddResidualBlock(new MultiplierCost(basis_.data(), n_, rows_, mu_, rho_), nullptr, x.data());
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    return static_cast<int>(summary.iterations.size());
  }

  /// Multiplier update mu_j <- max(0, mu_j - rho g_j); returns the complementarity
  /// max |min(g_j, |a_j| mu_j)| (both in function units: |a_j| mu_j is the size of the change the
  /// constraint causes).
  double update_multipliers(const std::vector<double>& g) {
    double complementarity = 0;
    for (size_t i = 0; i < rows_.size(); ++i) {
      mu_[i] = std::max(0.0, mu_[i] - rho_ * g[rows_[i]]);
      complementarity = std::max(complementarity, std::abs(std::min(g[rows_[i]], row_norm_ * mu_[i])));
    }
    return complementarity;
  }

  /// Drops the directions that are satisfied and carry no multiplier: their terms are zero here,
  /// and they rejoin if an iterate violates them again. Keeps the Ceres problem near the size of
  /// the active set instead of every direction ever violated.
  void prune(const std::vector<double>& g) {
    size_t kept = 0;
    for (size_t i = 0; i < rows_.size(); ++i) {
      if (mu_[i] == 0 && g[rows_[i]] > 0) {
        in_set_[rows_[i]] = 0;
        continue;
      }
      rows_[kept] = rows_[i];
      mu_[kept++] = mu_[i];
    }
    rows_.resize(kept);
    mu_.resize(kept);
  }

  /// The penalty grows tenfold, up to kMaxPenalty, when the violation fell by less than 4x.
  void adapt_penalty(double violation) {
    if (violation > 0.25 * last_violation_) rho_ = std::min(rho_ * 10.0, kMaxPenalty / row_norm2_);
    last_violation_ = violation;
  }

  size_t active_directions() const {
    size_t active = 0;
    for (double m : mu_) active += m > 0;
    return active;
  }

 private:
  const std::vector<double>& basis_;
  int n_;
  std::vector<size_t> rows_;  // working set
  std::vector<double> mu_;    // multipliers of the working set
  std::vector<char> in_set_;
  double row_norm2_, row_norm_, rho_;
  double last_violation_ = 1e300;
};

double max_violation(const std::vector<double>& g) {
  double violation = 0;
  for (double v : g) violation = std::max(violation, -v);
  return violation;
}

}  // namespace

DeringResult ShDeringer::dering(std::span<const double> c_in, std::span<double> out) const {
  const int n = count_;
  if (c_in.size() < size_t(n) || out.size() < size_t(n)) throw std::invalid_argument("ShDeringer::dering: span too small");
  DeringResult r;
  std::vector<double> g;
  eval_all(basis_, n, c_in, g);
  r.min_before = *std::min_element(g.begin(), g.end());
  if (!(r.min_before < 0)) {
    // Non-negative on the set (or all zero): untouched, bit for bit.
    if (out.data() != c_in.data()) std::copy(c_in.begin(), c_in.begin() + n, out.begin());
    r.min_after = r.min_before;
    return r;
  }
  r.changed = true;
  // Work in units of the function's scale, so that the tolerances are relative.
  double scale = 0;
  for (double v : g) scale = std::max(scale, std::abs(v));
  std::vector<double> c(n), x(n);
  for (int k = 0; k < n; ++k) c[k] = x[k] = c_in[k] / scale;
  for (double& v : g) v /= scale;

  const ceres::Solver::Options options = inner_solver_options();
  MultiplierIteration it(basis_, n, g.size());
  double violation = 0, complementarity = 0;
  for (int outer = 0; outer < kMaxOuterIterations; ++outer) {
    it.add_violators(g);
    r.ceres_iterations += it.solve_inner(options, c, x);
    ++r.outer_iterations;
    eval_all(basis_, n, x, g);
    violation = max_violation(g);
    complementarity = it.update_multipliers(g);
    if (violation <= kKktTolerance && complementarity <= kKktTolerance) break;
    it.prune(g);
    it.adapt_penalty(violation);
  }
  r.converged = violation <= kKktTolerance && complementarity <= kKktTolerance;
  r.kkt_residual = std::max(violation, complementarity);
  r.active_directions = it.active_directions();
  // Remove what is left of the violation with a constant (see the header comment).
  if (violation > 0) x[0] += violation / kY00;
  double change2 = 0;
  for (int k = 0; k < n; ++k) {
    out[k] = x[k] * scale;
    change2 += (out[k] - c_in[k]) * (out[k] - c_in[k]);
  }
  r.l2_change = std::sqrt(change2);
  r.min_after = min_on_directions(out.first(n));
  return r;
}

DeringStats dering_points(int order, std::span<float> coeffs, size_t point_count, const DeringParams& params) {
  const auto t0 = std::chrono::steady_clock::now();
  const ShDeringer deringer(order, params);
  const int n = deringer.coeff_count();
  if (coeffs.size() != point_count * size_t(n) * 3) throw std::invalid_argument("dering_points: coeffs size does not match the point count");
  const size_t nd = deringer.direction_count();
  const size_t n_check = static_cast<size_t>(std::ceil(params.check_directions_factor * nd));
  const std::vector<double> check_basis = n_check ? basis_table(order, random_directions(n_check, 0x5eed)) : std::vector<double>();

  struct PerPoint {
    double change2 = 0, norm2 = 0, before = 0, after = 0, before_check = 0, after_check = 0, rel_before = 0, rel_after = 0, kkt = 0;
    int channels_changed = 0;
    bool converged = true;
  };
  std::vector<PerPoint> per(point_count);
  auto work = [&](size_t p0, size_t p1) {
    std::vector<double> c(n), out(n), cf(n), g;
    for (size_t p = p0; p < p1; ++p) {
      PerPoint& pp = per[p];
      for (int ch = 0; ch < 3; ++ch) {
        for (int k = 0; k < n; ++k) c[k] = coeffs[(p * n + k) * 3 + ch];
        const DeringResult r = deringer.dering(c, out);
        pp.before = std::min(pp.before, r.min_before);
        if (n_check) {
          eval_all(check_basis, n, c, g);
          const auto [lo, hi] = std::minmax_element(g.begin(), g.end());
          pp.before_check = std::min(pp.before_check, *lo);
          if (*hi > 0) pp.rel_before = std::min(pp.rel_before, *lo / *hi);
        }
        if (r.changed) {
          ++pp.channels_changed;
          pp.converged &= r.converged;
          pp.kkt = std::max(pp.kkt, r.kkt_residual);
          for (int k = 0; k < n; ++k) coeffs[(p * n + k) * 3 + ch] = static_cast<float>(out[k]);
        }
        // The "after" figures are of what is stored: the float coefficients.
        for (int k = 0; k < n; ++k) {
          cf[k] = coeffs[(p * n + k) * 3 + ch];
          pp.change2 += (cf[k] - c[k]) * (cf[k] - c[k]);
          pp.norm2 += c[k] * c[k];
        }
        pp.after = std::min(pp.after, r.changed ? deringer.min_on_directions(cf) : r.min_before);
        if (n_check) {
          if (r.changed) eval_all(check_basis, n, cf, g);
          const auto [lo, hi] = std::minmax_element(g.begin(), g.end());
          pp.after_check = std::min(pp.after_check, *lo);
          if (*hi > 0) pp.rel_after = std::min(pp.rel_after, *lo / *hi);
        }
      }
    }
  };
  // An arena of its own holds the thread count: the library sets no process-wide state.
  tbb::task_arena arena(params.threads > 0 ? params.threads : tbb::info::default_concurrency());
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, point_count, 1),
                      [&](const tbb::blocked_range<size_t>& range) { work(range.begin(), range.end()); });
  });

  DeringStats s;
  s.points = point_count;
  s.directions = nd;
  s.check_directions = n_check;
  double sum_change = 0, sum_change_changed = 0, sum_rel = 0;
  for (const PerPoint& pp : per) {
    const double change = std::sqrt(pp.change2);
    sum_change += change;
    s.max_l2_change = std::max(s.max_l2_change, change);
    s.worst_before = std::min(s.worst_before, pp.before);
    s.worst_after = std::min(s.worst_after, pp.after);
    s.worst_before_check = std::min(s.worst_before_check, pp.before_check);
    s.worst_after_check = std::min(s.worst_after_check, pp.after_check);
    s.worst_relative_before_check = std::min(s.worst_relative_before_check, pp.rel_before);
    s.worst_relative_after_check = std::min(s.worst_relative_after_check, pp.rel_after);
    s.max_kkt_residual = std::max(s.max_kkt_residual, pp.kkt);
    s.channels_changed += pp.channels_changed;
    if (pp.channels_changed > 0) {
      ++s.points_changed;
      sum_change_changed += change;
      sum_rel += pp.norm2 > 0 ? change / std::sqrt(pp.norm2) : 0.0;
      s.not_converged += !pp.converged;
    }
  }
  if (point_count) s.mean_l2_change = sum_change / double(point_count);
  if (s.points_changed) {
    s.mean_l2_change_changed = sum_change_changed / double(s.points_changed);
    s.mean_relative_l2_change_changed = sum_rel / double(s.points_changed);
  }
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

std::string dering_note(const DeringStats& s) {
  return "non-negative on " + std::to_string(s.directions) +
         " Fibonacci directions, smallest L2 change (Sloan 2017, Deringing Spherical Harmonics); " +
         std::to_string(s.points_changed) + " points changed";
}

}  // namespace shbake
