// Vec3 (glm::dvec3), the vector of shbake's geometry, and the std::array triples of the interfaces
// that tools and tests call (Camera, query_radiance, the float positions of the file structs).
#pragma once

#include <array>

#include <glm/glm.hpp>

namespace shbake {

using Vec3 = glm::dvec3;

/// A triple of doubles, or the floats of ShMesh's positions, as a Vec3 (exact).
template <class T>
Vec3 to_vec3(const std::array<T, 3>& a) {
  return Vec3(a[0], a[1], a[2]);
}

/// The mean of a colour's three channels (the scalar that sampling weights by).
inline double channel_mean(const Vec3& v) { return (v.x + v.y + v.z) / 3.0; }

/// A Vec3 as the std::array<double, 3> of the public interfaces.
inline std::array<double, 3> to_array(const Vec3& v) { return {v.x, v.y, v.z}; }

}  // namespace shbake
