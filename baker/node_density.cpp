// The light paths' node density per grid cell and side. See node_density.h.
#include "node_density.h"

#include <algorithm>
#include <cmath>

namespace shbake {

namespace {
/// The normal's direction: its dominant axis and sign, 0 to 5.
uint64_t direction_bin(const Vec3& n) {
  const Vec3 a = glm::abs(n);
  const int axis = a.x >= a.y && a.x >= a.z ? 0 : a.y >= a.z ? 1 : 2;
  return uint64_t(2 * axis + (n[axis] < 0 ? 1 : 0));
}
constexpr int64_t kMaxCellsPerAxis = int64_t(1) << 20;  // 20 bits per axis in a key
}  // namespace

uint64_t NodeDensity::key(const Vec3& p, const Vec3& n) const {
  uint64_t k = 0;
  for (int a = 0; a < 3; ++a) {
    const int64_t c = std::clamp<int64_t>(static_cast<int64_t>(std::floor((p[a] - lo_[a]) / cell_[a])), 0, dims_[a] - 1);
    k = (k << 20) | uint64_t(c);
  }
  return (k << 3) | direction_bin(n);
}

NodeDensity::NodeDensity(const Scene& scene, const std::vector<NodePlace>& nodes, uint64_t paths) {
  double area = 0;  // one side of every surface
  for (size_t t = 0; t < scene.triangles.size(); ++t) area += 0.5 * glm::length(scene.triangle_cross(t));
  if (nodes.empty() || paths == 0 || !(area > 0)) return;
  // Both sides of every surface can hold nodes; the mean over them, per unit area and path.
  mean_ = double(nodes.size()) / (double(paths) * 2.0 * area);
  // A cell of edge h holds about h^2 of a surface that crosses it, so kNodesPerCell nodes on
  // average at h^2 = kNodesPerCell / (P mean); no finer than 2^20 cells per axis.
  const Vec3 extent = scene.bounds.hi - scene.bounds.lo;
  const double widest = std::max({extent.x, extent.y, extent.z});
  const double h = std::max(std::sqrt(kNodesPerCell / (double(paths) * mean_)), widest / double(kMaxCellsPerAxis));
  lo_ = scene.bounds.lo;
  // Whole cells of about h per axis: no sliver of a cell at the far side, whose tiny area would
  // make its estimate the prior's alone.
  for (int a = 0; a < 3; ++a) {
    dims_[a] = std::clamp<int64_t>(static_cast<int64_t>(std::ceil(extent[a] / h)), 1, kMaxCellsPerAxis);
    cell_[a] = extent[a] > 0 ? extent[a] / double(dims_[a]) : h;
  }
  const double nominal_cell_area = h * h;

  // The area of each cell and side: every triangle sampled at about kAreaSamples points per cell
  // it covers (a rank-1 lattice over the unit square, mapped to the triangle by the square-root
  // warp, which keeps the area uniform), each carrying its share of the triangle's area, on both
  // sides. With 4 per cell a cell's area was off by up to 2x on the test's cube
  // (NodeDensity.UniformNodesOnACubeGiveTheirDensity), and a cell that no sample reached read the
  // mean; 64 bring the cells' range within [0.5, 2] of the truth.
  std::unordered_map<uint64_t, double> cell_area, cell_nodes;
  for (size_t t = 0; t < scene.triangles.size(); ++t) {
    const Vec3 cross = scene.triangle_cross(t);
    const double len = glm::length(cross);
    if (!(len > 0)) continue;
    const Vec3 n = cross / len;
    const double a = 0.5 * len;
    const auto& tri = scene.triangles[t];
    const Vec3 &p0 = scene.positions[tri[0]], &p1 = scene.positions[tri[1]], &p2 = scene.positions[tri[2]];
    constexpr double kAreaSamples = 64;
    const uint64_t k = std::max<uint64_t>(1, static_cast<uint64_t>(std::ceil(kAreaSamples * a / nominal_cell_area)));
    const double share = a / double(k);
    for (uint64_t j = 0; j < k; ++j) {
      const double u = (double(j) + 0.5) / double(k);
      const double v = std::fmod(double(j) * 0.6180339887498949 + 0.5, 1.0);
      const double su = std::sqrt(u);
      const Vec3 p = (1.0 - su) * p0 + su * (1.0 - v) * p1 + su * v * p2;
      cell_area[key(p, n)] += share;
      cell_area[key(p, -n)] += share;
    }
  }
  for (const NodePlace& node : nodes) cell_nodes[key(node.position, node.normal)] += 1.0;
  // (N + 1) / (P (A + A0)), A0 = 1 / (P mean): the header's prior.
  const double p = double(paths), a0 = 1.0 / (p * mean_);
  rho_.reserve(cell_area.size());
  for (const auto& [k, a] : cell_area) {
    const auto it = cell_nodes.find(k);
    const double n = it == cell_nodes.end() ? 0.0 : it->second;
    rho_[k] = static_cast<float>((n + 1.0) / (p * (a + a0)));
  }
  for (const auto& [k, n] : cell_nodes)
    if (!rho_.count(k)) rho_[k] = static_cast<float>((n + 1.0) / (p * a0));
}

double NodeDensity::at(const Vec3& p, const Vec3& n) const {
  const auto it = rho_.find(key(p, n));
  return it == rho_.end() ? mean_ : double(it->second);
}

std::vector<float> NodeDensity::triangle_sides(const Scene& scene) const {
  std::vector<float> rho(2 * scene.triangles.size(), static_cast<float>(mean_));
  for (size_t t = 0; t < scene.triangles.size(); ++t) {
    const Vec3 cross = scene.triangle_cross(t);
    const double len = glm::length(cross);
    if (!(len > 0)) continue;
    const auto& tri = scene.triangles[t];
    const Vec3 c = (scene.positions[tri[0]] + scene.positions[tri[1]] + scene.positions[tri[2]]) / 3.0;
    rho[2 * t] = static_cast<float>(at(c, cross / len));
    rho[2 * t + 1] = static_cast<float>(at(c, -cross / len));
  }
  return rho;
}

}  // namespace shbake
