// The shbake command line, run as a user runs it: exit codes, messages and files.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "rng.h"
#include "sh.h"
#include "sh_ply.h"
#include "sh_vdb.h"
#include "test_util.h"

namespace shbake {

namespace {

namespace fs = std::filesystem;

struct CliRun {
  int code;
  std::string output;
};

/// Every test has a folder of its own, named by the test and the process, so that the tests can
/// run side by side (ctest -j) and beside another checkout's; it is removed when the test passes.
class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("shbake-cli-" + std::string(info->name()) + "-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  const fs::path& temp_dir() const { return dir_; }
  /// Runs shbake with `args`; stdout and stderr together.
  CliRun run_shbake(const std::string& args) const {
    const fs::path log = dir_ / "shbake.log";
    const std::string cmd = std::string(SHBAKE_BINARY) + " " + args + " > " + log.string() + " 2>&1";
    const int status = std::system(cmd.c_str());
    std::ifstream in(log);
    std::stringstream ss;
    ss << in.rdbuf();
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ss.str()};
  }

 private:
  fs::path dir_;
};

}  // namespace

TEST_F(Cli, HelpListsTheOptions) {
  const CliRun r = run_shbake("--help");
  EXPECT_EQ(r.code, 0);
  for (const char* opt : {"--out", "--order", "--max-edge", "--paths", "--time", "--seed", "--threads", "--quiet", "--report"})
    EXPECT_NE(r.output.find(opt), std::string::npos) << opt;
}

TEST_F(Cli, BakesTheBuiltInBoxWithAReport) {
  const fs::path out = temp_dir() / "box.ply", report = temp_dir() / "box.json";
  fs::remove(out);
  const CliRun r = run_shbake(test::source_dir() + "/scenes/cornell-box/cornell-box.obj --out " + out.string() +
                           " --paths 2000 --max-edge 100 --quiet --report " + report.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(r.output.empty()) << "--quiet printed: " << r.output;
  const ShMesh mesh = read_sh_ply(out.string());
  EXPECT_EQ(mesh.order, 2);
  EXPECT_EQ(mesh.meta("sh_function"), "outgoing radiance");
  EXPECT_EQ(mesh.meta("paths"), "2016");  // rounded up to whole batches of 32
  std::ifstream in(report);
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["paths"].get<uint64_t>(), 2016u);
  EXPECT_GT(j["shadow_rays_per_second"].get<double>(), 0);
  EXPECT_GT(j["estimated_relative_error"].get<double>(), 0);
  EXPECT_LT(j["estimated_relative_error"].get<double>(), 1);
}

TEST_F(Cli, BadInputsExitNonZeroWithAMessageAndNoFile) {
  const fs::path dir = temp_dir();
  std::ofstream(dir / "l.mtl") << "newmtl l\nKe 1 1 1\nKd 0.5 0.5 0.5\n";
  std::ofstream(dir / "hot.mtl") << "newmtl l\nKe 1 1 1\nKd 0.5 0.5 0.5\nnewmtl hot\nKd 0.9 0.9 0.9\nKs 0.2 0.2 0.2\n";
  std::ofstream(dir / "dark.mtl") << "newmtl d\nKd 0.5 0.5 0.5\n";
  const std::string quad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";
  std::ofstream(dir / "nan.obj") << "mtllib l.mtl\nv 0 0 0\nv nan 0 0\nv 0 1 0\nusemtl l\nf 1 2 3\n";
  std::ofstream(dir / "broken.obj") << "mtllib l.mtl\n" << quad << "usemtl l\nf 1 2 7\n";
  std::ofstream(dir / "nomtl.obj") << "mtllib gone.mtl\n" << quad << "usemtl l\nf 1 2 3\n";
  std::ofstream(dir / "dark.obj") << "mtllib dark.mtl\n" << quad << "usemtl d\nf 1 2 3\n";
  std::ofstream(dir / "hot.obj") << "mtllib hot.mtl\n" << quad << "usemtl l\nf 1 2 3\nusemtl hot\nf 1 3 4\n";
  const struct {
    std::string scene, expect;
  } cases[] = {
      {(dir / "missing.obj").string(), "missing.obj"},
      {(dir / "nan.obj").string(), "nan.obj:3: vertex coordinate 'nan' is not finite"},
      {(dir / "broken.obj").string(), "broken.obj:7: face refers to vertex 7, but the file has 4 vertices"},
      {(dir / "nomtl.obj").string(), "missing material library"},
      {(dir / "dark.obj").string(), "no emitter"},
      {(dir / "hot.obj").string(), "hot.mtl:4: material 'hot': Kd + Ks = 1.1 > 1"},
  };
  for (const auto& c : cases) {
    const fs::path out = dir / "out.ply";
    fs::remove(out);
    const CliRun r = run_shbake(c.scene + " --out " + out.string() + " --paths 100 --quiet");
    EXPECT_NE(r.code, 0) << c.scene;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << "for " << c.scene << " got: " << r.output;
    EXPECT_FALSE(fs::exists(out)) << c.scene;
  }
  // Bad options.
  const std::string box = test::source_dir() + "/scenes/cornell-box/cornell-box.obj";
  EXPECT_NE(run_shbake(box + " --out x.txt --paths 10").code, 0);
  EXPECT_NE(run_shbake(box + " --out a.ply --out b.ply --paths 10").code, 0) << "two outputs of one kind";
  EXPECT_NE(run_shbake(box + " --out " + (dir / "o.ply").string() + " --order -1").code, 0);
  EXPECT_NE(run_shbake(box + " --out " + (dir / "o.ply").string() + " --paths 0").code, 0);
  EXPECT_NE(run_shbake(box).code, 0) << "--out is required";
  // An unwritable destination fails with the file's name and leaves nothing.
  const CliRun r = run_shbake(box + " --out /nonexistent-dir/o.ply --paths 10 --quiet");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("/nonexistent-dir/o.ply"), std::string::npos) << r.output;
}

}  // namespace shbake

namespace shbake {

// A forward bake measured against a reference file: the report's checkpoints carry the true error,
// the figure of merit and the rays, and a reference of other points is refused by name.
TEST_F(Cli, ForwardBakeAgainstAReferenceFile) {
  const fs::path dir = temp_dir();
  const std::string box = test::source_dir() + "/scenes/cornell-box/cornell-box.obj";
  const fs::path ref = dir / "ref.ply", out = dir / "fwd.ply", report = dir / "fwd.json";
  fs::remove(out);
  ASSERT_EQ(run_shbake(box + " --out " + ref.string() + " --paths 4000 --max-edge 150 --quiet").code, 0);
  const CliRun r = run_shbake(box + " --out " + out.string() + " --estimator forward --paths 64 --max-edge 150 --quiet --reference " +
                              ref.string() + " --report " + report.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(read_sh_ply(out.string()).meta("estimator"), "forward");
  std::ifstream in(report);
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["estimator"], "forward");
  EXPECT_EQ(j["stopped_by"], "paths");
  ASSERT_GE(j["checkpoints"].size(), 2u);
  for (const auto& c : j["checkpoints"]) {
    EXPECT_GT(c["rays"].get<double>(), 0);
    EXPECT_GT(c["true_relative_error"].get<double>(), 0);
    // Its own reference's noise is part of what it measures, and is reported beside it.
    EXPECT_GT(c["reference_rel_mse"].get<double>(), 0);
    EXPECT_NEAR(c["figure_of_merit"].get<double>(), 1.0 / (c["rel_mse"].get<double>() * c["seconds"].get<double>()), 1e-9 * c["figure_of_merit"].get<double>());
  }
  // A reference of another subdivision: refused, with the file's name, and nothing written.
  fs::remove(out);
  const CliRun bad = run_shbake(box + " --out " + out.string() + " --paths 100 --max-edge 100 --quiet --reference " + ref.string());
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.output.find(ref.string()), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("--max-edge"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(out));
  const CliRun bad_spec = run_shbake(box + " --out " + out.string() + " --paths 100 --quiet --reference uniform:abc");
  EXPECT_EQ(bad_spec.code, 1);
  EXPECT_NE(bad_spec.output.find("uniform:L"), std::string::npos) << bad_spec.output;
}

namespace {
// Worst radiance over many random directions, relative to the function's peak there, over every
// point and channel of an interleaved array (coeffs[(p * count + k) * 3 + c]).
double worst_relative_dip(int order, const std::vector<float>& coeffs, size_t points) {
  const int nk = sh_count(order);
  constexpr int kDirections = 2000;  // independent of the deringing's Fibonacci set
  Pcg32 rng(99, 3);
  std::vector<std::vector<double>> basis;
  for (int d = 0; d < kDirections; ++d) {
    const double z = 1 - 2 * rng.uniform(), phi = 2 * std::numbers::pi * rng.uniform(), r = std::sqrt(std::max(0.0, 1 - z * z));
    basis.push_back(sh_eval(order, r * std::cos(phi), r * std::sin(phi), z));
  }
  double worst = 0;
  for (size_t p = 0; p < points; ++p)
    for (int c = 0; c < 3; ++c) {
      double lo = 1e300, hi = -1e300;
      for (const auto& y : basis) {
        double f = 0;
        for (int k = 0; k < nk; ++k) f += coeffs[(p * nk + k) * 3 + c] * y[k];
        lo = std::min(lo, f);
        hi = std::max(hi, f);
      }
      if (hi > 0) worst = std::min(worst, lo / hi);
    }
  return worst;
}
}  // namespace

// --dering makes every written point non-negative on its constraint directions and says what it
// did; the same bake without it rings (the light, seen from the probes at order 4). Between the
// directions a function can still dip: on the Cornell box's probes, whose light is far sharper than
// the band limit, by up to 5.7% of the probe's peak at order 4 with the default 8 directions per
// coefficient (docs/DERINGING.md), hence kBetweenDirections. The box's vertices are Lambertian
// (band 0 only): they never ring and must come back bit-identical.
TEST_F(Cli, DeringAtBakeTime) {
  constexpr double kBetweenDirections = 0.06;
  const fs::path dir = temp_dir();
  const std::string box = test::source_dir() + "/scenes/cornell-box/cornell-box.obj";
  const std::string common = box + " --order 4 --max-edge 150 --voxel 150 --paths 2000 --seed 3 --quiet";
  const fs::path ply = dir / "ring.ply", vdb = dir / "ring.vdb", dply = dir / "dering.ply", dvdb = dir / "dering.vdb",
                 report = dir / "dering.json";
  ASSERT_EQ(run_shbake(common + " --out " + ply.string() + " --out " + vdb.string()).code, 0);
  const CliRun r = run_shbake(common + " --dering --out " + dply.string() + " --out " + dvdb.string() + " --report " + report.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const ShMesh ring_mesh = read_sh_ply(ply.string()), mesh = read_sh_ply(dply.string());
  const ShVolume ring_volume = read_sh_vdb(vdb.string()), volume = read_sh_vdb(dvdb.string());
  const double before_v = worst_relative_dip(4, ring_volume.coeffs, ring_volume.probe_count());
  const double after_v = worst_relative_dip(4, volume.coeffs, volume.probe_count());
  const double before_m = worst_relative_dip(4, ring_mesh.coeffs, ring_mesh.vertex_count());
  const double after_m = worst_relative_dip(4, mesh.coeffs, mesh.vertex_count());
  std::printf("  worst dip relative to the peak: probes %.4f -> %.4f, vertices %.4f -> %.4f\n", before_v, after_v, before_m, after_m);
  EXPECT_LT(before_v, -0.1) << "the probes did not ring: the test would not test anything";
  EXPECT_GE(after_v, -kBetweenDirections);
  EXPECT_EQ(before_m, 0.0);
  EXPECT_TRUE(mesh.coeffs == ring_mesh.coeffs) << "a non-negative vertex was changed";
  EXPECT_NE(mesh.meta("sh_dering").find("points changed"), std::string::npos);
  std::ifstream in(report);
  const auto j = nlohmann::json::parse(in);
  ASSERT_EQ(j["dering"].size(), 2u);  // .ply first, then .vdb
  EXPECT_EQ(j["dering"][1]["points"].get<size_t>(), volume.probe_count());
  EXPECT_GT(j["dering"][1]["points_changed"].get<size_t>(), 0u);
  EXPECT_LT(j["dering"][1]["worst_before"].get<double>(), 0.0);
  // On the constraint directions themselves the stored floats are non-negative to round-off.
  EXPECT_GE(j["dering"][1]["worst_after"].get<double>(), -1e-5);
  EXPECT_EQ(j["dering"][0]["points_changed"].get<size_t>(), 0u);
  // Orders above the deringing's limit are refused before any work, with nothing written.
  fs::remove(dply);
  const CliRun bad = run_shbake(box + " --order 40 --dering --paths 10 --quiet --out " + dply.string());
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.output.find("orders up to 32"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(dply));
}

}  // namespace shbake
