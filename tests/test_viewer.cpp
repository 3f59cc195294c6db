// shview end to end, as a user runs it under xvfb-run with Mesa's llvmpipe: furnace images, the
// screenshot against the CPU reconstruction of common/, McGuire's Cornell box against Mitsuba's
// front.exr, bad files. tests/viewer/run_under_xvfb.sh starts the X server (or skips, code 77).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <sstream>
#include <unistd.h>

#include <openvdb/openvdb.h>

#include "camera.h"
#include "dynamic_resolution.h"
#include "image_file.h"
#include "gltf_scene.h"
#include "scene_mesh.h"
#include "sh.h"
#include "sh_mesh_query.h"
#include "sh_ply.h"
#include "probe_visibility.h"
#include "scene_variants.h"
#include "sh_vdb.h"
#include "tone_map.h"

namespace {

namespace fs = std::filesystem;
using shbake::Camera;

// ---- Tolerances --------------------------------------------------------------------------------
// A furnace file holding the exact coefficients renders the exact radiance but for float32
// rounding in the shader's sums (a few ulps of 2.0, ~1e-7 each; the volume mode adds eight
// weighted probes and a renormalisation): 1e-5 leaves room for that and for nothing else.
constexpr double kExactFurnaceTolerance = 1e-5;
// A baked furnace: kFurnacePaths paths with a fixed seed (so the verdict is the same every run and
// for any thread count). The image's mean must be within 1% (measured: +0.25% vertex, +0.33%
// volume). Single pixels carry the noise of the few vertices or probes they interpolate; measured
// worst: 2.8% vertex, 3.6% volume, so 5% holds them, while a viewer that drops a factor (pi, the
// albedo, the emission) or a band's normalisation is off by 25% or more.
constexpr double kBakedFurnaceMeanTolerance = 0.01;
constexpr double kBakedFurnacePixelTolerance = 0.05;
constexpr uint64_t kFurnacePaths = 4000;
// The bound for the GL screenshot against common/'s CPU reconstruction of the same file
// and camera: both interpolate the same coefficients with perspective-correct barycentrics and
// evaluate the same SH, the GPU in float32 (relative rounding ~1e-6), the CPU in double.
constexpr double kCpuMeanRelativeTolerance = 1e-3;
// Against Mitsuba (front.exr) the bake's own noise and the linear interpolation of the vertex
// radiance across kMitsubaMaxEdge triangles dominate; the figure is printed and documented in
// docs/VIEWER.md. The bound only catches a broken viewer (a wrong camera, a flipped axis or a
// missing factor of pi moves it past 30%).
constexpr double kMitsubaMeanRelativeTolerance = 0.10;
constexpr double kMitsubaMaxEdge = 0.1;
constexpr double kMitsubaBakeSeconds = 25;
// Volume mode: probes every kMitsubaVoxel (the box is 2 wide), and the probe interpolation across
// a voxel adds its own error at contact shadows and near walls; the bound again only catches a
// broken viewer.
constexpr double kMitsubaVoxel = 0.1;
constexpr double kMitsubaVolumeBakeSeconds = 20;
constexpr int kMitsubaVolumeOrder = 4;
constexpr double kMitsubaVolumeMeanRelativeTolerance = 0.15;
// The relative difference of a pixel is |a - b| / max(b, floor), floor a small fraction of the
// image's mean, so that black pixels do not divide by zero.
constexpr double kRelativeFloorFraction = 1e-3;

struct CliRun {
  int code;
  std::string output;
};

CliRun run(const std::string& cmd) {
  const std::string log = (fs::temp_directory_path() / ("shview-test-" + std::to_string(::getpid()) + ".log")).string();
  const int status = std::system((cmd + " > " + log + " 2>&1").c_str());
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  fs::remove(log);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ss.str()};
}

fs::path work_dir() {
  const fs::path d = fs::temp_directory_path() / ("shview-tests-" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

/// Removes the work folder after a run in which every test passed (a failure keeps it to look at).
struct RemoveWorkDirWhenAllPass : ::testing::Environment {
  void TearDown() override {
    if (::testing::UnitTest::GetInstance()->Passed()) fs::remove_all(work_dir());
  }
};
::testing::Environment* const g_cleanup = ::testing::AddGlobalTestEnvironment(new RemoveWorkDirWhenAllPass);

std::string source(const std::string& rel) { return std::string(SHBAKE_SOURCE_DIR) + "/" + rel; }

CliRun run_shview(const std::string& args) { return run(std::string(SHVIEW_BINARY) + " " + args); }
CliRun run_shbake(const std::string& args) { return run(std::string(SHBAKE_BINARY) + " " + args + " --quiet"); }

std::string shared_dir() {
  const fs::path p = fs::path(SHBAKE_SOURCE_DIR) / ".." / "shared";
  return fs::exists(p) ? p.lexically_normal().string() : std::string();
}

std::string camera_arg(const Camera& c) { return " --camera " + shbake::format_camera(c); }

/// Radiance of every pixel through common/'s CPU reconstruction (ray cast, barycentric
/// interpolation, SH evaluation), and a mask of the pixels whose four neighbours hit the same plane
/// (the rasteriser and the ray cast may pick different faces exactly at an edge).
struct CpuImage {
  std::vector<double> rgb;
  std::vector<bool> interior;
};

CpuImage cpu_reconstruction(const shbake::ShMesh& mesh, const Camera& cam, int w, int h) {
  CpuImage img;
  img.rgb.assign(size_t(w) * h * 3, 0.0);
  std::vector<std::array<double, 4>> plane(size_t(w) * h, {0, 0, 0, 1e300});  // unit normal, offset; 1e300: no hit
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const auto dir = shbake::camera_ray(cam, w, h, x + 0.5, y + 0.5);
      const auto q = shbake::query_radiance(mesh, cam.eye, dir);
      if (!q) continue;
      for (int c = 0; c < 3; ++c) img.rgb[(size_t(y) * w + x) * 3 + c] = q->radiance[c];
      const auto& f = mesh.faces[q->face];
      const auto& a = mesh.positions[f[0]], &b = mesh.positions[f[1]], &c = mesh.positions[f[2]];
      const double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
      double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
      const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      for (double& v : n) v /= len;
      plane[size_t(y) * w + x] = {n[0], n[1], n[2], n[0] * a[0] + n[1] * a[1] + n[2] * a[2]};
    }
  img.interior.assign(size_t(w) * h, false);
  double extent = 0;
  for (const auto& p : mesh.positions) extent = std::max({extent, double(std::abs(p[0])), double(std::abs(p[1])), double(std::abs(p[2]))});
  for (int y = 1; y + 1 < h; ++y)
    for (int x = 1; x + 1 < w; ++x) {
      const auto& p = plane[size_t(y) * w + x];
      if (p[3] == 1e300) continue;
      bool same = true;
      // Same plane: normals within about 8 degrees (the measured Cornell walls are not quite flat,
      // so the triangles of one wall differ a little) and offsets within 1% of the scene.
      for (auto [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
        const auto& q = plane[size_t(y + dy) * w + x + dx];
        same = same && q[3] != 1e300 && p[0] * q[0] + p[1] * q[1] + p[2] * q[2] > 0.99 && std::abs(p[3] - q[3]) < 1e-2 * extent;
      }
      img.interior[size_t(y) * w + x] = same;
    }
  return img;
}


/// The volume mode on the CPU, as shaders/volume_mode.frag states it, in double and with
/// common/'s SH: the nearest face along the ray (either side), the eight probes around the hit
/// (invalid ones and those behind the surface's plane get no weight; none left: the 4x4x4 around
/// with a tent twice as wide), renormalised trilinear weights, then the material: the cosine lobe
/// for Kd, the Phong lobe about the reflected view direction for Ks/Ns (cos theta_i at its axis),
/// the reflected direction for a mirror, and the front side's emission.
struct VolumeCpu {
  const shbake::ShVolume& v;
  const shview::SceneMesh& scene;
  std::map<std::array<int, 3>, size_t> index;
  VolumeCpu(const shbake::ShVolume& vol, const shview::SceneMesh& sc) : v(vol), scene(sc) {
    for (size_t p = 0; p < v.probe_count(); ++p) index[{v.coords[p][0], v.coords[p][1], v.coords[p][2]}] = p;
  }
  // Returns false where the ray meets nothing; plane gets the hit face's plane for the edge mask.
  bool radiance(const std::array<double, 3>& org, const std::array<double, 3>& dir, double out[3], std::array<double, 4>& plane) const {
    double best_t = 1e300;
    size_t best = 0;
    std::array<double, 3> bn{};
    for (size_t f = 0; f < scene.faces.size(); ++f) {
      const auto& a = scene.positions[scene.faces[f][0]];
      const auto& b = scene.positions[scene.faces[f][1]];
      const auto& c = scene.positions[scene.faces[f][2]];
      const double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
      const double pv[3] = {dir[1] * e2[2] - dir[2] * e2[1], dir[2] * e2[0] - dir[0] * e2[2], dir[0] * e2[1] - dir[1] * e2[0]};
      const double det = e1[0] * pv[0] + e1[1] * pv[1] + e1[2] * pv[2];
      if (std::abs(det) < 1e-300) continue;
      const double tv[3] = {org[0] - a[0], org[1] - a[1], org[2] - a[2]};
      const double uu = (tv[0] * pv[0] + tv[1] * pv[1] + tv[2] * pv[2]) / det;
      if (uu < 0 || uu > 1) continue;
      const double qv[3] = {tv[1] * e1[2] - tv[2] * e1[1], tv[2] * e1[0] - tv[0] * e1[2], tv[0] * e1[1] - tv[1] * e1[0]};
      const double vv = (dir[0] * qv[0] + dir[1] * qv[1] + dir[2] * qv[2]) / det;
      if (vv < 0 || uu + vv > 1) continue;
      const double t = (e2[0] * qv[0] + e2[1] * qv[1] + e2[2] * qv[2]) / det;
      if (t <= 0 || t >= best_t) continue;
      best_t = t;
      best = f;
      double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
      const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      bn = {n[0] / len, n[1] / len, n[2] / len};
    }
    if (best_t == 1e300) return false;
    const double p[3] = {org[0] + best_t * dir[0], org[1] + best_t * dir[1], org[2] + best_t * dir[2]};
    const auto& a = scene.positions[scene.faces[best][0]];
    plane = {bn[0], bn[1], bn[2], bn[0] * a[0] + bn[1] * a[1] + bn[2] * a[2]};
    const bool front = -(bn[0] * dir[0] + bn[1] * dir[1] + bn[2] * dir[2]) > 0;
    const double n[3] = {front ? bn[0] : -bn[0], front ? bn[1] : -bn[1], front ? bn[2] : -bn[2]};
    const int nk = v.coeff_count();
    std::vector<double> C(size_t(nk) * 3, 0.0);
    double weight_sum = 0;
    int base[3];
    double fr[3];
    for (int i = 0; i < 3; ++i) {
      const double g = p[i] / v.voxel;
      base[i] = int(std::floor(g));
      fr[i] = g - base[i];
    }
    // The visibility test's point: off the surface and toward the eye (probe_visibility.h).
    const double nb = shbake::kVisibilityNormalBiasVoxels * v.voxel, vb = shbake::kVisibilityViewBiasVoxels * v.voxel;
    const shbake::Vec3 x_vis(p[0] + nb * n[0] - vb * dir[0], p[1] + nb * n[1] - vb * dir[1], p[2] + nb * n[2] - vb * dir[2]);
    auto gather = [&](int lo, int hi, double width, bool use_vis) {
      for (int dz = lo; dz <= hi; ++dz)
        for (int dy = lo; dy <= hi; ++dy)
          for (int dx = lo; dx <= hi; ++dx) {
            const std::array<int, 3> idx = {base[0] + dx, base[1] + dy, base[2] + dz};
            const auto it = index.find(idx);
            if (it == index.end()) continue;
            const size_t q = it->second;
            double d = 0;
            for (int i = 0; i < 3; ++i) d += (v.voxel * idx[i] + (v.moved[q] ? v.offsets[q][i] : 0.0) - p[i]) * n[i];
            if (d <= 0) continue;
            const int o[3] = {dx, dy, dz};
            double wt = 1;
            for (int i = 0; i < 3; ++i) wt *= std::max(0.0, 1.0 - std::abs(o[i] - fr[i]) / width);
            if (wt <= 0) continue;
            if (use_vis && v.visibility_resolution > 0) {
              const shbake::Vec3 probe(v.voxel * idx[0] + (v.moved[q] ? v.offsets[q][0] : 0.0), v.voxel * idx[1] + (v.moved[q] ? v.offsets[q][1] : 0.0),
                                       v.voxel * idx[2] + (v.moved[q] ? v.offsets[q][2] : 0.0));
              const shbake::Vec3 dv = x_vis - probe;
              const double r = glm::length(dv);
              if (r > 0) {
                double mean = 0, mean2 = 0;
                shbake::visibility_moments(dv / r, v.visibility_resolution, [&](int tx, int ty, int i) { return double(v.visibility_moment(q, tx, ty, i)); },
                                           mean, mean2);
                const double vis = shbake::chebyshev_visibility(mean, mean2, r);
                if (vis < shbake::kVisibilityFloor) continue;
                wt *= vis;
              }
            }
            weight_sum += wt;
            for (int j = 0; j < nk * 3; ++j) C[j] += wt * v.coeffs[q * nk * 3 + j];
          }
    };
    gather(0, 1, 1.0, true);
    if (weight_sum <= 0) gather(-1, 2, 2.0, true);
    if (weight_sum <= 0) gather(0, 1, 1.0, false);
    out[0] = out[1] = out[2] = 0;
    if (weight_sum <= 0) return true;  // black, as the shader
    const auto Y = shbake::sh_eval(v.order, n[0], n[1], n[2]);
    const auto A = shbake::clamped_cosine_factors(v.order);
    const auto& m = scene.materials[scene.face_material[best]];
    // The reflected view direction r = dir - 2 (dir . n) n, and the lobes about it.
    const double dn = dir[0] * n[0] + dir[1] * n[1] + dir[2] * n[2];
    const double r[3] = {dir[0] - 2 * dn * n[0], dir[1] - 2 * dn * n[1], dir[2] - 2 * dn * n[2]};
    const auto Yr = shbake::sh_eval(v.order, r[0], r[1], r[2]);
    const auto phong = shbake::cosine_power_lobe_factors(m.ns, v.order);
    const double cos_r = std::max(0.0, r[0] * n[0] + r[1] * n[1] + r[2] * n[2]);
    for (int c = 0; c < 3; ++c) {
      double e = 0, li = 0, ls = 0;
      for (int k = 0; k < nk; ++k) {
        const double ck = C[3 * k + c] / weight_sum;
        e += A[shbake::sh_band(k)] * ck * Y[k];
        li += ck * Yr[k];
        ls += phong[shbake::sh_band(k)] * (m.ns + 2) / (m.ns + 1) * ck * Yr[k];
      }
      out[c] = front ? m.ke[c] : 0.0;
      if (m.mirror) out[c] += m.ks[c] * li;
      else out[c] += m.kd[c] / std::numbers::pi * e + m.ks[c] * cos_r * ls;
    }
    return true;
  }
};

struct Comparison {
  double mean_relative = 0, rms_relative = 0;
  size_t pixels = 0, masked = 0;
};

/// Mean (and RMS) over unmasked pixels of the channel-averaged |a - b| / max(b, floor).
Comparison compare(const std::vector<float>& a, const std::vector<double>& b, const std::vector<bool>& use) {
  double mean_b = 0;
  for (double v : b) mean_b += v;
  mean_b /= double(b.size());
  const double floor = kRelativeFloorFraction * mean_b;
  Comparison c;
  for (size_t i = 0; i < use.size(); ++i) {
    if (!use[i]) {
      ++c.masked;
      continue;
    }
    double d = 0;
    for (int ch = 0; ch < 3; ++ch) d += std::abs(a[3 * i + ch] - b[3 * i + ch]) / std::max(b[3 * i + ch], floor) / 3.0;
    c.mean_relative += d;
    c.rms_relative += d * d;
    ++c.pixels;
  }
  c.mean_relative /= double(std::max<size_t>(c.pixels, 1));
  c.rms_relative = std::sqrt(c.rms_relative / double(std::max<size_t>(c.pixels, 1)));
  return c;
}

/// The furnace's unit cube as an SH mesh or probe volume holding the exact field: radiance 2 in
/// every direction (C_0 = 2 sqrt(pi) * 2), every higher coefficient 0, at the given order.
shbake::ShMesh exact_furnace_mesh(int order) {
  const shview::SceneMesh scene = shview::load_scene_mesh(source("scenes/furnace/furnace-050.obj"));
  shbake::ShMesh m;
  m.order = order;
  m.positions = scene.positions;
  m.faces = scene.faces;
  const size_t nk = m.coeff_count();
  for (size_t v = 0; v < m.positions.size(); ++v) {
    m.normals.push_back({0, 0, 1});
    for (size_t j = 0; j < nk * 3; ++j) m.coeffs.push_back(j < 3 ? float(2.0 * shbake::kTwoSqrtPi) : 0.0f);
    m.kinds.push_back(0);
    m.rel_errors.push_back(0);
  }
  m.metadata = {{"sh_function", "outgoing radiance"}};
  return m;
}

Camera furnace_camera() { return shbake::parse_camera("0.5,0.45,0.1,0.55,0.5,1,0,1,0,100"); }

void expect_uniform(const shbake::ImageRgb& img, double truth, double mean_tol, double pixel_tol, const std::string& what) {
  double mean = 0, worst = 0;
  for (float v : img.rgb) {
    mean += v;
    worst = std::max(worst, std::abs(v / truth - 1));
  }
  mean /= double(img.rgb.size());
  std::printf("  %s: mean %.6f (exact %.1f), worst pixel off by %.3g%%\n", what.c_str(), mean, truth, 100 * worst);
  EXPECT_NEAR(mean / truth, 1.0, mean_tol) << what;
  EXPECT_LE(worst, pixel_tol) << what;
}

}  // namespace

TEST(Viewer, HelpListsTheKeysAndOptions) {
  const CliRun r = run_shview("--help");
  EXPECT_EQ(r.code, 0);
  for (const char* s : {"W A S D", "--screenshot", "--camera", "--size", "--benchmark", "--scene", "Tab", "irradiance", "--quiet"})
    EXPECT_NE(r.output.find(s), std::string::npos) << s << " missing from --help:\n" << r.output;
}

TEST(Viewer, ExactFurnaceRendersUniformInBothModes) {
  const fs::path dir = work_dir();
  const int order = 4;  // higher bands present (as zeros), so the whole evaluation runs
  shbake::write_sh_ply((dir / "exact.ply").string(), exact_furnace_mesh(order));
  shbake::ShVolume vol;
  vol.order = order;
  vol.voxel = 0.125;
  for (int i = 1; i < 8; ++i)
    for (int j = 1; j < 8; ++j)
      for (int k = 1; k < 8; ++k) {
        vol.coords.push_back({i, j, k});
        for (int c = 0; c < vol.coeff_count() * 3; ++c) vol.coeffs.push_back(c < 3 ? float(2.0 * shbake::kTwoSqrtPi) : 0.0f);
        vol.rel_errors.push_back(0);
        vol.offsets.push_back({0, 0, 0});
        vol.moved.push_back(0);
      }
  vol.metadata = {{"sh_function", "incident radiance"}};
  shbake::write_sh_vdb((dir / "exact.vdb").string(), vol);
  const std::string common = camera_arg(furnace_camera()) + " --size 64x48 --quiet";
  CliRun r = run_shview((dir / "exact.ply").string() + common + " --screenshot " + (dir / "exact-vertex.exr").string());
  ASSERT_EQ(r.code, 0) << r.output;
  r = run_shview((dir / "exact.vdb").string() + " --scene " + source("scenes/furnace/furnace-050.obj") + common + " --screenshot " +
             (dir / "exact-volume.exr").string());
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* mode : {"vertex", "volume"}) {
    const shbake::ImageRgb img = shbake::read_exr((dir / ("exact-" + std::string(mode) + ".exr")).string());
    ASSERT_EQ(img.width, 64);
    ASSERT_EQ(img.height, 48);
    expect_uniform(img, 2.0, kExactFurnaceTolerance, kExactFurnaceTolerance, std::string("exact furnace, ") + mode + " mode");
  }
}

TEST(Viewer, BakedFurnaceRendersUniformAtTheExactRadiance) {
  const fs::path dir = work_dir();
  const std::string scene = source("scenes/furnace/furnace-050.obj");
  CliRun r = run_shbake(scene + " --out " + (dir / "f.ply").string() + " --out " + (dir / "f.vdb").string() +
                 " --voxel 0.125 --max-edge 0.25 --paths " + std::to_string(kFurnacePaths) + " --seed 3");
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string common = camera_arg(furnace_camera()) + " --size 64x48 --quiet";
  r = run_shview((dir / "f.ply").string() + common + " --screenshot " + (dir / "f-vertex.exr").string());
  ASSERT_EQ(r.code, 0) << r.output;
  r = run_shview((dir / "f.vdb").string() + " --scene " + scene + common + " --screenshot " + (dir / "f-volume.exr").string());
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* mode : {"vertex", "volume"})
    expect_uniform(shbake::read_exr((dir / ("f-" + std::string(mode) + ".exr")).string()), 2.0, kBakedFurnaceMeanTolerance,
                   kBakedFurnacePixelTolerance, std::string("baked furnace, ") + mode + " mode");
}

TEST(Viewer, ScreenshotMatchesTheCpuReconstruction) {
  const fs::path dir = work_dir();
  CliRun r = run_shbake(source("scenes/cornell-box/cornell-box.obj") + " --out " + (dir / "box.ply").string() +
                 " --max-edge 100 --paths 300 --seed 5");
  ASSERT_EQ(r.code, 0) << r.output;
  shbake::ShMesh baked = shbake::read_sh_ply((dir / "box.ply").string());
  // A Lambertian bake has band 0 only; the second file puts random higher bands (order 6) on the
  // same mesh, and makes the back wall a mirror, so that every band and the reflected lookup are
  // compared. Each higher coefficient is at most 0.5 / sqrt(K) of band 0 over its band's peak, so
  // the random sum is typically a few tens of percent of band 0.
  shbake::ShMesh rich = baked;
  rich.order = 6;
  const int nk = rich.coeff_count(), nk0 = baked.coeff_count();
  rich.coeffs.assign(rich.vertex_count() * nk * 3, 0.0f);
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (size_t v = 0; v < rich.vertex_count(); ++v)
    for (int c = 0; c < 3; ++c) {
      const float c0 = baked.coeffs[(v * nk0) * 3 + c];
      rich.coeffs[(v * nk) * 3 + c] = c0;
      for (int k = 1; k < nk; ++k) {
        const int l = shbake::sh_band(k);
        const double ymax = std::sqrt((2 * l + 1) / (4 * std::numbers::pi));
        rich.coeffs[(v * nk + k) * 3 + c] = float(u(rng) * 0.5 * c0 * shbake::kY00 / (std::sqrt(double(nk)) * ymax));
      }
      if (rich.positions[v][2] > 559.0f && rich.normals[v][2] < -0.5f) rich.kinds[v] = uint8_t(shbake::SampleKind::Mirror);
    }
  shbake::write_sh_ply((dir / "rich.ply").string(), rich);
  const Camera cam = shbake::parse_camera("278,273,-800,278,273,0,0,1,0,39.3");
  const int w = 160, h = 120;
  std::vector<std::vector<float>> images;
  for (const auto& [name, mesh] : {std::pair<std::string, const shbake::ShMesh*>{"box", &baked}, {"rich", &rich}}) {
    const fs::path exr = dir / (name + ".exr");
    r = run_shview((dir / (name + ".ply")).string() + camera_arg(cam) + " --size " + std::to_string(w) + "x" + std::to_string(h) +
               " --quiet --screenshot " + exr.string());
    ASSERT_EQ(r.code, 0) << r.output;
    const shbake::ImageRgb gl = shbake::read_exr(exr.string());
    const CpuImage cpu = cpu_reconstruction(*mesh, cam, w, h);
    const Comparison c = compare(gl.rgb, cpu.rgb, cpu.interior);
    std::printf("  %s (order %d): mean relative difference GL vs CPU %.3g (RMS %.3g) over %zu pixels, %zu edge pixels masked\n",
                name.c_str(), mesh->order, c.mean_relative, c.rms_relative, c.pixels, c.masked);
    EXPECT_GT(c.pixels, size_t(w * h) / 2) << "the mask took most of the image: the camera misses the box?";
    EXPECT_LT(c.mean_relative, kCpuMeanRelativeTolerance) << name;
    images.push_back(gl.rgb);
  }
  // The comparison can fail: the two files' images differ by far more than the tolerance.
  const Comparison between = compare(images[1], std::vector<double>(images[0].begin(), images[0].end()), std::vector<bool>(w * h, true));
  std::printf("  the order-6 file's image differs from the baked one's by %.3g on average\n", between.mean_relative);
  EXPECT_GT(between.mean_relative, 10 * kCpuMeanRelativeTolerance);
}


namespace {
/// Bakes a probe volume of the scene (coarse, short), renders it in volume mode and compares with
/// VolumeCpu over the pixels away from geometric edges.
void compare_volume_with_cpu(const std::string& scene_path, const std::string& tag, const std::string& name) {
  const fs::path dir = work_dir();
  const fs::path vdb = dir / (tag + ".vdb"), exr = dir / (tag + ".exr");
  // A coarse grid (35 mm) keeps the bake short; order 3 so that bands past the cosine's reach
  // (A_3 = 0) are in the file too.
  CliRun r = run_shbake(scene_path + " --out " + vdb.string() + " --voxel 35 --order 3 --paths 200 --seed 5");
  ASSERT_EQ(r.code, 0) << r.output;
  const shbake::ShVolume vol = shbake::read_sh_vdb(vdb.string());
  const shview::SceneMesh scene = shview::load_scene_mesh(scene_path);
  const Camera cam = shbake::parse_camera("278,273,-800,278,273,0,0,1,0,39.3");
  const int w = 120, h = 90;
  r = run_shview(vdb.string() + " --scene " + scene_path + camera_arg(cam) + " --size " + std::to_string(w) + "x" + std::to_string(h) +
                 " --quiet --screenshot " + exr.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const shbake::ImageRgb gl = shbake::read_exr(exr.string());
  const VolumeCpu cpu(vol, scene);
  std::vector<double> rgb(size_t(w) * h * 3, 0.0);
  std::vector<std::array<double, 4>> plane(size_t(w) * h, {0, 0, 0, 1e300});
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const auto d = shbake::camera_ray(cam, w, h, x + 0.5, y + 0.5);
      cpu.radiance(cam.eye, d, &rgb[(size_t(y) * w + x) * 3], plane[size_t(y) * w + x]);
    }
  std::vector<bool> use(size_t(w) * h, false);
  for (int y = 1; y + 1 < h; ++y)
    for (int x = 1; x + 1 < w; ++x) {
      const auto& p = plane[size_t(y) * w + x];
      bool same = p[3] != 1e300;
      for (auto [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
        const auto& q = plane[size_t(y + dy) * w + x + dx];
        same = same && q[3] != 1e300 && p[0] * q[0] + p[1] * q[1] + p[2] * q[2] > 0.99 && std::abs(p[3] - q[3]) < 5.0;
      }
      use[size_t(y) * w + x] = same;
    }
  const Comparison c = compare(gl.rgb, rgb, use);
  std::printf("  volume mode, %s (order %d, %zu probes): mean relative difference GL vs CPU %.3g (RMS %.3g) over %zu pixels, %zu masked\n",
              name.c_str(), vol.order, vol.probe_count(), c.mean_relative, c.rms_relative, c.pixels, c.masked);
  EXPECT_GT(c.pixels, size_t(w * h) / 2);
  EXPECT_LT(c.mean_relative, kCpuMeanRelativeTolerance) << name;
}
}  // namespace

TEST(Viewer, VolumeScreenshotMatchesTheCpuReconstruction) {
  compare_volume_with_cpu(source("scenes/cornell-box/cornell-box.obj"), "diffuse", "diffuse box");
  // The same box with glossy white walls (Kd 0.45, Ks 0.25, Ns 20) and a mirror for the green
  // wall (illum 3, Ks 0.8-0.9): the Phong lobe and the mirror lookup against the CPU.
  compare_volume_with_cpu(shbake::test::write_glossy_mirror_box(SHBAKE_SOURCE_DIR, work_dir()), "glossy", "glossy box with a mirror");
  // Walls of Phong n = 1, whose lobe factors are zero for the odd bands above 1 (order 3 here: the
  // shader skips band 3, common/sh.h even_bands_above), against the CPU, which sums every band.
  compare_volume_with_cpu(shbake::test::write_glossy_mirror_box(SHBAKE_SOURCE_DIR, work_dir(), 1), "glossy-n1",
                          "glossy box of Phong n = 1 with a mirror");
}

TEST(Viewer, McGuireCornellBoxAgreesWithMitsuba) {
  const std::string shared = shared_dir();
  if (shared.empty()) GTEST_SKIP() << "../shared is absent; this test needs McGuire's Cornell box and Mitsuba's front.exr";
  const fs::path dir = work_dir();
  const std::string scene = shared + "/scenes/cornell-box/CornellBox-Original.obj";
  char secs[32];
  std::snprintf(secs, sizeof secs, "%g", kMitsubaBakeSeconds);
  CliRun r = run_shbake(scene + " --out " + (dir / "mcguire.ply").string() + " --max-edge " + std::to_string(kMitsubaMaxEdge) + " --time " +
                 secs + " --seed 7 --threads 0");
  ASSERT_EQ(r.code, 0) << r.output;
  const shbake::ImageRgb ref = shbake::read_exr(shared + "/reference/cornell-box/front.exr");
  const Camera cam = shbake::parse_camera("0,1,3.5,0,1,0,0,1,0,40");  // the README's camera
  const std::string size = std::to_string(ref.width) + "x" + std::to_string(ref.height);
  r = run_shview((dir / "mcguire.ply").string() + camera_arg(cam) + " --size " + size + " --quiet --screenshot " + (dir / "mcguire.exr").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const shbake::ImageRgb gl = shbake::read_exr((dir / "mcguire.exr").string());
  ASSERT_EQ(gl.width, ref.width);
  ASSERT_EQ(gl.height, ref.height);
  const shbake::ShMesh mesh = shbake::read_sh_ply((dir / "mcguire.ply").string());
  // Mask: geometric edges (the reference's box filter blends across them) and the light (Ke, not
  // baked light; and its pixels are 20x the rest).
  CpuImage cpu = cpu_reconstruction(mesh, cam, ref.width, ref.height);
  std::vector<double> refd(ref.rgb.begin(), ref.rgb.end());
  std::vector<bool> use = cpu.interior;
  for (size_t i = 0; i < use.size(); ++i)
    if (ref.rgb[3 * i] + ref.rgb[3 * i + 1] + ref.rgb[3 * i + 2] > 3.0) use[i] = false;
  const Comparison c = compare(gl.rgb, refd, use);
  std::printf("  McGuire's box, vertex mode, --max-edge %g, %s paths in %g s (estimated error %s): mean relative difference to "
              "front.exr %.4f (RMS %.4f) over %zu pixels (%zu masked: edges and the light)\n",
              kMitsubaMaxEdge, mesh.meta("paths").c_str(), kMitsubaBakeSeconds, mesh.meta("estimated_relative_error").c_str(),
              c.mean_relative, c.rms_relative, c.pixels, c.masked);
  EXPECT_LT(c.mean_relative, kMitsubaMeanRelativeTolerance);
}

TEST(Viewer, McGuireCornellBoxVolumeAgreesWithMitsuba) {
  const std::string shared = shared_dir();
  if (shared.empty()) GTEST_SKIP() << "../shared is absent; this test needs McGuire's Cornell box and Mitsuba's front.exr";
  const fs::path dir = work_dir();
  const std::string scene = shared + "/scenes/cornell-box/CornellBox-Original.obj";
  char args[128];
  std::snprintf(args, sizeof args, " --voxel %g --time %g --order %d --seed 7 --threads 0", kMitsubaVoxel, kMitsubaVolumeBakeSeconds,
                kMitsubaVolumeOrder);
  CliRun r = run_shbake(scene + " --out " + (dir / "mcguire.vdb").string() + args);
  ASSERT_EQ(r.code, 0) << r.output;
  const shbake::ImageRgb ref = shbake::read_exr(shared + "/reference/cornell-box/front.exr");
  const Camera cam = shbake::parse_camera("0,1,3.5,0,1,0,0,1,0,40");
  const std::string size = std::to_string(ref.width) + "x" + std::to_string(ref.height);
  r = run_shview((dir / "mcguire.vdb").string() + " --scene " + scene + camera_arg(cam) + " --size " + size + " --quiet --screenshot " +
                 (dir / "mcguire-volume.exr").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const shbake::ImageRgb gl = shbake::read_exr((dir / "mcguire-volume.exr").string());
  ASSERT_EQ(gl.width, ref.width);
  const shbake::ShVolume vol = shbake::read_sh_vdb((dir / "mcguire.vdb").string());
  const shview::SceneMesh mesh = shview::load_scene_mesh(scene);
  const VolumeCpu cpu(vol, mesh);
  const int w = ref.width, h = ref.height;
  std::vector<std::array<double, 4>> plane(size_t(w) * h, {0, 0, 0, 1e300});
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double unused[3];
      cpu.radiance(cam.eye, shbake::camera_ray(cam, w, h, x + 0.5, y + 0.5), unused, plane[size_t(y) * w + x]);
    }
  std::vector<bool> use(size_t(w) * h, false);
  for (int y = 1; y + 1 < h; ++y)
    for (int x = 1; x + 1 < w; ++x) {
      const auto& p = plane[size_t(y) * w + x];
      bool same = p[3] != 1e300;
      for (auto [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
        const auto& q = plane[size_t(y + dy) * w + x + dx];
        same = same && q[3] != 1e300 && p[0] * q[0] + p[1] * q[1] + p[2] * q[2] > 0.99 && std::abs(p[3] - q[3]) < 0.02;
      }
      const size_t i = size_t(y) * w + x;
      use[i] = same && ref.rgb[3 * i] + ref.rgb[3 * i + 1] + ref.rgb[3 * i + 2] <= 3.0;
    }
  const Comparison c = compare(gl.rgb, std::vector<double>(ref.rgb.begin(), ref.rgb.end()), use);
  std::printf("  McGuire's box, volume mode, order %d, --voxel %g, %zu probes, %s paths in %g s (estimated error %s): mean relative "
              "difference to front.exr %.4f (RMS %.4f) over %zu pixels (%zu masked: edges and the light)\n",
              vol.order, kMitsubaVoxel, vol.probe_count(), vol.meta("paths").c_str(), kMitsubaVolumeBakeSeconds,
              vol.meta("estimated_relative_error").c_str(), c.mean_relative, c.rms_relative, c.pixels, c.masked);
  EXPECT_LT(c.mean_relative, kMitsubaVolumeMeanRelativeTolerance);
}

TEST(Viewer, BadFilesGetAClearMessageAndNonZeroExit) {
  const fs::path dir = work_dir();
  const fs::path shot = dir / "never.exr";
  const std::string tail = " --size 32x32 --quiet --screenshot " + shot.string();
  const shbake::ShMesh good = exact_furnace_mesh(2);
  // The dense layout, whose vertex element names every coefficient (so that a wrong sh_order, below,
  // contradicts it; a sparse file of band 0 alone is good at any order).
  shbake::write_sh_ply((dir / "good.ply").string(), good, shbake::PlyLayout::Dense);
  // Truncated: the first half of a good file.
  {
    std::ifstream in(dir / "good.ply", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(dir / "truncated.ply", std::ios::binary).write(bytes.data(), std::streamsize(bytes.size() / 2));
  }
  // Wrong order: the header says 3, the properties are those of order 2.
  {
    std::ifstream in(dir / "good.ply", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    bytes.replace(bytes.find("sh_order 2"), 10, "sh_order 3");
    std::ofstream(dir / "wrong-order.ply", std::ios::binary) << bytes;
  }
  // An order past what the viewer renders.
  shbake::write_sh_ply((dir / "order-17.ply").string(), exact_furnace_mesh(17));
  // A plain mesh.
  std::ofstream(dir / "plain.ply") << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                                      "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  std::ofstream(dir / "plain-binary.ply") << "ply\nformat binary_little_endian 1.0\nelement vertex 0\nproperty float x\nend_header\n";
  // A VDB without sh_* grids.
  {
    openvdb::initialize();
    auto grid = openvdb::FloatGrid::create(0.0f);
    grid->setName("density");
    grid->tree().setValue(openvdb::Coord(1, 2, 3), 1.0f);
    openvdb::io::File((dir / "density.vdb").string()).write({grid});
  }
  // A VDB whose sh_order (2: nine grids) does not match its grids (four).
  {
    openvdb::GridPtrVec grids;
    for (int k = 0; k < 4; ++k) {
      auto grid = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
      grid->setName("sh_" + std::to_string(k));
      grid->tree().setValue(openvdb::Coord(1, 2, 3), openvdb::Vec3s(1.0f));
      grids.push_back(grid);
    }
    openvdb::MetaMap meta;
    meta.insertMeta("sh_order", openvdb::Int32Metadata(2));
    openvdb::io::File((dir / "wrong-order.vdb").string()).write(grids, meta);
  }
  std::ofstream(dir / "garbage.vdb") << "not a vdb";
  const std::string scene = " --scene " + source("scenes/furnace/furnace-050.obj");
  struct Case {
    std::string args, file, expect;
  };
  const std::vector<Case> cases = {
      {(dir / "missing.ply").string(), "missing.ply", "cannot open"},
      {(dir / "truncated.ply").string(), "truncated.ply", "truncated"},
      {(dir / "wrong-order.ply").string(), "wrong-order.ply", "sh_order"},
      {(dir / "order-17.ply").string(), "order-17.ply", "up to 16"},
      {(dir / "plain.ply").string(), "plain.ply", "binary_little_endian"},
      {(dir / "plain-binary.ply").string(), "plain-binary.ply", "not an SH file"},
      {(dir / "density.vdb").string() + scene, "density.vdb", "sh_0"},
      {(dir / "garbage.vdb").string() + scene, "garbage.vdb", "OpenVDB"},
      {(dir / "wrong-order.vdb").string() + scene, "wrong-order.vdb", "sh_4 is missing"},
      {(dir / "missing.vdb").string() + scene, "missing.vdb", "cannot open"},
      {(dir / "density.vdb").string(), "density.vdb", "--scene"},
      {(dir / "good.ply").string() + " --scene-typo x", "scene-typo", "scene-typo"},
      {(dir / "good.ply").string() + " --camera 1,2,3", "--camera", "10 numbers"},
  };
  for (const Case& c : cases) {
    const CliRun r = run_shview(c.args + tail);
    EXPECT_NE(r.code, 0) << c.args << " exited 0:\n" << r.output;
    EXPECT_NE(r.output.find(c.file), std::string::npos) << "the message does not name " << c.file << ":\n" << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << "the message does not say '" << c.expect << "':\n" << r.output;
    EXPECT_EQ(r.output.find("Segmentation"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(shot)) << "a failed run left " << shot;
  }
  const CliRun r = run_shview((dir / "good.ply").string() + " --size 0x5 --screenshot " + shot.string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("expected WxH"), std::string::npos) << r.output;
}

TEST(Viewer, PngScreenshotWindowAndBenchmark) {
  const fs::path dir = work_dir();
  shbake::write_sh_ply((dir / "exact.ply").string(), exact_furnace_mesh(2));
  const fs::path png = dir / "shot.png";
  // Exposure -1 stop and the clamp tone map: radiance 2 becomes 1.0, sRGB byte 255.
  CliRun r = run_shview((dir / "exact.ply").string() + camera_arg(furnace_camera()) + " --size 40x30 --quiet --tone clamp --exposure -1 --screenshot " +
                 png.string());
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream in(png, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 8u);
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << "temporary file left: " << e.path();
  // The interactive window: a few frames of the loop (window, tone map to its back buffer, the
  // heads-up line), then it closes itself.
  r = run_shview((dir / "exact.ply").string() + " --size 64x64 --quiet --frames 3");
  EXPECT_EQ(r.code, 0) << r.output;
  r = run_shview((dir / "exact.ply").string() + camera_arg(furnace_camera()) + " --size 64x64 --quiet --benchmark 3");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("frames per second"), std::string::npos) << r.output;
}

// A wall a tenth of a voxel thick between a lit room and a dark one (tests/scenes/thin-wall.obj):
// the probes on its lit side are within a voxel of the dark room's floor and walls, so the plane
// test alone interpolates their light into the dark room. With the baked depth moments every
// probe behind the wall fails its Chebyshev test (common/probe_visibility.h), and every pixel of
// the dark room stays below 1% of the lit room's mean. The same bake without the moments leaks
// beyond that bound, so the test can fail.
TEST(Viewer, ThinWallKeepsTheDarkRoomDark) {
  const fs::path dir = work_dir();
  const std::string scene = source("tests/scenes/thin-wall.obj");
  const std::string lit_view = camera_arg(shbake::parse_camera("0.15,0.6,0.5,0.9,0.2,0.5,0,1,0,70")) + " --size 64x48 --quiet";
  const std::string dark_view = camera_arg(shbake::parse_camera("1.85,0.6,0.5,0.96,0.15,0.5,0,1,0,70")) + " --size 64x48 --quiet";
  double leak_without = 0;
  for (const int res : {8, 0}) {
    const std::string vdb = (dir / ("rooms-" + std::to_string(res) + ".vdb")).string();
    CliRun r = run_shbake(scene + " --out " + vdb + " --voxel 0.1 --paths 4000 --seed 3 --visibility-resolution " + std::to_string(res));
    ASSERT_EQ(r.code, 0) << r.output;
    const std::string lit = (dir / ("lit-" + std::to_string(res) + ".exr")).string(), dark = (dir / ("dark-" + std::to_string(res) + ".exr")).string();
    r = run_shview(vdb + " --scene " + scene + lit_view + " --screenshot " + lit);
    ASSERT_EQ(r.code, 0) << r.output;
    r = run_shview(vdb + " --scene " + scene + dark_view + " --screenshot " + dark);
    ASSERT_EQ(r.code, 0) << r.output;
    const shbake::ImageRgb a = shbake::read_exr(lit), b = shbake::read_exr(dark);
    double lit_mean = 0, dark_max = 0;
    for (float x : a.rgb) lit_mean += x;
    lit_mean /= double(a.rgb.size());
    size_t at = 0;
    for (size_t j = 0; j < b.rgb.size(); ++j)
      if (b.rgb[j] > dark_max) dark_max = b.rgb[at = j];
    std::printf("  thin wall, visibility resolution %d: lit room mean %.4g, dark room brightest %.4g (%.3g%% of it) at pixel (%zu, %zu)\n", res,
                lit_mean, dark_max, 100 * dark_max / lit_mean, (at / 3) % size_t(b.width), (at / 3) / size_t(b.width));
    ASSERT_GT(lit_mean, 0.1);
    if (res > 0) EXPECT_LT(dark_max, 0.01 * lit_mean);
    else leak_without = dark_max / lit_mean;
  }
  EXPECT_GT(leak_without, 0.01) << "without the depth moments the wall should leak (else this test shows nothing)";
}

// The CPU display transform (common/tone_map.h: `shbake render`'s previews) is the viewer's: the
// PNG screenshot of a bake of the Cornell box against tone_map_rgba of the EXR screenshot of the
// same frame, for every tone map, within one code value (the GPU's float rounding of the sRGB
// curve against the CPU's double).
TEST(Viewer, CpuToneMapIsTheViewers) {
  const fs::path dir = work_dir();
  const std::string ply = (dir / "box.ply").string();
  CliRun r = run_shbake(source("scenes/cornell-box/cornell-box.obj") + " --out " + ply + " --paths 500 --seed 2");
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string view = ply + camera_arg(shbake::parse_camera("278,273,-800,278,273,0,0,1,0,39.3")) + " --size 64x48 --quiet";
  r = run_shview(view + " --screenshot " + (dir / "shot.exr").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const shbake::ImageRgb exr = shbake::read_exr((dir / "shot.exr").string());
  for (const shbake::ToneMap tone : shbake::kToneMaps) {
    const std::string name = shbake::tone_name(tone);
    r = run_shview(view + " --tone " + name + " --exposure 0.5 --screenshot " + (dir / (name + ".png")).string());
    ASSERT_EQ(r.code, 0) << r.output;
    int w = 0, h = 0;
    const std::vector<uint8_t> gl = shbake::read_png((dir / (name + ".png")).string(), w, h);
    ASSERT_EQ(w, exr.width);
    ASSERT_EQ(h, exr.height);
    const std::vector<uint8_t> cpu = shbake::tone_map_rgba(exr, 0.5, tone);
    int worst = 0;
    size_t bright = 0;
    for (size_t j = 0; j < cpu.size(); ++j) {
      worst = std::max(worst, std::abs(int(cpu[j]) - int(gl[j])));
      bright += j % 4 != 3 && gl[j] > 64;
    }
    EXPECT_LE(worst, 1) << name;
    // A guard against comparing two black frames, not a measure: about an eighth of this frame's
    // bytes are channels above 64, a count that moves with the bake's noise (1,509 and 1,492 of
    // 12,288 under reinhard and aces with the light paths of 2026-12-24, just under 1/8).
    EXPECT_GT(bright, cpu.size() / 16) << name << ": the frame is nearly black";
  }
}

// Dynamic resolution (viewer/dynamic_resolution.h) against a frame cost of a + b scale^2 (a fixed
// part and a part per pixel): while moving it settles on the scale whose frames take the target,
// within the 1/64 grid it snaps to and the damping's last step (kTolerance 2/64); still frames are
// at full resolution; the next move starts from the settled scale (before any, from the still
// frames' time); a cost above the target even at the least scale gives the least scale.
TEST(Viewer, DynamicResolutionHoldsTheFrameTime) {
  constexpr double kTarget = 1.0 / 30.0, kFixed = 0.002, kPerPixel = 0.100, kTolerance = 2.0 / 64.0;
  shview::DynamicResolution dyn(kTarget, 1.0 / 8.0);
  auto cost = [](double scale, double per_pixel) { return kFixed + per_pixel * scale * scale; };
  double scale = 1;
  for (int i = 0; i < 40; ++i) {
    scale = dyn.next(true);
    dyn.frame_done(cost(scale, kPerPixel));
  }
  // Moving frames aim at kAim of the target, to stay within it despite their scatter.
  const double aim = shview::DynamicResolution::kAim * kTarget;
  const double settled = std::sqrt((aim - kFixed) / kPerPixel);  // 0.528
  EXPECT_NEAR(dyn.next(true), settled, kTolerance);
  dyn.frame_done(cost(dyn.next(true), kPerPixel));
  EXPECT_EQ(dyn.next(false), 1.0) << "a still camera gets a full-resolution frame";
  dyn.frame_done(cost(1.0, kPerPixel));  // a still frame's time does not steer the moving scale
  EXPECT_NEAR(dyn.next(true), settled, kTolerance) << "the next move starts from the settled scale";
  // Before any moving frame, a full-resolution frame's time says where to start: sqrt(aim / cost(1)).
  shview::DynamicResolution fresh(kTarget, 1.0 / 8.0);
  EXPECT_EQ(fresh.next(false), 1.0);
  fresh.frame_done(cost(1.0, kPerPixel));
  EXPECT_NEAR(fresh.next(true), std::sqrt(aim / cost(1.0, kPerPixel)), 1.0 / 128);
  shview::DynamicResolution slow(kTarget, 1.0 / 8.0);
  for (int i = 0; i < 40; ++i) slow.frame_done(cost(slow.next(true), 100.0));
  EXPECT_EQ(slow.next(true), 1.0 / 8.0);
}

// The moving benchmark: an orbit with dynamic resolution at a frame time it cannot hold at full
// resolution (0.01 ms) drops the scale, and reports it.
TEST(Viewer, MovingBenchmarkReportsTheScale) {
  const fs::path dir = work_dir();
  shbake::write_sh_ply((dir / "exact.ply").string(), exact_furnace_mesh(2));
  const CliRun r = run_shview((dir / "exact.ply").string() + camera_arg(furnace_camera()) +
                              " --size 320x200 --quiet --benchmark 12 --path orbit --frame-time 0.01");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("moving (orbit)"), std::string::npos) << r.output;
  double mean = 0, least = 0;
  const size_t at = r.output.find("scale mean ");
  ASSERT_NE(at, std::string::npos) << r.output;
  ASSERT_EQ(std::sscanf(r.output.c_str() + at, "scale mean %lf, least %lf", &mean, &least), 2) << r.output;
  EXPECT_LT(least, 1.0) << r.output;
  EXPECT_NE(r.output.find("still full-resolution frame"), std::string::npos) << r.output;
  const CliRun bad = run_shview((dir / "exact.ply").string() + " --quiet --benchmark 2 --path " + (dir / "none.txt").string());
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.output.find("cannot open the camera path"), std::string::npos) << bad.output;
}

namespace shbake {
namespace {

// The volume mode reads a glTF scene through the baker's own loader (scene_mesh.h), so it draws what
// was baked: tests/scenes/two-quads.gltf (a floor scaled 2x, a mirror quad turned upright by its
// node; a dielectric and a metal of roughness 0) gives the baker's world-space positions (to float),
// triangles, and mapped materials.
TEST(Viewer, GltfSceneIsTheBakersScene) {
  const std::string path = source("tests/scenes/two-quads.gltf");
  const shview::SceneMesh mesh = shview::load_scene_mesh(path);
  const Scene scene = load_gltf_scene(path).scene;
  ASSERT_EQ(mesh.positions.size(), scene.positions.size());
  ASSERT_EQ(mesh.faces.size(), 4u);
  ASSERT_EQ(mesh.faces.size(), scene.triangles.size());
  for (size_t i = 0; i < mesh.positions.size(); ++i)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(mesh.positions[i][size_t(c)], scene.positions[i][c], 1e-6) << i;
  for (size_t t = 0; t < mesh.faces.size(); ++t) {
    for (int j = 0; j < 3; ++j) EXPECT_EQ(uint32_t(mesh.faces[t][size_t(j)]), scene.triangles[t][size_t(j)]);
    EXPECT_EQ(uint32_t(mesh.face_material[t]), scene.triangle_material[t]);
  }
  EXPECT_NEAR(mesh.positions[2][0], 2.0f, 1e-6);  // the floor's far corner, scaled
  EXPECT_NEAR(mesh.positions[5][1], 0.0f, 1e-6);  // the upright quad: (0, 0, 1) turned to (0, -1, 0) + (0, 1, 0)
  ASSERT_EQ(mesh.materials.size(), 2u);
  EXPECT_FALSE(mesh.materials[0].mirror);
  EXPECT_NEAR(mesh.materials[0].kd[0], 0.96f * 0.6f, 1e-6);
  EXPECT_NEAR(mesh.materials[0].ke[1], 0.5f, 1e-6);
  EXPECT_TRUE(mesh.materials[1].mirror);
  EXPECT_NEAR(mesh.materials[1].ks[2], 0.9f, 1e-6);
}


// The sky the bake was lit by is drawn behind the scene (viewer/sky_background.h), in the baker's
// convention: a constant sky is its radiance in every background pixel of the linear screenshot;
// a map whose left half (u < 1/2) is red and right half blue shows red toward +X (u = 1/4) and
// blue toward -X (u = 3/4) with up +Y, and --sky-rotate 180 swaps them. Pixels are exact to float.
TEST(Viewer, SkyIsDrawnBehindTheScene) {
  const fs::path dir = work_dir();
  std::ofstream(dir / "plane.mtl") << "newmtl grey\nKd 0.5 0.5 0.5\n";
  std::ofstream(dir / "plane.obj") << "mtllib plane.mtl\nv -5 0 -5\nv 5 0 -5\nv 5 0 5\nv -5 0 5\nusemtl grey\nf 1 3 2\nf 1 4 3\n";
  const std::string scene = (dir / "plane.obj").string(), ply = (dir / "p.ply").string();
  CliRun r = run_shbake(scene + " --out " + ply + " --paths 64 --sky 0.7,0.6,0.5");
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string up_shot = (dir / "up.exr").string();
  r = run_shview(ply + camera_arg(shbake::parse_camera("0,1,0,0,3,0.01,0,0,1,60")) + " --size 32x24 --quiet --screenshot " + up_shot);
  ASSERT_EQ(r.code, 0) << r.output;
  const shbake::ImageRgb up = shbake::read_exr(up_shot);
  for (size_t j = 0; j < up.rgb.size(); ++j) ASSERT_NEAR(up.rgb[j], (j % 3 == 0 ? 0.7f : j % 3 == 1 ? 0.6f : 0.5f), 1e-6) << "value " << j;

  shbake::ImageRgb map;
  map.width = 16;
  map.height = 8;
  map.rgb.assign(16 * 8 * 3, 0.0f);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 16; ++x) map.rgb[size_t((y * 16 + x) * 3 + (x < 8 ? 0 : 2))] = 1.0f;
  const std::string sky = (dir / "sky.exr").string();
  shbake::write_exr(sky, map);
  for (const int rotate : {0, 180}) {
    const std::string ply2 = (dir / ("m" + std::to_string(rotate) + ".ply")).string();
    r = run_shbake(scene + " --out " + ply2 + " --paths 64 --sky " + sky + " --sky-scale 2 --sky-rotate " + std::to_string(rotate));
    ASSERT_EQ(r.code, 0) << r.output;
    for (const int toward : {+1, -1}) {
      const std::string shot = (dir / ("h" + std::to_string(rotate) + "_" + std::to_string(toward) + ".exr")).string();
      const std::string cam = "0,2,0," + std::to_string(toward * 5) + ",2.5,0,0,1,0,20";
      r = run_shview(ply2 + camera_arg(shbake::parse_camera(cam)) + " --size 16x16 --quiet --screenshot " + shot);
      ASSERT_EQ(r.code, 0) << r.output;
      const shbake::ImageRgb img = shbake::read_exr(shot);
      const size_t centre = (size_t(8) * 16 + 8) * 3;
      const bool red = (toward > 0) == (rotate == 0);
      EXPECT_EQ(img.rgb[centre + 0], red ? 2.0f : 0.0f) << "rotate " << rotate << ", toward " << toward << "X";
      EXPECT_EQ(img.rgb[centre + 2], red ? 0.0f : 2.0f) << "rotate " << rotate << ", toward " << toward << "X";
    }
  }
}

}  // namespace
}  // namespace shbake

// Albedo textures at pixel scale in both modes (issue 12). A 10 x 10 ground, four vertices, with a
// 16 x 16 checker texture (blocks of 8 x 8 texels) under a delta sun straight down, E = 2: its
// exact radiance is rho(u, v) E / pi, rho the texture's bilinear value (baker/texture.h). Vertex
// mode adds (T(uv) - 1) D to the stored, texture-free radiance per pixel: with D exact (the
// forward estimator's sun sample at a vertex is exact given its shadow ray) every pixel is the
// exact value within 1e-4 relative (float), though the texture varies 37-fold between vertices
// 10 m apart. Volume mode multiplies Kd by the texture per pixel; the probes' irradiance varies
// slowly (and band-limited at order 2), so radiance / rho stays within 3% of its mean over the
// middle of the ground, while rho itself varies 37-fold there.
TEST(Viewer, AlbedoTexturesShowAtPixelScaleInBothModes) {
  const fs::path dir = work_dir() / "textured";
  fs::create_directories(dir);
  constexpr int kTexels = 16, kBright = 230, kDark = 40;
  std::vector<uint8_t> rgba;
  for (int j = 0; j < kTexels; ++j)
    for (int i = 0; i < kTexels; ++i) {
      const uint8_t c = (i < kTexels / 2) == (j < kTexels / 2) ? kBright : kDark;
      rgba.insert(rgba.end(), {c, c, c, 255});
    }
  shbake::write_png((dir / "checker.png").string(), kTexels, kTexels, rgba);
  std::ofstream(dir / "ground.mtl") << "newmtl ground\nKd 1 1 1\nmap_Kd checker.png\nnewmtl black\nKd 0 0 0\n";
  std::ofstream(dir / "ground.obj") << "mtllib ground.mtl\nv -5 0 -5\nv 5 0 -5\nv 5 0 5\nv -5 0 5\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                                       "usemtl ground\nf 1/1 3/3 2/2\nf 1/1 4/4 3/3\nv 4.98 3 4.98\nv 4.99 3 4.98\nv 4.98 3 4.99\nusemtl black\nf 5 6 7\n";
  const std::string scene = (dir / "ground.obj").string(), ply = (dir / "g.ply").string(), vdb = (dir / "g.vdb").string();
  CliRun r = run_shbake(scene + " --out " + ply + " --paths 16 --estimator forward --sun 0,1,0,2,2,2,0");
  ASSERT_EQ(r.code, 0) << r.output;
  r = run_shbake(scene + " --out " + vdb + " --voxel 1 --paths 2000 --sun 0,1,0,2,2,2,0");
  ASSERT_EQ(r.code, 0) << r.output;
  auto srgb = [](int code) {
    const double c = code / 255.0;
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
  };
  auto rho = [&](double u, double v) {  // the checker's bilinear value (test_textures.cpp derives it)
    const double m = 0.5 * (srgb(kBright) + srgb(kDark)), h = 0.5 * (srgb(kBright) - srgb(kDark));
    auto s = [](double x) {
      const double f = std::floor(x - 0.5), w = x - 0.5 - f;
      auto sign = [](long i) { return ((i % kTexels) + kTexels) % kTexels < kTexels / 2 ? 1.0 : -1.0; };
      return (1 - w) * sign(long(f)) + w * sign(long(f) + 1);
    };
    return m + h * s(u * kTexels) * s((1.0 - v) * kTexels);
  };
  const Camera cam = shbake::parse_camera("0,12,0,0,0,0,0,0,1,45");
  constexpr int kSize = 96;
  for (const bool volume : {false, true}) {
    const std::string shot = (dir / (volume ? "volume.exr" : "vertex.exr")).string();
    r = run_shview((volume ? vdb + " --scene " + scene : ply) + camera_arg(cam) + " --size 96x96 --quiet --screenshot " + shot);
    ASSERT_EQ(r.code, 0) << r.output;
    const shbake::ImageRgb img = shbake::read_exr(shot);
    double worst = 0, sum_ratio = 0, max_ratio = 0, min_ratio = 1e300, rho_lo = 1e300, rho_hi = 0;
    size_t n = 0;
    for (int y = 0; y < kSize; ++y)
      for (int x = 0; x < kSize; ++x) {
        const auto d = shbake::camera_ray(cam, kSize, kSize, x + 0.5, y + 0.5);
        const double t = -cam.eye[1] / d[1];
        const double px = cam.eye[0] + t * d[0], pz = cam.eye[2] + t * d[2];
        if (std::abs(px) > 3 || std::abs(pz) > 3) continue;
        const double want = rho((px + 5) / 10, (pz + 5) / 10);
        const double got = img.rgb[(size_t(y) * kSize + size_t(x)) * 3 + 1];
        rho_lo = std::min(rho_lo, want);
        rho_hi = std::max(rho_hi, want);
        if (!volume) {
          worst = std::max(worst, std::abs(got - want * 2.0 / std::numbers::pi) / (want * 2.0 / std::numbers::pi));
        } else {
          const double ratio = got / want;
          sum_ratio += ratio;
          max_ratio = std::max(max_ratio, ratio);
          min_ratio = std::min(min_ratio, ratio);
        }
        ++n;
      }
    ASSERT_GT(n, 2000u);
    EXPECT_GT(rho_hi / rho_lo, 30.0);
    if (!volume) {
      EXPECT_LT(worst, 1e-4) << "vertex mode: worst relative difference from rho E / pi";
      std::printf("  vertex mode: %zu pixels, worst relative difference %.2g\n", n, worst);
    } else {
      const double mean = sum_ratio / double(n);
      EXPECT_LT(max_ratio / mean - 1, 0.03);
      EXPECT_LT(1 - min_ratio / mean, 0.03);
      std::printf("  volume mode: %zu pixels, radiance / rho from %.4f to %.4f (mean %.4f; E / pi = %.4f)\n", n, min_ratio, max_ratio, mean,
                  2.0 / std::numbers::pi);
    }
  }
}

// Probe files of format 1 (before 2026-12-24) held the depth moments as a grid per texel and
// moment, visibility_mean_<t> and visibility_mean2_<t> at the probes' own voxels; format 2 holds
// two atlases (common/sh_vdb.h). The viewer reads both: a volume written today is rewritten here
// in format 1 from the atlas's documented layout (texel (tx, ty) of probe (i, j, k) at voxel
// (N i + tx, N j + ty, k)), and both files read back the same moments, bit for bit.
TEST(Viewer, ReadsTheDepthMomentsOfFormatOneFiles) {
  const fs::path dir = fs::temp_directory_path() / ("shview-format-one-" + std::to_string(getpid()));
  fs::create_directories(dir);
  constexpr int kRes = 3;
  shbake::ShVolume v;
  v.order = 1;
  v.voxel = 0.5;
  v.coords = {{0, 0, 0}, {1, -2, 3}, {-4, 4, 4}};
  for (size_t p = 0; p < v.coords.size(); ++p) {
    for (int k = 0; k < 4; ++k)
      for (int c = 0; c < 3; ++c) v.coeffs.push_back(k == 0 ? 1.0f + float(p) : 0.1f * float(k + c));
    v.rel_errors.push_back(0.01f);
    v.offsets.push_back({0, 0, 0});
    v.moved.push_back(0);
  }
  v.visibility_resolution = kRes;
  const float cap = float(shbake::kVisibilityMaxDistanceVoxels * v.voxel);
  for (size_t p = 0; p < v.coords.size(); ++p)
    for (int t = 0; t < kRes * kRes; ++t)
      for (int i = 0; i < 2; ++i) {
        const float d = t % 2 == 0 ? cap : 0.05f * float(1 + t + 9 * int(p));  // capped and not
        v.visibility.push_back(i == 0 ? d : d * d * 1.25f);
      }
  const std::string now = (dir / "format-2.vdb").string(), old = (dir / "format-1.vdb").string();
  shbake::write_sh_vdb(now, v);

  openvdb::initialize();
  openvdb::io::File in(now);
  in.open();
  openvdb::GridPtrVec grids;
  openvdb::FloatGrid::Ptr atlas[2];
  for (auto it = in.beginName(); it != in.endName(); ++it) {
    auto g = in.readGrid(it.gridName());
    if (g->getName() == "visibility_mean") atlas[0] = openvdb::gridPtrCast<openvdb::FloatGrid>(g);
    else if (g->getName() == "visibility_mean2") atlas[1] = openvdb::gridPtrCast<openvdb::FloatGrid>(g);
    else grids.push_back(g);
  }
  openvdb::MetaMap::Ptr meta = in.getMetadata();
  in.close();
  ASSERT_TRUE(atlas[0] && atlas[1]);
  const auto sh0 = openvdb::gridPtrCast<openvdb::Vec3SGrid>(*std::find_if(grids.begin(), grids.end(), [](auto& g) { return g->getName() == "sh_0"; }));
  for (int i = 0; i < 2; ++i)
    for (int t = 0; t < kRes * kRes; ++t) {
      auto g = openvdb::FloatGrid::create(0.0f);
      g->setName((i == 0 ? "visibility_mean_" : "visibility_mean2_") + std::to_string(t));
      g->setTransform(sh0->transform().copy());
      auto a = atlas[i]->getConstAccessor();
      for (const auto& c : v.coords)
        g->tree().setValue(openvdb::Coord(c[0], c[1], c[2]), a.getValue(openvdb::Coord(kRes * c[0] + t % kRes, kRes * c[1] + t / kRes, c[2])));
      grids.push_back(g);
    }
  meta->removeMeta("shbake_format");
  meta->insertMeta("shbake_format", openvdb::Int32Metadata(1));
  openvdb::io::File(old).write(grids, *meta);

  const shbake::ShVolume a = shbake::read_sh_vdb(now), b = shbake::read_sh_vdb(old);
  ASSERT_EQ(a.visibility.size(), v.visibility.size());
  ASSERT_EQ(b.visibility.size(), v.visibility.size());
  for (size_t p = 0; p < v.coords.size(); ++p) {
    size_t qa = 0, qb = 0;
    while (a.coords[qa] != v.coords[p]) ++qa;
    while (b.coords[qb] != v.coords[p]) ++qb;
    for (int t = 0; t < kRes * kRes; ++t)
      for (int i = 0; i < 2; ++i) {
        EXPECT_EQ(a.visibility_moment(qa, t % kRes, t / kRes, i), v.visibility_moment(p, t % kRes, t / kRes, i)) << "format 2, probe " << p << " texel " << t;
        EXPECT_EQ(b.visibility_moment(qb, t % kRes, t / kRes, i), v.visibility_moment(p, t % kRes, t / kRes, i)) << "format 1, probe " << p << " texel " << t;
      }
  }
  fs::remove_all(dir);
}
