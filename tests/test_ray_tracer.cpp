// Tests of baker/ray_tracer.h: Embree's errors surface as clear exceptions instead of a scene that
// silently misses every ray.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "ray_tracer.h"
#include "rng.h"

namespace shbake {
namespace {

/// One triangle in the z = 0 plane, (0,0,0) (1,0,0) (0,1,0); only what RayTracer reads.
Scene one_triangle() {
  Scene s;
  s.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  s.triangles = {std::array<uint32_t, 3>{0, 1, 2}};
  s.triangle_material = {0};
  s.materials = {Material{}};
  for (const Vec3& p : s.positions) s.bounds.extend(p);
  return s;
}

/// The message of the std::runtime_error that constructing a RayTracer throws, or "" if none.
std::string construction_error(const Scene& scene, const std::string& config) {
  try {
    RayTracer tracer(scene, config);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// The control: with Embree's defaults the triangle is hit where it is and blocks a shadow ray.
TEST(RayTracer, DefaultDeviceHitsTheTriangle) {
  const Scene scene = one_triangle();
  const RayTracer tracer(scene);
  Hit hit;
  ASSERT_TRUE(tracer.intersect(Vec3(0.25, 0.25, -1), Vec3(0, 0, 1), 0, 10, hit));
  EXPECT_NEAR(hit.t, 1.0, 1e-6);
  EXPECT_EQ(hit.triangle, 0u);
  std::vector<ShadowRay> rays = {{Vec3(0.25, 0.25, -1), Vec3(0, 0, 2), 0, 1, false}, {Vec3(2, 2, -1), Vec3(0, 0, 2), 0, 1, true}};
  tracer.occluded(rays);
  EXPECT_TRUE(rays[0].blocked);
  EXPECT_FALSE(rays[1].blocked);
}

// An empty scene is no error (an empty buffer comes back null from Embree; that must not be
// mistaken for a failed allocation): every ray misses.
TEST(RayTracer, EmptySceneBuildsAndMisses) {
  Scene scene;
  scene.bounds.extend(Vec3(0.0));
  scene.bounds.extend(Vec3(1.0));
  const RayTracer tracer(scene);
  Hit hit;
  EXPECT_FALSE(tracer.intersect(Vec3(0.25, 0.25, -1), Vec3(0, 0, 1), 0, 10, hit));
}

// A build that fails inside rtcCommitScene: an acceleration structure Embree does not know. Embree
// reports it only through its error function and error code and leaves the scene uncommitted, so
// that unchecked, the bake went on with every ray missing (every shadow ray unblocked).
TEST(RayTracer, FailedSceneBuildThrowsAClearError) {
  const std::string message = construction_error(one_triangle(), "tri_accel=no_such_structure");
  ASSERT_FALSE(message.empty()) << "the RayTracer was built on a scene Embree failed to commit";
  EXPECT_TRUE(contains(message, "Embree")) << message;
  EXPECT_TRUE(contains(message, "rtcCommitScene")) << message;
  EXPECT_TRUE(contains(message, "unknown triangle acceleration structure no_such_structure")) << message;
}

// A device Embree cannot create: the message names Embree's error and the configuration.
TEST(RayTracer, BadDeviceConfigurationThrowsAClearError) {
  const std::string message = construction_error(one_triangle(), "threads=not_a_number");
  ASSERT_FALSE(message.empty()) << "a device was created from a malformed configuration";
  EXPECT_TRUE(contains(message, "cannot create a device")) << message;
  EXPECT_TRUE(contains(message, "threads=not_a_number")) << message;
}

/// The exact distance from p to triangle (a, b, c) by another route than the tracer's Voronoi
/// regions: the distance to the plane where p projects inside the triangle (all three edge
/// functions of one sign), else the nearest of the three edges as segments.
double reference_distance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 n = glm::normalize(glm::cross(b - a, c - a));
  const Vec3 q = p - n * glm::dot(p - a, n);
  const double e0 = glm::dot(glm::cross(b - a, q - a), n), e1 = glm::dot(glm::cross(c - b, q - b), n),
               e2 = glm::dot(glm::cross(a - c, q - c), n);
  if (e0 >= 0 && e1 >= 0 && e2 >= 0) return std::abs(glm::dot(p - a, n));
  auto segment = [&](const Vec3& s, const Vec3& e) {
    const double t = std::clamp(glm::dot(p - s, e - s) / glm::dot(e - s, e - s), 0.0, 1.0);
    return glm::length(s + (e - s) * t - p);
  };
  return std::min({segment(a, b), segment(b, c), segment(c, a)});
}

// The point query's distance to the nearest surface, against a brute force over every triangle of
// random soup, at points inside, around and far from it; and max_distance where none is nearer.
// Tolerance 1e-5 of the soup's size: the tracer's vertices are floats relative to the centre.
TEST(RayTracer, DistanceToSurfaceIsTheNearestTriangle) {
  Scene s;
  Pcg32 rng(7, 1);
  for (uint32_t t = 0; t < 60; ++t) {
    const Vec3 a(rng.uniform(), rng.uniform(), rng.uniform());
    for (int i = 0; i < 3; ++i) {
      const double x = rng.uniform(), y = rng.uniform(), z = rng.uniform();
      s.positions.push_back(i == 0 ? a : a + 0.3 * (Vec3(x, y, z) - 0.5));
    }
    s.triangles.push_back({3 * t, 3 * t + 1, 3 * t + 2});
    s.triangle_material.push_back(0);
  }
  s.materials = {Material{}};
  for (const Vec3& p : s.positions) s.bounds.extend(p);
  const RayTracer tracer(s);
  int capped = 0;
  for (int n = 0; n < 500; ++n) {
    const double x = rng.uniform(), y = rng.uniform(), z = rng.uniform();
    const Vec3 p = Vec3(x, y, z) * 1.6 - 0.3;
    double exact = 1e300;
    for (const auto& t : s.triangles) exact = std::min(exact, reference_distance(p, s.positions[t[0]], s.positions[t[1]], s.positions[t[2]]));
    const double cap = 0.1;
    const double d = tracer.distance_to_surface(p, cap);
    if (exact >= cap) {
      ++capped;
      EXPECT_EQ(d, cap) << "at point " << n << " the nearest triangle is " << exact << " away";
    } else {
      EXPECT_NEAR(d, exact, 1e-5) << "at point " << n;
    }
    EXPECT_NEAR(tracer.distance_to_surface(p, 10.0), exact, 1e-5) << "at point " << n;
  }
  EXPECT_GT(capped, 20);  // both branches were exercised
  EXPECT_LT(capped, 480);
}

}  // namespace
}  // namespace shbake
