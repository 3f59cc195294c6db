// Shared parts of the estimators. See estimator.h.
#include "estimator.h"

#include "sh.h"

namespace shbake {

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
