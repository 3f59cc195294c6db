// Numbers in file metadata read back bit for bit: format_double, the camera string, PLY and VDB metadata, and a real bake's files.
#include <gtest/gtest.h>

#include <bit>
#include <cfloat>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>

#include "camera.h"
#include "error.h"
#include "number_format.h"
#include "sh_ply.h"
#include "sh_vdb.h"
#include "test_util.h"

#include <unistd.h>  // getpid: a folder per test process, so that ctest -j runs do not collide

namespace shbake {

namespace {

namespace fs = std::filesystem;

/// What an ordinary reader gets from the text: strtod (not our parse_double, so that the test does not
/// check the writer against its own twin). The whole text must be the number.
double read_back(const std::string& text) {
  char* end = nullptr;
  const double x = std::strtod(text.c_str(), &end);
  EXPECT_TRUE(!text.empty() && *end == '\0') << "'" << text << "' is not wholly a number";
  return x;
}

uint64_t bits(double x) { return std::bit_cast<uint64_t>(x); }

/// The values the issue named (a voxel of 1e-7 once became "0.000000"), the edges of the double
/// range, and a few that need all 17 digits.
std::vector<double> hard_values() {
  return {1e-7, 0.1, 1.0 / 3.0, 0.2, 0.25 / 3.0, 2.0 / 3.0, 278.00000000000006, 0.1 + 0.2, -0.0, 0.0, 1.0, 1e300, -1e-300,
          DBL_MAX, DBL_MIN, std::numeric_limits<double>::denorm_min(), 1e-310, 123456789012345680.0, 0.011763488348792837};
}

fs::path temp_dir() {
  return test::scratch_dir("shbake-metadata-tests");
}

}  // namespace

TEST(Metadata, FormatDoubleReadsBackBitForBit) {
  std::vector<double> values = hard_values();
  // Random bit patterns cover every exponent; non-finite ones are skipped (writers refuse them).
  std::mt19937_64 rng(13);
  for (int i = 0; i < 20000; ++i) {
    const double x = std::bit_cast<double>(rng());
    if (std::isfinite(x)) values.push_back(x);
  }
  for (double x : values) {
    const std::string text = format_double(x);
    EXPECT_EQ(bits(read_back(text)), bits(x)) << text;
    const std::optional<double> parsed = parse_double(text);
    ASSERT_TRUE(parsed.has_value()) << text;
    EXPECT_EQ(bits(*parsed), bits(x)) << text;
    EXPECT_LE(text.size(), 24u) << text;
  }
  // Shortest, not padded: what a person reads in a header.
  EXPECT_EQ(format_double(0.1), "0.1");
  EXPECT_EQ(format_double(1e-7), "1e-07");
  EXPECT_EQ(format_double(2.0), "2");
  EXPECT_FALSE(parse_double("").has_value());
  EXPECT_FALSE(parse_double("0.1x").has_value());
  EXPECT_FALSE(parse_double(" 0.1").has_value());
  EXPECT_FALSE(parse_double("1e999").has_value());
  EXPECT_EQ(parse_double("+0.5").value_or(0), 0.5);
}

TEST(Metadata, CameraStringRoundTripsBitForBit) {
  std::vector<Camera> cameras;
  Camera c;
  c.eye = {278, 273, -800};
  c.target = {278, 273, 0};
  c.up = {0, 1, 0};
  c.fovy_degrees = 39.3;
  cameras.push_back(c);
  c.eye = {1.0 / 3.0, 0.1 + 0.2, 1e-7};
  c.target = {2.0 / 3.0, 278.00000000000006, std::numeric_limits<double>::denorm_min()};
  c.up = {0.011763488348792837, 1, -0.0};
  c.fovy_degrees = 100.0 / 3.0;
  cameras.push_back(c);
  // A fly-through leaves the camera wherever the mouse put it: every digit is significant.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> pos(-1000, 1000), fov(1, 179);
  for (int i = 0; i < 2000; ++i) {
    c.eye = {pos(rng), pos(rng), pos(rng)};
    c.target = {pos(rng), pos(rng), pos(rng)};
    c.up = {pos(rng), pos(rng), pos(rng)};
    c.fovy_degrees = fov(rng);
    cameras.push_back(c);
  }
  for (const Camera& cam : cameras) {
    const std::string text = format_camera(cam);
    const Camera back = parse_camera(text);
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(bits(back.eye[i]), bits(cam.eye[i])) << text;
      EXPECT_EQ(bits(back.target[i]), bits(cam.target[i])) << text;
      EXPECT_EQ(bits(back.up[i]), bits(cam.up[i])) << text;
    }
    EXPECT_EQ(bits(back.fovy_degrees), bits(cam.fovy_degrees)) << text;
  }
  // What people type still parses: spaces after commas, a leading '+'.
  const Camera typed = parse_camera("278, 273, -800, +278, 273, 0, 0, 1, 0, 39.3 ");
  EXPECT_EQ(typed.eye[1], 273);
  EXPECT_EQ(typed.target[0], 278);
  EXPECT_EQ(typed.fovy_degrees, 39.3);
  EXPECT_THROW(parse_camera("278,273,-800,278,273,0,0,1,0,1e999"), std::invalid_argument);
  EXPECT_THROW(parse_camera("278,273,-800,278,273,0,0,1,0,3x"), std::invalid_argument);
}

// The writers keep metadata strings as they are, newlines aside: what format_double wrote is what a
// reader of the file parses.
TEST(Metadata, PlyAndVdbCarryFormattedNumbersExactly) {
  const std::vector<std::pair<std::string, double>> numbers = {
      {"voxel_size", 1e-7}, {"max_edge", 0.1}, {"probe_clearance", 1.0 / 3.0}, {"clamp_radius", 0.2 * 1.7320508075688772},
      {"estimated_relative_error", 0.011763488348792837}, {"tiny", std::numeric_limits<double>::denorm_min()}};
  std::vector<std::pair<std::string, std::string>> meta = {{"paths", "18446744073709551615"}};
  for (const auto& [key, x] : numbers) meta.emplace_back(key, format_double(x));

  ShMesh mesh;
  mesh.order = 0;
  for (int v = 0; v < 3; ++v) {
    mesh.positions.push_back({float(v), 0.f, 0.f});
    mesh.normals.push_back({0.f, 0.f, 1.f});
    mesh.kinds.push_back(0);
    mesh.rel_errors.push_back(0.01f);
    for (int c = 0; c < 3; ++c) mesh.coeffs.push_back(1.f);
  }
  mesh.faces = {{0, 1, 2}};
  mesh.metadata = meta;
  const std::string ply = (temp_dir() / "numbers.ply").string();
  write_sh_ply(ply, mesh);
  const ShMesh mesh_back = read_sh_ply(ply);

  ShVolume vol;
  vol.order = 0;
  vol.voxel = 1.0 / 3.0;  // OpenVDB cannot hold 1e-7 (Metadata.VdbRefusesAVoxelOpenVdbCannotHold); the string can
  vol.coords = {{0, 0, 0}, {1, 0, 0}};
  vol.coeffs.assign(2 * 3, 1.f);
  vol.rel_errors = {0.01f, 0.02f};
  vol.offsets = {{0.f, 0.f, 0.f}, {0.f, 0.f, 0.f}};
  vol.moved = {0, 0};
  vol.metadata = meta;
  const std::string vdb = (temp_dir() / "numbers.vdb").string();
  write_sh_vdb(vdb, vol);
  const ShVolume vol_back = read_sh_vdb(vdb);

  EXPECT_EQ(bits(vol_back.voxel), bits(1.0 / 3.0));
  EXPECT_EQ(mesh_back.meta("paths"), "18446744073709551615");
  EXPECT_EQ(vol_back.meta("paths"), "18446744073709551615");
  for (const auto& [key, x] : numbers) {
    EXPECT_EQ(bits(read_back(mesh_back.meta(key))), bits(x)) << "PLY " << key << " = " << mesh_back.meta(key);
    EXPECT_EQ(bits(read_back(vol_back.meta(key))), bits(x)) << "VDB " << key << " = " << vol_back.meta(key);
  }
  fs::remove(ply);
  fs::remove(vdb);
}

// OpenVDB's transform refuses a scale whose cube is under 3e-15 with an ArithmeticError that named
// no file; the writer says which file, which voxel size and what to do, and leaves nothing behind.
TEST(Metadata, VdbRefusesAVoxelOpenVdbCannotHold) {
  ShVolume vol;
  vol.order = 0;
  vol.coords = {{0, 0, 0}};
  vol.coeffs.assign(3, 1.f);
  vol.rel_errors = {0.01f};
  vol.offsets = {{0.f, 0.f, 0.f}};
  vol.moved = {0};
  const fs::path path = temp_dir() / "tiny-voxel.vdb";
  for (double voxel : {1e-7, 0.0, -1.0}) {
    vol.voxel = voxel;
    fs::remove(path);
    try {
      write_sh_vdb(path.string(), vol);
      ADD_FAILURE() << "voxel " << voxel << " was written";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(path.string() + ": voxel size " + format_double(voxel) + " cannot be stored"), std::string::npos)
          << e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << "voxel " << voxel << ": not an InputError: " << e.what();
    }
    EXPECT_FALSE(fs::exists(path));
  }
  // The smallest voxels it can hold still round-trip exactly.
  vol.voxel = 2e-5;
  write_sh_vdb(path.string(), vol);
  EXPECT_EQ(bits(read_sh_vdb(path.string()).voxel), bits(2e-5));
  fs::remove(path);
}

// A real bake: every number shbake puts in the files' metadata equals, bit for bit, the one its JSON
// report gives (nlohmann::json writes the shortest round-trip form). A voxel and an edge of 1/3 have
// 16 significant digits; std::to_string wrote "0.333333".
TEST(Metadata, BakedFilesCarryTheBakesNumbersExactly) {
  const fs::path dir = temp_dir() / "bake";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path ply = dir / "f.ply", vdb = dir / "f.vdb", report = dir / "f.json", log = dir / "log.txt";
  const std::string third = "0.3333333333333333";
  const std::string command = std::string(SHBAKE_BINARY) + " " + test::source_dir() + "/scenes/furnace/furnace-050.obj --out " +
                              ply.string() + " --out " + vdb.string() + " --report " + report.string() + " --voxel " + third +
                              " --max-edge " + third + " --paths 64 --seed 3 --threads 2 --quiet";
  const test::CommandRun run = test::run_command(command, log);
  ASSERT_EQ(run.code, 0) << command << "\n" << run.output;
  std::ifstream in(report);
  const auto j = nlohmann::json::parse(in);
  const ShMesh mesh = read_sh_ply(ply.string());
  const ShVolume vol = read_sh_vdb(vdb.string());

  const auto expect_exact = [](const std::string& what, const std::string& text, double expected) {
    ASSERT_FALSE(text.empty()) << what << " is missing";
    EXPECT_EQ(bits(read_back(text)), bits(expected)) << what << " = '" << text << "', the bake's value " << format_double(expected);
  };
  expect_exact("PLY max_edge", mesh.meta("max_edge"), j["max_edge"].get<double>());
  expect_exact("PLY estimated_relative_error", mesh.meta("estimated_relative_error"), j["vertex_estimated_relative_error"].get<double>());
  expect_exact("VDB voxel_size", vol.meta("voxel_size"), j["probes"]["voxel"].get<double>());
  expect_exact("VDB probe_clearance", vol.meta("probe_clearance"), j["probes"]["clearance"].get<double>());
  expect_exact("VDB estimated_relative_error", vol.meta("estimated_relative_error"), j["probes"]["estimated_relative_error"].get<double>());
  // The transform's voxel size is the same double as the metadata's.
  EXPECT_EQ(bits(vol.voxel), bits(j["probes"]["voxel"].get<double>()));
  EXPECT_EQ(mesh.meta("paths"), std::to_string(j["paths"].get<uint64_t>()));
  fs::remove_all(dir);
}

}  // namespace shbake
