// The SH coefficients of what a sample point stores for light arriving from one direction.
#pragma once

#include <span>
#include <vector>

#include "sample_points.h"

namespace shbake {

/// B_k(p, w) of DESIGN.md: for light of value v arriving at point p from the unit direction w,
/// the point's stored function gains v * B_k(p, w). Shared by every estimator, so that they all
/// store the same function of the same light.
///   Lambertian:  B_0 = Kd / pi * 4 pi Y_00 = 2 Kd / sqrt(pi), nothing else;
///   Phong:       the zonal lobe Ks (n + 2) / (2 pi) max(0, w_o . r)^n about the mirror direction r of
///                w, whose coefficients are Ks (n + 2) / (n + 1) a_l(n) Y_lm(r) (sh.h), extended over the
///                whole sphere by its own formula;
///   mirror vertex or probe: the incident field itself, B_k = Y_k(w).
class LobeProjector {
 public:
  LobeProjector(const Scene& scene, const SamplePoints& points);
  /// accum[slot(i, side, k, c)] += value[c] * B_k(i, w). `sh` is scratch of at least sh_count(order).
  /// Returns what it added to C_0, summed over the channels (a measure of the energy deposited).
  double deposit(uint32_t i, int side, const Vec3& value, const Vec3& w, std::vector<double>& accum, std::span<double> sh) const;
  /// B_0(i, w) per channel, which does not depend on w (Y_00 is a constant): what deposit() adds
  /// to point i's C_0 per unit of value, so that deposit returns dot(value, band0_weight(i)).
  Vec3 band0_weight(uint32_t i) const;

 private:
  const Scene& scene_;
  const SamplePoints& pts_;
  /// Per material: the Phong zonal factors without Ks, (n + 2) / (n + 1) a_l(n), l = 0..order.
  std::vector<std::vector<double>> phong_factor_;
};

}  // namespace shbake
