// Probe levels (--probe-levels): which voxels are interpolated rather than baked, and how they are filled.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include <unistd.h>

#include "bake_info.h"
#include "error.h"
#include "gltf_scene.h"
#include "probe_grid.h"
#include "lights.h"
#include "probe_levels.h"
#include "quadrature.h"
#include "sh.h"
#include "ray_tracer.h"
#include "sh_vdb.h"
#include "test_util.h"

namespace shbake {
namespace {

using Coord = std::array<int32_t, 3>;

const std::string& cornell_path() {
  static const std::string p = test::source_dir() + "/scenes/cornell-box/cornell-box.obj";
  return p;
}

// The Cornell box at 25 mm: 10,710 valid voxels, half of them far enough from every surface to be
// interpolated (measured: 4,322 at two levels).
constexpr double kVoxel = 25;

int32_t mod(int32_t x, int32_t s) { return ((x % s) + s) % s; }
bool on_lattice(const Coord& c, int32_t s) { return !mod(c[0], s) && !mod(c[1], s) && !mod(c[2], s); }

/// The corners of c's cell at stride s that its trilinear weights read (nonzero weight).
std::vector<Coord> used_corners(const Coord& c, int32_t s) {
  std::vector<Coord> out;
  for (int corner = 0; corner < 8; ++corner) {
    Coord q{};
    bool used = true;
    for (int a = 0; a < 3; ++a) {
      const bool upper = (corner >> a) & 1;
      used = used && !(upper && mod(c[a], s) == 0);
      q[a] = c[a] - mod(c[a], s) + (upper ? s : 0);
    }
    if (used) out.push_back(q);
  }
  return out;
}

struct Placed {
  Scene scene;
  std::unique_ptr<RayTracer> tracer;
  ProbeSet uniform, levels2, levels3;
};

const Placed& placed() {
  static const Placed p = [] {
    Placed x;
    x.scene = load_scene_file(cornell_path()).scene;
    x.tracer = std::make_unique<RayTracer>(x.scene);
    ProbeParams pp;
    pp.voxel = kVoxel;
    x.uniform = place_probes(x.scene, *x.tracer, pp);
    pp.levels = 2;
    x.levels2 = place_probes(x.scene, *x.tracer, pp);
    pp.levels = 3;
    x.levels3 = place_probes(x.scene, *x.tracer, pp);
    return x;
  }();
  return p;
}

/// Every rule place_probes promises for one placement against the uniform one.
void check_placement(const Placed& p, const ProbeSet& set, int levels) {
  const double v = set.voxel;
  // The same valid voxels as the uniform placement, each either baked or filled, never both.
  std::set<Coord> uniform(p.uniform.coord.begin(), p.uniform.coord.end()), baked(set.coord.begin(), set.coord.end());
  std::set<Coord> all = baked;
  for (const Coord& c : set.filled_coord) EXPECT_TRUE(all.insert(c).second) << "voxel filled twice or both baked and filled";
  EXPECT_EQ(all, uniform);
  EXPECT_EQ(set.coord.size() + set.filled_coord.size(), p.uniform.coord.size());
  std::set<Coord> known = baked;  // what a fill in list order finds already there
  const int32_t max_stride = 1 << (levels - 1);
  std::map<int32_t, size_t> by_stride;
  for (size_t f = 0; f < set.filled_coord.size(); ++f) {
    const Coord& c = set.filled_coord[f];
    const int32_t s = set.filled_stride[f];
    ++by_stride[s];
    ASSERT_TRUE(s == 2 || s == 4 || s == 8) << "stride " << s;
    ASSERT_LE(s, max_stride);
    if (f > 0) EXPECT_LE(s, set.filled_stride[f - 1]) << "not sorted by stride, largest first";
    EXPECT_FALSE(on_lattice(c, s)) << "a voxel on its own lattice is baked, not filled";
    // Far enough: no surface between it and the corners it reads, none within sqrt(3) voxels (the
    // viewer shades a surface point from the 8 voxels around it, all within sqrt(3) voxels).
    const Vec3 x = v * Vec3(c[0], c[1], c[2]);
    const double d = p.tracer->distance_to_surface(x, 1e30);
    EXPECT_GE(d, level_distance(s, v, set.clearance) * (1 - 1e-9));
    EXPECT_GT(d, std::sqrt(3.0) * v);
    for (const Coord& q : used_corners(c, s)) {
      EXPECT_TRUE(known.count(q)) << "corner of a filled voxel is neither baked nor filled before it";
      EXPECT_LE(glm::length(v * Vec3(q[0], q[1], q[2]) - x), d) << "a corner lies beyond the voxel's surface-free ball";
    }
    known.insert(c);
  }
  // Nothing baked needlessly: a baked voxel far enough for stride 2, off its lattice, has a corner
  // that is not a valid voxel (the box's bounds or a block's inside).
  size_t needless = 0;
  for (const Coord& c : set.coord) {
    const double d = p.tracer->distance_to_surface(v * Vec3(c[0], c[1], c[2]), 1e30);
    if (d < level_distance(2, v, set.clearance) * (1 + 1e-9) || on_lattice(c, 2)) continue;
    bool all_valid = true;
    for (const Coord& q : used_corners(c, 2)) all_valid = all_valid && uniform.count(q);
    if (all_valid) ++needless;
  }
  EXPECT_EQ(needless, 0u);
  std::printf("  levels %d: %zu baked, %zu filled (stride 2: %zu, 4: %zu) of %zu valid voxels\n", levels, set.coord.size(),
              set.filled_coord.size(), by_stride[2], by_stride[4], p.uniform.coord.size());
}

}  // namespace

// Two and three levels on the Cornell box at 25 mm against the uniform placement.
TEST(ProbeLevels, FarVoxelsAreFilledAndEveryOtherBaked) {
  const Placed& p = placed();
  EXPECT_TRUE(p.uniform.filled_coord.empty());
  check_placement(p, p.levels2, 2);
  check_placement(p, p.levels3, 3);
  // Not vacuous: at 25 mm a third of the box's voxels or more are far from every surface, and
  // three levels reach stride 4 in its middle.
  EXPECT_GT(p.levels2.filled_coord.size(), p.uniform.coord.size() / 3);
  EXPECT_GT(std::count(p.levels3.filled_stride.begin(), p.levels3.filled_stride.end(), 4), 10);
  EXPECT_LT(p.levels3.coord.size(), p.levels2.coord.size());
  // Deterministic: the same placement again (any thread count; TBB schedules differently each run).
  ProbeParams pp;
  pp.voxel = kVoxel;
  pp.levels = 3;
  const ProbeSet again = place_probes(p.scene, *p.tracer, pp);
  EXPECT_EQ(again.coord, p.levels3.coord);
  EXPECT_EQ(again.filled_coord, p.levels3.filled_coord);
  EXPECT_EQ(again.filled_stride, p.levels3.filled_stride);
  pp.levels = 5;
  EXPECT_THROW(place_probes(p.scene, *p.tracer, pp), std::invalid_argument);
}

// The light test keeps baked the voxels where the direct light varies too fast to interpolate. Above
// the lone emitter quad (scenes/furnace: Ke 1 on [-0.5, 0.5]^2, z = 0, in empty space), the exact
// direct field of every voxel is the quad's solid angle projected onto SH, by 32 x 32 Gauss-Legendre
// quadrature (as in Probes.LoneEmitterMatchesQuadrature). At each filled voxel, the blend of its
// corners' exact fields (filled corners blended too, in the fill's order) must stay within
// kBound = 3 x the 2% tolerance of the voxel's exact field, plus the rule's floor: the rule judges
// 64-sample estimates, whose difference from the blend of estimates shares their samples (measured
// worst on this scene 1.11 times the tolerance, printed below). By the distance alone, voxels near
// the quad break that bound (8.5 times).
TEST(ProbeLevels, TheLightTestBakesWhereTheDirectLightVaries) {
  const Scene scene = load_scene_file(test::source_dir() + "/scenes/furnace/lone-emitter.obj").scene;
  const RayTracer tracer(scene);
  const LightSet lights(scene, LightSpecs{});
  ProbeParams pp;
  pp.voxel = 0.125;
  pp.levels = 2;
  pp.regions = {Bounds{Vec3(-1.5, -1.5, 0.0), Vec3(1.5, 1.5, 2.0)}};
  const ProbeSet tested = place_probes(scene, tracer, pp, &lights);
  const ProbeSet by_distance = place_probes(scene, tracer, pp);
  const test::Rule rule = test::gauss_legendre(32);
  std::map<Coord, std::vector<double>> exact;
  auto field = [&](const Coord& c) -> const std::vector<double>& {
    auto it = exact.find(c);
    if (it != exact.end()) return it->second;
    const Vec3 x = pp.voxel * Vec3(c[0], c[1], c[2]);
    std::vector<double> f(9, 0.0), y(9);
    for (size_t a = 0; a < rule.x.size(); ++a)
      for (size_t b = 0; b < rule.x.size(); ++b) {
        const Vec3 d = Vec3(0.5 * rule.x[a], 0.5 * rule.x[b], 0.0) - x;
        const double dist = glm::length(d);
        const Vec3 w = d / dist;
        if (-w.z <= 0) continue;
        sh_eval(2, w.x, w.y, w.z, y);
        for (int k = 0; k < 9; ++k) f[size_t(k)] += 0.25 * rule.w[a] * rule.w[b] * -w.z / (dist * dist) * y[size_t(k)];
      }
    return exact.emplace(c, f).first->second;
  };
  // The worst departure of the blend, over its bound's tolerance part, among the filled voxels.
  auto worst_ratio = [&](const ProbeSet& set) {
    std::map<Coord, std::vector<double>> blended;
    // The rule's floor, 1e-3 of the 99th percentile of the fields' norms over every valid voxel.
    std::vector<double> norms;
    for (const auto* list : {&set.coord, &set.filled_coord})
      for (const Coord& c : *list) {
        double n2 = 0;
        for (double v : field(c)) n2 += v * v;
        norms.push_back(std::sqrt(n2));
      }
    std::sort(norms.begin(), norms.end());
    const double floor = 1e-3 * norms[size_t(0.99 * double(norms.size() - 1))];
    double worst = 0;
    for (size_t f = 0; f < set.filled_coord.size(); ++f) {
      const Coord& c = set.filled_coord[f];
      const int32_t s = set.filled_stride[f];
      std::vector<double> blend(9, 0.0);
      for (const Coord& q : used_corners(c, s)) {
        double w = 1;
        for (int a = 0; a < 3; ++a) {
          const double t = double(mod(c[a], s)) / s;
          w *= q[a] > c[a] ? t : 1 - t;
        }
        const auto it = blended.find(q);
        const std::vector<double>& v = it != blended.end() ? it->second : field(q);
        for (int k = 0; k < 9; ++k) blend[size_t(k)] += w * v[size_t(k)];
      }
      double d2 = 0, n2 = 0;
      for (int k = 0; k < 9; ++k) {
        d2 += (blend[size_t(k)] - field(c)[size_t(k)]) * (blend[size_t(k)] - field(c)[size_t(k)]);
        n2 += field(c)[size_t(k)] * field(c)[size_t(k)];
      }
      worst = std::max(worst, (std::sqrt(d2) - floor) / (pp.level_tolerance * std::sqrt(n2)));
      blended.emplace(c, blend);
    }
    return worst;
  };
  constexpr double kBound = 3;
  ASSERT_GT(tested.filled_coord.size(), 200u);
  EXPECT_GT(tested.kept_for_light, 0u);
  EXPECT_GT(tested.light_test_rays, 0u);
  const double with_test = worst_ratio(tested), without = worst_ratio(by_distance);
  EXPECT_LT(with_test, kBound);
  EXPECT_GT(without, kBound) << "the scene does not exercise the light test";
  std::printf("  %zu filled with the light test (%llu kept finer), %zu by distance alone; worst departure %.2f and %.2f times the "
              "tolerance\n",
              tested.filled_coord.size(), (unsigned long long)tested.kept_for_light, by_distance.filled_coord.size(), with_test, without);
}

// Trilinear interpolation reproduces every multilinear function a + b x + c y + d z + e xy + f yz +
// g zx + h xyz exactly, so a field of that form on the baked probes must come back exact at every
// filled voxel, those filled from filled corners (stride 2 inside stride 4) included; float
// storage allows 1e-5 of the field's scale. Depth moments come from the given array unchanged.
TEST(ProbeLevels, FilledVoxelsAreTheTrilinearBlendOfTheirCorners) {
  const ProbeSet& set = placed().levels3;
  ShVolume v;
  v.order = 1;
  v.voxel = set.voxel;
  v.visibility_resolution = 1;
  auto field = [](const Vec3& x, int k, int c) {
    const Vec3 u = x / 555.0;  // the box's size: u in [0, 1]^3
    return 1.0 + 0.3 * k - 0.2 * c + (0.5 + k) * u.x - 0.7 * u.y + 0.2 * c * u.z + 0.9 * u.x * u.y - 0.4 * u.y * u.z + 0.6 * u.z * u.x +
           (1.5 - k) * u.x * u.y * u.z;
  };
  for (size_t p = 0; p < set.coord.size(); ++p) {
    const Vec3 x = set.voxel * Vec3(set.coord[p][0], set.coord[p][1], set.coord[p][2]);
    v.coords.push_back(set.coord[p]);
    for (int k = 0; k < 4; ++k)
      for (int c = 0; c < 3; ++c) v.coeffs.push_back(float(field(x, k, c)));
    v.rel_errors.push_back(float(0.01 + 0.02 * x.x / 555.0));
    v.offsets.push_back({0, 0, 0});
    v.moved.push_back(0);
    v.visibility.insert(v.visibility.end(), {1.0f, 1.0f});
  }
  const size_t baked = v.probe_count();
  std::vector<float> depth;
  for (size_t f = 0; f < set.filled_coord.size(); ++f) depth.insert(depth.end(), {float(f), float(f * f)});
  fill_interpolated_probes(v, set, depth);
  ASSERT_EQ(v.probe_count(), baked + set.filled_coord.size());
  ASSERT_EQ(v.interpolated.size(), v.probe_count());
  double worst = 0;
  for (size_t p = 0; p < v.probe_count(); ++p) {
    const bool filled = p >= baked;
    EXPECT_EQ(v.is_interpolated(p), filled);
    if (!filled) continue;
    const size_t f = p - baked;
    EXPECT_EQ(v.coords[p], set.filled_coord[f]);
    EXPECT_EQ(int(v.interpolated[p]), set.filled_stride[f]);
    const Vec3 x = set.voxel * Vec3(v.coords[p][0], v.coords[p][1], v.coords[p][2]);
    for (int k = 0; k < 4; ++k)
      for (int c = 0; c < 3; ++c) {
        worst = std::max(worst, std::abs(v.coeff(p, k, c) - field(x, k, c)));
        EXPECT_NEAR(v.coeff(p, k, c), field(x, k, c), 1e-5 * 4);
      }
    EXPECT_NEAR(v.rel_errors[p], 0.01 + 0.02 * x.x / 555.0, 1e-6);  // linear in x: exact too
    EXPECT_EQ(v.visibility_moment(p, 0, 0, 0), float(f));
    EXPECT_EQ(v.visibility_moment(p, 0, 0, 1), float(f * f));
  }
  std::printf("  %zu filled voxels, worst departure from the multilinear field %.2e\n", set.filled_coord.size(), worst);
  // A corner that is missing is a broken placement, not bad input.
  ShVolume lacking = v;
  lacking.coords.resize(1);
  lacking.coeffs.resize(12);
  lacking.rel_errors.resize(1);
  lacking.offsets.resize(1);
  lacking.moved.resize(1);
  lacking.visibility.resize(2);
  lacking.interpolated.clear();
  EXPECT_THROW(fill_interpolated_probes(lacking, set, depth), std::logic_error);
}

// Through the bake: the volume holds every valid voxel of the uniform grid, the interpolated ones
// marked, in the file too (probe_interpolated), with the setting in the metadata; a stride that is
// not a whole number from 2 up is refused when read.
TEST(ProbeLevels, TheBakedVolumeHoldsTheWholeGridAndMarksTheFilled) {
  namespace fs = std::filesystem;
  BakeParams params;
  params.order = 2;
  params.paths = 2000;
  params.seed = 4;
  test::BakeSpec spec;
  spec.vertices = false;
  spec.voxel = 40;
  spec.probe_levels = 2;
  const test::BakedScene b = test::bake_file(cornell_path(), spec, params);
  const ShVolume& v = b.volume;
  ASSERT_FALSE(b.probes.filled_coord.empty());
  ASSERT_EQ(v.probe_count(), b.probes.coord.size() + b.probes.filled_coord.size());
  size_t marked = 0;
  for (size_t p = 0; p < v.probe_count(); ++p) marked += v.is_interpolated(p);
  EXPECT_EQ(marked, b.probes.filled_coord.size());
  EXPECT_NE(v.meta("probe_levels").find("interpolated trilinearly"), std::string::npos) << v.meta("probe_levels");
  EXPECT_EQ(v.visibility.size(), v.probe_count() * size_t(v.visibility_texels()) * 2);
  for (float e : v.rel_errors) EXPECT_TRUE(std::isfinite(e) && e >= 0);
  const std::string path = (fs::temp_directory_path() / ("shbake-levels-" + std::to_string(::getpid()) + ".vdb")).string();
  write_sh_vdb(path, v, true);
  const ShVolume r = read_sh_vdb(path);
  ASSERT_EQ(r.probe_count(), v.probe_count());
  std::map<Coord, int> stride;
  for (size_t p = 0; p < v.probe_count(); ++p) stride[v.coords[p]] = v.interpolated[p];
  for (size_t p = 0; p < r.probe_count(); ++p) EXPECT_EQ(int(r.is_interpolated(p) ? r.interpolated[p] : 0), stride.at(r.coords[p]));
  EXPECT_EQ(describe_bake_file(path).interpolated_probes, marked);  // shbake info counts them
  ShVolume bad = v;
  bad.interpolated[b.probes.coord.size()] = 1;  // a stride of 1 is no interpolation
  write_sh_vdb(path, bad, true);
  try {
    read_sh_vdb(path);
    ADD_FAILURE() << "a probe_interpolated stride of 1 was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("probe_interpolated"), std::string::npos) << e.what();
  }
  fs::remove(path);
}

}  // namespace shbake
