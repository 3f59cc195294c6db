// Light paths: Markov chains that start on the lights and carry flux through the scene.
#pragma once

#include <algorithm>

#include "bsdf.h"
#include "sobol.h"
#include "trace_context.h"

namespace shbake {

/// A node of a light path that can be connected to sample points.
/// depth 0: a point on an emitter (normal = its front side; the connection factor is 1/pi), or a
///   lamp (lamp >= 0; beta is I / p(pick), the lamp's profile applies toward each point, and there
///   is no emitter cosine). The sun and the sky have no depth-0 node.
/// depth >= 1: a surface hit; normal faces the side the light came from, wi points back along it.
struct PathNode {
  Vec3 position, normal, wi;
  Vec3 beta;  // flux carried (RGB), already divided by every sampling pdf
  Vec3 kd{0.0};  // the diffuse albedo at a surface hit (its material's Kd times its texture)
  uint32_t triangle = 0;
  int depth = 0;
  int lamp = -1;
};

/// The factors of connecting node x to a point in direction w_out (unit, from x toward the point):
/// the node's cosine cos_x (1 for a lamp) and its f (1/pi for an emitter's point, the lamp's
/// profile, else the BSDF). False when nothing leaves x toward w_out.
inline bool node_toward(const TraceContext& ctx, const PathNode& node, const Vec3& w_out, double& cos_x, Vec3& f) {
  if (node.lamp >= 0) {
    cos_x = 1.0;
    f = Vec3(ctx.lights.lamp_profile(node.lamp, w_out));
    return f.x > 0;
  }
  cos_x = glm::dot(node.normal, w_out);
  if (cos_x <= 0) return false;
  if (node.depth == 0) {
    f = Vec3(1.0 / std::numbers::pi);
    return true;
  }
  f = bsdf_eval(ctx.scene.material_of(node.triangle).with_kd(node.kd), node.normal, node.wi, w_out);
  return f.x > 0 || f.y > 0 || f.z > 0;
}

/// node_toward for one node and many directions (a node's connections to every point): what does
/// not depend on the direction is worked out once. An emitter's point and a Lambertian node have
/// the same f toward every direction on their front side, so only the cosine is left per
/// direction; lamps and Phong nodes take node_toward itself. Returns exactly node_toward's values.
class NodeConnector {
 public:
  NodeConnector(const TraceContext& ctx, const PathNode& node) : ctx_(ctx), node_(node) {
    if (node.lamp >= 0) return;
    if (node.depth == 0) {
      constant_ = true;
      f_ = Vec3(1.0 / std::numbers::pi);
      return;
    }
    const Reflectance m = ctx.scene.material_of(node.triangle).with_kd(node.kd);
    if (m.mirror || m.has_phong()) return;
    constant_ = true;
    f_ = diffuse_bsdf(m.kd);
  }
  bool toward(const Vec3& w_out, double& cos_x, Vec3& f) const {
    if (!constant_) return node_toward(ctx_, node_, w_out, cos_x, f);
    cos_x = glm::dot(node_.normal, w_out);
    if (cos_x <= 0) return false;
    f = f_;
    return f.x > 0 || f.y > 0 || f.z > 0;
  }

 private:
  const TraceContext& ctx_;
  const PathNode& node_;
  bool constant_ = false;
  Vec3 f_{0.0};
};

/// The first random numbers of a light path, when they come from a randomized quasi-Monte Carlo
/// point (sobol.h) instead of the path's stream: u[0], u[1] the point on the light (on the emitter
/// triangle, or on the disk of a sun's or the sky's paths), u[2] the light and triangle, u[3],
/// u[4] the emission direction, u[5..7] the first bounce, u[8..10] the second and u[11..13] the
/// third (the BSDF's lobe and direction), of which the first `bounces` are used. The emitter's
/// point takes Sobol' dimensions 0 and 1, the pair that forms a (0, m, 2)-net: the set of a
/// batch's emitter points is then stratified over the lights, for every sample point at once.
struct LightPathDims {
  static constexpr int kMaxBounces = 3;
  static constexpr int kCount = 5 + 3 * kMaxBounces;
  double u[kCount];
  int bounces = 1;
};

/// Traces one light path: a light by power, a point on it (lights.h emit), a direction; then
/// BSDF sampling with Russian roulette. Calls visit(node) for every node a shadow ray can reach
/// (an emitter's point or a lamp, and every non-delta surface hit). Returns the number of rays
/// traced. With `dims`, the emission and the first dims->bounces bounces use its numbers (the rest, and Russian
/// roulette, draw from rng); without, everything draws from rng.
template <class Visit>
int trace_light_path(const TraceContext& ctx, Pcg32& rng, Visit&& visit, const LightPathDims* dims = nullptr) {
  const Pcg32::Draw3 ue = dims ? Pcg32::Draw3{dims->u[2], dims->u[0], dims->u[1]} : rng.uniform3();
  EmittedRay e = ctx.lights.emit(ue.u1, ue.u2, ue.u3);
  PathNode node;
  if (e.has_node) {
    node.position = e.node_position;
    node.normal = e.node_normal;
    node.wi = e.node_normal;
    node.beta = e.node_beta;
    node.triangle = e.triangle;
    node.depth = 0;
    node.lamp = e.lamp;
    visit(node);
  }
  node.lamp = -1;
  const Pcg32::Draw2 ud = dims ? Pcg32::Draw2{dims->u[3], dims->u[4]} : rng.uniform2();
  ctx.lights.emit_direction(e, ud.u1, ud.u2);
  const Vec3 beta0 = e.beta;
  node.beta = beta0;  // the first hit's (an area emitter's beta0 is its node's)
  Vec3 throughput(1.0);  // product of the f cos / pdf factors and roulette weights
  Vec3 dir = e.dir;
  Vec3 origin = e.origin + e.offset_normal * ctx.tracer.epsilon();
  int rays = 0;
  for (int depth = 1; depth <= ctx.max_depth; ++depth) {
    Hit hit;
    ++rays;
    if (!ctx.tracer.intersect(origin, dir, 0.0, 1e300, hit)) break;
    const SurfaceHit s = make_surface_hit(ctx, hit, dir);
    const Reflectance m = s.reflectance(ctx.scene);
    node.kd = s.kd;
    node.position = s.position;
    node.normal = s.facing_normal;
    node.wi = -dir;
    node.triangle = s.triangle;
    node.depth = depth;
    if (!m.reflects()) break;
    if (!m.mirror) visit(node);
    const int q = 5 + 3 * (depth - 1);  // this bounce's first Sobol' dimension
    const Pcg32::Draw3 ub = dims && depth <= dims->bounces ? Pcg32::Draw3{dims->u[q], dims->u[q + 1], dims->u[q + 2]} : rng.uniform3();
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
/// estimator and the render's double local one): path `path` takes its emission and first `sobol_bounces` bounces
/// from point `path` of the batch's own Owen-scrambled Sobol' set (randomized QMC, seeded from seed
/// and batch apart from rng) when `sobol`, everything else from rng. Calls visit(node) for every
/// connectable node; returns the rays traced.
template <class Visit>
uint64_t trace_batch_light_paths(const TraceContext& ctx, Pcg32& rng, uint64_t seed, uint64_t batch, uint32_t paths, bool sobol,
                                 int sobol_bounces, Visit&& visit) {
  static_assert(LightPathDims::kCount <= kSobolDimensions);
  const ScrambledSobol scrambled(splitmix64(seed * 0xD1B54A32D192ED03ULL + batch) ^ 0x50B01ULL);
  LightPathDims dims;
  dims.bounces = std::clamp(sobol_bounces, 0, LightPathDims::kMaxBounces);
  const int used = 5 + 3 * dims.bounces;
  uint64_t rays = 0;
  for (uint32_t path = 0; path < paths; ++path) {
    if (sobol)
      for (int d = 0; d < used; ++d) dims.u[d] = scrambled.sample(path, d);
    rays += trace_light_path(ctx, rng, visit, sobol ? &dims : nullptr);
  }
  return rays;
}

}  // namespace shbake
