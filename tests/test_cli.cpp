// The shbake command line, run as a user runs it: exit codes, messages and files.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "sh_ply.h"
#include "test_util.h"

namespace shbake {

namespace {

namespace fs = std::filesystem;

struct CliRun {
  int code;
  std::string output;
};

CliRun run_shbake(const std::string& args) {
  const fs::path log = fs::temp_directory_path() / "shbake-cli-test.log";
  const std::string cmd = std::string(SHBAKE_BINARY) + " " + args + " > " + log.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ss.str()};
}

fs::path temp_dir() {
  const fs::path d = fs::temp_directory_path() / "shbake-cli-tests";
  fs::create_directories(d);
  return d;
}

}  // namespace

TEST(Cli, HelpListsTheOptions) {
  const CliRun r = run_shbake("--help");
  EXPECT_EQ(r.code, 0);
  for (const char* opt : {"--out", "--order", "--max-edge", "--paths", "--time", "--seed", "--threads", "--quiet", "--report"})
    EXPECT_NE(r.output.find(opt), std::string::npos) << opt;
}

TEST(Cli, BakesTheBuiltInBoxWithAReport) {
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

TEST(Cli, BadInputsExitNonZeroWithAMessageAndNoFile) {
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
TEST(Cli, ForwardBakeAgainstAReferenceFile) {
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

}  // namespace shbake
