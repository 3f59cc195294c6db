// Ray queries against the scene: the one narrow interface behind which Embree lives.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "scene.h"

namespace shbake {

struct Hit {
  double t = 0;
  uint32_t triangle = 0;
  double u = 0, v = 0;  // barycentrics of vertices 1 and 2
};

/// A shadow ray from origin toward origin + dir * tfar (dir need not be unit). After occluded(),
/// `blocked` says whether anything lies in (tnear, tfar).
struct ShadowRay {
  Vec3 org, dir;
  double tnear, tfar;
  bool blocked;
};

class RayTracer {
 public:
  /// Builds Embree's acceleration structure over the scene's triangles. device_config is Embree's
  /// device configuration string (rtcNewDevice; empty: its defaults). Every error Embree reports
  /// while building throws std::runtime_error naming the step and Embree's message.
  explicit RayTracer(const Scene& scene, const std::string& device_config = {});
  ~RayTracer();
  RayTracer(const RayTracer&) = delete;
  RayTracer& operator=(const RayTracer&) = delete;

  /// Closest hit along org + t dir, t in (tnear, tfar); dir is a unit vector. False on a miss.
  bool intersect(const Vec3& org, const Vec3& dir, double tnear, double tfar, Hit& hit) const;

  /// Answers many shadow rays at once through Embree's ray-stream interface.
  void occluded(std::span<ShadowRay> rays) const;

  /// The distance from p to the nearest point of any triangle, if that is below max_distance;
  /// max_distance otherwise (Embree's point query over the same BVH, rtcPointQuery).
  double distance_to_surface(const Vec3& p, double max_distance) const;

  /// A length below which distances are numerical noise for this scene (ray offsets).
  double epsilon() const { return epsilon_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  double epsilon_;
};

}  // namespace shbake
