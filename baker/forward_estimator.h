// The forward estimator: paths traced from every sample point, as per-probe bakers do, projected through the same lobes.
#pragma once

#include "estimator.h"
#include "lobe_projector.h"
#include "trace_context.h"

namespace shbake {

/// The baseline the local estimator is measured against (Godot, Unity and DDGI bake this way): from
/// every sample point and side, sample directions, estimate the radiance arriving along each by
/// path tracing with next-event estimation (radiance_estimate.h), and project it onto SH through
/// the point's lobe (lobe_projector.h). The light arriving directly from emitters is estimated by
/// both an emitter point and the sampled direction, combined by the power heuristic, so that small
/// lights do not depend on a direction hitting them. No kernel clamp is needed: the first hop
/// samples directions, so there is no 1/d^2 at the point; at the hit, MIS keeps the next-event
/// estimate finite (see radiance_estimate.cpp).
class ForwardEstimator final : public Estimator {
 public:
  ForwardEstimator(const TraceContext& ctx, const SamplePoints& points);
  /// `paths` samples at every point and side.
  BatchCounts run_batch(uint64_t seed, uint64_t batch, uint32_t paths, std::vector<double>& accum) const override;

 private:
  void sample_point(uint32_t i, int side, Pcg32& rng, std::vector<double>& accum, std::vector<double>& sh, BatchCounts& counts) const;
  const TraceContext& ctx_;
  const SamplePoints& pts_;
  LobeProjector lobes_;
};

}  // namespace shbake
