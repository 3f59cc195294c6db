// The render's estimators. See camera_estimators.h.
//
// Notation as in local_estimator.cpp: a light-path node x (flux beta, BRDF f_x, normal n_x turned to
// the side its light came from), a visualization point p (BRDF f_p, normal n_p turned toward the
// viewer, wo toward the viewer, the chain's mirror factor T and its m mirrors), d = |x - p| and
// w = (x - p) / d. The radiance p sends toward the eye is
//     L(p, wo) = Le(p, wo) + integral over surfaces y of L(y -> p) f_p(w_y, wo) G(p, y) V(p, y) dA_y,
// G = cos_y cos_p / d^2. A node's flux beta is an unbiased measure of the light arriving at x (the
// light path's densities divided out), so one connection, T beta f_x(w_in, -w) G f_p(w, wo) V,
// estimates the integral at y = x: the local estimate (the seed's eq. 13) evaluated toward the eye,
// whence "double". Its variance is infinite where d -> 0 (the 1/d^2 of G at creases and corners:
// the seed's fig. 6 shows the bursts), so G is clamped at b and the gathers give back
//     integral of L(y -> p) f_p cos_p (1 - b / G)^+ dw
// (Kollig and Keller 2004; G dA_y = cos_p dw), by a direction sampled from f_p cos_p and by a point
// on the emitters for the emitted part, combined by the power heuristic (Veach 1997), exactly as the
// bake's gathers (local_estimator.cpp) but through the BRDF toward the eye instead of the SH lobe.
//
// Multiplicity (--multiplicity K): the reflections a contribution's light made between its
// emitter and the eye. An emitter the chain sees: m (the chain's mirrors). A connection from an
// emitter point (depth 0): 1 + m (reflected at p); from a node at depth j: j + 1 + m (the j hits of
// the light path, mirrors included, and p). A gather's emitted part: 1 + m; its path-traced part:
// k + 1 + m, k the reflections radiance_estimate.h counts from the gather's hit. The filter only
// drops deposits (and the shadow rays of dropped connections, which draw no random numbers), so the
// random streams, and every kept deposit, are those of the full image: for the same seed and
// paths the images of K = 0, 1, 2, ... sum to the full image.
#include "camera_estimators.h"

#include <cmath>
#include <limits>
#include <numbers>

#include "light_path.h"
#include "radiance_estimate.h"

namespace shbake {

namespace {
constexpr size_t kRayChunk = 512;
double channel_sum(const Vec3& v) { return v.x + v.y + v.z; }
bool nonzero(const Vec3& v) { return v.x > 0 || v.y > 0 || v.z > 0; }
}  // namespace

DoubleLocalEstimator::DoubleLocalEstimator(const TraceContext& ctx, const RenderView& view, const KernelParams& kernel)
    : ctx_(ctx), view_(view), kernel_(kernel) {
  clamp_radius_ = kernel.clamp_radius(ctx.scene.bounds.diagonal());
  clamp_b_ = clamp_radius_ > 0 ? 1.0 / (clamp_radius_ * clamp_radius_) : std::numeric_limits<double>::infinity();
  for (const Material& m : ctx.scene.materials) has_mirrors_ = has_mirrors_ || (m.mirror && m.reflects());
}

void DoubleLocalEstimator::connect(const PathNode& node, const std::vector<VisualizationPoint>& vis, std::vector<ShadowRay>& rays,
                                   std::vector<Pending>& pending, std::vector<double>& accum, BatchCounts& counts) const {
  const double eps = ctx_.tracer.epsilon();
  const Vec3 node_org = node.position + node.normal * eps;  // a lamp's normal is 0: its own point
  for (uint32_t i = 0; i < vis.size(); ++i) {
    const VisualizationPoint& v = vis[i];
    if (!v.valid || !view_.keeps(node.depth + 1 + v.mirrors)) continue;
    Vec3 w = node.position - v.position;
    const double d2 = glm::dot(w, w);
    if (!(d2 > 0)) continue;
    w /= std::sqrt(d2);
    const double cos_p = glm::dot(v.normal, w);
    if (cos_p <= 0) continue;  // reflectors are two-sided but do not transmit
    double cos_x;
    Vec3 fx;
    if (!node_toward(ctx_, node, -w, cos_x, fx)) continue;
    const Vec3 fp = bsdf_eval(ctx_.scene.material_of(v.triangle).with_kd(v.kd), v.normal, w, v.wo);
    if (!nonzero(fp)) continue;
    const double g = std::min(cos_x * cos_p / d2, clamp_b_);
    rays.push_back(shadow_ray_between(ctx_, v.position + v.normal * eps, node_org));
    pending.push_back({i, v.throughput * node.beta * fx * fp * g});
    if (rays.size() == kRayChunk) flush(rays, pending, accum, counts);
  }
}

void DoubleLocalEstimator::flush(std::vector<ShadowRay>& rays, std::vector<Pending>& pending, std::vector<double>& accum,
                                 BatchCounts& counts) const {
  ctx_.tracer.occluded(rays);
  counts.shadow_rays += rays.size();
  for (size_t j = 0; j < rays.size(); ++j)
    if (!rays[j].blocked) {
      add_to_pixel(accum, pending[j].pixel, pending[j].value);
      counts.connected_c0 += channel_sum(pending[j].value);
    }
  rays.clear();
  pending.clear();
}

void DoubleLocalEstimator::gather(uint32_t pixel, const VisualizationPoint& v, Pcg32& rng, double scale, std::vector<double>& accum,
                                  BatchCounts& counts) const {
  const double eps = ctx_.tracer.epsilon();
  const Reflectance m = ctx_.scene.material_of(v.triangle).with_kd(v.kd);
  const double b = clamp_b_;
  const Vec3 org = v.position + v.normal * eps;
  const int base = 1 + v.mirrors;  // the reflection at p and the chain's
  const Vec3 t = v.throughput * scale;
  auto deposit = [&](int reflections, const Vec3& value) {
    if (!view_.keeps(reflections) || !nonzero(value)) return;
    add_to_pixel(accum, pixel, value);
    counts.compensated_c0 += channel_sum(value);
  };
  // Light strategy, for the emitted part of the near field (none without a clamp) and all of the
  // sun's and the sky's direct light.
  {
    const Pcg32::Draw3 u = rng.uniform3();
    if (std::isfinite(b) || ctx_.lights.has_infinite()) {
      const LightSample e = ctx_.lights.sample(v.position, u.u1, u.u2, u.u3);
      const Vec3& w = e.wi;
      const double cos_p = e.valid ? glm::dot(v.normal, w) : 0.0;
      const double share = !(cos_p > 0) ? 0.0 : e.infinite ? 1.0 : clamped_share(e.cos_light * cos_p / e.d2, b);
      if (share > 0 && view_.keeps(base)) {
        const Vec3 f = bsdf_eval(m, v.normal, w, v.wo);
        if (nonzero(f)) {
          ++counts.gather_rays;
          if (light_visible(ctx_, org, e)) {
            const double mis = e.delta ? 1.0 : power_heuristic(e.pdf, bsdf_pdf(m, v.normal, v.wo, w));
            deposit(base, t * f * e.li * (cos_p / e.pdf * mis * share));
          }
        }
      }
    }
  }
  // Direction strategy: w from f_p cos_p (its weight f cos / pdf).
  const Pcg32::Draw3 u = rng.uniform3();
  const BsdfSample s = bsdf_sample(m, v.normal, v.wo, u.u1, u.u2, u.u3);
  if (!s.valid) return;
  const double pdf = bsdf_pdf(m, v.normal, v.wo, s.wo);
  // Without mirrors or lights at infinity only the near field (d < clamp radius) can add anything;
  // with them, a mirror at any distance can, and so can the sky.
  const bool far = has_mirrors_ || ctx_.lights.has_infinite();
  const double reach = far ? std::numeric_limits<double>::infinity() : 1.0 / std::sqrt(b);
  Hit hit;
  ++counts.gather_rays;
  if (!ctx_.tracer.intersect(org, s.wo, 0.0, reach, hit)) {
    if (ctx_.lights.has_infinite())
      deposit(base, t * s.weight * ctx_.lights.escaped(s.wo) * power_heuristic(pdf, ctx_.lights.pdf_escaped(s.wo)));
    return;
  }
  const SurfaceHit y = make_surface_hit(ctx_, hit, s.wo);
  const bool via_mirror = ctx_.scene.material_of(y.triangle).mirror;
  const Vec3 to_y = y.position - v.position;
  const double d2 = glm::dot(to_y, to_y);
  const double cos_y = std::abs(glm::dot(y.face_normal, s.wo)), cos_p = glm::dot(v.normal, s.wo);
  const double g = cos_y * cos_p / d2;
  const double near = clamped_share(g, b);  // the share of this direction's kernel the clamp left out
  if (!(near > 0) && !via_mirror) return;
  if (near > 0) {
    const Vec3 le = emitted_radiance(ctx_.scene, y, -s.wo);
    if (nonzero(le)) {
      deposit(base, t * s.weight * le * (power_heuristic(pdf, ctx_.lights.pdf_hit(y.triangle, d2, cos_y)) * near));
    }
  }
  // Reflected at y: off a mirror no connection carries any of it (weight 1), off anything else the
  // connections carried min(G, b) of it.
  const Vec3 share = t * s.weight * (via_mirror ? 1.0 : near);
  counts.gather_rays += trace_reflected_radiance(ctx_, y, -s.wo, rng, [&](int k, const Vec3& l) { deposit(base + k, share * l); });
}

BatchCounts DoubleLocalEstimator::run_batch(uint64_t seed, uint64_t batch, uint32_t paths, std::vector<double>& accum) const {
  BatchCounts counts;
  Pcg32 rng(splitmix64(seed * 0x9E3779B97F4A7C15ULL + batch), batch);
  thread_local std::vector<VisualizationPoint> vis;
  thread_local std::vector<ShadowRay> rays;
  thread_local std::vector<Pending> pending;
  rays.clear();
  pending.clear();
  vis.resize(view_.pixels());
  const double per_batch = double(paths);  // the batch is divided by `paths` at the end
  // One jittered camera ray per pixel; the emitters it sees are exact given the ray.
  for (int py = 0; py < view_.height; ++py)
    for (int px = 0; px < view_.width; ++px) {
      const uint32_t i = uint32_t(py) * uint32_t(view_.width) + uint32_t(px);
      const Pcg32::Draw2 u = rng.uniform2();
      vis[i] = trace_visualization_chain(
          ctx_, view_.eye(), view_.ray(px + u.u1, py + u.u2), view_.max_mirrors,
          [&](int k, const Vec3& le) {
            if (view_.keeps(k)) add_to_pixel(accum, i, le * per_batch);
          },
          counts.path_rays);
    }
  // Light paths, as the bake traces them (randomized QMC emission and first bounce: light_path.h).
  counts.path_rays += trace_batch_light_paths(ctx_, rng, seed, batch, paths, kernel_.sobol_light_paths, kernel_.sobol_bounces, [&](const PathNode& node) {
    ++counts.nodes;
    connect(node, vis, rays, pending, accum, counts);
  });
  counts.paths += paths;
  flush(rays, pending, accum, counts);
  // Gathers: gathers_per_path per path and pixel, rounded at random and weighted to keep the mean
  // (Wald's identity, as in the bake); at least one per batch where mirrors or the sun and the sky need them.
  if ((std::isfinite(clamp_b_) && kernel_.gathers_per_path > 0) || has_mirrors_ || ctx_.lights.has_infinite()) {
    double expected = kernel_.gathers_per_path * paths;
    if (!(expected > 0)) expected = 1;
    const double scale = double(paths) / expected;
    for (uint32_t i = 0; i < vis.size(); ++i) {
      if (!vis[i].valid) continue;
      int gathers = static_cast<int>(std::floor(expected));
      if (rng.uniform() < expected - gathers) ++gathers;
      for (int g = 0; g < gathers; ++g) gather(i, vis[i], rng, scale, accum, counts);
    }
  }
  const double inv = 1.0 / paths;
  for (double& x : accum) x *= inv;
  counts.connected_c0 *= inv;
  counts.compensated_c0 *= inv;
  return counts;
}

CameraPathEstimator::CameraPathEstimator(const TraceContext& ctx, const RenderView& view) : ctx_(ctx), view_(view) {}

BatchCounts CameraPathEstimator::run_batch(uint64_t seed, uint64_t batch, uint32_t paths, std::vector<double>& accum) const {
  BatchCounts counts;
  Pcg32 rng(splitmix64(seed * 0xD1B54A32D192ED03ULL + batch), batch);
  const Vec3 eye = view_.eye();
  for (int py = 0; py < view_.height; ++py)
    for (int px = 0; px < view_.width; ++px) {
      const size_t i = size_t(py) * size_t(view_.width) + size_t(px);
      auto deposit = [&](int k, const Vec3& l) {
        if (view_.keeps(k)) add_to_pixel(accum, i, l);
      };
      for (uint32_t s = 0; s < paths; ++s) {
        const Pcg32::Draw2 u = rng.uniform2();
        const Vec3 dir = view_.ray(px + u.u1, py + u.u2);
        Hit hit;
        ++counts.path_rays;
        ++counts.nodes;
        if (!ctx_.tracer.intersect(eye, dir, 0.0, 1e300, hit)) {
          deposit(0, ctx_.lights.escaped(dir));  // the sky and the sun's disk, seen directly
          continue;
        }
        const SurfaceHit y = make_surface_hit(ctx_, hit, dir);
        deposit(0, emitted_radiance(ctx_.scene, y, -dir));
        counts.path_rays += trace_reflected_radiance(ctx_, y, -dir, rng, deposit);
      }
    }
  counts.paths = paths;
  const double inv = 1.0 / paths;
  for (double& x : accum) x *= inv;
  return counts;
}

}  // namespace shbake
