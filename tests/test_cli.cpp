// The shbake command line, run as a user runs it: exit codes, messages and files.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <set>
#include <tuple>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "rng.h"
#include "sh_mesh_query.h"
#include "sh.h"
#include "sh_ply.h"
#include "sh_vdb.h"
#include "test_util.h"

namespace shbake {

namespace {

namespace fs = std::filesystem;

using CliRun = test::CommandRun;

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
  CliRun run_shbake(const std::string& args) const { return test::run_command(std::string(SHBAKE_BINARY) + " " + args, dir_ / "shbake.log"); }

 private:
  fs::path dir_;
};

}  // namespace

// `shbake --help` lists the subcommands, `shbake bake --help` the bake's options.
TEST_F(Cli, HelpListsTheOptions) {
  const CliRun top = run_shbake("--help");
  EXPECT_EQ(top.code, 0);
  for (const char* sub : {"bake", "dering", "info"}) EXPECT_NE(top.output.find(sub), std::string::npos) << sub;
  const CliRun r = run_shbake("bake --help");
  EXPECT_EQ(r.code, 0);
  for (const char* opt : {"--out", "--order", "--max-edge", "--paths", "--time", "--seed", "--threads", "--quiet", "--report"})
    EXPECT_NE(r.output.find(opt), std::string::npos) << opt;
}

// The subcommands on the files of one bake: `shbake bake` and its shorthand give the same file,
// `shbake info` describes both kinds (text and JSON), `shbake dering` deringes both. A bad argument
// exits 2 with what was expected in words, whatever the subcommand.
TEST_F(Cli, SubcommandsOnOneBake) {
  const std::string box = test::source_dir() + "/scenes/cornell-box/cornell-box.obj";
  const fs::path ply = temp_dir() / "b.ply", vdb = temp_dir() / "b.vdb", shorthand = temp_dir() / "s.ply";
  ASSERT_EQ(run_shbake("bake " + box + " --out " + ply.string() + " --out " + vdb.string() + " --voxel 100 --paths 500 --quiet").code, 0);
  ASSERT_EQ(run_shbake(box + " --out " + shorthand.string() + " --paths 500 --quiet").code, 0);
  std::ifstream a(ply, std::ios::binary), b(shorthand, std::ios::binary);
  EXPECT_TRUE(std::equal(std::istreambuf_iterator<char>(a), {}, std::istreambuf_iterator<char>(b))) << "the shorthand bakes the same";
  const CliRun info = run_shbake("info " + ply.string());
  EXPECT_EQ(info.code, 0) << info.output;
  for (const char* field : {"sh_order", "outgoing radiance", "vertices", "paths", "estimated_relative_error", "cornell-box.obj"})
    EXPECT_NE(info.output.find(field), std::string::npos) << field;
  const CliRun json = run_shbake("info --json " + vdb.string());
  ASSERT_EQ(json.code, 0) << json.output;
  const nlohmann::json j = nlohmann::json::parse(json.output);
  EXPECT_EQ(j["kind"], "probes");
  EXPECT_EQ(j["sh_order"], 2);
  EXPECT_GT(j["probes"].get<int>(), 100);
  for (const fs::path& in : {ply, vdb}) {
    const fs::path out = temp_dir() / ("d" + in.extension().string());
    const CliRun d = run_shbake("dering " + in.string() + " " + out.string() + " --quiet");
    EXPECT_EQ(d.code, 0) << d.output;
    EXPECT_TRUE(fs::exists(out));
  }
  const CliRun bad = run_shbake(box + " --out " + (temp_dir() / "v.vdb").string() + " --voxel 0");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.output.find("--voxel: expected a number greater than 0, got 0"), std::string::npos) << bad.output;
  EXPECT_LT(bad.output.size(), 300u) << "no 300-digit range: " << bad.output;
  EXPECT_EQ(run_shbake("info").code, 2);
  EXPECT_EQ(run_shbake("dering " + ply.string()).code, 2);
  EXPECT_EQ(run_shbake("info " + (temp_dir() / "missing.ply").string()).code, 1);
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
      {(dir / "dark.obj").string(), "no light: give a material Ke > 0, or add one on the command line"},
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
  // Converged points stop only under the local estimator, and not in a partial.
  for (const char* args : {" --estimator forward", " --batches 0-3 --partial "}) {
    std::string cmd = box + " --out " + (dir / "o.ply").string() + " --paths 100 --point-target-error 0.1 --quiet" + args;
    if (std::string(args).find("--partial") != std::string::npos) cmd += (dir / "o.partial").string();
    const CliRun stop = run_shbake(cmd);
    EXPECT_NE(stop.code, 0) << args;
    EXPECT_NE(stop.output.find("--point-target-error"), std::string::npos) << stop.output;
    EXPECT_FALSE(fs::exists(dir / "o.ply")) << args;
  }
  // An unwritable destination fails with the file's name and leaves nothing.
  const CliRun r = run_shbake(box + " --out /nonexistent-dir/o.ply --paths 10 --quiet");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("/nonexistent-dir/o.ply"), std::string::npos) << r.output;
}

}  // namespace shbake

namespace shbake {

// The lights of the command line (docs/LIGHTS.md): a scene with no emitter bakes under --sun,
// --sky, --point-light or --spot-light (and renders under them); a malformed value exits 2 naming
// the option and what it expected; a sky map that is not an EXR exits 1 naming the file; none
// leaves an output.
TEST_F(Cli, LightOptionsAreCheckedAndUsed) {
  const fs::path dir = temp_dir();
  std::ofstream(dir / "dark.mtl") << "newmtl dark\nKd 0.5 0.5 0.5\n";
  std::ofstream(dir / "dark.obj") << "mtllib dark.mtl\nv -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\nusemtl dark\nf 1 3 2\nf 1 4 3\n";
  const std::string scene = (dir / "dark.obj").string(), out = (dir / "o.ply").string();
  for (const std::string light : {"--sun 0,1,0,1,1,1", "--sun 0.2,1,0,1,1,1,0.53 --sky 0.1,0.1,0.2", "--sky 1,1,1 --sky-scale 0.5",
                                  "--point-light 0,1,0,2,2,2", "--spot-light 0,1,0,0,-1,0,1,1,1,20,40"}) {
    fs::remove(out);
    const CliRun r = run_shbake(scene + " --out " + out + " --paths 200 --quiet " + light);
    EXPECT_EQ(r.code, 0) << light << ": " << r.output;
    EXPECT_TRUE(fs::exists(out)) << light;
  }
  const CliRun render = run_shbake("render " + scene + " --camera 0,2,2,0,0,0,0,1,0,50 --size 8x8 --paths 40 --out " + (dir / "r.exr").string() +
                                   " --no-preview --quiet --sun 0,1,0,1,1,1 --sky 0.2,0.2,0.3");
  EXPECT_EQ(render.code, 0) << render.output;
  fs::remove(out);
  std::ofstream(dir / "fake.exr") << "not an image\n";
  const struct {
    std::string args, expect;
    int code;
  } cases[] = {
      {"--sun 0,1,0,1,1", "--sun 0,1,0,1,1: expected DX,DY,DZ,R,G,B or DX,DY,DZ,R,G,B,ANGLE_DEG", 2},
      {"--sun 0,0,0,1,1,1", "the direction toward the sun must be nonzero", 2},
      {"--sun 0,1,0,1,-1,1", "the irradiance must be non-negative", 2},
      {"--sun 0,1,0,1,1,1,200", "the angular diameter must be from 0 to below 180 degrees", 2},
      {"--sky 1,2", "--sky 1,2: expected R,G,B (a constant radiance) or an equirectangular .exr file", 2},
      {"--sky " + (dir / "missing.exr").string(), "missing.exr: no such file", 2},
      {"--sky " + (dir / "fake.exr").string(), "fake.exr: not a readable EXR", 1},
      {"--sky 1,1,1 --up 0,0,0", "--up 0,0,0: expected X,Y,Z, a nonzero vector", 2},
      {"--point-light 0,1,0,1,1", "--point-light 0,1,0,1,1: expected X,Y,Z,R,G,B", 2},
      {"--spot-light 0,1,0,0,-1,0,1,1,1,60,30", "the cone angles must satisfy 0 <= INNER <= OUTER <= 180", 2},
      {"--spot-light 0,1,0,0,0,0,1,1,1,20,30", "--spot-light 0,1,0,0,0,0,1,1,1,20,30: the direction must be nonzero", 2},
      {"--sun 0,1,0,0,0,0", "the scene has no light", 1},
  };
  for (const auto& c : cases) {
    const CliRun r = run_shbake(scene + " --out " + out + " --paths 10 --quiet " + c.args);
    EXPECT_EQ(r.code, c.code) << c.args << ": " << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.args << "\n  expected: " << c.expect << "\n  got:      " << r.output;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
}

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

namespace {
/// Appends a quad to an OBJ, wound so that its counter-clockwise normal is `inward`; positions in
/// the quad's own vertex lines (OBJ indices from `first`).
void add_quad(std::ostream& obj, int& first, const std::array<std::array<double, 3>, 4>& q, const std::array<double, 3>& inward) {
  const std::array<double, 3> e1{q[1][0] - q[0][0], q[1][1] - q[0][1], q[1][2] - q[0][2]},
      e2{q[2][0] - q[0][0], q[2][1] - q[0][1], q[2][2] - q[0][2]};
  const double d = (e1[1] * e2[2] - e1[2] * e2[1]) * inward[0] + (e1[2] * e2[0] - e1[0] * e2[2]) * inward[1] +
                   (e1[0] * e2[1] - e1[1] * e2[0]) * inward[2];
  for (const auto& v : q) obj << "v " << v[0] << " " << v[1] << " " << v[2] << "\n";
  if (d > 0)
    obj << "f " << first << " " << first + 1 << " " << first + 2 << " " << first + 3 << "\n";
  else
    obj << "f " << first + 3 << " " << first + 2 << " " << first + 1 << " " << first << "\n";
  first += 4;
}
}  // namespace

// A mirror is two-sided like every reflector (README): one lit from both sides is written twice,
// the back copy with the flipped normal, the reversed faces and the same coefficients (one incident
// field serves both sides, looked up in the direction reflected about either normal), and is seen
// from both. The unit box is split at x = 0.5 by a mirror wall (front toward -x) into two sealed
// rooms of emitting grey walls, the back room three times as bright as the front one.
TEST_F(Cli, MirrorLitFromBothSidesIsSeenFromBoth) {
  const fs::path dir = temp_dir();
  std::ofstream(dir / "rooms.mtl") << "newmtl dim\nKd 0.5 0.5 0.5\nKe 1 1 1\nnewmtl bright\nKd 0.5 0.5 0.5\nKe 3 3 3\n"
                                      "newmtl mirror\nillum 3\nKd 0 0 0\nKs 0.8 0.8 0.8\n";
  {
    std::ofstream obj(dir / "rooms.obj");
    obj << "mtllib rooms.mtl\n";
    int first = 1;
    for (const auto& [x0, x1, name] : {std::tuple{0.0, 0.5, "dim"}, std::tuple{0.5, 1.0, "bright"}}) {
      obj << "usemtl " << name << "\n";
      const double xo = x0 == 0.0 ? 0.0 : 1.0;  // the room's outer wall
      add_quad(obj, first, {{{xo, 0, 0}, {xo, 1, 0}, {xo, 1, 1}, {xo, 0, 1}}}, {xo == 0.0 ? 1.0 : -1.0, 0, 0});
      for (double y : {0.0, 1.0}) add_quad(obj, first, {{{x0, y, 0}, {x1, y, 0}, {x1, y, 1}, {x0, y, 1}}}, {0, y == 0.0 ? 1.0 : -1.0, 0});
      for (double z : {0.0, 1.0}) add_quad(obj, first, {{{x0, 0, z}, {x1, 0, z}, {x1, 1, z}, {x0, 1, z}}}, {0, 0, z == 0.0 ? 1.0 : -1.0});
    }
    obj << "usemtl mirror\n";
    add_quad(obj, first, {{{0.5, 0, 0}, {0.5, 1, 0}, {0.5, 1, 1}, {0.5, 0, 1}}}, {-1, 0, 0});
  }
  const fs::path out = dir / "rooms.ply";
  const CliRun r = run_shbake((dir / "rooms.obj").string() + " --out " + out.string() + " --paths 4000 --max-edge 0.25 --quiet");
  ASSERT_EQ(r.code, 0) << r.output;
  const ShMesh mesh = read_sh_ply(out.string());
  const int nk = mesh.coeff_count();
  // Every mirror vertex has its back copy: the same position, coefficients and error, the flipped normal.
  std::vector<size_t> front, back;
  for (size_t v = 0; v < mesh.vertex_count(); ++v)
    if (mesh.kinds[v] == static_cast<uint8_t>(SampleKind::Mirror)) (mesh.normals[v][0] < 0 ? front : back).push_back(v);
  ASSERT_FALSE(front.empty());
  ASSERT_EQ(back.size(), front.size()) << "mirror vertices facing -x (front) and +x (back copies)";
  for (size_t f : front) {
    size_t match = 0, found = 0;
    for (size_t b : back)
      if (mesh.positions[b] == mesh.positions[f]) match = b, ++found;
    ASSERT_EQ(found, 1u) << "front mirror vertex " << f;
    EXPECT_EQ(mesh.normals[match][0], -mesh.normals[f][0]);
    EXPECT_EQ(mesh.normals[match][1], -mesh.normals[f][1]);
    EXPECT_EQ(mesh.normals[match][2], -mesh.normals[f][2]);
    EXPECT_EQ(mesh.rel_errors[match], mesh.rel_errors[f]);
    for (int k = 0; k < 3 * nk; ++k) EXPECT_EQ(mesh.coeffs[match * 3 * nk + k], mesh.coeffs[f * 3 * nk + k]) << "vertex " << f << " slot " << k;
  }
  // Seen from each room, a ray toward the mirror meets it (not the far room's wall behind it), and the
  // back room, three times as bright, is what the mirror shows it.
  auto look = [&](double x, double dx) {
    const auto q = query_radiance(mesh, {x, 0.43, 0.56}, {dx, 0.07, -0.05});
    EXPECT_TRUE(q.has_value());
    if (!q) return 0.0;
    EXPECT_NEAR(q->t * std::abs(dx), 0.25, 1e-6) << "from x = " << x << " the ray met face " << q->face << " at t = " << q->t;
    for (int j = 0; j < 3; ++j) EXPECT_EQ(mesh.kinds[mesh.faces[q->face][j]], static_cast<uint8_t>(SampleKind::Mirror));
    return q->radiance[0];
  };
  const double from_front = look(0.25, 1.0), from_back = look(0.75, -1.0);
  std::printf("  %zu mirror vertices, each with its back copy; radiance seen in the mirror from the dim room %.3f, from the bright room %.3f\n",
              front.size(), from_front, from_back);
  EXPECT_GT(from_front, 0.0);
  EXPECT_GT(from_back, from_front);
}

// The library's defaults are the command line's: a bake through bake() with BakeParams{} (its
// KernelParams{} included) writes the same file, bit for bit, as shbake with no options but the
// budget, since both come from one place. (Before, KernelParams{} had no clamp: the command line
// and the tests applied the 20% default themselves.)
TEST_F(Cli, LibraryDefaultsAreTheCommandLinesDefaults) {
  const std::string box = test::source_dir() + "/scenes/cornell-box/cornell-box.obj";
  const fs::path out = temp_dir() / "defaults.ply";
  const CliRun r = run_shbake(box + " --out " + out.string() + " --paths 2000 --max-edge 100 --quiet");
  ASSERT_EQ(r.code, 0) << r.output;
  const ShMesh cli = read_sh_ply(out.string());
  Scene scene = load_obj_scene(box);
  subdivide_scene(scene, 100);
  const RayTracer tracer(scene);
  const LightSet lights(scene, LightSpecs{});
  BakeParams params;
  params.paths = 2000;
  const TraceContext ctx{scene, tracer, lights, params.max_depth, params.rr_threshold};
  const SamplePoints points = build_surface_points(scene, params.order);
  const BakeResult result = bake(ctx, points, params);
  const ShMesh lib = make_sh_mesh(points, result);
  EXPECT_GT(result.stats.counts.compensation_share(), 0.0) << "the default bake has no near-field clamp";
  ASSERT_EQ(lib.coeffs.size(), cli.coeffs.size());
  EXPECT_TRUE(lib.coeffs == cli.coeffs) << "the library's default bake differs from the command line's";
}

// The report states what the bake used: the path limits of the TraceContext it ran with (bake()
// never reads BakeParams's, which only build the caller's context) and the clamp radii resolved
// against the scene, in scene units.
TEST_F(Cli, ReportStatesWhatTheBakeUsed) {
  const std::string box = test::source_dir() + "/scenes/cornell-box/cornell-box.obj";
  const double diagonal = load_obj_scene(box).bounds.diagonal();
  const fs::path out = temp_dir() / "used.ply", report = temp_dir() / "used.json";
  const CliRun r = run_shbake(box + " --out " + out.string() + " --paths 200 --max-depth 5000 --rr-threshold 0.5 --clamp-radius 0.1 " +
                              "--probe-clamp-radius 0.3 --quiet --report " + report.string());
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream in(report);
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["max_depth"].get<int>(), 5000);
  EXPECT_EQ(j["rr_threshold"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(j["clamp_radius"].get<double>(), 0.1 * diagonal);
  EXPECT_DOUBLE_EQ(j["probe_clamp_radius"].get<double>(), 0.3 * diagonal);
  // In the library: a context whose limits differ from BakeParams's defaults.
  Scene scene = load_obj_scene(box);
  const RayTracer tracer(scene);
  const LightSet lights(scene, LightSpecs{});
  const TraceContext ctx{scene, tracer, lights, 7, 0.25};
  const SamplePoints points = build_surface_points(scene, 2);
  BakeParams params;
  params.paths = 64;
  const BakeStats local = bake(ctx, points, params).stats;
  EXPECT_EQ(local.max_depth, 7);
  EXPECT_EQ(local.rr_threshold, 0.25);
  EXPECT_DOUBLE_EQ(local.clamp_radius, kDefaultClampFraction * diagonal);
  EXPECT_DOUBLE_EQ(local.probe_clamp_radius, kDefaultProbeClampFraction * diagonal);
  params.estimator = EstimatorKind::Forward;
  params.paths = 2;
  const BakeStats forward = bake(ctx, points, params).stats;
  EXPECT_EQ(forward.max_depth, 7);
  EXPECT_EQ(forward.clamp_radius, 0.0) << "the forward estimator has no clamp";
}

}  // namespace shbake

namespace shbake {

// docs/REPORT.md lists every key the report writes, with its unit and definition: a bake with
// vertices, probes, a reference (uniform:2 on the furnace), deringing and --max-edge auto writes all of them, and
// each must be in the first column of one of its tables.
TEST_F(Cli, ReportKeysAreDocumented) {
  const fs::path ply = temp_dir() / "f.ply", vdb = temp_dir() / "f.vdb", report = temp_dir() / "f.json";
  const CliRun r = run_shbake(test::source_dir() + "/scenes/furnace/furnace-050.obj --out " + ply.string() + " --out " + vdb.string() +
                              " --voxel 0.25 --paths 2000 --reference uniform:2 --dering --target-error 0.5 --max-edge auto --point-target-error 0.5 --quiet --report " +
                              report.string());
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream in(report);
  const nlohmann::json j = nlohmann::json::parse(in);
  std::set<std::string> keys;
  test::json_key_paths(j, "", keys);
  std::ifstream doc(test::source_dir() + "/docs/REPORT.md");
  std::set<std::string> documented;
  for (std::string line; std::getline(doc, line);)
    if (line.rfind("| `", 0) == 0) documented.insert(line.substr(3, line.find('`', 3) - 3));
  ASSERT_GT(documented.size(), 50u);
  for (const std::string& k : keys) EXPECT_TRUE(documented.count(k)) << "report key '" << k << "' is not in docs/REPORT.md";
  for (const char* k : {"probes.voxel", "checkpoints[].rel_mse", "dering[].points", "true_relative_error", "target_error", "refine.rounds", "point_stops.share"})
    EXPECT_TRUE(keys.count(k)) << "the bake should have written " << k;
}

}  // namespace shbake
