// The estimators of `shbake render`: the seed's double local estimate from a camera, and path tracing from the eye as its baseline.
#pragma once

#include "estimator.h"
#include "local_estimator.h"
#include "render_view.h"
#include "trace_context.h"
#include "visualization_points.h"

namespace shbake {

/// Adds an RGB value to a pixel's three accumulator slots (render_view.h's layout).
inline void add_to_pixel(std::vector<double>& accum, size_t pixel, const Vec3& value) {
  for (int c = 0; c < 3; ++c) accum[3 * pixel + c] += value[c];
}

/// `shbake render`'s estimator (docs/RENDER.md). A batch jitters one camera ray per pixel (a box
/// filter), follows it through mirrors to its visualization point p (visualization_points.h), and
/// traces `paths` light paths as the bake does (light_path.h). Every node x of every path is
/// connected to every p by a shadow ray:
///     L(p -> eye) += T beta f_x(w_in, x -> p) min(G, b) f_p(x -> p, eye) ,  G = cos_x cos_p / d^2,
/// T the chain's mirror reflectances. That is the local estimate of the bake with the point's BRDF
/// toward the eye in place of its SH lobe: a connection per node and pixel, so one light path
/// lights the whole image (the paper's figs. 3-5). The clamp of G at b = 1 / r^2 and the
/// Kollig-Keller gathers that give back what it left out are the bake's (local_estimator.cpp),
/// sampled by the point's BRDF; the gathers also carry what reaches p straight off a mirror, which
/// no connection can (a mirror node has a delta BRDF). Unbiased apart from the mirror cap.
class DoubleLocalEstimator final : public Estimator {
 public:
  /// kernel: clamp_fraction, gathers_per_path and sobol_light_paths are used (the rest are the
  /// bake's allocation rules for points, which a render does not adapt).
  DoubleLocalEstimator(const TraceContext& ctx, const RenderView& view, const KernelParams& kernel);
  /// `paths` light paths and one camera ray per pixel. accum holds 3 values per pixel (render_view.h).
  BatchCounts run_batch(uint64_t seed, uint64_t batch, uint32_t paths, std::vector<double>& accum) const override;
  double clamp_radius() const { return clamp_radius_; }

 private:
  struct Pending {
    uint32_t pixel;
    Vec3 value;
  };
  void connect(const PathNode& node, const std::vector<VisualizationPoint>& vis, std::vector<ShadowRay>& rays,
               std::vector<Pending>& pending, std::vector<double>& accum, BatchCounts& counts) const;
  void flush(std::vector<ShadowRay>& rays, std::vector<Pending>& pending, std::vector<double>& accum, BatchCounts& counts) const;
  void gather(uint32_t pixel, const VisualizationPoint& v, Pcg32& rng, double scale, std::vector<double>& accum, BatchCounts& counts) const;

  const TraceContext& ctx_;
  RenderView view_;
  KernelParams kernel_;
  double clamp_radius_ = 0;
  double clamp_b_;            // b = 1 / radius^2, or +inf
  bool has_mirrors_ = false;  // some material is a reflecting mirror: the gathers also carry what reaches a point off one
};

/// `shbake render --estimator forward`: the baseline, path tracing from the eye. `paths` samples per
/// pixel and batch, each a jittered camera ray, the emission it meets, and the radiance reflected
/// toward it by path tracing with next-event estimation and MIS (radiance_estimate.h).
class CameraPathEstimator final : public Estimator {
 public:
  CameraPathEstimator(const TraceContext& ctx, const RenderView& view);
  BatchCounts run_batch(uint64_t seed, uint64_t batch, uint32_t paths, std::vector<double>& accum) const override;

 private:
  const TraceContext& ctx_;
  RenderView view_;
};

}  // namespace shbake
