// What every path-tracing routine needs to see of the scene: geometry, rays, lights and the path limits.
#pragma once

#include <algorithm>

#include <limits>

#include "lights.h"
#include "ray_tracer.h"
#include "rng.h"
#include "scene.h"

namespace shbake {

struct TraceContext {
  const Scene& scene;
  const RayTracer& tracer;
  const LightSet& lights;
  /// Safety net only: paths end by Russian roulette. At albedo rho a cap of K bounces loses
  /// rho^(K+1) of the light: at the default 100000 that is e^-100 at rho = 0.999 (a cap of 1000
  /// would lose 37% there).
  int max_depth = 100000;
  /// Russian roulette starts once the path throughput falls below this (see russian_roulette).
  double rr_threshold = 1.0;
};

/// A point where a ray met a surface: position, unit geometric normal of the face (front side),
/// the normal turned toward the side the ray came from, and the diffuse albedo there (the
/// material's Kd times its texture at the hit).
struct SurfaceHit {
  Vec3 position, face_normal, facing_normal;
  Vec3 kd{0.0};
  uint32_t triangle = 0;

  /// The reflection model at the hit: its material with the albedo of the hit.
  Reflectance reflectance(const Scene& scene) const { return scene.material_of(triangle).with_kd(kd); }
};

/// The hit of a ray of unit direction ray_dir. Its position is the point on the triangle (from the
/// barycentrics) stepped back along the ray by min(epsilon, t / 2), so that it lies on the ray's
/// free segment, in the room the ray came from. The barycentrics are floats: the point on the
/// triangle is off by about 1e-7 of the triangle's size *within its plane*, and where a ray meets
/// a floor right at the foot of a wall that stands on it (a T-junction), that error alone can put
/// the point on the far side of the wall; every ray and connection from it would then start behind
/// the wall (Transport.NoLightThroughContacts: a path from the dark room hit the floor at the
/// partition's foot, at x = 0.899999976 for a wall at x = 0.9, and went on in the lit room). The
/// step is a thousand times that error and moves the point by at most an epsilon (1e-5 of the
/// scene's diagonal), a shift that no estimate can see but the corners' 1/d^2, which the clamp
/// bounds. Offsets off the surface (+ epsilon facing_normal) are then taken from there.
inline SurfaceHit make_surface_hit(const TraceContext& ctx, const Hit& hit, const Vec3& ray_dir) {
  const Scene& scene = ctx.scene;
  SurfaceHit s;
  const auto& tri = scene.triangles[hit.triangle];
  const Vec3 on_triangle = (1.0 - hit.u - hit.v) * scene.positions[tri[0]] + hit.u * scene.positions[tri[1]] + hit.v * scene.positions[tri[2]];
  s.position = on_triangle - ray_dir * std::min(ctx.tracer.epsilon(), 0.5 * hit.t);
  s.face_normal = glm::normalize(scene.triangle_cross(hit.triangle));
  s.facing_normal = glm::dot(s.face_normal, ray_dir) < 0 ? s.face_normal : -s.face_normal;
  s.triangle = hit.triangle;
  s.kd = scene.albedo_at(hit.triangle, hit.u, hit.v);
  return s;
}

/// A shadow ray between two points that are both already offset off their surfaces (by the
/// tracer's epsilon along the side's normal), tested over the whole segment but the last
/// kShadowStopShare of an epsilon. The end point lies an epsilon in front of its own surface, so
/// that surface cannot block it, and anything nearer the end than that is round-off. (A stop at a
/// fixed fraction of the length, as before, left the last 1e-4 of a ray untested: at the scene's
/// size that is ten epsilons, and a node that near a contact line, e.g. on the floor beside a wall
/// that stands on it, was connected through the wall to the whole room behind it.)
inline constexpr double kShadowStopShare = 0.01;
inline ShadowRay shadow_ray_between(const TraceContext& ctx, const Vec3& from, const Vec3& to) {
  ShadowRay ray;
  ray.org = from;
  ray.dir = to - from;
  ray.tnear = 0;
  const double len = glm::length(ray.dir);
  ray.tfar = len > 0 ? std::max(0.0, 1.0 - kShadowStopShare * ctx.tracer.epsilon() / len) : 0.0;
  ray.blocked = false;
  return ray;
}

/// The shadow ray that tests whether the light of next-event sample s reaches `org` (already
/// offset off its surface): to just in front of an emitter's point, to a lamp, or to infinity for
/// the sun and the sky.
inline ShadowRay light_shadow_ray(const TraceContext& ctx, const Vec3& org, const LightSample& s) {
  if (!s.infinite) return shadow_ray_between(ctx, org, s.target + s.target_normal * ctx.tracer.epsilon());
  ShadowRay ray;
  ray.org = org;
  ray.dir = s.wi;
  ray.tnear = 0;
  ray.tfar = std::numeric_limits<double>::infinity();
  ray.blocked = false;
  return ray;
}

/// Whether the light of next-event sample s reaches `org`: one light_shadow_ray.
inline bool light_visible(const TraceContext& ctx, const Vec3& org, const LightSample& s) {
  ShadowRay ray = light_shadow_ray(ctx, org, s);
  ctx.tracer.occluded({&ray, 1});
  return !ray.blocked;
}

/// The share of a near-field contribution that the connections' clamp min(G, b) left out,
/// (1 - b / G)^+: what the Kollig-Keller gathers add back.
inline double clamped_share(double g, double b) { return g > b ? 1.0 - b / g : 0.0; }

/// Russian roulette on the path throughput t (the product of the f cos / pdf factors): survive with
/// q = min(1, max channel of t / threshold) and divide t by q, so that an ended path's expected
/// contribution is carried by the survivors (unbiased). At threshold 1 every node carries the same
/// weight and a path's length is geometric, with a spread as large as its mean at any albedo: at
/// albedo 0.999 that spread dominates the error. A lower threshold traces the first bounces
/// deterministically (down to throughput `threshold`) and leaves only the tail to chance: about
/// ln(threshold) / ln(rho) more bounces per path, far less spread (docs/STABILITY.md).
/// Returns false when the path ends.
inline bool russian_roulette(Vec3& throughput, Pcg32& rng, double threshold = 1.0) {
  const double q = std::min(1.0, std::max({throughput.x, throughput.y, throughput.z}) / threshold);
  if (!(q > 0.0)) return false;
  if (q >= 1.0) return true;
  if (rng.uniform() >= q) return false;
  throughput /= q;
  return true;
}

}  // namespace shbake
