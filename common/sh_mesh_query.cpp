// Ray casting and interpolation over an ShMesh. See sh_mesh_query.h.
#include "sh_mesh_query.h"

#include <cmath>

#include "sampling.h"
#include "sh.h"

namespace shbake {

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

std::optional<MeshRadianceQuery> query_radiance(const ShMesh& mesh, const std::array<double, 3>& origin,
                                                const std::array<double, 3>& direction) {
  const Vec3 org = to_vec3(origin), dir = to_vec3(direction);
  auto corner = [&](size_t f, int j) { return to_vec3(mesh.positions[mesh.faces[f][j]]); };
  auto face_cross = [&](size_t f) { return glm::cross(corner(f, 1) - corner(f, 0), corner(f, 2) - corner(f, 0)); };
  std::optional<MeshRadianceQuery> best;
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    const Vec3 p0 = corner(f, 0), e1 = corner(f, 1) - p0, e2 = corner(f, 2) - p0;
    if (glm::dot(face_cross(f), dir) >= 0) continue;  // only the side facing the ray (back copies face the other way)
    // Moller-Trumbore.
    const Vec3 pv = glm::cross(dir, e2);
    const double det = glm::dot(e1, pv);
    if (std::abs(det) < 1e-300) continue;
    const Vec3 tv = org - p0;
    const double u = glm::dot(tv, pv) / det;
    if (u < 0 || u > 1) continue;
    const Vec3 qv = glm::cross(tv, e1);
    const double v = glm::dot(dir, qv) / det;
    if (v < 0 || u + v > 1) continue;
    const double t = glm::dot(e2, qv) / det;
    if (t <= 0 || (best && t >= best->t)) continue;
    best = MeshRadianceQuery{f, t, u, v, {}};
  }
  if (!best) return best;
  std::vector<double> c;
  interpolate_coefficients(mesh, best->face, best->b1, best->b2, c);
  Vec3 w = glm::normalize(-dir);
  // Mirror: the stored field is incident radiance; look it up in the reflected direction.
  if (mesh.kinds[mesh.faces[best->face][0]] == static_cast<uint8_t>(SampleKind::Mirror))
    w = reflect_about(w, glm::normalize(face_cross(best->face)));
  best->radiance = evaluate_sh_rgb(mesh.order, c, w.x, w.y, w.z);
  return best;
}

}  // namespace shbake
