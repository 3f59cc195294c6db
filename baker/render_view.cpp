// The render's pixels as sample points. See render_view.h.
#include "render_view.h"

namespace shbake {

SamplePoints image_points(const RenderView& view) {
  SamplePoints p;
  p.order = 0;
  const size_t n = view.pixels();
  p.position.assign(n, Vec3(0.0));
  p.sample_position.assign(n, Vec3(0.0));
  p.normal.assign(n, Vec3(0.0, 0.0, 1.0));
  p.material.assign(n, kNoMaterial);
  p.kind.assign(n, SampleKind::Probe);
  p.coeff_count.assign(n, 1);
  p.sides.assign(n, 1);
  p.offset.resize(n);
  for (size_t i = 0; i < n; ++i) p.offset[i] = 3 * i;
  p.slot_count = 3 * n;
  p.surface_count = 0;
  return p;
}

}  // namespace shbake
