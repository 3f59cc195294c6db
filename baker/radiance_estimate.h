// An unbiased estimate of the radiance leaving a surface point toward a direction, by path tracing with next-event estimation.
#pragma once

#include <algorithm>
#include <cmath>

#include "bsdf.h"
#include "trace_context.h"

namespace shbake {

struct RadianceEstimate {
  Vec3 radiance{0.0};
  int rays = 0;
};

/// Radiance reflected at s toward wo (emission at s itself excluded): a path from s that samples
/// the BSDF, ends by Russian roulette, and at every non-delta node estimates the direct light both
/// by one next-event sample of the lights (lights.h) and by the BSDF-sampled ray (which sees
/// emitters it hits, and the sky and sun disks when it leaves the scene), combined by multiple
/// importance sampling. After a mirror bounce only the ray can see emission.
RadianceEstimate estimate_reflected_radiance(const TraceContext& ctx, const SurfaceHit& s, const Vec3& wo, Pcg32& rng);

/// Ke of the hit's material if wo leaves its front (emitting) side, else 0.
inline Vec3 emitted_radiance(const Scene& scene, const SurfaceHit& s, const Vec3& wo) {
  const Material& m = scene.material_of(s.triangle);
  return (m.is_emitter() && glm::dot(s.face_normal, wo) > 0) ? m.ke : Vec3(0.0);
}

/// The path of estimate_reflected_radiance, each contribution given to deposit(k, value) with k
/// the reflections its light made from the emitter to wo: 1 for the direct light at s, 2 for the
/// light reflected once before s, and so on, mirrors counted (`shbake render --multiplicity`).
/// Returns the rays traced.
template <class Deposit>
int trace_reflected_radiance(const TraceContext& ctx, const SurfaceHit& start, const Vec3& wo_start, Pcg32& rng, Deposit&& deposit) {
  int rays = 0;
  const double eps = ctx.tracer.epsilon();
  SurfaceHit s = start;
  Vec3 wo = wo_start;
  Vec3 throughput(1.0);
  for (int depth = 0; depth < ctx.max_depth; ++depth) {
    const Reflectance m = s.reflectance(ctx.scene);
    if (!m.reflects()) break;
    const Vec3 n = s.facing_normal;  // faces wo
    if (!m.mirror) {
      // Light sample: f Li cos_s / p_light, weighted against the BSDF's pdf for the same direction
      // (weight 1 for a delta light, which no direction can find).
      const Pcg32::Draw3 u = rng.uniform3();
      const LightSample e = ctx.lights.sample(s.position, u.u1, u.u2, u.u3);
      if (e.valid) {
        const Vec3& w = e.wi;
        const double cos_s = glm::dot(n, w);
        if (cos_s > 0) {
          const Vec3 f = bsdf_eval(m, n, wo, w);
          if (f.x > 0 || f.y > 0 || f.z > 0) {
            ++rays;
            if (light_visible(ctx, s.position + n * eps, e)) {
              const double mis = e.delta ? 1.0 : power_heuristic(e.pdf, bsdf_pdf(m, n, wo, w));
              deposit(depth + 1, throughput * f * e.li * (cos_s / e.pdf * mis));
            }
          }
        }
      }
    }
    const Pcg32::Draw3 u3 = rng.uniform3();
    const BsdfSample b = bsdf_sample(m, n, wo, u3.u1, u3.u2, u3.u3);
    if (!b.valid) break;
    const double p_bsdf = b.delta ? 0.0 : bsdf_pdf(m, n, wo, b.wo);
    throughput *= b.weight;
    if (!russian_roulette(throughput, rng, ctx.rr_threshold)) break;
    Hit hit;
    ++rays;
    if (!ctx.tracer.intersect(s.position + n * eps, b.wo, 0.0, 1e300, hit)) {
      // Left the scene: the sky and the sun's disk (after a mirror bounce, weight 1).
      const Vec3 le = ctx.lights.escaped(b.wo);
      if (le.x > 0 || le.y > 0 || le.z > 0)
        deposit(depth + 1, throughput * le * (b.delta ? 1.0 : power_heuristic(p_bsdf, ctx.lights.pdf_escaped(b.wo))));
      break;
    }
    const SurfaceHit next = make_surface_hit(ctx, hit, b.wo);
    const Vec3 le = emitted_radiance(ctx.scene, next, -b.wo);
    if (le.x > 0 || le.y > 0 || le.z > 0) {
      double mis = 1.0;  // after a mirror bounce only this strategy can find the emitter
      if (!b.delta) mis = power_heuristic(p_bsdf, ctx.lights.pdf_hit(next.triangle, hit.t * hit.t, std::abs(glm::dot(next.face_normal, b.wo))));
      deposit(depth + 1, throughput * le * mis);
    }
    s = next;
    wo = -b.wo;
  }
  return rays;
}

}  // namespace shbake
