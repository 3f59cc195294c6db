// Tests of baker/ray_tracer.h: Embree's errors surface as clear exceptions instead of a scene that
// silently misses every ray.
#include <gtest/gtest.h>

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include "ray_tracer.h"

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

}  // namespace
}  // namespace shbake
