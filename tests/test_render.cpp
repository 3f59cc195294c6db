// `shbake render` (run_render.h): the double local estimate from a camera against exact answers, its own multiplicities,
// path tracing from the eye, and an independent renderer's image.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "image_file.h"
#include "run_render.h"
#include "scene_variants.h"
#include "test_util.h"

namespace shbake {
namespace {

namespace fs = std::filesystem;

/// False-alarm rate of each test's family of per-pixel comparisons (Sidak-corrected over the family).
using test::kFamilyAlpha;

fs::path render_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("shbake-render-" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string source(const std::string& rel) { return test::source_dir() + "/" + rel; }

RenderJob job_for(const std::string& scene, const std::string& camera, int w, int h, uint64_t paths, uint32_t batch_paths) {
  RenderJob job;
  job.scene = scene;
  job.view.camera = parse_camera(camera);
  job.view.width = w;
  job.view.height = h;
  job.params.paths = paths;
  job.params.batch_paths = batch_paths;
  job.params.seed = 3;
  return job;
}

const char* kCornellCamera = "278,273,-800,278,273,0,0,1,0,39.3";

// A closed box whose walls all emit Le = 1 with albedo 0.5 has radiance 1 / (1 - 0.5) = 2 at every
// point in every direction, so a camera inside sees a uniform image of 2. Every pixel and channel of
// both estimators lies within the Sidak z (family rate 1e-3, Student-t for the 63 degrees of
// freedom of 64 batch means) of 2 by its own standard error; the standard errors are positive
// (the reflected half is estimated, not known) and each pixel's is below 5% of 2 (a stated
// budget: the test fails if an estimator is far noisier than measured, 1.1-1.5%).
TEST(Render, FurnaceIsAUniformImageOfTheKnownRadiance) {
  for (const EstimatorKind kind : {EstimatorKind::Local, EstimatorKind::Forward}) {
    const bool forward = kind == EstimatorKind::Forward;
    RenderJob job = job_for(source("scenes/furnace/furnace-050.obj"), "0.5,0.5,0.05,0.5,0.5,1,0,1,0,70", 16, 16, forward ? 1024 : 2048,
                            forward ? 16 : 32);
    job.params.estimator = kind;
    const RenderOutcome o = run_render(job);
    ASSERT_EQ(o.result.stats.batches, 64u);
    const double z = test::student_bound(test::sidak_z(kFamilyAlpha, 3 * job.view.pixels()), 63);
    double worst = 0;
    for (float se : o.error.rgb) worst = std::max(worst, double(se));
    std::printf("%s: worst standard error %.3g\n", forward ? "forward" : "local", worst);
    for (size_t j = 0; j < o.image.rgb.size(); ++j) {
      const double se = o.error.rgb[j];
      ASSERT_GT(se, 0.0) << j;
      EXPECT_LT(se, 0.05 * 2.0) << (forward ? "forward" : "local") << " slot " << j;
      EXPECT_NEAR(o.image.rgb[j], 2.0, z * se) << (forward ? "forward" : "local") << " slot " << j;
    }
  }
}

// --multiplicity K keeps the light reflected exactly K times; the filter drops deposits only, so
// with the same seed and paths the images of K = 0..max_depth + 1 (light paths and gathers stop at
// --max-depth 3, so no light is reflected more than 4 times) add up to the full image, to double
// rounding (each image's batch sums are rounded once to the exact statistics' fixed point and the
// pixels' accumulators add the same deposits in a different grouping: 1e-12 relative is a
// million times that), and K = 5 is black. K = 0 holds the light itself and nothing else.
TEST(Render, MultiplicityImagesSumToTheFullImage) {
  RenderJob job = job_for(source("scenes/cornell-box/cornell-box.obj"), kCornellCamera, 24, 24, 64, 8);
  job.params.max_depth = 3;
  job.params.threads = 2;
  const RenderOutcome full = run_render(job);
  std::vector<double> sum(full.result.mean.size(), 0.0);
  size_t emitter_pixels = 0;
  for (int k = 0; k <= 5; ++k) {
    job.view.multiplicity = k;
    const RenderOutcome part = run_render(job);
    for (size_t j = 0; j < sum.size(); ++j) sum[j] += part.result.mean[j];
    if (k == 0)
      for (size_t j = 0; j < sum.size(); ++j) emitter_pixels += part.result.mean[j] > 0;
    if (k == 1 || k == 2) {
      double total = 0;
      for (double v : part.result.mean) total += v;
      EXPECT_GT(total, 0.0) << "multiplicity " << k << " is black";
    }
    if (k == 5)
      for (double v : part.result.mean) ASSERT_EQ(v, 0.0) << "light reflected 5 times under --max-depth 3";
  }
  // The light is a small quad under the ceiling: a few pixels' worth, not the image.
  EXPECT_GT(emitter_pixels, 0u);
  EXPECT_LT(emitter_pixels, sum.size() / 10);
  for (size_t j = 0; j < sum.size(); ++j) EXPECT_NEAR(sum[j], full.result.mean[j], 1e-12 * (1.0 + std::abs(full.result.mean[j]))) << j;
}

// Double local against path tracing from the eye on the glossy box with a mirror wall: the Phong
// lobes of the visualization points, the mirror chains (the pixels that see the mirror) and the
// gathers that carry light arriving off the mirror. The image is 8x8, so each pixel is a block of
// the view (a box filter over it), and its standard error, from 64 batch means, holds every
// correlation inside the block. Every pixel and channel agrees within the Sidak z of the two
// standard errors combined.
TEST(Render, DoubleLocalAgreesWithPathTracingOnMirrorAndPhong) {
  const fs::path dir = render_dir("glossy");
  const std::string scene = test::write_glossy_mirror_box(test::source_dir(), dir);
  RenderJob local = job_for(scene, kCornellCamera, 8, 8, 64 * 48, 48);
  RenderJob forward = job_for(scene, kCornellCamera, 8, 8, 64 * 64, 64);
  forward.params.estimator = EstimatorKind::Forward;
  const RenderOutcome a = run_render(local), b = run_render(forward);
  const double z = test::student_bound(test::sidak_z(kFamilyAlpha, a.image.rgb.size()), 63);
  size_t mirror_side = 0;
  for (size_t j = 0; j < a.image.rgb.size(); ++j) {
    const double se = std::hypot(a.error.rgb[j], b.error.rgb[j]);
    ASSERT_GT(se, 0.0) << j;
    EXPECT_NEAR(a.image.rgb[j], b.image.rgb[j], z * se) << "slot " << j << " (pixel " << j / 3 << ")";
    mirror_side += (j / 3) % 8 == 7;
  }
  EXPECT_GT(mirror_side, 0u);
}

// The double local render of McGuire's Cornell box against Mitsuba 3's front.exr (4096 samples per
// pixel, ../shared/reference). The render is 128x128 and the reference is averaged over 2x2 blocks:
// with a box filter that is the same image. What the relative MSE should be, if both are unbiased,
// is the sum of the two images' variances over the squared reference, per pixel:
//   ours from our standard errors; the reference's from our own path tracer's variance per sample
//   (a 16-sample-per-pixel forward render) over its 4 x 4096 samples, on the argument that two path
//   tracers with next-event estimation and MIS have about the same variance per sample.
// The measured relative MSE is asserted within [0.5, 2] times that prediction: a bias, or a standard
// error too small by more than sqrt(2), shows up as a ratio above 2.
TEST(Render, CornellBoxAgreesWithMitsuba) {
  const std::string shared = test::shared_dir();
  if (shared.empty()) GTEST_SKIP() << "../shared is absent";
  const ImageRgb ref = read_exr(shared + "/reference/cornell-box/front.exr");
  ASSERT_EQ(ref.width, 256);
  ImageRgb ref2;
  ref2.width = ref2.height = 128;
  ref2.rgb.assign(128 * 128 * 3, 0.0f);
  for (int y = 0; y < 256; ++y)
    for (int x = 0; x < 256; ++x)
      for (int c = 0; c < 3; ++c) ref2.rgb[((y / 2) * 128 + x / 2) * 3 + c] += 0.25f * ref.rgb[(y * 256 + x) * 3 + c];
  const std::string scene = shared + "/scenes/cornell-box/CornellBox-Original.obj";
  const std::string camera = "0,1,3.5,0,1,0,0,1,0,40";
  RenderJob local = job_for(scene, camera, 128, 128, 64 * 24, 24);
  RenderJob forward = job_for(scene, camera, 128, 128, 16, 1);
  forward.params.estimator = EstimatorKind::Forward;
  forward.params.batch_paths = 1;
  const RenderOutcome a = run_render(local), f = run_render(forward);
  const double ref_samples = 4.0 * 4096.0;
  double measured = 0, predicted = 0, predicted_ref = 0;
  size_t pixels = 0;
  // eps: 1e-2 squared of the median squared norm, as the true error of the bakes (docs/ERROR.md).
  std::vector<double> n2;
  for (size_t i = 0; i < ref2.rgb.size() / 3; ++i) {
    double r2 = 0;
    for (int c = 0; c < 3; ++c) r2 += double(ref2.rgb[3 * i + c]) * ref2.rgb[3 * i + c];
    n2.push_back(r2);
  }
  std::vector<double> sorted = n2;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double eps = 1e-4 * sorted[sorted.size() / 2];
  for (size_t i = 0; i < n2.size(); ++i) {
    if (!(n2[i] > 0)) continue;
    double e2 = 0, v = 0, vr = 0;
    for (int c = 0; c < 3; ++c) {
      const size_t j = 3 * i + c;
      const double d = a.image.rgb[j] - ref2.rgb[j];
      e2 += d * d;
      v += double(a.error.rgb[j]) * a.error.rgb[j] + double(f.error.rgb[j]) * f.error.rgb[j] * 16.0 / ref_samples;
      vr += double(f.error.rgb[j]) * f.error.rgb[j] * 16.0 / ref_samples;
    }
    predicted_ref += vr / (n2[i] + eps);
    measured += e2 / (n2[i] + eps);
    predicted += v / (n2[i] + eps);
    ++pixels;
  }
  measured /= double(pixels);
  predicted /= double(pixels);
  predicted_ref /= double(pixels);
  std::printf("relative MSE against Mitsuba: measured %.3g, predicted %.3g (the reference's share %.3g; ratio %.2f) over %zu pixels\n",
              measured, predicted, predicted_ref, measured / predicted, pixels);
  EXPECT_LT(measured, 2.0 * predicted);
  EXPECT_GT(measured, 0.5 * predicted);
}

// The command line writes the EXR, its preview and the error image, and a report with the
// checkpoints; a bad argument says what was expected, exits 2 and writes nothing; Ctrl-C exits 130
// and writes nothing.
TEST(Render, CommandWritesTheImagesAndRefusesBadArguments) {
  const fs::path dir = render_dir("cli");
  const std::string bin = SHBAKE_BINARY;
  const std::string scene = source("scenes/cornell-box/cornell-box.obj");
  const std::string base = bin + " render " + scene + " --camera " + kCornellCamera + " --size 24x16 --paths 64 --quiet";
  const test::CommandRun ok = test::run_command(base + " --out " + (dir / "a.exr").string() + " --error-image " + (dir / "e.exr").string() +
                                                    " --report " + (dir / "r.json").string(),
                                                dir / "ok.log");
  ASSERT_EQ(ok.code, 0) << ok.output;
  const ImageRgb img = read_exr((dir / "a.exr").string()), err = read_exr((dir / "e.exr").string());
  EXPECT_EQ(img.width, 24);
  EXPECT_EQ(img.height, 16);
  EXPECT_EQ(err.width, 24);
  EXPECT_TRUE(fs::exists(dir / "a.png"));
  std::ifstream rin(dir / "r.json");
  const nlohmann::json report = nlohmann::json::parse(rin);
  EXPECT_EQ(report["command"], "render");
  EXPECT_EQ(report["paths"], 64);
  EXPECT_FALSE(report["checkpoints"].empty());
  // Against a reference (the first image), every key of the report is in docs/REPORT.md.
  const test::CommandRun again = test::run_command(base + " --seed 9 --no-preview --out " + (dir / "b.exr").string() + " --reference " +
                                                       (dir / "a.exr").string() + " --report " + (dir / "rr.json").string(),
                                                   dir / "again.log");
  ASSERT_EQ(again.code, 0) << again.output;
  EXPECT_FALSE(fs::exists(dir / "b.png"));
  std::ifstream rrin(dir / "rr.json");
  const nlohmann::json rr = nlohmann::json::parse(rrin);
  std::set<std::string> keys, documented;
  test::json_key_paths(rr, "", keys);
  std::ifstream doc(test::source_dir() + "/docs/REPORT.md");
  for (std::string line; std::getline(doc, line);)
    if (line.rfind("| `", 0) == 0) documented.insert(line.substr(3, line.find('`', 3) - 3));
  for (const std::string& k : keys) EXPECT_TRUE(documented.count(k)) << "render report key '" << k << "' is not in docs/REPORT.md";
  EXPECT_TRUE(keys.count("checkpoints[].rel_mse"));
  EXPECT_GT(rr["rel_mse"].get<double>(), 0.0);

  struct Bad {
    std::string args, message;
  };
  for (const Bad& b : {Bad{" --size 24 --out x.exr", "expected WxH"}, Bad{" --size 24x16 --out x.png", "expected an .exr"},
                       Bad{" --camera 1,2,3 --size 8x8 --out x.exr", "expected 10 numbers"},
                       Bad{" --size 8x8 --out x.exr --tone sepia", "unknown tone map"}}) {
    const std::string cmd = bin + " render " + scene + (b.args.find("--camera") == std::string::npos ? std::string(" --camera ") + kCornellCamera : "") +
                            b.args + " --paths 4 --quiet";
    const test::CommandRun r = test::run_command("cd " + dir.string() + " && " + cmd, dir / "bad.log");
    EXPECT_EQ(r.code, 2) << cmd << "\n" << r.output;
    EXPECT_NE(r.output.find(b.message), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir / "x.exr"));
  }
  // Ctrl-C: status 130, no image, no preview, no temporary file left.
  const std::string slow = bin + " render " + scene + " --camera " + kCornellCamera + " --size 64x64 --time 60 --quiet --out " +
                           (dir / "int.exr").string();
  const test::CommandRun r = test::run_command("bash -c '" + slow + " & pid=$!; sleep 1.5; kill -INT $pid; wait $pid; echo status $?'", dir / "interrupt.log");
  EXPECT_NE(r.output.find("status 130"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("nothing written"), std::string::npos) << r.output;
  for (const auto& e : fs::directory_iterator(dir)) {
    EXPECT_EQ(e.path().filename().string().find("int."), std::string::npos) << e.path() << " written by an interrupted render";
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << "temporary file left: " << e.path();
  }
}

}  // namespace
}  // namespace shbake
