// A reference answer for a bake (a long bake of the same points, or an exact constant) and the true error against it.
#pragma once

#include <string>
#include <vector>

#include "probe_grid.h"
#include "sample_points.h"

namespace shbake {

/// The reference coefficients, laid out like the bake's accumulator (SamplePoints::slot).
struct Reference {
  std::string description;
  /// Per slot, the reference coefficient (0 past the reference's order is not allowed: its order
  /// must be at least the bake's).
  std::vector<double> value;
  /// Per point side (index 2 i + side): 1 where the reference is compared with the bake.
  std::vector<uint8_t> compared;
  /// Per point side: the reference's own estimated relative variance (its rel_error squared; 0
  /// for an exact reference). Its mean is the floor under the measured relative MSE.
  std::vector<double> own_rel_var;
  /// Regulariser of the relative error, per point side (see reference.cpp).
  std::vector<double> eps;
  /// An exact constant (furnace): compare the sides the bake itself finds lit.
  bool uniform = false;
  size_t unmatched = 0;  // sample points the reference file does not hold
};

/// Each spec is a baked .ply (the same scene and --max-edge: it covers the vertices), a baked
/// .vdb (the same scene and --voxel: the probes), or `uniform:L` / `uniform:R,G,B`, the radiance of
/// a furnace, L in every direction at every point. Throws InputError naming the file when it does
/// not fit the bake's points. `probes` may be null when the bake has no probes.
Reference load_references(const std::vector<std::string>& specs, const Scene& scene, const SamplePoints& points,
                          const ProbeSet* probes);

/// A reference given as a value per slot of `points` (e.g. an image's pixels, run_render.cpp),
/// compared where it is lit by the bake's rule (lit_sides; none of it is taken as the points' own
/// emission), with an own variance of 0.
Reference reference_from_values(const std::string& description, std::vector<double> value, const SamplePoints& points);

struct TrueError {
  /// sqrt(rel_mse): comparable with the estimated relative error of docs/ERROR.md.
  double relative_error = 0;
  /// Mean over compared point sides of sum_kc (x - r)^2 / (sum_kc r^2 + eps): by Parseval, each
  /// point's squared L2 error over directions relative to its own mean square radiance.
  double rel_mse = 0;
  /// The same mean of the reference's own relative variance (0 when exact).
  double reference_rel_mse = 0;
  size_t sides = 0;
  /// rel_mse and reference_rel_mse over the vertices' sides alone and over the probes alone (0,
  /// with 0 sides, where there are none).
  double vertex_rel_mse = 0, vertex_reference_rel_mse = 0, probe_rel_mse = 0, probe_reference_rel_mse = 0;
  size_t vertex_sides = 0, probe_sides = 0;
};

/// The error of `mean` (per slot, emission included) against the reference. `side_errors` are the
/// bake's per side estimates (-1 where dark), which pick the sides of a uniform reference.
TrueError true_error(const Reference& ref, const SamplePoints& points, const std::vector<double>& mean,
                     const std::vector<double>& side_errors);

}  // namespace shbake
