// CPU reconstruction from a baked SH mesh: radiance at a ray's hit, interpolated as the viewer does.
#pragma once

#include <array>
#include <optional>
#include <vector>

#include "sh_ply.h"

namespace shbake {

struct MeshRadianceQuery {
  size_t face = 0;
  double t = 0, b1 = 0, b2 = 0;  // distance and barycentrics of corners 1 and 2
  std::array<double, 3> radiance{};
};

/// Interpolates the coefficients of the three corners of a face at barycentrics (b1, b2), into
/// out[(k * 3) + c].
void interpolate_coefficients(const ShMesh& mesh, size_t face, double b1, double b2, std::vector<double>& out);

/// Radiance sum_k C_k Y_k(w) from interleaved RGB coefficients of the given order.
std::array<double, 3> evaluate_sh_rgb(int order, const std::vector<double>& coeffs, double wx, double wy, double wz);

/// Casts the ray org + t dir (brute force over all faces, for tests and tools) and returns the
/// radiance toward -dir at the nearest face whose front faces the ray. Mirror vertices are looked
/// up in the reflected direction, as the viewer does.
std::optional<MeshRadianceQuery> query_radiance(const ShMesh& mesh, const std::array<double, 3>& org,
                                                const std::array<double, 3>& dir);

}  // namespace shbake
