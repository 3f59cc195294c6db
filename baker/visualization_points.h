// Visualization points of the seed's double local estimate: where a camera ray, continued through mirrors, meets a surface that scatters.
//
// The seed paper ("Implementation and practice", fig. 2) renders an image by connecting every node
// of every light path to the point each pixel sees. A pixel that sees a mirror sees, through it, the
// point its reflected ray meets, and so on: the pixel's visualization point is the end of that
// chain, and the mirrors' reflectances Ks multiply what reaches the eye from it.
#pragma once

#include "bsdf.h"
#include "radiance_estimate.h"
#include "trace_context.h"

namespace shbake {

/// The end of a pixel's chain: the first surface the camera ray meets, after at most max_mirrors
/// mirror reflections, that has a non-delta BSDF.
struct VisualizationPoint {
  Vec3 position{0.0};
  Vec3 normal{0.0};      // unit geometric normal turned toward the viewer
  Vec3 wo{0.0};          // unit, toward the viewer: the previous point of the chain, or the eye
  Vec3 throughput{0.0};  // the product of the mirrors' Ks along the chain (1 without mirrors)
  Vec3 kd{0.0};          // the diffuse albedo there (Kd times the texture)
  uint32_t triangle = 0;
  int mirrors = 0;       // mirror reflections between it and the eye
  bool valid = false;    // false: the chain left the scene, ended on a surface that does not reflect, or met the cap
};

/// Follows the ray from the eye through mirrors to its visualization point. Each emitter the chain
/// meets (on the way, or at its end; the sky and a sun's disk where it leaves the scene) is reported as emitted(k, throughput * Le toward the viewer),
/// k the mirror reflections before it: that light reaches the eye with no other sampling, so it is
/// exact given the ray. Adds the rays it traced to `rays`.
template <class Emitted>
VisualizationPoint trace_visualization_chain(const TraceContext& ctx, Vec3 origin, Vec3 dir, int max_mirrors, Emitted&& emitted, uint64_t& rays) {
  VisualizationPoint v;
  Vec3 throughput(1.0);
  for (int mirrors = 0;; ++mirrors) {
    Hit hit;
    ++rays;
    if (!ctx.tracer.intersect(origin, dir, 0.0, 1e300, hit)) {
      const Vec3 le = ctx.lights.escaped(dir);  // the sky and the sun's disk, exact given the ray
      if (le.x > 0 || le.y > 0 || le.z > 0) emitted(mirrors, throughput * le);
      return v;
    }
    const SurfaceHit s = make_surface_hit(ctx, hit, dir);
    const Material& m = ctx.scene.material_of(s.triangle);  // a mirror's Ks is never textured
    const Vec3 le = emitted_radiance(ctx.scene, s, -dir);
    if (le.x > 0 || le.y > 0 || le.z > 0) emitted(mirrors, throughput * le);
    if (!m.reflects()) return v;
    if (!m.mirror) {
      v.position = s.position;
      v.normal = s.facing_normal;
      v.wo = -dir;
      v.throughput = throughput;
      v.triangle = s.triangle;
      v.kd = s.kd;
      v.mirrors = mirrors;
      v.valid = true;
      return v;
    }
    if (mirrors == max_mirrors) return v;  // the cap: what lies beyond it is left out (biased, docs/RENDER.md)
    throughput *= m.ks;
    dir = dir - 2.0 * glm::dot(dir, s.facing_normal) * s.facing_normal;
    origin = s.position + s.facing_normal * ctx.tracer.epsilon();
  }
}

}  // namespace shbake
