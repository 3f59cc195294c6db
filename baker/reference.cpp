// Loading a reference and measuring a bake against it. See reference.h.
//
// The relative MSE of DESIGN.md, mean((x - r)^2 / (r^2 + eps)), is taken per point side over its
// coefficients, that is (Parseval) over directions of its radiance function, relative to that
// side's own mean square radiance: a ratio taken direction by direction would explode where a lobe
// falls to zero. eps is kErrorFloor^2 times the median squared norm over the reference's lit sides
// of the same kind (vertices and probes each), as in the estimated error (bake.cpp), so that the
// true and the estimated figures are the same quantity and can be compared.
#include "reference.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <sstream>

#include "error.h"
#include "estimator.h"
#include "sh.h"
#include "sh_ply.h"
#include "sh_vdb.h"

namespace shbake {

namespace {

double side_norm2(const Reference& r, const SamplePoints& points, size_t i, int side, const std::vector<double>* less = nullptr) {
  double v2 = 0;
  for (uint32_t k = 0; k < points.coeff_count[i]; ++k)
    for (int c = 0; c < 3; ++c) {
      const size_t j = points.slot(i, side, k, c);
      const double v = r.value[j] - (less ? (*less)[j] : 0.0);
      v2 += v * v;
    }
  return v2;
}

/// Leaves out the reference's dark sides and sets eps over the range [begin, end) of points, by the
/// bake's own rule (lit_sides): a side is lit when what it received (its value less its own
/// emission) is. A side the reference does not hold has received 0 here, so it is never lit.
void finish_sides(Reference& r, const SamplePoints& points, size_t begin, size_t end, const std::vector<uint8_t>& present,
                  const std::vector<double>& emission) {
  std::vector<double> n2(2 * points.size(), 0.0), recv2(2 * points.size(), 0.0);
  for (size_t i = begin; i < end; ++i)
    for (int s = 0; s < points.sides[i]; ++s)
      if (present[2 * i + s]) {
        n2[2 * i + s] = side_norm2(r, points, i, s);
        recv2[2 * i + s] = side_norm2(r, points, i, s, &emission);
      }
  const LitSides sides = lit_sides(recv2, n2, begin, end);
  for (size_t j = 2 * begin; j < 2 * end; ++j)
    if (sides.lit[j]) {
      r.compared[j] = 1;
      r.eps[j] = sides.eps;
    }
}

std::string format_point(const Vec3& p) {
  std::ostringstream s;
  s.precision(9);
  s << "(" << p.x << ", " << p.y << ", " << p.z << ")";
  return s.str();
}

void from_ply(Reference& r, const std::string& path, const SamplePoints& points, const std::vector<double>& emission) {
  const ShMesh mesh = read_sh_ply(path);
  const size_t n = points.surface_count;
  if (n == 0) throw InputError(path, "a .ply reference, but the bake has no vertices (give the .ply reference with a .ply --out)");
  if (mesh.order < points.order)
    throw InputError(path, "reference of SH order " + std::to_string(mesh.order) + " is lower than the bake's " +
                               std::to_string(points.order));
  if (mesh.vertex_count() < n)
    throw InputError(path, "reference holds " + std::to_string(mesh.vertex_count()) + " vertices, the bake " + std::to_string(n) +
                               ": bake the reference from the same scene with the same --max-edge");
  std::vector<uint8_t> present(2 * points.size(), 0);
  auto copy = [&](size_t v, size_t i, int side) {
    for (uint32_t k = 0; k < points.coeff_count[i]; ++k)
      for (int c = 0; c < 3; ++c) r.value[points.slot(i, side, k, c)] = mesh.coeff(v, int(k), c);
    const double e = v < mesh.rel_errors.size() ? mesh.rel_errors[v] : 0.0;
    r.own_rel_var[2 * i + side] = e * e;
    present[2 * i + side] = 1;
  };
  // The front copies come first, in the bake's point order (bake.cpp, make_sh_mesh).
  using Key = std::array<float, 6>;
  std::multimap<Key, size_t> by_position_normal;
  // Positions match to a millionth of the scene's extent: a float written by another build of the
  // same subdivision may differ in its last bit.
  Vec3 lo(1e300), hi(-1e300);
  for (size_t i = 0; i < n; ++i) {
    lo = glm::min(lo, points.position[i]);
    hi = glm::max(hi, points.position[i]);
  }
  const double tolerance = 1e-6 * glm::length(hi - lo);
  for (size_t i = 0; i < n; ++i) {
    const Vec3 p = points.position[i];
    const auto& q = mesh.positions[i];
    if (glm::length(p - Vec3(q[0], q[1], q[2])) > tolerance || mesh.kinds[i] != static_cast<uint8_t>(points.kind[i]))
      throw InputError(path, "reference vertex " + std::to_string(i) + " lies at " + format_point(Vec3(q[0], q[1], q[2])) +
                                 ", the bake's at " + format_point(p) +
                                 ": bake the reference from the same scene with the same --max-edge");
    copy(i, i, 0);
    const auto& nn = mesh.normals[i];
    by_position_normal.insert({Key{q[0], q[1], q[2], nn[0], nn[1], nn[2]}, i});
  }
  // Back copies: the same position, the normal negated (exactly, in float).
  for (size_t v = n; v < mesh.vertex_count(); ++v) {
    const auto& q = mesh.positions[v];
    const auto& nn = mesh.normals[v];
    auto it = by_position_normal.find(Key{q[0], q[1], q[2], -nn[0], -nn[1], -nn[2]});
    if (it == by_position_normal.end()) throw InputError(path, "reference vertex " + std::to_string(v) + " is no back copy of a bake vertex");
    const size_t i = it->second;
    by_position_normal.erase(it);
    if (points.sides[i] == 2) copy(v, i, 1);
  }
  finish_sides(r, points, 0, n, present, emission);
}

void from_vdb(Reference& r, const std::string& path, const SamplePoints& points, const ProbeSet* probes,
              const std::vector<double>& emission) {
  const ShVolume vol = read_sh_vdb(path);
  if (!probes || probes->position.empty())
    throw InputError(path, "a .vdb reference, but the bake has no probes (give the .vdb reference with a .vdb --out)");
  if (vol.order < points.order)
    throw InputError(path, "reference of SH order " + std::to_string(vol.order) + " is lower than the bake's " + std::to_string(points.order));
  if (std::abs(vol.voxel - probes->voxel) > 1e-6 * probes->voxel)
    throw InputError(path, "reference voxel size " + std::to_string(vol.voxel) + " differs from the bake's " + std::to_string(probes->voxel));
  std::map<std::array<int32_t, 3>, size_t> index;
  for (size_t p = 0; p < vol.probe_count(); ++p) index[vol.coords[p]] = p;
  std::vector<uint8_t> present(2 * points.size(), 0);
  for (size_t p = 0; p < probes->coord.size(); ++p) {
    auto it = index.find(probes->coord[p]);
    if (it == index.end()) {
      ++r.unmatched;
      continue;
    }
    const size_t i = points.surface_count + p, v = it->second;
    for (uint32_t k = 0; k < points.coeff_count[i]; ++k)
      for (int c = 0; c < 3; ++c) r.value[points.slot(i, 0, k, c)] = vol.coeff(v, int(k), c);
    const double e = v < vol.rel_errors.size() ? vol.rel_errors[v] : 0.0;
    r.own_rel_var[2 * i] = e * e;
    present[2 * i] = 1;
  }
  finish_sides(r, points, points.surface_count, points.size(), present, emission);
}

void uniform(Reference& r, const std::string& spec, const std::string& values, const SamplePoints& points) {
  std::vector<double> v;
  std::stringstream ss(values);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double x = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(x) || x <= 0)
      throw InputError(spec, "expected uniform:L or uniform:R,G,B with positive finite radiances");
    v.push_back(x);
  }
  if (v.size() == 1) v = {v[0], v[0], v[0]};
  if (v.size() != 3) throw InputError(spec, "expected uniform:L or uniform:R,G,B with positive finite radiances");
  r.uniform = true;
  double max_eps = 0;
  for (int c = 0; c < 3; ++c) max_eps += (kTwoSqrtPi * v[c]) * (kTwoSqrtPi * v[c]);
  for (size_t i = 0; i < points.size(); ++i)
    for (int s = 0; s < points.sides[i]; ++s) {
      for (int c = 0; c < 3; ++c) r.value[points.slot(i, s, 0, c)] = kTwoSqrtPi * v[c];
      r.compared[2 * i + s] = 1;
      r.eps[2 * i + s] = kErrorFloor * kErrorFloor * max_eps;
    }
}

}  // namespace

Reference load_references(const std::vector<std::string>& specs, const Scene& scene, const SamplePoints& points, const ProbeSet* probes) {
  std::vector<double> emission(points.slot_count, 0.0);
  add_point_emission(scene, points, emission);
  Reference r;
  r.value.assign(points.slot_count, 0.0);
  r.compared.assign(points.size() * 2, 0);
  r.own_rel_var.assign(points.size() * 2, 0.0);
  r.eps.assign(points.size() * 2, 0.0);
  bool ply = false, vdb = false;
  for (const std::string& spec : specs) {
    r.description += (r.description.empty() ? "" : " and ") + spec;
    if (spec.rfind("uniform:", 0) == 0) {
      if (specs.size() > 1) throw InputError(spec, "a uniform reference covers every point: give it alone");
      uniform(r, spec, spec.substr(8), points);
    } else if (spec.ends_with(".ply") && !ply) {
      from_ply(r, spec, points, emission);
      ply = true;
    } else if (spec.ends_with(".vdb") && !vdb) {
      from_vdb(r, spec, points, probes, emission);
      vdb = true;
    } else {
      throw InputError(spec, "expected a reference .ply, a .vdb (at most one of each) or uniform:L");
    }
  }
  return r;
}

TrueError true_error(const Reference& ref, const SamplePoints& points, const std::vector<double>& mean,
                     const std::vector<double>& side_errors) {
  TrueError t;
  double sum = 0, own = 0;
  double part_sum[2] = {0, 0}, part_own[2] = {0, 0};  // vertices, probes
  size_t part_sides[2] = {0, 0};
  for (size_t i = 0; i < points.size(); ++i)
    for (int s = 0; s < points.sides[i]; ++s) {
      const size_t j = 2 * i + s;
      if (!ref.compared[j] || (ref.uniform && side_errors[j] < 0)) continue;
      double e2 = 0, r2 = 0;
      for (uint32_t k = 0; k < points.coeff_count[i]; ++k)
        for (int c = 0; c < 3; ++c) {
          const size_t slot = points.slot(i, s, k, c);
          const double d = mean[slot] - ref.value[slot];
          e2 += d * d;
          r2 += ref.value[slot] * ref.value[slot];
        }
      const double rel = e2 / (r2 + ref.eps[j]);
      sum += rel;
      own += ref.own_rel_var[j];
      ++t.sides;
      const int part = points.is_probe(uint32_t(i)) ? 1 : 0;
      part_sum[part] += rel;
      part_own[part] += ref.own_rel_var[j];
      ++part_sides[part];
    }
  t.vertex_sides = part_sides[0];
  t.probe_sides = part_sides[1];
  if (part_sides[0]) {
    t.vertex_rel_mse = part_sum[0] / double(part_sides[0]);
    t.vertex_reference_rel_mse = part_own[0] / double(part_sides[0]);
  }
  if (part_sides[1]) {
    t.probe_rel_mse = part_sum[1] / double(part_sides[1]);
    t.probe_reference_rel_mse = part_own[1] / double(part_sides[1]);
  }
  if (t.sides) {
    t.rel_mse = sum / double(t.sides);
    t.reference_rel_mse = own / double(t.sides);
    t.relative_error = std::sqrt(t.rel_mse);
  }
  return t;
}

Reference reference_from_values(const std::string& description, std::vector<double> value, const SamplePoints& points) {
  if (value.size() != points.slot_count)
    throw InputError(description, "holds " + std::to_string(value.size()) + " values, the points " + std::to_string(points.slot_count));
  Reference r;
  r.description = description;
  r.value = std::move(value);
  r.compared.assign(points.size() * 2, 0);
  r.own_rel_var.assign(points.size() * 2, 0.0);
  r.eps.assign(points.size() * 2, 0.0);
  std::vector<uint8_t> present(points.size() * 2, 0);
  for (size_t i = 0; i < points.size(); ++i)
    for (int s = 0; s < points.sides[i]; ++s) present[2 * i + s] = 1;
  const std::vector<double> no_emission(points.slot_count, 0.0);
  finish_sides(r, points, 0, points.surface_count, present, no_emission);
  finish_sides(r, points, points.surface_count, points.size(), present, no_emission);
  return r;
}

}  // namespace shbake
