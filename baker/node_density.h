// The light paths' node density over the scene's surfaces: the balance heuristic's weights between connections and gathers.
#pragma once

#include <algorithm>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "scene.h"

namespace shbake {

/// Where a light-path node lies: its position and the unit normal of the side it lies on (the side
/// its light came from, the side its connections leave from).
struct NodePlace {
  Vec3 position, normal;
};

/// Nodes per unit area and per light path on each side of the scene's surfaces, estimated from
/// the nodes of a pilot of light paths: piecewise constant over the cells of a uniform grid and
/// six directions of the normal (the dominant axis and its sign, so that the two sides of a thin
/// wall keep their own densities). A cell's estimate is (N + 1) / (P (A + A0)), N the pilot's nodes
/// in it, P its paths, A the surface area in it: a prior of one node spread over A0, the area in
/// which the scene's mean density puts one pilot node, so that a cell the pilot missed reads
/// little but not zero, and a cell with hardly any area (a triangle's corner) reads the mean
/// rather than a spike. Any positive function gives unbiased weights (local_estimator.cpp); a
/// better estimate only lowers the variance.
class NodeDensity {
 public:
  NodeDensity() = default;
  /// From the depth >= 1 nodes of `paths` light paths over the scene's triangles. The cells' size
  /// is chosen so that a cell holds about kNodesPerCell pilot nodes on average.
  NodeDensity(const Scene& scene, const std::vector<NodePlace>& nodes, uint64_t paths);

  /// False when there is nothing to estimate from (no node, or no area).
  bool valid() const { return mean_ > 0; }
  /// The density at surface point p on the side whose unit normal is n.
  double at(const Vec3& p, const Vec3& n) const;
  /// at() for each triangle of `scene` at its centroid: its front side's (the side of its
  /// winding's normal) at 2 t, its back side's at 2 t + 1; the mean for a triangle without area.
  std::vector<float> triangle_sides(const Scene& scene) const;
  /// The mean density over both sides of every surface, and the cells' edge.
  double mean() const { return mean_; }
  double cell_size() const { return std::max({cell_.x, cell_.y, cell_.z}); }
  size_t cells() const { return rho_.size(); }

  static constexpr double kNodesPerCell = 16;

 private:
  uint64_t key(const Vec3& p, const Vec3& n) const;
  Vec3 lo_{0.0};
  Vec3 cell_{1.0};  // the cells' edges per axis: the bounds split into whole cells
  int64_t dims_[3] = {1, 1, 1};
  double mean_ = 0;
  std::unordered_map<uint64_t, float> rho_;
};

}  // namespace shbake
