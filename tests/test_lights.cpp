// Sun, sky and lamps (lights.h, environment_map.h, issue 12) against closed forms: a lamp, the sun
// and the sky over a plane, the sky map's sampling, the two estimators against each other in an
// open corner lit by all of them, and a camera that sees the sky.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>

#include <unistd.h>

#include "environment_map.h"
#include "image_file.h"
#include "run_render.h"
#include "sh.h"
#include "sphere_lattice.h"
#include "test_util.h"

namespace shbake {
namespace {

namespace fs = std::filesystem;
using test::kPi;
/// False-alarm rate of each test's family of comparisons (Sidak-corrected over the family).
using test::kFamilyAlpha;

fs::path lights_dir(const std::string& name) { return test::fresh_dir("lights", name); }

/// A 10 x 10 Lambertian plane at y = 0 (Kd 0.5), no emitter; reflectors are two-sided.
constexpr double kAlbedo = 0.5;
std::string write_plane(const fs::path& dir) {
  std::ofstream(dir / "plane.mtl") << "newmtl grey\nKd 0.5 0.5 0.5\n";
  std::ofstream(dir / "plane.obj") << "mtllib plane.mtl\nv -5 0 -5\nv 5 0 -5\nv 5 0 5\nv -5 0 5\nusemtl grey\nf 1 3 2\nf 1 4 3\n";
  return (dir / "plane.obj").string();
}

BakeParams light_params(uint64_t paths, EstimatorKind kind) { return test::bake_params(paths, kind, 7); }

test::BakedScene bake_plane(const std::string& obj, const LightSpecs& lights, uint64_t paths, EstimatorKind kind, double max_edge = 2.0) {
  BakeJob job;
  job.scene = obj;
  job.max_edge = max_edge;
  job.lights = lights;
  job.params = light_params(paths, kind);
  // 8 paths per batch: each point gets exactly 2 gathers per batch (0.25 per path), so the share of
  // a lamp's or a delta sun's light that the clamp left to the gathers is deterministic too (a
  // count rounded at random would add noise of its own).
  job.params.batch_paths = kind == EstimatorKind::Local ? 8 : 0;
  job.params.kernel.auto_gathers = false;  // at the fixed 0.25 (--gathers auto would lower it under a sun or a sky)
  return run_bake(job);
}

/// C_0 of a Lambertian vertex of albedo rho under irradiance E: 2 sqrt(pi) rho E / pi.
double c0_of_irradiance(double e) { return 2.0 * std::sqrt(kPi) * kAlbedo * e / kPi; }

/// Every lit vertex side's C_0 (green) against `exact(position, side normal)`, within the family's
/// z of its own standard error plus `floor` (relative): for the deterministic parts (a lamp's or a
/// delta sun's direct light, whose estimate is exact given one shadow ray) the standard error is
/// zero and `floor` is float storage and the mean's rounding. Returns the number compared.
template <class Exact>
size_t check_vertices(const test::BakedScene& b, Exact&& exact, double floor) {
  const SamplePoints& pts = *b.points;
  const double dof = double(b.result.stats.batches - 1);
  const double z = test::student_bound(test::sidak_z(kFamilyAlpha, 2 * pts.surface_count), dof);
  size_t compared = 0;
  for (uint32_t i = 0; i < pts.surface_count; ++i)
    for (int side = 0; side < pts.sides[i]; ++side) {
      const Vec3 n = side == 0 ? pts.normal[i] : -pts.normal[i];
      const double want = exact(pts.sample_position[i], n);
      const size_t j = pts.slot(i, side, 0, 1);
      const double got = b.result.mean[j], se = b.result.std_error[j];
      EXPECT_LE(std::abs(got - want), z * se + floor * std::abs(want))
          << "vertex " << i << " side " << side << " at (" << pts.position[i].x << ", " << pts.position[i].y << ", " << pts.position[i].z
          << "): got " << got << ", exact " << want << ", standard error " << se;
      ++compared;
    }
  return compared;
}

// A point lamp of intensity I at height h over the plane gives irradiance I cos(theta) / d^2 on
// its upper side and nothing below. Both estimators see it exactly (one shadow ray, no random
// direction; the local estimate's clamped part comes back through the gathers' lamp sample, with
// weight 1, two gathers per point and batch): every vertex within 1e-5 relative (float storage
// and the batch mean's sums).
TEST(Lights, PointLampOverAPlaneGivesICosOverDSquared) {
  const fs::path dir = lights_dir("lamp");
  const std::string obj = write_plane(dir);
  LightSpecs lights;
  lights.points.push_back({Vec3(0.3, 2.0, -0.4), Vec3(3.0)});
  for (const EstimatorKind kind : {EstimatorKind::Local, EstimatorKind::Forward}) {
    const test::BakedScene b = bake_plane(obj, lights, kind == EstimatorKind::Local ? 400 : 64, kind);
    const size_t compared = check_vertices(
        b,
        [&](const Vec3& p, const Vec3& n) {
          const Vec3 to = lights.points[0].position - p;
          const double d2 = glm::dot(to, to), c = glm::dot(n, to) / std::sqrt(d2);
          return c > 0 ? c0_of_irradiance(3.0 * c / d2) : 0.0;
        },
        1e-5);
    EXPECT_GT(compared, 100u);
  }
  fs::remove_all(dir);
}

// A spot: I t^2 with t = (cos a - cos outer) / (cos inner - cos outer) clamped, nothing outside
// the outer cone: the same exact check, vertices inside, across and outside the cones.
TEST(Lights, SpotFollowsItsConeFalloff) {
  const fs::path dir = lights_dir("spot");
  const std::string obj = write_plane(dir);
  LightSpecs lights;
  SpotLight spot;
  spot.position = Vec3(0.0, 2.0, 0.0);
  spot.axis = glm::normalize(Vec3(0.3, -1.0, 0.0));
  spot.intensity = Vec3(5.0);
  spot.inner_deg = 20;
  spot.outer_deg = 50;
  lights.spots.push_back(spot);
  const double ci = std::cos(20 * kPi / 180), co = std::cos(50 * kPi / 180);
  size_t inside = 0, falloff = 0, outside = 0;
  for (const EstimatorKind kind : {EstimatorKind::Local, EstimatorKind::Forward}) {
    const test::BakedScene b = bake_plane(obj, lights, kind == EstimatorKind::Local ? 400 : 64, kind, 0.5);
    check_vertices(
        b,
        [&](const Vec3& p, const Vec3& n) {
          const Vec3 to = spot.position - p;
          const double d2 = glm::dot(to, to), d = std::sqrt(d2), c = glm::dot(n, to) / d;
          const double a = glm::dot(spot.axis, -to / d);
          const double t = std::clamp((a - co) / (ci - co), 0.0, 1.0);
          if (kind == EstimatorKind::Local && c > 0) (a >= ci ? inside : a > co ? falloff : outside)++;
          return c > 0 ? c0_of_irradiance(5.0 * t * t * c / d2) : 0.0;
        },
        1e-5);
  }
  EXPECT_GT(inside, 3u);
  EXPECT_GT(falloff, 10u);
  EXPECT_GT(outside, 10u);
  fs::remove_all(dir);
}

// The sun: irradiance E cos(theta) on the plane's lit side. A delta sun is exact given one shadow
// ray (1e-5, as for the lamp). A sun of 0.53 degrees is a uniform disk of radiance E / (pi sin^2 a):
// over a plane that sees all of it the irradiance is still exactly E cos(theta) (the cap's integral
// of n . w is n . axis pi sin^2 a); its samples differ in cos by about a tan(theta) = 0.5%, so it
// is tested within the family's z of the standard error.
TEST(Lights, SunGivesECosThetaForADeltaAndADisk) {
  const fs::path dir = lights_dir("sun");
  const std::string obj = write_plane(dir);
  const Vec3 toward = glm::normalize(Vec3(1.0, 2.0, 0.5));
  for (const double angle : {0.0, 0.53})
    for (const EstimatorKind kind : {EstimatorKind::Local, EstimatorKind::Forward}) {
      LightSpecs lights;
      lights.suns.push_back({toward, Vec3(2.0), angle});
      const test::BakedScene b = bake_plane(obj, lights, kind == EstimatorKind::Local ? 2000 : 256, kind);
      check_vertices(
          b,
          [&](const Vec3&, const Vec3& n) {
            const double c = glm::dot(n, toward);
            return c > 0 ? c0_of_irradiance(2.0 * c) : 0.0;
          },
          1e-5);
    }
  fs::remove_all(dir);
}

// A constant sky L on the whole sphere over a two-sided plane: each side sees a hemisphere of sky
// and nothing else (the plane cannot see itself), irradiance pi L, so C_0 = 2 sqrt(pi) rho L on
// both sides, within the family's z of each vertex's standard error (1e-5 floor for storage).
TEST(Lights, ConstantSkyOverAPlaneGivesRhoL) {
  const fs::path dir = lights_dir("sky");
  const std::string obj = write_plane(dir);
  LightSpecs lights;
  lights.sky = SkyLight{Vec3(0.8), "", 0.0, 1.5};  // radiance 0.8 scaled by 1.5
  for (const EstimatorKind kind : {EstimatorKind::Local, EstimatorKind::Forward}) {
    const test::BakedScene b = bake_plane(obj, lights, kind == EstimatorKind::Local ? 4000 : 512, kind);
    const size_t n = check_vertices(b, [&](const Vec3&, const Vec3&) { return c0_of_irradiance(kPi * 1.2); }, 1e-5);
    EXPECT_GT(n, 100u);
  }
  fs::remove_all(dir);
}

// Shared gather numbers (KernelParams::shared_gather_numbers, the default). Under a constant sky
// each side of the plane sees the same hemisphere of sky and nothing else, and all its light comes
// through the gathers (no connection reaches it: the plane cannot see itself). With the numbers
// shared, the g-th gather of every up side (and of every down side) takes the same light sample and
// the same direction, so all up sides' estimates are equal: their spread over the sides, in units of
// their squared standard errors, is 0 (below 1e-9 for float storage). With numbers of their own the
// sides' errors are independent and that ratio, the variance of C_0 over N sides over the mean of
// their squared standard errors, is near 1: its standard deviation is about sqrt(2 / (N - 1)),
// 0.1 at the 100 or more sides compared, so the bounds 0.5 and 2 are 5 and 10 of them away. Both
// bakes stay within the family's z of the exact answer (the marginal of each side is unchanged).
TEST(Lights, SharedGatherNumbersMakeNeighbouringErrorsAlike) {
  const fs::path dir = lights_dir("shared-gathers");
  const std::string obj = write_plane(dir);
  LightSpecs lights;
  lights.sky = SkyLight{Vec3(0.8), "", 0.0, 1.0};
  for (const bool shared : {true, false}) {
    BakeJob job;
    job.scene = obj;
    job.max_edge = 2.0;
    job.lights = lights;
    job.params = light_params(1024, EstimatorKind::Local);
    job.params.batch_paths = 8;
    job.params.kernel.shared_gather_numbers = shared;
    const test::BakedScene b = run_bake(job);
    const size_t n = check_vertices(b, [&](const Vec3&, const Vec3&) { return c0_of_irradiance(kPi * 0.8); }, 1e-5);
    EXPECT_GT(n, 100u);
    const SamplePoints& pts = *b.points;
    double spread = 0, se2 = 0;
    size_t sides = 0;
    for (int side = 0; side < 2; ++side) {
      double sum = 0, sum2 = 0, s2 = 0;
      size_t m = 0;
      for (uint32_t i = 0; i < pts.surface_count; ++i) {
        if (side >= pts.sides[i]) continue;
        const size_t j = pts.slot(i, side, 0, 1);
        sum += b.result.mean[j], sum2 += b.result.mean[j] * b.result.mean[j], s2 += b.result.std_error[j] * b.result.std_error[j];
        ++m;
      }
      ASSERT_GT(m, 2u);
      spread += (sum2 - sum * sum / double(m)) / double(m - 1) * double(m);  // m times the sample variance
      se2 += s2;
      sides += m;
    }
    const double ratio = spread / se2;
    std::printf("  %s numbers: %zu sides, variance of C_0 over the sides / mean squared standard error = %.3g\n",
                shared ? "shared" : "own", sides, ratio);
    if (shared) {
      EXPECT_LT(ratio, 1e-9) << "shared numbers: the sides' estimates differ";
    } else {
      EXPECT_GT(ratio, 0.5) << "numbers of their own: the sides' errors should be independent";
      EXPECT_LT(ratio, 2.0) << "numbers of their own: the sides' errors should be independent";
    }
    EXPECT_GT(sides, 100u);
  }
  fs::remove_all(dir);
}

// A probe above a ground of albedo rho under a uniform sky L: the ground's upper side sees only sky
// (radiance rho L exactly, the plane cannot see itself), so the probe's incident field is L above
// the horizon and below it rho L where a direction meets the 10 x 10 square and L where it passes
// beside it. Its coefficients are C_k = L (2 sqrt(pi) delta_k0 - (1 - rho) integral over the
// square's solid angle of Y_k), the integral by a 600 x 600 midpoint rule over the square (dOmega =
// h dA / r^3; error below 1e-5 of C_0). A black 1 cm triangle at height 3 in a far corner makes the
// bounds tall enough for probes (it hides under 1e-5 sr of sky: below 1e-6 of C_0). Both
// estimators, probes at least 2 from the square's edges, bands 0-2, each within the family's z of
// its standard error (1e-5 of C_0 for the quadrature).
TEST(Lights, ProbeOverAGroundUnderASkyMatchesItsClosedForm) {
  const fs::path dir = lights_dir("ground");
  std::ofstream(dir / "ground.mtl") << "newmtl grey\nKd 0.5 0.5 0.5\nnewmtl black\nKd 0 0 0\n";
  std::ofstream(dir / "ground.obj") << "mtllib ground.mtl\nv -5 0 -5\nv 5 0 -5\nv 5 0 5\nv -5 0 5\nv 4.98 3 4.98\nv 4.99 3 4.98\nv 4.98 3 4.99\n"
                                       "usemtl grey\nf 1 3 2\nf 1 4 3\nusemtl black\nf 5 6 7\n";
  constexpr double kSky = 0.8;
  LightSpecs lights;
  lights.sky = SkyLight{Vec3(kSky), "", 0.0, 1.0};
  for (const EstimatorKind kind : {EstimatorKind::Local, EstimatorKind::Forward}) {
    BakeJob job;
    job.scene = (dir / "ground.obj").string();
    job.vertices = false;
    job.probes = true;
    job.probe.voxel = 1.0;
    job.lights = lights;
    job.params = light_params(kind == EstimatorKind::Local ? 4000 : 1024, kind);
    const test::BakedScene b = run_bake(job);
    const SamplePoints& pts = *b.points;
    const std::vector<uint32_t> use = test::probes_over_ground_middle(pts);
    ASSERT_GE(use.size(), 20u);
    const double dof = double(b.result.stats.batches - 1);
    const double z = test::student_bound(test::sidak_z(kFamilyAlpha, use.size() * 9), dof);
    double worst = 0;
    for (const uint32_t i : use) {
      const Vec3 p = pts.sample_position[i];
      std::vector<double> exact(9, 0.0), y(9);
      constexpr int kSteps = 600;
      const double da = (10.0 / kSteps) * (10.0 / kSteps);
      for (int a = 0; a < kSteps; ++a)
        for (int c = 0; c < kSteps; ++c) {
          const Vec3 q(-5 + 10.0 * (a + 0.5) / kSteps, 0.0, -5 + 10.0 * (c + 0.5) / kSteps);
          const Vec3 d = q - p;
          const double r = glm::length(d);
          sh_eval(2, d.x / r, d.y / r, d.z / r, y);
          const double domega = p.y * da / (r * r * r);
          for (int k = 0; k < 9; ++k) exact[size_t(k)] -= (1.0 - kAlbedo) * kSky * y[size_t(k)] * domega;
        }
      exact[0] += kSky * kTwoSqrtPi;
      for (int k = 0; k < 9; ++k) {
        const size_t j = pts.slot(i, 0, k, 1);
        const double d = b.result.mean[j] - exact[size_t(k)], se = b.result.std_error[j];
        worst = std::max(worst, std::abs(d) / std::max(se, 1e-300));
        EXPECT_LE(std::abs(d), z * se + 1e-5 * exact[0])
            << "probe at (" << p.x << ", " << p.y << ", " << p.z << ") coefficient " << k << ": got " << b.result.mean[j] << ", exact "
            << exact[size_t(k)] << ", standard error " << se;
      }
    }
    std::printf("  %s: %zu probes, worst |z| %.2f (bound %.2f)\n", kind == EstimatorKind::Local ? "local" : "forward", use.size(), worst, z);
  }
  fs::remove_all(dir);
}

/// A 16 x 8 sky map: a dim gradient with a bright patch (radiance 40) near the zenith and another
/// below the horizon.
ImageRgb test_map() {
  ImageRgb m;
  m.width = 16;
  m.height = 8;
  m.rgb.resize(16 * 8 * 3);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 16; ++x)
      for (int c = 0; c < 3; ++c) m.rgb[size_t((y * 16 + x) * 3 + c)] = float(0.1 + 0.05 * x + 0.02 * y + 0.1 * c);
  for (int c = 0; c < 3; ++c) {
    m.rgb[size_t((1 * 16 + 5) * 3 + c)] = 40.0f;
    m.rgb[size_t((6 * 16 + 12) * 3 + c)] = 20.0f;
  }
  return m;
}

// The sky map's sampler: every sample's density is the density pdf() gives its direction, and
// max-channel radiance / pdf is the same constant, the integral of the max channel over the
// sphere, for every sample (the density is proportional to it: zero variance for that channel);
// the densities integrate to 1 over the sphere (a spherical Fibonacci quadrature of 400k points,
// whose error on a piecewise-constant map is of the order of the pixel edges' share, < 0.2%).
// Orientation (Mitsuba 3's convention, docs/LIGHTS.md): a patch in row 0 is near up; with up = +Y
// the column at u = 1/2 just below the horizon looks toward +Z, and --sky-rotate 90 turns it to -X.
TEST(Lights, SkyMapSamplesInProportionToItsRadiance) {
  const EnvironmentMap map(test_map(), Vec3(0, 1, 0), 0.0, 2.0);
  double max_integral = 0;
  {
    const ImageRgb img = test_map();
    for (int y = 0; y < 8; ++y) {
      const double omega = 2 * kPi / 16 * (std::cos(kPi * y / 8) - std::cos(kPi * (y + 1) / 8));
      for (int x = 0; x < 16; ++x) max_integral += 2.0 * img.rgb[size_t((y * 16 + x) * 3 + 2)] * omega;
    }
  }
  Pcg32 rng(11, 3);
  for (int s = 0; s < 20000; ++s) {
    const double u1 = rng.uniform(), u2 = rng.uniform();
    double pdf = 0;
    const Vec3 w = map.sample(u1, u2, pdf);
    ASSERT_NEAR(glm::length(w), 1.0, 1e-12);
    ASSERT_GT(pdf, 0);
    EXPECT_NEAR(map.pdf(w) / pdf, 1.0, 1e-9) << "sample " << s;
    const Vec3 l = map.radiance(w);
    EXPECT_NEAR(std::max({l.x, l.y, l.z}) / pdf / max_integral, 1.0, 1e-9) << "sample " << s;
  }
  const std::vector<Vec3> dirs = fibonacci_directions(400000);
  double sum = 0;
  for (const Vec3& w : dirs) sum += map.pdf(w);
  EXPECT_NEAR(sum * 4 * kPi / double(dirs.size()), 1.0, 2e-3);
  // Orientation.
  ImageRgb one;
  one.width = 16;
  one.height = 8;
  one.rgb.assign(16 * 8 * 3, 0.0f);
  one.rgb[size_t((4 * 16 + 8) * 3 + 1)] = 1.0f;  // just below the horizon, u from 1/2 to 9/16
  double pdf;
  const Vec3 w0 = EnvironmentMap(one, Vec3(0, 1, 0), 0.0, 1.0).sample(0.5, 0.5, pdf);
  EXPECT_LT(glm::length(w0 - glm::normalize(Vec3(-0.2, -0.2, 1.0))), 0.3) << w0.x << " " << w0.y << " " << w0.z;
  const Vec3 w90 = EnvironmentMap(one, Vec3(0, 1, 0), 90.0, 1.0).sample(0.5, 0.5, pdf);
  EXPECT_LT(glm::length(w90 - glm::normalize(Vec3(-1.0, -0.2, -0.2))), 0.3) << w90.x << " " << w90.y << " " << w90.z;
  one.rgb.assign(16 * 8 * 3, 0.0f);
  one.rgb[size_t(3 * 3)] = 1.0f;  // row 0: the zenith
  EXPECT_GT(EnvironmentMap(one, Vec3(0, 0, 1), 0.0, 1.0).sample(0.5, 0.5, pdf).z, 0.9);
}

// A sky map over the plane: the upper side's irradiance is the integral of L cos over the upper
// hemisphere, the lower side's over the lower one, summed over the map's own pixels (
// the plane's cosine depends on the polar angle alone, so the sum is exact). Both estimators, each
// vertex within the family's z of its standard error. The estimates are skewed (a quarter of the
// sky's light is in one bright pixel; for one side, 40% of the map's samples lie below its
// horizon): at 512 forward samples per vertex the low tail of the batch means gave |z| up to 4.9
// against a bound of 4.8, so the forward bake takes 4096 (0.3 s) and the local one 8000 paths.
TEST(Lights, SkyMapOverAPlaneMatchesQuadrature) {
  const fs::path dir = lights_dir("skymap");
  const std::string obj = write_plane(dir);
  write_exr((dir / "sky.exr").string(), test_map());
  const EnvironmentMap map((dir / "sky.exr").string(), Vec3(0, 1, 0), 30.0, 0.5);
  // Irradiance on the +y and -y sides (green channel), exactly: the plane's cosine depends on the
  // polar angle alone, so a pixel of rows theta_0..theta_1 gives L (2 pi / W) times the integral of
  // |cos| sin over its band, |sin^2 theta_1 - sin^2 theta_0| / 2 (the horizon is a row boundary).
  double e_up = 0, e_down = 0;
  {
    const ImageRgb img = test_map();
    for (int y = 0; y < img.height; ++y) {
      const double t0 = kPi * y / img.height, t1 = kPi * (y + 1) / img.height;
      const double band = std::abs(std::sin(t1) * std::sin(t1) - std::sin(t0) * std::sin(t0)) / 2;
      for (int x = 0; x < img.width; ++x)
        (y < img.height / 2 ? e_up : e_down) += 0.5 * img.rgb[size_t((y * img.width + x) * 3 + 1)] * (2 * kPi / img.width) * band;
    }
  }
  LightSpecs lights;
  lights.sky = SkyLight{Vec3(0.0), (dir / "sky.exr").string(), 30.0, 0.5};
  for (const EstimatorKind kind : {EstimatorKind::Local, EstimatorKind::Forward}) {
    const test::BakedScene b = bake_plane(obj, lights, kind == EstimatorKind::Local ? 8000 : 4096, kind);
    check_vertices(b, [&](const Vec3&, const Vec3& n) { return c0_of_irradiance(n.y > 0 ? e_up : e_down); }, 1e-5);
  }
  fs::remove_all(dir);
}

// A sky map black but for one bright texel is a small light in that texel's direction: over the
// plane its irradiance is exactly L (2 pi / W) (sin^2 theta_1 - sin^2 theta_0) / 2 on the upper side
// and 0 below (both estimators, within the family's z), and it matches a small emitting square
// 1000 away in the texel's central direction, of the texel's radiance and solid angle: the mean
// over the plane's 4 corners within 1.5%. (By quadrature of the square, each corner sees 0.979 to
// 1.005 of the texel's irradiance, the square's solid angle being 0.6% below the texel's and the
// corners' parallax moving their distances and angles; the mean of the four, 0.992.)
TEST(Lights, OneBrightTexelIsASmallLightInItsDirection) {
  const fs::path dir = lights_dir("texel");
  const std::string obj = write_plane(dir);
  constexpr int kW = 32, kH = 16, kX = 5, kY = 3;
  constexpr double kL = 50.0;
  ImageRgb map;
  map.width = kW;
  map.height = kH;
  map.rgb.assign(size_t(kW * kH * 3), 0.0f);
  for (int c = 0; c < 3; ++c) map.rgb[size_t((kY * kW + kX) * 3 + c)] = float(kL);
  write_exr((dir / "texel.exr").string(), map);
  const double t0 = kPi * kY / kH, t1 = kPi * (kY + 1) / kH;
  const double e_exact = kL * (2 * kPi / kW) * (std::sin(t1) * std::sin(t1) - std::sin(t0) * std::sin(t0)) / 2;
  LightSpecs lights;
  lights.sky = SkyLight{Vec3(0.0), (dir / "texel.exr").string(), 0.0, 1.0};
  for (const EstimatorKind kind : {EstimatorKind::Local, EstimatorKind::Forward}) {
    const test::BakedScene b = bake_plane(obj, lights, kind == EstimatorKind::Local ? 2000 : 256, kind);
    check_vertices(b, [&](const Vec3&, const Vec3& n) { return n.y > 0 ? c0_of_irradiance(e_exact) : 0.0; }, 1e-5);
  }
  // The texel's centre direction (environment_map.h: u = (x + 1/2) / W, theta at the band's middle
  // in cos) and its solid angle; a square of that solid angle at distance 1000 facing the plane.
  const double cos_mid = 0.5 * (std::cos(t0) + std::cos(t1)), sin_mid = std::sqrt(1 - cos_mid * cos_mid);
  const double phi = 2 * kPi * (kX + 0.5) / kW;
  const Vec3 w(sin_mid * std::sin(phi), cos_mid, -sin_mid * std::cos(phi));
  const double omega = 2 * kPi / kW * (std::cos(t0) - std::cos(t1));
  const double dist = 1000, side = dist * std::sqrt(omega);
  const Frame f(-w);  // the square faces the plane
  const Vec3 c = dist * w, a = 0.5 * side * f.t, bb = 0.5 * side * f.b;
  const Vec3 q[4] = {c - a - bb, c + a - bb, c + a + bb, c - a + bb};
  std::ofstream(dir / "lamp.mtl") << "newmtl grey\nKd 0.5 0.5 0.5\nnewmtl lamp\nKd 0 0 0\nKe " << kL << " " << kL << " " << kL << "\n";
  {
    std::ofstream o(dir / "lamp.obj");
    o.precision(17);
    o << "mtllib lamp.mtl\nv -5 0 -5\nv 5 0 -5\nv 5 0 5\nv -5 0 5\n";
    for (const Vec3& v : q) o << "v " << v.x << " " << v.y << " " << v.z << "\n";
    // Wound so that its normal is -w (toward the plane): (q1 - q0) x (q2 - q0) = side^2 (t x b) = side^2 n.
    o << "usemtl grey\nf 1 3 2\nf 1 4 3\nusemtl lamp\nf 5 6 7\nf 5 7 8\n";
  }
  BakeJob job;
  job.scene = (dir / "lamp.obj").string();
  job.params = light_params(4096, EstimatorKind::Forward);
  const test::BakedScene lamp = run_bake(job);
  const test::BakedScene texel = bake_plane(obj, lights, 4096, EstimatorKind::Forward, 0.0);
  // The plane's own 4 vertices in both bakes (no --max-edge), upper side: their mean.
  double sum_lamp = 0, sum_texel = 0;
  for (uint32_t i = 0; i < 4; ++i) {
    sum_lamp += lamp.result.mean[lamp.points->slot(i, 0, 0, 1)];
    sum_texel += texel.result.mean[texel.points->slot(i, 0, 0, 1)];
  }
  std::printf("  one bright texel against a square of its solid angle: the corners' mean differs by %.2f%%\n", 100 * (sum_lamp / sum_texel - 1));
  EXPECT_NEAR(sum_lamp / sum_texel, 1.0, 0.015);
  fs::remove_all(dir);
}

// A closed room (floor, a glossy back wall, a red left wall) with a square skylight in its
// ceiling, lit through it by a sun and a sky map and inside by a spot, a point lamp and an emitting
// square under the ceiling (every light type at once): most of the room sees the sun
// only after a bounce off the sunlit floor, so the light paths that start off the scene on the
// sun's and the sky's disks carry much of every point's light in the local estimate, while
// forward path tracing finds it from every point. The two must agree coefficient by coefficient
// (bands 0-2, green; vertices and probes) within the family's z of their combined standard errors.
// (A flux 30% too high on the disks' paths fails it, worst |z| 5.73 against the bound 5.53; in an
// open corner, where the interreflection is small, it did not.)
TEST(Lights, LocalAgreesWithForwardInARoomUnderSunSkyAndSpot) {
  const fs::path dir = lights_dir("room");
  std::ofstream(dir / "room.mtl") << "newmtl white\nKd 0.7 0.7 0.7\nnewmtl back\nKd 0.4 0.4 0.4\nKs 0.3 0.3 0.3\nNs 10\n"
                                     "newmtl red\nKd 0.7 0.1 0.1\nnewmtl panel\nKd 0 0 0\nKe 2 2 2\n";
  std::ofstream(dir / "room.obj") << "mtllib room.mtl\n"
                                     "v 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nv 0 1 0\nv 1 1 0\nv 1 1 1\nv 0 1 1\n"
                                     "v 0.35 1 0.35\nv 0.65 1 0.35\nv 0.65 1 0.65\nv 0.35 1 0.65\nv 0 1 0.35\nv 1 1 0.35\nv 1 1 0.65\nv 0 1 0.65\n"
                                     "usemtl white\nf 1 4 3\nf 1 3 2\nf 2 3 7\nf 2 7 6\nf 4 8 7\nf 4 7 3\n"
                                     // the ceiling around the skylight (x, z in 0.35-0.65)
                                     "f 5 6 14\nf 5 14 13\nf 16 15 7\nf 16 7 8\nf 13 9 12\nf 13 12 16\nf 10 14 15\nf 10 15 11\n"
                                     "usemtl back\nf 1 2 6\nf 1 6 5\n"
                                     "usemtl red\nf 1 5 8\nf 1 8 4\n"
                                     // a 0.1 x 0.1 panel 1 cm under the ceiling, facing down
                                     "v 0.1 0.99 0.8\nv 0.2 0.99 0.8\nv 0.2 0.99 0.9\nv 0.1 0.99 0.9\nusemtl panel\nf 17 18 19\nf 17 19 20\n";
  LightSpecs lights;
  lights.suns.push_back({glm::normalize(Vec3(0.25, 1.0, 0.15)), Vec3(3.0), 0.53});
  write_exr((dir / "sky.exr").string(), test_map());
  lights.sky = SkyLight{Vec3(0.0), (dir / "sky.exr").string(), 40.0, 0.05};
  lights.points.push_back({Vec3(0.25, 0.5, 0.75), Vec3(0.01)});
  SpotLight spot;
  spot.position = Vec3(0.8, 0.8, 0.8);
  spot.axis = glm::normalize(Vec3(-1.0, -0.6, -1.0));
  spot.intensity = Vec3(0.05);
  spot.inner_deg = 15;
  spot.outer_deg = 40;
  lights.spots.push_back(spot);
  auto bake = [&](EstimatorKind kind, uint64_t paths) {
    BakeJob job;
    job.scene = (dir / "room.obj").string();
    job.max_edge = 0.25;
    job.probes = true;
    job.probe.voxel = 0.25;
    job.lights = lights;
    job.params = light_params(paths, kind);
    return run_bake(job);
  };
  const test::BakedScene local = bake(EstimatorKind::Local, 80000);
  const test::BakedScene fwd = bake(EstimatorKind::Forward, 1024);
  const SamplePoints& pts = *local.points;
  struct Item {
    size_t j;
    uint32_t i;
  };
  std::vector<Item> items;
  // Vertices on the room's edges, where two walls meet, are left out: there both estimators see
  // the adjoining wall's 1/d^2 near field and their batch means are skewed (measured at 400k
  // local paths and 8192 forward samples: ratios 0.80-1.24 with mean 0.993, against 0.85-1.19 and
  // 1.003 elsewhere), which a z test would read as disagreement.
  auto on_edge = [&](uint32_t i) {
    int at = 0;
    for (int a = 0; a < 3; ++a) at += std::abs(pts.position[i][a]) < 1e-9 || std::abs(pts.position[i][a] - 1.0) < 1e-9;
    return !pts.is_probe(i) && at >= 2;
  };
  for (uint32_t i = 0; i < pts.size(); ++i)
    for (int s = 0; s < pts.sides[i]; ++s) {
      if (on_edge(i)) continue;
      const double c0 = std::abs(fwd.result.mean[pts.slot(i, s, 0, 1)]);
      if (!(c0 > 0)) continue;
      for (int k = 0; k < std::min<int>(int(pts.coeff_count[i]), 9); ++k)
        if (std::abs(fwd.result.mean[pts.slot(i, s, k, 1)]) > 0.05 * c0) items.push_back({pts.slot(i, s, k, 1), i});
    }
  ASSERT_GT(items.size(), 100u);
  const double dof = double(std::min(local.result.stats.batches, fwd.result.stats.batches) - 1);
  const double z = test::student_bound(test::sidak_z(kFamilyAlpha, items.size()), dof);
  double worst = 0;
  for (const Item& it : items) {
    const double se = std::hypot(local.result.std_error[it.j], fwd.result.std_error[it.j]);
    const double d = local.result.mean[it.j] - fwd.result.mean[it.j];
    if (se > 0) worst = std::max(worst, std::abs(d) / se);
    // (an emitter's vertices hold their exact Ke and nothing else: both sides equal, se 0)
    EXPECT_LE(std::abs(d), z * se) << (pts.is_probe(it.i) ? "probe " : "vertex ") << it.i << " at (" << pts.position[it.i].x << ", " << pts.position[it.i].y << ", "
                                   << pts.position[it.i].z << "): local " << local.result.mean[it.j] << ", forward " << fwd.result.mean[it.j];
  }
  std::printf("  %zu coefficients compared, worst |z| %.2f (bound %.2f)\n", items.size(), worst, z);
  fs::remove_all(dir);
}

// A camera inside no geometry but for a floor below it, looking up: every pixel sees the constant
// sky (exact given the ray: radiance 0.7 in every channel, to float storage), with both of the
// render's estimators.
TEST(Lights, RenderSeesTheSkyDirectly) {
  const fs::path dir = lights_dir("render");
  const std::string obj = write_plane(dir);
  for (const EstimatorKind kind : {EstimatorKind::Local, EstimatorKind::Forward}) {
    RenderJob job;
    job.scene = obj;
    job.view.camera = parse_camera("0,1,0,0,3,0.01,0,0,1,40");
    job.view.width = 8;
    job.view.height = 8;
    job.lights.sky = SkyLight{Vec3(0.7), "", 0.0, 1.0};
    job.params.paths = 8;
    job.params.batch_paths = 2;
    job.params.estimator = kind;
    const RenderOutcome o = run_render(job);
    for (float v : o.image.rgb) EXPECT_NEAR(v, 0.7, 1e-6);
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace shbake
