// Volume probes: placement, the furnace, a lone emitter against quadrature, the VDB file, and Mitsuba's Cornell box probes.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "error.h"
#include "probe_depth.h"
#include "probe_visibility.h"
#include "quadrature.h"
#include "sh.h"
#include "sh_vdb.h"
#include "test_util.h"

#include <unistd.h>  // getpid: a folder per test process, so that ctest -j runs do not collide

namespace shbake {

namespace {
using test::kFamilyAlpha;
// The probe at (0.6, 0.5, 0.6) sits 0.0251 from the short block's side, just outside the default
// clearance (0.025), in its shadow: C_0 is 6% of the other probes'. Under the plain allocation its
// estimated error was 12% at 20k paths and 5.6% at 40k (finite variance, as 1/sqrt(paths)), and its
// band 2 was 11% from Mitsuba's at 40k (a long forward bake of it agrees with Mitsuba: 0.8% and
// 1.3% in bands 1-2 at 2M directions, so it is variance, not bias). The adaptive allocation
// (LocalEstimator::adapt) gives such probes the gathers they need: at 20k paths its estimated error
// is about 1%, near the median probe's, and its band 2 is 2.0% from Mitsuba's (measured, order 2;
// 2.5% at order 4). So every probe is held to the bounds with the adaptive allocation.
// Once the grid of 7,000 probes was baked to compare six, at 20k paths in three and a half minutes
// (the thinnest margin then band 0 at (-0.6, 1.5, -0.5): -1.7% to -1.8% against the 2% bound);
// now only the six are (--probe-region), and 200k paths take a few seconds: worst band 0 about
// 0.19%, band 2 at the shadowed probe 0.96% (measured on the seed below).
constexpr uint64_t kCornellProbePaths = 200000;

Vec3 probe_world(const ShVolume& v, size_t p) {
  return v.voxel * Vec3(v.coords[p][0], v.coords[p][1], v.coords[p][2]) + Vec3(v.offsets[p][0], v.offsets[p][1], v.offsets[p][2]);
}

}  // namespace

// A closed furnace box holding a solid cube: every valid probe sees radiance 2 from every
// direction, so C_0 = 2 sqrt(pi) * 2 and every other coefficient is 0.
TEST(Probes, FurnaceWithSolidCube) {
  BakeParams params;
  params.order = 2;
  // Measured at 100k paths: median C_0 deviation 0.26%, worst 1.45% (probes moved to 0.026 from a
  // wall, where the near field is hardest); 250k paths bring the worst under the 1% bound (over the
  // octant below, 208 probes: worst 0.55%).
  params.paths = 250000;
  params.seed = 9;
  test::BakeSpec spec;
  spec.vertices = false;
  spec.voxel = 0.1;
  // The box and its central cube share the cube's 48 symmetries, so the octant x, y, z <= 0.5 holds
  // a probe of every kind the whole grid has (beside a wall, an edge, a corner of the box, a face,
  // an edge, a corner of the cube, and the cube's own inside); baking it alone takes an eighth of
  // the time (CI).
  spec.probe_regions = {Bounds{Vec3(-1.0), Vec3(0.5 + 1e-6)}};
  test::BakedScene b = test::bake_file(test::source_dir() + "/scenes/furnace/furnace-cube-050.obj", spec, params);
  const ShVolume& v = b.volume;
  ASSERT_GT(v.probe_count(), 60u);
  const double exact_c0 = 2.0 * std::sqrt(std::numbers::pi) * 2.0;
  const int nk = v.coeff_count();
  const double z = test::sidak_z(kFamilyAlpha, v.probe_count() * nk * 3);
  double worst0 = 0;
  for (size_t p = 0; p < v.probe_count(); ++p) {
    const Vec3 x = probe_world(v, p);
    // No valid probe lies inside the solid cube [0.35, 0.65]^3 or outside the box.
    const bool in_cube = glm::all(glm::greaterThan(x, Vec3(0.35))) && glm::all(glm::lessThan(x, Vec3(0.65)));
    EXPECT_FALSE(in_cube) << "probe at " << x.x << " " << x.y << " " << x.z << " is inside the solid cube";
    EXPECT_TRUE(glm::all(glm::greaterThan(x, Vec3(0.0))) && glm::all(glm::lessThan(x, Vec3(1.0))));
    const size_t i = b.points->surface_count + p;
    for (int c = 0; c < 3; ++c) {
      const double c0 = v.coeff(p, 0, c);
      worst0 = std::max(worst0, std::abs(c0 / exact_c0 - 1));
      EXPECT_NEAR(c0 / exact_c0, 1.0, 0.01) << "probe " << p;
      for (int k = 1; k < nk; ++k) {
        const double se = b.result.std_error[b.points->slot(i, 0, k, c)];
        EXPECT_LT(std::abs(v.coeff(p, k, c)), z * se + 1e-6) << "probe " << p << " coefficient " << k << " is not at noise level";
      }
    }
  }
  // The probes of the inner cube's voxels (0.4 .. 0.6) are inactive.
  for (size_t p = 0; p < v.probe_count(); ++p) {
    const auto& c = v.coords[p];
    EXPECT_FALSE(c[0] == 5 && c[1] == 5 && c[2] == 5);
  }
  EXPECT_GT(b.probes.inside_solid, 0u);
  std::printf("  %zu valid probes of %llu (%llu inside, %llu too close, %llu moved); worst C_0 deviation %.3f%%\n", v.probe_count(),
              (unsigned long long)b.probes.candidates, (unsigned long long)b.probes.inside_solid,
              (unsigned long long)b.probes.too_close, (unsigned long long)b.probes.moved_count, 100 * worst0);
}

// A probe facing a lone emitter quad in empty space: its SH is the quad's solid angle projected
// onto SH, C_k = integral over the quad of Y_k(w) cos_e / d^2 dA, here by 64 x 64 Gauss-Legendre
// quadrature (exact to ~1e-12 for this smooth integrand). The bake's coefficients must agree
// within z standard errors (Sidak over all of them) plus 1e-4 of C_0 for the float storage.
TEST(Probes, LoneEmitterMatchesQuadrature) {
  BakeParams params;
  params.order = 4;
  params.paths = 200000;
  params.seed = 4;
  test::BakeSpec spec;
  spec.vertices = false;
  spec.voxel = 0.5;
  test::BakedScene b = test::bake_file(test::source_dir() + "/scenes/furnace/lone-emitter.obj", spec, params);
  const ShVolume& v = b.volume;
  const int nk = v.coeff_count();
  const test::Rule rule = test::gauss_legendre(64);
  const std::vector<double>&gx = rule.x, &gw = rule.w;
  const double z = test::sidak_z(kFamilyAlpha, size_t(4) * nk);
  int checked = 0;
  for (const Vec3 target : {Vec3(0, 0, 1), Vec3(0.5, 0, 0.5), Vec3(1, 1, 1), Vec3(-0.5, 0.5, 1.5)}) {
    size_t p = v.probe_count();
    for (size_t q = 0; q < v.probe_count(); ++q)
      if (glm::length(probe_world(v, q) - target) < 1e-9) p = q;
    ASSERT_LT(p, v.probe_count()) << "no valid probe at " << target.x << " " << target.y << " " << target.z;
    std::vector<double> exact(nk, 0.0), y(nk);
    for (size_t a = 0; a < gx.size(); ++a)
      for (size_t c = 0; c < gx.size(); ++c) {
        const Vec3 e(0.5 * gx[a], 0.5 * gx[c], 0.0);
        const Vec3 d = e - target;
        const double dist = glm::length(d);
        const Vec3 w = d / dist;
        const double cos_e = -w.z;  // emitter normal +z, light travels from e toward the probe
        if (cos_e <= 0) continue;
        sh_eval(params.order, w.x, w.y, w.z, y);
        const double weight = 0.25 * gw[a] * gw[c] * cos_e / (dist * dist);
        for (int k = 0; k < nk; ++k) exact[k] += weight * y[k];
      }
    const size_t i = b.points->surface_count + p;
    for (int k = 0; k < nk; ++k) {
      const double se = b.result.std_error[b.points->slot(i, 0, k, 0)];
      EXPECT_LT(std::abs(v.coeff(p, k, 0) - exact[k]), z * se + 1e-4 * std::abs(exact[0]))
          << "probe at " << target.x << " " << target.y << " " << target.z << ", k = " << k << ": baked " << v.coeff(p, k, 0)
          << ", quadrature " << exact[k] << ", standard error " << se;
      ++checked;
    }
    std::printf("  probe at (%g %g %g): C_0 %.5f, quadrature %.5f (%+.2f%%)\n", target.x, target.y, target.z, v.coeff(p, 0, 0), exact[0],
                100 * (v.coeff(p, 0, 0) / exact[0] - 1));
  }
  EXPECT_EQ(checked, 4 * nk);
}

TEST(Probes, VdbRoundTripAndBadFiles) {
  namespace fs = std::filesystem;
  ShVolume v;
  v.order = 2;
  v.voxel = 0.25;
  v.coords = {{0, 0, 0}, {1, -2, 3}, {4, 4, 4}};
  for (size_t p = 0; p < 3; ++p)
    for (int k = 0; k < 9; ++k)
      for (int c = 0; c < 3; ++c) v.coeffs.push_back(0.1f * p + 0.01f * k + 0.001f * c);
  v.rel_errors = {0.01f, 0.02f, 0.03f};
  v.offsets = {{0, 0, 0}, {0.01f, 0, 0}, {0, 0, 0}};
  v.moved = {0, 1, 0};
  v.metadata = {{"sh_function", "incident radiance"}, {"scene", "x.obj"}};
  const std::string path = (fs::temp_directory_path() / ("shbake-test-" + std::to_string(::getpid()) + ".vdb")).string();
  write_sh_vdb(path, v, true);
  ShVolume r = read_sh_vdb(path);
  EXPECT_EQ(r.order, 2);
  EXPECT_DOUBLE_EQ(r.voxel, 0.25);
  ASSERT_EQ(r.probe_count(), 3u);
  // The reader visits voxels in tree order; compare by coordinate.
  for (size_t p = 0; p < 3; ++p) {
    size_t q = 0;
    while (r.coords[q] != v.coords[p]) ++q;
    for (int k = 0; k < 9; ++k)
      for (int c = 0; c < 3; ++c) EXPECT_EQ(r.coeff(q, k, c), v.coeff(p, k, c));
    EXPECT_EQ(r.rel_errors[q], v.rel_errors[p]);
    EXPECT_EQ(r.moved[q], v.moved[p]);
    EXPECT_EQ(r.offsets[q], v.offsets[p]);
  }
  EXPECT_EQ(r.meta("sh_function"), "incident radiance");
  EXPECT_EQ(r.visibility_resolution, 0);
  EXPECT_TRUE(r.visibility.empty());
  // Depth moments (probe_visibility.h) go through the file bit for bit, probe by probe.
  {
    ShVolume d = v;
    d.visibility_resolution = 3;
    for (size_t j = 0; j < 3 * 9 * 2; ++j) d.visibility.push_back(0.125f * float(j % 7) + 0.001f * float(j));
    write_sh_vdb(path, d, true);
    const ShVolume rd = read_sh_vdb(path);
    ASSERT_EQ(rd.visibility_resolution, 3);
    for (size_t p = 0; p < 3; ++p) {
      size_t q = 0;
      while (rd.coords[q] != d.coords[p]) ++q;
      for (int t = 0; t < 9; ++t)
        for (int i = 0; i < 2; ++i) EXPECT_EQ(rd.visibility_moment(q, t % 3, t / 3, i), d.visibility_moment(p, t % 3, t / 3, i));
    }
    // A probe whose atlas texels (3 i + tx) would pass 32 bits is refused, and no file is left.
    ShVolume far = d;
    far.coords[1] = {1000000000, 0, 0};
    EXPECT_THROW(write_sh_vdb(path + ".far.vdb", far), InputError);
    EXPECT_FALSE(fs::exists(path + ".far.vdb"));
    d.visibility[5] = -1.0f;
    EXPECT_THROW(write_sh_vdb(path, d), InputError);
  }
  // Texels whose every distance reached the cap are left out of the file (the grids' background
  // holds them) and read back bit for bit, as do values one float step from the cap; a volume of
  // capped texels is a fraction of one whose texels all differ.
  {
    constexpr int kRes = 8;
    ShVolume d = v;
    d.visibility_resolution = kRes;
    const double cap = kVisibilityMaxDistanceVoxels * d.voxel;
    const float capped[2] = {float(cap), float(cap * cap)};
    ShVolume varied = d;
    for (size_t p = 0; p < 3; ++p)
      for (int t = 0; t < kRes * kRes; ++t)
        for (int i = 0; i < 2; ++i) {
          // Probe 0 all capped; probe 1 capped but for texel 5, one float step below; probe 2 a mix.
          float m = capped[i];
          if (p == 1 && t == 5) m = std::nextafter(capped[i], 0.0f);
          if (p == 2 && t % 3 == 0) m = capped[i] * 0.5f;
          d.visibility.push_back(m);
          varied.visibility.push_back(capped[i] * (0.25f + 0.001f * float(t)));
        }
    write_sh_vdb(path, d, true);
    const auto sparse_bytes = fs::file_size(path);
    const ShVolume rd = read_sh_vdb(path);
    ASSERT_EQ(rd.visibility.size(), d.visibility.size());
    for (size_t p = 0; p < 3; ++p) {
      size_t q = 0;
      while (rd.coords[q] != d.coords[p]) ++q;
      for (int t = 0; t < kRes * kRes; ++t)
        for (int i = 0; i < 2; ++i)
          EXPECT_EQ(std::bit_cast<uint32_t>(rd.visibility_moment(q, t % kRes, t / kRes, i)),
                    std::bit_cast<uint32_t>(d.visibility_moment(p, t % kRes, t / kRes, i)))
              << "probe " << p << " texel " << t << " moment " << i;
    }
    write_sh_vdb(path, varied, true);
    const auto dense_bytes = fs::file_size(path);
    std::printf("  visibility %dx%d, 3 probes: %llu bytes with capped texels left out, %llu with none capped\n", kRes, kRes,
                static_cast<unsigned long long>(sparse_bytes), static_cast<unsigned long long>(dense_bytes));
    EXPECT_LT(sparse_bytes, dense_bytes);
  }
  // Uncompressed writes read back the same.
  write_sh_vdb(path, v, false);
  EXPECT_EQ(read_sh_vdb(path).coeffs.size(), v.coeffs.size());
  // NaN is refused and the old file stays.
  ShVolume bad = v;
  bad.coeffs[4] = std::nanf("");
  EXPECT_THROW(write_sh_vdb(path, bad), InputError);
  EXPECT_EQ(read_sh_vdb(path).probe_count(), 3u);
  // Bad files.
  auto message = [](const std::string& p) {
    try {
      read_sh_vdb(p);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(message(path + ".missing").find("cannot open"), std::string::npos);
  std::ofstream(path + ".txt") << "not a volume";
  EXPECT_NE(message(path + ".txt").find("not a readable OpenVDB file"), std::string::npos) << message(path + ".txt");
  fs::remove(path);
  fs::remove(path + ".txt");
}

// The octahedral map (probe_visibility.h) is a bijection of the square onto the sphere: decode gives
// unit vectors, encode inverts it (to 1e-12), and the octants land in their quadrants.
TEST(Probes, OctahedralMapRoundTrips) {
  for (int i = 0; i <= 40; ++i)
    for (int j = 0; j <= 40; ++j) {
      const double u = -1.0 + i / 20.0, v = -1.0 + j / 20.0;
      const Vec3 d = octahedral_decode(u, v);
      EXPECT_NEAR(glm::length(d), 1.0, 1e-12);
      double eu = 0, ev = 0;
      octahedral_encode(d, eu, ev);
      // The square's edges fold onto each other (the lower hemisphere's seam): compare directions there.
      const Vec3 back = octahedral_decode(eu, ev);
      EXPECT_NEAR(glm::length(back - d), 0.0, 1e-12) << u << " " << v;
      if (std::abs(u) + std::abs(v) < 0.999) {
        EXPECT_NEAR(eu, u, 1e-12);
        EXPECT_NEAR(ev, v, 1e-12);
      }
    }
  double u = 0, v = 0;
  octahedral_encode(Vec3(0, 0, 1), u, v);
  EXPECT_EQ(u, 0.0);
  EXPECT_EQ(v, 0.0);
  octahedral_encode(Vec3(0, 0, -1), u, v);
  EXPECT_EQ(std::abs(u) + std::abs(v), 2.0);
}

// The depth moments of a probe at the centre of the closed unit cube, against the distances the
// cube's geometry gives along the same directions (0.5 / max |d_i|): every texel's mean and mean
// square to float precision; and the Chebyshev weight of a point beyond a wall is below the
// viewer's floor, of a point before it 1.
TEST(Probes, DepthMomentsMatchTheGeometry) {
  const Scene scene = load_obj_scene(test::source_dir() + "/scenes/furnace/furnace-050.obj");
  const RayTracer tracer(scene);
  ProbeParams pp;
  pp.voxel = 0.5;
  // The centre probe alone (the others sit on the walls and were moved off them).
  const ProbeSet all = place_probes(scene, tracer, pp);
  ProbeSet probes;
  probes.voxel = all.voxel;
  for (size_t p = 0; p < all.position.size(); ++p)
    if (all.coord[p] == std::array<int32_t, 3>{1, 1, 1}) {
      probes.coord.push_back(all.coord[p]);
      probes.position.push_back(all.position[p]);
      probes.moved.push_back(all.moved[p]);
    }
  ASSERT_EQ(probes.position.size(), 1u);
  ASSERT_NEAR(glm::length(probes.position[0] - Vec3(0.5)), 0.0, 1e-12);
  DepthParams dp;
  const std::vector<float> m = bake_probe_depth(tracer, probes, dp);
  const int n = dp.resolution, s = dp.rays_per_side;
  ASSERT_EQ(m.size(), size_t(n) * n * 2);
  const double cap = dp.max_distance_voxels * pp.voxel;
  ASSERT_GT(cap, std::sqrt(3.0) / 2.0);  // no distance is capped
  for (int ty = 0; ty < n; ++ty)
    for (int tx = 0; tx < n; ++tx) {
      double sum = 0, sum2 = 0;
      for (int sy = 0; sy < s; ++sy)
        for (int sx = 0; sx < s; ++sx) {
          const Vec3 d = octahedral_decode(-1.0 + 2.0 * (tx + (sx + 0.5) / s) / n, -1.0 + 2.0 * (ty + (sy + 0.5) / s) / n);
          const double dist = 0.5 / std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)});
          sum += dist;
          sum2 += dist * dist;
        }
      const size_t j = (size_t(ty) * n + tx) * 2;
      EXPECT_NEAR(m[j], sum / (s * s), 1e-5) << tx << " " << ty;
      EXPECT_NEAR(m[j + 1], sum2 / (s * s), 1e-5) << tx << " " << ty;
    }
  // Toward +x the wall is 0.5 away: a point 0.45 away is seen, one 0.7 away (behind the wall) is not.
  double mean = 0, mean2 = 0;
  visibility_moments(Vec3(1, 0, 0), n, [&](int tx, int ty, int i) { return double(m[(size_t(ty) * n + tx) * 2 + i]); }, mean, mean2);
  EXPECT_EQ(chebyshev_visibility(mean, mean2, 0.45), 1.0);
  EXPECT_LT(chebyshev_visibility(mean, mean2, 0.7), kVisibilityFloor);
}

// --probe-region: the probes placed inside a union of boxes are exactly those of the whole
// scene's grid that lie in them, with the same positions (moved or not); none is tested outside.
TEST(Probes, RegionsKeepTheWholeGridsProbesInsideThem) {
  const Scene scene = load_obj_scene(test::source_dir() + "/scenes/furnace/furnace-cube-050.obj");
  const RayTracer tracer(scene);
  ProbeParams pp;
  pp.voxel = 0.1;
  const ProbeSet all = place_probes(scene, tracer, pp);
  pp.regions = {Bounds{Vec3(0.05, 0.05, 0.05), Vec3(0.42, 0.33, 0.95)}, Bounds{Vec3(0.6, 0.6, 0.6), Vec3(0.9, 2.0, 0.7)}};
  const ProbeSet some = place_probes(scene, tracer, pp);
  // The second box's bounds 0.6 and 0.7 are voxel centres (0.1 * 7 is 0.7000000000000001 in
  // binary): both are inside, by index. The boxes' index ranges, written out.
  const int range[2][6] = {{1, 1, 1, 4, 3, 9}, {6, 6, 6, 9, 20, 7}};
  bool saw_upper_centre = false;
  size_t inside = 0;
  for (size_t p = 0; p < all.coord.size(); ++p) {
    const auto& c = all.coord[p];
    bool in = false;
    for (const auto& r : range) in = in || (c[0] >= r[0] && c[1] >= r[1] && c[2] >= r[2] && c[0] <= r[3] && c[1] <= r[4] && c[2] <= r[5]);
    if (!in) continue;
    saw_upper_centre = saw_upper_centre || c[2] == 7;
    ASSERT_LT(inside, some.coord.size());
    EXPECT_EQ(some.coord[inside], all.coord[p]);
    EXPECT_EQ(some.position[inside], all.position[p]);
    EXPECT_EQ(some.moved[inside], all.moved[p]);
    ++inside;
  }
  EXPECT_EQ(inside, some.coord.size());
  EXPECT_TRUE(saw_upper_centre);
  EXPECT_GT(inside, 20u);
  EXPECT_LT(some.candidates, all.candidates / 4);
}

// Mitsuba 3's probes of McGuire's Cornell box (order 4, at multiples of 0.1: voxel centres of a
// 0.1 grid anchored at the origin). The bounds: band 0 within 2% per channel, bands 1 and
// 2 within 5% in the L2 norm of the band. The reference's own error is about 0.3% and 0.6%.
TEST(Probes, CornellBoxMatchesMitsuba) {
  const std::string shared = test::shared_dir();
  if (shared.empty()) GTEST_SKIP() << "../shared is absent; this test needs its Cornell box and reference";
  std::ifstream ref_in(shared + "/reference/cornell-box/reference.json");
  const nlohmann::json ref = nlohmann::json::parse(ref_in);
  BakeParams params;
  // Bands 0-2 are compared, and a bake's band l does not depend on the order it is baked to (each
  // coefficient is its own projection), so order 2 bakes what is compared at 9 coefficients per
  // channel instead of 25 (the reference stores order 4).
  params.order = 2;
  params.paths = kCornellProbePaths;
  params.seed = 12;
  test::BakeSpec spec;
  spec.vertices = false;
  spec.voxel = 0.1;
  // Only the compared probes are baked (a region of one voxel centre around each): each probe's
  // estimate is unbiased whatever the other points are (its connections and gathers are its own;
  // only the adaptive share of the gathers is now among these six), and the grid of 7,000 probes
  // the test once baked to compare six took 6 minutes of CI.
  for (const auto& item : ref.at("probes").at("items")) {
    const Vec3 c(item["position"][0].get<double>(), item["position"][1].get<double>(), item["position"][2].get<double>());
    spec.probe_regions.push_back(Bounds{c - Vec3(0.01), c + Vec3(0.01)});
  }
  // The adaptive allocation that equalises the probes' errors (--max-gather-boost 64
  // --gather-boost-exponent 2): the compared probes include the worst one, in the shadow of the
  // tall block at (0.6, 0.5, 0.6), which the default Neyman rule serves less (8% in band 2 at these
  // paths, against 5% allowed).
  spec.max_gather_boost = kAdaptiveGatherBoost;
  params.kernel.gather_boost_exponent = 2;
  test::BakedScene b = test::bake_file(shared + "/scenes/cornell-box/CornellBox-Original.obj", spec, params);
  const ShVolume& v = b.volume;
  for (const auto& item : ref.at("probes").at("items")) {
    std::array<int32_t, 3> c{};
    for (int a = 0; a < 3; ++a) c[a] = static_cast<int32_t>(std::lround(item["position"][a].get<double>() / 0.1));
    size_t p = 0;
    while (p < v.probe_count() && v.coords[p] != c) ++p;
    ASSERT_LT(p, v.probe_count()) << "probe at " << item["position"] << " is not active";
    EXPECT_EQ(v.moved[p], 0) << "reference probe at " << item["position"] << " was moved";
    const auto& sh = item["sh_rgb"];
    for (int ch = 0; ch < 3; ++ch) {
      const double want = sh[0][ch].get<double>();
      EXPECT_NEAR(v.coeff(p, 0, ch) / want, 1.0, 0.02) << "band 0 at " << item["position"] << " channel " << ch;
    }
    for (int l = 1; l <= 2; ++l) {
      double d2 = 0, r2 = 0;
      for (int k = l * l; k < (l + 1) * (l + 1); ++k)
        for (int ch = 0; ch < 3; ++ch) {
          const double want = sh[k][ch].get<double>();
          d2 += (v.coeff(p, k, ch) - want) * (v.coeff(p, k, ch) - want);
          r2 += want * want;
        }
      EXPECT_LT(std::sqrt(d2 / r2), 0.05) << "band " << l << " at " << item["position"];
      std::printf("  %s band %d: relative L2 difference %.2f%%\n", item["position"].dump().c_str(), l, 100 * std::sqrt(d2 / r2));
    }
    std::printf("  %s band 0: %.2f%% %.2f%% %.2f%%, estimated error of the probe %.2f%%\n", item["position"].dump().c_str(),
                100 * (v.coeff(p, 0, 0) / sh[0][0].get<double>() - 1), 100 * (v.coeff(p, 0, 1) / sh[0][1].get<double>() - 1),
                100 * (v.coeff(p, 0, 2) / sh[0][2].get<double>() - 1), 100 * v.rel_errors[p]);
  }
}

}  // namespace shbake

namespace shbake {

// The same incident field baked two ways from the same light paths: at a probe in free space
// and at the vertices of a mirror (which store the incident radiance). The mirror is 0.02 wide and
// 1e-4 above the probe, facing the emitter, and reflects 0.001 of the light: from below both see
// the emitter; from above the probe sees the mirror (at most 0.001 of the field) and the mirror's
// back sees nothing. The corners sit 0.014 to the side of the probe, which tilts their field by
// about 1% of C_0 in bands 1-2 (measured), but symmetrically: their average cancels that to first
// order, and kGeometryAllowance covers the second-order rest. Beyond it the difference must be
// within the combined standard errors (the two are positively correlated through the shared
// paths, so adding the variances overstates the spread of their difference: conservative).
TEST(Probes, AgreeWithMirrorVertexIncidentField) {
  constexpr double kGeometryAllowance = 0.003;  // of C_0
  BakeParams params;
  params.order = 2;
  // 300k paths, 45 s on 2 cores (1M took 160 s): the probe's standard error on C_0 is then about
  // 1e-4 of it (measured: 0.00002 on 0.227), far below kGeometryAllowance, and the bound below
  // scales with it.
  params.paths = 300000;
  params.seed = 21;
  test::BakeSpec spec;
  spec.vertices = true;
  spec.voxel = 0.5;
  spec.clearance_fraction = 0.0;  // the probe sits 1e-4 from the mirror on purpose
  test::BakedScene b = test::bake_file(test::source_dir() + "/scenes/furnace/mirror-probe.obj", spec, params);
  const SamplePoints& pts = *b.points;
  size_t probe = pts.size();
  for (size_t i = pts.surface_count; i < pts.size(); ++i)
    if (glm::length(pts.position[i] - Vec3(0, 0, 1)) < 1e-9) probe = i;
  ASSERT_LT(probe, pts.size()) << "no probe at (0, 0, 1)";
  const int nk = sh_count(params.order);
  std::vector<size_t> mirrors;
  for (size_t i = 0; i < pts.surface_count; ++i)
    if (pts.kind[i] == SampleKind::Mirror) mirrors.push_back(i);
  ASSERT_EQ(mirrors.size(), 4u);
  const double z = test::sidak_z(kFamilyAlpha, size_t(3) * nk);
  const double c0 = b.result.mean[pts.slot(probe, 0, 0, 0)];
  for (int k = 0; k < nk; ++k)
    for (int c = 0; c < 3; ++c) {
      double a = 0, sa = 0;
      for (size_t i : mirrors) {
        a += b.result.mean[pts.slot(i, 0, k, c)] / 4.0;
        sa = std::max(sa, b.result.std_error[pts.slot(i, 0, k, c)]);  // bounds the average's error
      }
      const double p = b.result.mean[pts.slot(probe, 0, k, c)], sp = b.result.std_error[pts.slot(probe, 0, k, c)];
      EXPECT_LT(std::abs(a - p), z * std::sqrt(sa * sa + sp * sp) + kGeometryAllowance * c0)
          << "k = " << k << ": mirror vertices " << a << " vs probe " << p << " (standard errors " << sa << ", " << sp << ")";
      if (c == 0 && k < 4) std::printf("  k = %d: mirror vertices %.5f, probe %.5f +- %.5f\n", k, a, p, sp);
    }

}

}  // namespace shbake
