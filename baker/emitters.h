// The emitters of a scene as a distribution: pick a triangle by power, a point uniformly on it.
#pragma once

#include <array>
#include <vector>

#include "guided_cdf.h"
#include "scene.h"

namespace shbake {

struct EmitterSample {
  uint32_t triangle = 0;
  Vec3 position{0.0}, normal{0.0};  // normal: the emitting (front) side, unit
  Vec3 radiance{0.0};               // Ke
  double pdf_area = 0;              // probability density per unit area: p(triangle) / area
};

class EmitterSet {
 public:
  explicit EmitterSet(const Scene& scene);
  /// Total emitted flux, Phi = sum over emitters of pi * area * Ke (RGB).
  Vec3 total_power() const { return total_power_; }
  size_t size() const { return triangles_.size(); }
  EmitterSample sample(double u_pick, double u1, double u2) const;
  /// Density per unit area with which sample() returns a point on triangle t (0 if t does not emit).
  double pdf_area(uint32_t t) const;

 private:
  /// What sample() needs of emitter i, precomputed (exactly the values it computed from the scene
  /// on every call before) and kept together: a sample touches one of these and the cdf.
  struct Emitter {
    std::array<Vec3, 3> corners;
    Vec3 normal, radiance;
    double pdf_area;
  };
  const Scene& scene_;
  std::vector<uint32_t> triangles_;
  std::vector<Emitter> emitters_;
  std::vector<double> prob_of_triangle_;
  GuidedCdf search_;  // the emitters' cumulative power, normalised
  Vec3 total_power_{0.0};
};

}  // namespace shbake
