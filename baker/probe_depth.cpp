// The probes' depth moments. See probe_depth.h.
#include "probe_depth.h"

#include <tbb/parallel_for.h>

namespace shbake {

std::vector<float> bake_probe_depth(const RayTracer& tracer, const ProbeSet& probes, const DepthParams& params) {
  const int n = params.resolution, s = params.rays_per_side;
  if (n <= 0) return {};
  const size_t texels = size_t(n) * n;
  std::vector<float> out(probes.position.size() * texels * 2, 0.0f);
  const double cap = params.max_distance_voxels * probes.voxel;
  tbb::parallel_for(size_t(0), probes.position.size(), [&](size_t p) {
    const Vec3 org = probes.position[p];
    for (int ty = 0; ty < n; ++ty)
      for (int tx = 0; tx < n; ++tx) {
        double sum = 0, sum2 = 0;
        for (int sy = 0; sy < s; ++sy)
          for (int sx = 0; sx < s; ++sx) {
            const double u = -1.0 + 2.0 * (tx + (sx + 0.5) / s) / n, v = -1.0 + 2.0 * (ty + (sy + 0.5) / s) / n;
            const Vec3 dir = octahedral_decode(u, v);
            Hit hit;
            const double d = tracer.intersect(org, dir, 0.0, cap, hit) ? std::min(hit.t, cap) : cap;
            sum += d;
            sum2 += d * d;
          }
        const size_t j = (p * texels + size_t(ty) * n + tx) * 2;
        out[j] = static_cast<float>(sum / (s * s));
        out[j + 1] = static_cast<float>(sum2 / (s * s));
      }
  });
  return out;
}

}  // namespace shbake
