// The sample points of vertex mode: mesh vertices split by material and crease, with their accumulator layout.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "scene.h"
#include "sh_ply.h"

namespace shbake {

/// One entry per output vertex. A scene vertex shared by faces of different materials, or by faces
/// whose normals differ by more than kCreaseAngleDegrees, becomes several points, so that radiance
/// is never averaged across a material boundary or a crease.
struct SurfacePoints {
  int order = 0;
  std::vector<Vec3> position;         // the vertex itself (written to the file)
  std::vector<Vec3> sample_position;  // where connections end: nudged a hair into its faces (see .cpp)
  std::vector<Vec3> normal;           // unit, area-weighted over the point's faces, front side
  std::vector<uint32_t> material;
  std::vector<SampleKind> kind;
  std::vector<uint32_t> coeff_count;  // coefficients per side and channel the material can show
  std::vector<uint8_t> sides;         // 2 (front, back) for reflectors, 1 for mirrors (incident field)
  std::vector<size_t> offset;         // first accumulator slot; slot = offset + (side * count + k) * 3 + c
  size_t slot_count = 0;
  std::vector<std::array<uint32_t, 3>> faces;

  size_t size() const { return position.size(); }
  size_t slot(size_t i, int side, int k, int c) const { return offset[i] + (size_t(side) * coeff_count[i] + k) * 3 + c; }
};

inline constexpr double kCreaseAngleDegrees = 30.0;

SurfacePoints build_surface_points(const Scene& scene, int order);

}  // namespace shbake
