// Shared parts of the estimators. See estimator.h.
#include "estimator.h"

#include <algorithm>

#include "sh.h"

namespace shbake {

LitSides lit_sides(const std::vector<double>& received2, const std::vector<double>& norm2, size_t begin, size_t end) {
  LitSides sides;
  sides.lit.assign(received2.size(), 0);
  double max2 = 0;
  for (size_t j = 2 * begin; j < 2 * end; ++j) max2 = std::max(max2, received2[j]);
  std::vector<double> lit_norm2;
  for (size_t j = 2 * begin; j < 2 * end; ++j)
    if (received2[j] > kLitFraction * max2) {
      sides.lit[j] = 1;
      lit_norm2.push_back(norm2[j]);
    }
  if (lit_norm2.empty()) return sides;
  std::nth_element(lit_norm2.begin(), lit_norm2.begin() + lit_norm2.size() / 2, lit_norm2.end());
  sides.eps = kErrorFloor * kErrorFloor * lit_norm2[lit_norm2.size() / 2];
  return sides;
}

void add_point_emission(const Scene& scene, const SamplePoints& points, std::vector<double>& coeffs) {
  for (uint32_t i = 0; i < points.surface_count; ++i) {
    const Material& m = scene.materials[points.material[i]];
    // A mirror vertex stores its incident field, looked up in the reflected direction; its own Ke,
    // the same toward every direction, is a constant added to that field (its front copy; the
    // back copy of the file has none, make_sh_mesh), so that the lookup gives Ke + Ks L_in.
    if (!m.is_emitter()) continue;
    for (int c = 0; c < 3; ++c) coeffs[points.slot(i, 0, 0, c)] += kTwoSqrtPi * m.ke[c];
  }
}

}  // namespace shbake
