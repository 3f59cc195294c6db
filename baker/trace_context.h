// What every path-tracing routine needs to see of the scene: geometry, rays, emitters and the path limits.
#pragma once

#include "emitters.h"
#include "ray_tracer.h"
#include "rng.h"
#include "scene.h"

namespace shbake {

struct TraceContext {
  const Scene& scene;
  const RayTracer& tracer;
  const EmitterSet& emitters;
  /// Safety net only: paths end by Russian roulette. At albedo rho a cap of K bounces loses
  /// rho^(K+1) of the light; 1000 keeps that below 1e-4 up to rho = 0.99.
  int max_depth = 1000;
};

/// A point where a ray met a surface: position, unit geometric normal of the face (front side),
/// and the normal turned toward the side the ray came from.
struct SurfaceHit {
  Vec3 position, face_normal, facing_normal;
  uint32_t triangle = 0;
};

inline SurfaceHit make_surface_hit(const Scene& scene, const Hit& hit, const Vec3& ray_dir) {
  SurfaceHit s;
  const auto& tri = scene.triangles[hit.triangle];
  s.position = (1.0 - hit.u - hit.v) * scene.positions[tri[0]] + hit.u * scene.positions[tri[1]] + hit.v * scene.positions[tri[2]];
  s.face_normal = glm::normalize(scene.triangle_cross(hit.triangle));
  s.facing_normal = glm::dot(s.face_normal, ray_dir) < 0 ? s.face_normal : -s.face_normal;
  s.triangle = hit.triangle;
  return s;
}

/// Russian roulette on the path throughput (the product of the f cos / pdf factors): survive with
/// q = min(1, max channel), and divide by q. Returns false when the path ends.
inline bool russian_roulette(Vec3& throughput, Pcg32& rng) {
  const double q = std::min(1.0, std::max({throughput.x, throughput.y, throughput.z}));
  if (!(q > 0.0) || rng.uniform() >= q) return false;
  throughput /= q;
  return true;
}

}  // namespace shbake
