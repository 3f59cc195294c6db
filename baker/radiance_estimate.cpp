// Path tracing with next-event estimation and multiple importance sampling. See radiance_estimate.h.
//
// At every non-delta node the direct light is estimated twice, by an emitter point (area pdf
// converted to solid angle, p_light = pdf_area d^2 / cos_e) and by the BSDF-sampled ray when it
// hits an emitter, each weighted by the power heuristic (Veach 1997, ch. 9). Near a crease the
// emitter sample's 1/d^2 would give infinite variance; the BSDF sample takes those directions over.
#include "radiance_estimate.h"

namespace shbake {

RadianceEstimate estimate_reflected_radiance(const TraceContext& ctx, const SurfaceHit& start, const Vec3& wo_start, Pcg32& rng) {
  RadianceEstimate out;
  out.rays = trace_reflected_radiance(ctx, start, wo_start, rng, [&](int, const Vec3& value) { out.radiance += value; });
  return out;
}

}  // namespace shbake
