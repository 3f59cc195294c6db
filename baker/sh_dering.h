// Non-negative SH reconstruction: the smallest L2 change of a point's coefficients that makes its radiance non-negative.
//
// After Sloan, "Deringing Spherical Harmonics" (SIGGRAPH Asia 2017 technical briefs): a truncated
// SH expansion of a sharp function (a light source seen from a probe, a Phong lobe) rings, and the
// ringing is negative radiance. Instead of a window, which blurs every point by the same amount,
// we look, per point and per colour channel, for the coefficients c' closest to the baked c,
//
//     minimise  ||c' - c||^2   subject to   f'(w_j) = sum_k c'_k Y_k(w_j) >= 0,  j = 1..N,
//
// where w_j is a Fibonacci set of N directions (N = directions_per_coefficient (L+1)^2, see
// sh_dering.cpp for the choice). Because the basis is orthonormal, ||c' - c|| is exactly the L2
// distance on the sphere between the two radiance functions, so the result is the L2-nearest
// function that is non-negative on the set, and a point that is already non-negative there is
// returned bit-identical. The problem is a convex quadratic programme; Ceres (which has bounds but
// no general inequality constraints) solves the inner problems of an augmented Lagrangian (method
// of multipliers) over a growing working set of directions (sh_dering.cpp).
//
// Ceres lives in the baker (not common/): the viewer reads coefficients and must not need it.
// The library never prints; it reports through return values.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace shbake {

struct DeringParams {
  /// Constraint directions per coefficient: N = ceil(this * (L+1)^2), at least 64. The deringed
  /// function can dip below zero between directions, by about 1/this (the spacing squared):
  /// measured worst dips 2.7%, 1.3% and 0.9% of its maximum at 4, 8 and 16 (docs/DERINGING.md),
  /// at a cost roughly proportional to it. 8 is the default.
  double directions_per_coefficient = 8.0;
  /// Directions of the independent check set (a seeded uniform random set, not the Fibonacci set
  /// the constraints use) per constraint direction, for the "after" figures; 0 skips the check.
  double check_directions_factor = 4.0;
  /// Worker threads for dering_points (0: all cores).
  int threads = 0;
};

/// What happened to one function (one colour channel of one point).
struct DeringResult {
  bool changed = false;        ///< false: it was non-negative on the set and is returned bit-identical
  bool converged = true;       ///< the multiplier iteration met its tolerances (sh_dering.cpp)
  double min_before = 0;       ///< min over the constraint directions of the input, radiance units
  double min_after = 0;        ///< the same for the output (>= 0 up to round-off)
  double l2_change = 0;        ///< ||c' - c||, the L2 distance of the two functions on the sphere
  double kkt_residual = 0;     ///< max complementarity |min(lambda_j, f'(w_j))| relative to the scale
  int outer_iterations = 0;    ///< multiplier updates
  int ceres_iterations = 0;    ///< Ceres trust-region iterations, summed
  size_t active_directions = 0;  ///< directions with a positive multiplier at the end
};

/// The direction set and basis matrix for one order, reused for every point of a file.
class ShDeringer {
 public:
  explicit ShDeringer(int order, const DeringParams& params = {});

  int order() const { return order_; }
  int coeff_count() const { return count_; }
  size_t direction_count() const { return directions_.size() / 3; }
  /// Unit directions, x y z per direction.
  const std::vector<double>& directions() const { return directions_; }

  /// Deringes one function: c and out hold coeff_count() coefficients (they may alias).
  DeringResult dering(std::span<const double> c, std::span<double> out) const;

  /// min_j sum_k c_k Y_k(w_j) over the constraint directions.
  double min_on_directions(std::span<const double> c) const;
  /// Value at every constraint direction (size direction_count()).
  std::vector<double> values_on_directions(std::span<const double> c) const;
  /// Y_k(w_j) at constraint direction j: basis()[j * coeff_count() + k].
  const std::vector<double>& basis() const { return basis_; }

 private:
  int order_, count_;
  std::vector<double> directions_, basis_;
};

/// Totals over a file's points (all three channels).
struct DeringStats {
  size_t points = 0, points_changed = 0, channels_changed = 0, not_converged = 0;
  size_t directions = 0, check_directions = 0;
  double worst_before = 0;        ///< most negative radiance on the constraint directions, before
  double worst_after = 0;         ///< the same after (float output), on the constraint directions
  double worst_before_check = 0;  ///< most negative on the independent check set, before
  double worst_after_check = 0;   ///< the same after
  /// Most negative min/max of one function (channel) on the check set, before and after: the
  /// dip relative to the function's own peak (a dark point's tiny dip is not a bright point's).
  double worst_relative_before_check = 0, worst_relative_after_check = 0;
  double mean_l2_change = 0;      ///< mean over all points of sqrt(sum over channels ||c' - c||^2)
  double mean_l2_change_changed = 0;  ///< the same over the changed points only
  double max_l2_change = 0;
  double mean_relative_l2_change_changed = 0;  ///< mean of ||c' - c|| / ||c|| over changed points
  double max_kkt_residual = 0;
  double seconds = 0;             ///< wall time of the deringing itself
};

/// Deringes every point of an interleaved array, in place: coeffs[(p * (L+1)^2 + k) * 3 + c],
/// the layout of ShMesh::coeffs and ShVolume::coeffs. Each colour channel is its own function.
DeringStats dering_points(int order, std::span<float> coeffs, size_t point_count, const DeringParams& params = {});

/// The highest order dering_points accepts (its cost grows as L^6; docs/DERINGING.md, sh_dering.cpp).
inline constexpr int kMaxDeringOrder = 32;

/// The `sh_dering` metadata line of a deringed file: the method and how many points it changed.
std::string dering_note(const DeringStats& stats);

}  // namespace shbake
