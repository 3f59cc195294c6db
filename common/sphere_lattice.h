// The spherical Fibonacci lattice: N near-uniform unit directions, for probe test rays and deringing.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <vector>

#include "vec3.h"

namespace shbake {

/// N unit directions of the spherical Fibonacci set: z_j = 1 - (2j + 1)/N (equal-area bands),
/// phi_j = 2 pi frac(j / golden ratio) (Swinbank and Purser 2006; Gonzalez 2010, "Measurement of
/// areas on a sphere using Fibonacci and latitude-longitude lattices"; Marques et al. 2013). The
/// fraction is taken before the multiplication by 2 pi, so that phi stays accurate for large j.
/// Equal areas per point; covering radius about 2.6 / sqrt(N) radians (measured in test_dering).
inline std::vector<Vec3> fibonacci_directions(size_t count) {
  const double golden = 0.5 * (1.0 + std::sqrt(5.0));
  std::vector<Vec3> dirs(count);
  for (size_t j = 0; j < count; ++j) {
    const double z = 1.0 - (2.0 * j + 1.0) / double(count);
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = 2.0 * std::numbers::pi * std::fmod(double(j) / golden, 1.0);
    dirs[j] = Vec3(r * std::cos(phi), r * std::sin(phi), z);
  }
  return dirs;
}

}  // namespace shbake
