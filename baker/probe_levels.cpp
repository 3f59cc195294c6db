// Filling the unbaked voxels of probe levels. See probe_levels.h.
#include "probe_levels.h"

#include <map>
#include <stdexcept>

#include "number_format.h"

namespace shbake {

ProbeSet filled_probe_centres(const ProbeSet& probes) {
  ProbeSet f;
  f.voxel = probes.voxel;
  f.clearance = probes.clearance;
  f.coord = probes.filled_coord;
  for (const auto& c : probes.filled_coord) f.position.push_back(probes.voxel * Vec3(c[0], c[1], c[2]));
  f.moved.assign(f.coord.size(), 0);
  return f;
}

void fill_interpolated_probes(ShVolume& v, const ProbeSet& probes, const std::vector<float>& visibility) {
  const size_t nf = probes.filled_coord.size(), texels = size_t(v.visibility_texels());
  if (probes.filled_stride.size() != nf || (texels > 0 && visibility.size() != nf * texels * 2))
    throw std::logic_error("fill_interpolated_probes: inconsistent sizes");
  if (nf == 0) return;
  const size_t nk = size_t(v.coeff_count());
  std::map<std::array<int32_t, 3>, size_t> index;  // probes by voxel, as reference.cpp matches them
  for (size_t p = 0; p < v.probe_count(); ++p) index.emplace(v.coords[p], p);
  v.interpolated.resize(v.probe_count(), 0);
  for (size_t f = 0; f < nf; ++f) {
    const auto& c = probes.filled_coord[f];
    const int32_t s = probes.filled_stride[f];
    std::vector<double> coeff(nk * 3, 0.0);
    double rel_error = 0;
    std::array<CellCorner, 8> corners;
    const int used = cell_corners(c, s, corners);
    for (int i = 0; i < used; ++i) {
      const auto it = index.find(corners[size_t(i)].coord);
      if (it == index.end()) throw std::logic_error("fill_interpolated_probes: a corner of a filled voxel has no probe");
      const size_t p = it->second;
      const double w = corners[size_t(i)].weight;
      for (size_t j = 0; j < nk * 3; ++j) coeff[j] += w * v.coeffs[p * nk * 3 + j];
      // The error of a weighted sum is at most the weighted sum of the errors (they are each
      // relative to a similar brightness, the corners being within one cell of free space).
      rel_error += w * v.rel_errors[p];
    }
    index.emplace(c, v.probe_count());
    v.coords.push_back(c);
    for (double x : coeff) v.coeffs.push_back(static_cast<float>(x));
    v.rel_errors.push_back(static_cast<float>(rel_error));
    v.offsets.push_back({0.f, 0.f, 0.f});
    v.moved.push_back(0);
    v.interpolated.push_back(static_cast<uint8_t>(s));
    for (size_t j = 0; j < texels * 2; ++j) v.visibility.push_back(visibility[f * texels * 2 + j]);
  }
}

std::string probe_levels_sentence(const ProbeSet& probes) {
  if (probes.levels <= 1) return "1: every voxel baked";
  std::string s = std::to_string(probes.levels) + ": voxels at least ";
  for (int l = 2, stride = 2; l <= probes.levels; ++l, stride *= 2)
    s += (l > 2 ? ", " : "") + format_double(level_distance(stride, probes.voxel, probes.clearance)) + " (stride " + std::to_string(stride) + ")";
  return s + " from every surface are not baked but interpolated trilinearly from the probes whose indices are multiples of the "
             "stride (grid probe_interpolated holds the stride there)";
}

}  // namespace shbake
