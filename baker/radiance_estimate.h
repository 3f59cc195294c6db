// An unbiased estimate of the radiance leaving a surface point toward a direction, by path tracing with next-event estimation.
#pragma once

#include "bsdf.h"
#include "trace_context.h"

namespace shbake {

struct RadianceEstimate {
  Vec3 radiance{0.0};
  int rays = 0;
};

/// Radiance reflected at s toward wo (emission at s itself excluded): a path from s that samples
/// the BSDF, ends by Russian roulette, and at every non-delta node estimates the direct light both
/// by one emitter point (chosen as the light paths choose theirs) and by the BSDF-sampled ray,
/// combined by multiple importance sampling. After a mirror bounce only the ray can see emission.
RadianceEstimate estimate_reflected_radiance(const TraceContext& ctx, const SurfaceHit& s, const Vec3& wo, Pcg32& rng);

/// Ke of the hit's material if wo leaves its front (emitting) side, else 0.
inline Vec3 emitted_radiance(const Scene& scene, const SurfaceHit& s, const Vec3& wo) {
  const Material& m = scene.material_of(s.triangle);
  return (m.is_emitter() && glm::dot(s.face_normal, wo) > 0) ? m.ke : Vec3(0.0);
}

}  // namespace shbake
