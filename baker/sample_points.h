// The sample points of a bake (mesh vertices, then volume probes) and their accumulator layout.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "band_rule.h"
#include "scene.h"
#include "sh_ply.h"

namespace shbake {

/// Points [0, surface_count) are output vertices: a scene vertex shared by faces of different
/// materials, or by faces whose normals differ by more than kCreaseAngleDegrees, becomes several
/// points, so that radiance is never averaged across a material boundary or a crease. Points from
/// surface_count on are probes in free space (kind Probe), which store the incident radiance.
struct SamplePoints {
  int order = 0;
  std::vector<Vec3> position;         // the vertex itself (written to the file)
  std::vector<Vec3> sample_position;  // where connections end: nudged a hair into its faces (see .cpp)
  std::vector<Vec3> normal;           // unit, area-weighted over the point's faces, front side
  std::vector<uint32_t> material;   // kNoMaterial for probes
  std::vector<SampleKind> kind;
  std::vector<uint32_t> coeff_count;  // coefficients per side and channel the material can show
  std::vector<uint8_t> sides;         // 2 (front, back) for reflectors, 1 for mirrors (incident field)
  std::vector<size_t> offset;         // first accumulator slot; slot = offset + (side * count + k) * 3 + c
  size_t slot_count = 0;
  std::vector<std::array<uint32_t, 3>> faces;  // of the surface points
  size_t surface_count = 0;

  size_t size() const { return position.size(); }
  bool is_probe(size_t i) const { return kind[i] == SampleKind::Probe; }
  size_t slot(size_t i, int side, int k, int c) const { return offset[i] + (size_t(side) * coeff_count[i] + k) * 3 + c; }
};

inline constexpr double kCreaseAngleDegrees = 30.0;
inline constexpr uint32_t kNoMaterial = 0xFFFFFFFFu;

/// Each point's coeff_count holds the bands its material keeps under `rule` (band_rule.h).
SamplePoints build_surface_points(const Scene& scene, int order, BandRule rule = BandRule::All);

/// Appends probes at the given positions: (order + 1)^2 coefficients of incident radiance, one side.
void append_probes(SamplePoints& points, const std::vector<Vec3>& positions);

}  // namespace shbake
