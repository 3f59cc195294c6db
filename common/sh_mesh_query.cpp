// Ray casting and interpolation over an ShMesh. See sh_mesh_query.h.
#include "sh_mesh_query.h"

#include <cmath>

#include "sh.h"

namespace shbake {

namespace {
using V3 = std::array<double, 3>;
V3 sub(const V3& a, const V3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
V3 cross(const V3& a, const V3& b) { return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; }
double dot(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
V3 to_v3(const std::array<float, 3>& p) { return {p[0], p[1], p[2]}; }
}  // namespace

void interpolate_coefficients(const ShMesh& mesh, size_t face, double b1, double b2, std::vector<double>& out) {
  const int nk = mesh.coeff_count();
  out.assign(size_t(nk) * 3, 0.0);
  const double w[3] = {1.0 - b1 - b2, b1, b2};
  for (int j = 0; j < 3; ++j) {
    const size_t v = static_cast<size_t>(mesh.faces[face][j]);
    for (int k = 0; k < nk * 3; ++k) out[k] += w[j] * mesh.coeffs[v * nk * 3 + k];
  }
}

std::array<double, 3> evaluate_sh_rgb(int order, const std::vector<double>& coeffs, double wx, double wy, double wz) {
  const std::vector<double> y = sh_eval(order, wx, wy, wz);
  std::array<double, 3> r{};
  for (size_t k = 0; k < y.size(); ++k)
    for (int c = 0; c < 3; ++c) r[c] += coeffs[3 * k + c] * y[k];
  return r;
}

std::optional<MeshRadianceQuery> query_radiance(const ShMesh& mesh, const V3& org, const V3& dir) {
  std::optional<MeshRadianceQuery> best;
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    const V3 p0 = to_v3(mesh.positions[mesh.faces[f][0]]);
    const V3 e1 = sub(to_v3(mesh.positions[mesh.faces[f][1]]), p0), e2 = sub(to_v3(mesh.positions[mesh.faces[f][2]]), p0);
    const V3 n = cross(e1, e2);
    if (dot(n, dir) >= 0) continue;  // only the side facing the ray (back copies face the other way)
    // Moller-Trumbore.
    const V3 pv = cross(dir, e2);
    const double det = dot(e1, pv);
    if (std::abs(det) < 1e-300) continue;
    const V3 tv = sub(org, p0);
    const double u = dot(tv, pv) / det;
    if (u < 0 || u > 1) continue;
    const V3 qv = cross(tv, e1);
    const double v = dot(dir, qv) / det;
    if (v < 0 || u + v > 1) continue;
    const double t = dot(e2, qv) / det;
    if (t <= 0 || (best && t >= best->t)) continue;
    best = MeshRadianceQuery{f, t, u, v, {}};
  }
  if (!best) return best;
  std::vector<double> c;
  interpolate_coefficients(mesh, best->face, best->b1, best->b2, c);
  V3 w = {-dir[0], -dir[1], -dir[2]};
  const double len = std::sqrt(dot(w, w));
  for (double& x : w) x /= len;
  if (mesh.kinds[mesh.faces[best->face][0]] == static_cast<uint8_t>(SampleKind::Mirror)) {
    // Mirror: the stored field is incident radiance; look it up in the reflected direction.
    const size_t f = best->face;
    const V3 p0 = to_v3(mesh.positions[mesh.faces[f][0]]);
    V3 n = cross(sub(to_v3(mesh.positions[mesh.faces[f][1]]), p0), sub(to_v3(mesh.positions[mesh.faces[f][2]]), p0));
    const double nl = std::sqrt(dot(n, n));
    for (double& x : n) x /= nl;
    const double d = dot(w, n);
    w = {2 * d * n[0] - w[0], 2 * d * n[1] - w[1], 2 * d * n[2] - w[2]};
  }
  best->radiance = evaluate_sh_rgb(mesh.order, c, w[0], w[1], w[2]);
  return best;
}

}  // namespace shbake
