// Light paths: Markov chains that start on the emitters and carry flux through the scene.
#pragma once

#include "bsdf.h"
#include "sobol.h"
#include "trace_context.h"

namespace shbake {

/// A node of a light path that can be connected to sample points.
/// depth 0: a point on an emitter (normal = its front side; the connection factor is 1/pi).
/// depth >= 1: a surface hit; normal faces the side the light came from, wi points back along it.
struct PathNode {
  Vec3 position, normal, wi;
  Vec3 beta;  // flux carried (RGB), already divided by every sampling pdf
  uint32_t triangle = 0;
  int depth = 0;
};

/// The first random numbers of a light path, when they come from a randomized quasi-Monte Carlo
/// point (sobol.h) instead of the path's stream: u[0], u[1] the point on the emitter triangle,
/// u[2] the triangle, u[3], u[4] the emission direction, u[5..7] the first bounce. The emitter's
/// point takes Sobol' dimensions 0 and 1, the pair that forms a (0, m, 2)-net: the set of a
/// batch's emitter points is then stratified over the lights, for every sample point at once.
struct LightPathDims {
  static constexpr int kCount = 8;
  double u[kCount];
};

/// Traces one light path: emitter triangle by power, point uniform on it, cosine direction; then
/// BSDF sampling with Russian roulette. Calls visit(node) for every node a shadow ray can reach
/// (the emitter point and every non-delta surface hit). Returns the number of rays traced. With
/// `dims`, the emission and the first bounce use its numbers (the rest, and Russian roulette,
/// draw from rng); without, everything draws from rng.
template <class Visit>
int trace_light_path(const TraceContext& ctx, Pcg32& rng, Visit&& visit, const LightPathDims* dims = nullptr) {
  const Pcg32::Draw3 ue = dims ? Pcg32::Draw3{dims->u[2], dims->u[0], dims->u[1]} : rng.uniform3();
  const EmitterSample e = ctx.emitters.sample(ue.u1, ue.u2, ue.u3);
  PathNode node;
  node.position = e.position;
  node.normal = e.normal;
  node.wi = e.normal;
  // Flux: Le cos / (pdf_area * cos / pi) = pi Le / pdf_area.
  node.beta = e.radiance * (std::numbers::pi / e.pdf_area);
  node.triangle = e.triangle;
  node.depth = 0;
  visit(node);
  const Vec3 beta0 = node.beta;
  Vec3 throughput(1.0);  // product of the f cos / pdf factors and roulette weights
  const Pcg32::Draw2 ud = dims ? Pcg32::Draw2{dims->u[3], dims->u[4]} : rng.uniform2();
  Vec3 dir = Frame(e.normal).to_world(sample_cosine_hemisphere(ud.u1, ud.u2));
  Vec3 origin = e.position + e.normal * ctx.tracer.epsilon();
  int rays = 0;
  for (int depth = 1; depth <= ctx.max_depth; ++depth) {
    Hit hit;
    ++rays;
    if (!ctx.tracer.intersect(origin, dir, 0.0, 1e300, hit)) break;
    const SurfaceHit s = make_surface_hit(ctx.scene, hit, dir);
    const Material& m = ctx.scene.material_of(s.triangle);
    node.position = s.position;
    node.normal = s.facing_normal;
    node.wi = -dir;
    node.triangle = s.triangle;
    node.depth = depth;
    if (!m.reflects()) break;
    if (!m.mirror) visit(node);
    const Pcg32::Draw3 ub = dims && depth == 1 ? Pcg32::Draw3{dims->u[5], dims->u[6], dims->u[7]} : rng.uniform3();
    const BsdfSample b = bsdf_sample(m, node.normal, node.wi, ub.u1, ub.u2, ub.u3);
    if (!b.valid) break;
    throughput *= b.weight;
    if (!russian_roulette(throughput, rng, ctx.rr_threshold)) break;
    node.beta = beta0 * throughput;
    dir = b.wo;
    origin = s.position + s.facing_normal * ctx.tracer.epsilon();
  }
  return rays;
}

/// The light paths of one batch, as the estimators that connect them trace them (the bake's local
/// estimator and the render's double local one): path `path` takes its emission and first bounce
/// from point `path` of the batch's own Owen-scrambled Sobol' set (randomized QMC, seeded from seed
/// and batch apart from rng) when `sobol`, everything else from rng. Calls visit(node) for every
/// connectable node; returns the rays traced.
template <class Visit>
uint64_t trace_batch_light_paths(const TraceContext& ctx, Pcg32& rng, uint64_t seed, uint64_t batch, uint32_t paths, bool sobol, Visit&& visit) {
  static_assert(LightPathDims::kCount <= kSobolDimensions);
  const ScrambledSobol scrambled(splitmix64(seed * 0xD1B54A32D192ED03ULL + batch) ^ 0x50B01ULL);
  LightPathDims dims;
  uint64_t rays = 0;
  for (uint32_t path = 0; path < paths; ++path) {
    if (sobol)
      for (int d = 0; d < LightPathDims::kCount; ++d) dims.u[d] = scrambled.sample(path, d);
    rays += trace_light_path(ctx, rng, visit, sobol ? &dims : nullptr);
  }
  return rays;
}

}  // namespace shbake
