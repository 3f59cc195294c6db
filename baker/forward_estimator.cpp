// Per-point path tracing projected onto SH. See forward_estimator.h.
//
// A point p stores sum_k C_k Y_k with C_k = integral over the sphere of L_in(p, w) c(w) B_k(p, w) dw,
// where c(w) = max(0, cos_p) on the chosen side for a reflecting vertex and 1 for a probe or a
// mirror vertex (their stored function is the incident field; B_k is in lobe_projector.h). One
// sample of that integral combines two strategies (Veach 1997, ch. 9, power heuristic):
//   directions: w from the density p_dir (cosine about the side's normal, or uniform over the
//     sphere), the ray's first hit y, and L_in = Le(y, -w) * weight + L_reflected(y, -w), the latter
//     an unbiased path-traced estimate; deposit L_in c / p_dir;
//   lights:     a next-event sample of the lights (lights.h: an emitter point, its area density
//     converted to solid angle, p_light = pdf_area d^2 / cos_e; a lamp or a delta sun, weight 1;
//     a direction of the sun's disk or the sky), deposit Le c / p_light * weight when visible.
// Only the emission reached directly is weighted; the reflected part has no second strategy. A
// direction that leaves the scene sees the sky and the sun's disk (lights.h escaped).
#include "forward_estimator.h"

#include <cmath>

#include "radiance_estimate.h"
#include "sh.h"

namespace shbake {

namespace {
constexpr double kUniformSpherePdf = 1.0 / (4.0 * std::numbers::pi);
}  // namespace

ForwardEstimator::ForwardEstimator(const TraceContext& ctx, const SamplePoints& points) : ctx_(ctx), pts_(points), lobes_(ctx.scene, points) {}

void ForwardEstimator::sample_point(uint32_t i, int side, Pcg32& rng, std::vector<double>& accum, std::vector<double>& sh,
                                    BatchCounts& counts) const {
  const double eps = ctx_.tracer.epsilon();
  const bool incident = pts_.kind[i] != SampleKind::Outgoing;  // probe or mirror vertex
  const bool probe = pts_.is_probe(i);
  const Vec3 p = pts_.sample_position[i];
  const Vec3 n = side == 0 ? pts_.normal[i] : -pts_.normal[i];  // meaningless for probes
  // Where a ray toward w starts: off the surface on w's side (probes sit in free space).
  auto origin_toward = [&](const Vec3& w) { return probe ? p : p + (glm::dot(pts_.normal[i], w) >= 0 ? eps : -eps) * pts_.normal[i]; };
  // The density of the direction strategy and the point's factor c(w).
  auto dir_pdf = [&](const Vec3& w) { return incident ? kUniformSpherePdf : cosine_hemisphere_pdf(glm::dot(n, w)); };
  auto point_factor = [&](const Vec3& w) { return incident ? 1.0 : std::max(0.0, glm::dot(n, w)); };

  // Light strategy.
  {
    const Pcg32::Draw3 u = rng.uniform3();
    const LightSample e = ctx_.lights.sample(p, u.u1, u.u2, u.u3);
    if (e.valid) {
      const Vec3& w = e.wi;
      const double c = point_factor(w);
      if (c > 0) {
        ++counts.shadow_rays;
        if (light_visible(ctx_, origin_toward(w), e)) {
          const double weight = e.delta ? 1.0 : power_heuristic(e.pdf, dir_pdf(w));
          lobes_.deposit(i, side, e.li * (c / e.pdf * weight), w, accum, sh);
        }
      }
    }
  }
  // Direction strategy.
  Vec3 w;
  if (incident) {
    const double u1 = rng.uniform(), u2 = rng.uniform();  // in this order
    w = sample_uniform_sphere(u1, u2);
  } else {
    const Pcg32::Draw2 u = rng.uniform2();
    w = Frame(n).to_world(sample_cosine_hemisphere(u.u1, u.u2));
  }
  const double pdf = dir_pdf(w), c = point_factor(w);
  if (!(pdf > 0) || !(c > 0)) return;
  Hit hit;
  ++counts.path_rays;
  ++counts.nodes;
  if (!ctx_.tracer.intersect(origin_toward(w), w, 0.0, 1e300, hit)) {
    const Vec3 le = ctx_.lights.escaped(w);  // the sky, a sun's disk
    if (le.x > 0 || le.y > 0 || le.z > 0) lobes_.deposit(i, side, le * (c / pdf * power_heuristic(pdf, ctx_.lights.pdf_escaped(w))), w, accum, sh);
    return;
  }
  const SurfaceHit y = make_surface_hit(ctx_, hit, w);
  Vec3 radiance(0.0);
  const Vec3 le = emitted_radiance(ctx_.scene, y, -w);
  if (le.x > 0 || le.y > 0 || le.z > 0)
    radiance += le * power_heuristic(pdf, ctx_.lights.pdf_hit(y.triangle, hit.t * hit.t, std::abs(glm::dot(y.face_normal, w))));
  const RadianceEstimate reflected = estimate_reflected_radiance(ctx_, y, -w, rng);
  counts.path_rays += reflected.rays;
  radiance += reflected.radiance;
  if (radiance.x > 0 || radiance.y > 0 || radiance.z > 0) lobes_.deposit(i, side, radiance * (c / pdf), w, accum, sh);
}

BatchCounts ForwardEstimator::run_batch(uint64_t seed, uint64_t batch, uint32_t paths, std::vector<double>& accum) const {
  BatchCounts counts;
  Pcg32 rng(splitmix64(seed * 0xD1B54A32D192ED03ULL + batch), batch);
  thread_local std::vector<double> sh;
  sh.resize(sh_count(pts_.order));
  for (uint32_t i = 0; i < pts_.size(); ++i) {
    if (!pts_.is_probe(i) && !ctx_.scene.materials[pts_.material[i]].reflects()) continue;  // it shows its emission only
    for (int side = 0; side < pts_.sides[i]; ++side)
      for (uint32_t s = 0; s < paths; ++s) sample_point(i, side, rng, accum, sh, counts);
  }
  counts.paths = paths;
  const double inv = 1.0 / paths;
  for (double& v : accum) v *= inv;
  return counts;
}

}  // namespace shbake
