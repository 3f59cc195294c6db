// describe_bake_file (shbake info): what it reads from baked files, as fields, text and JSON, and how it refuses bad ones.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>  // getpid: a folder per test process, so that ctest -j runs do not collide

#include <nlohmann/json.hpp>

#include "bake_info.h"
#include "error.h"
#include "number_format.h"
#include "sh_ply.h"
#include "sh_vdb.h"
#include "test_util.h"

namespace shbake {

namespace {

namespace fs = std::filesystem;

/// A fresh folder named by the test and the process.
fs::path scratch_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = fs::temp_directory_path() / ("shbake-bake-info-" + std::string(info->name()) + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

/// A short bake: order 2, 2000 paths, seed 3.
BakeParams short_bake_params() {
  BakeParams params;
  params.order = 2;
  params.paths = 2000;
  params.seed = 3;
  return params;
}

/// What describe_bake_file says about `path`: the InputError's message, or what else happened.
std::string refusal(const std::string& path) {
  try {
    describe_bake_file(path);
    return "(accepted)";
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("(not an InputError: ") + e.what() + ")";
  }
}

/// The line of `text` that starts with `name` followed by a space, or "".
std::string line_of(const std::string& text, const std::string& name) {
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (line.compare(0, name.size() + 1, name + " ") == 0) return line;
  return "";
}

/// `name` padded to `column`, then `value`: a line of format_bake_info_text.
std::string aligned_line(const std::string& name, size_t column, const std::string& value) {
  return name + std::string(column > name.size() ? column - name.size() : 1, ' ') + value;
}

/// The malformed battery's .ply and .vdb files with the message their reader gives (tests/malformed/EXPECTED.tsv).
std::vector<std::pair<std::string, std::string>> battery_sh_files() {
  const fs::path dir = fs::path(test::source_dir()) / "tests" / "malformed";
  std::ifstream in(dir / "EXPECTED.tsv");
  EXPECT_TRUE(in) << "cannot open the battery's EXPECTED.tsv";
  std::vector<std::pair<std::string, std::string>> files;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> fields;
    std::istringstream ls(line);
    for (std::string f; std::getline(ls, f, '\t');) fields.push_back(f);
    if (fields.size() == 3 && (fields[1] == "ply" || fields[1] == "vdb")) files.emplace_back((dir / fields[0]).string(), fields[2]);
  }
  return files;
}

}  // namespace

// The furnace baked by the shbake binary (vertices and probes from the same paths):
// describe_bake_file reads back what the bake wrote, field for field as the readers see it.
TEST(BakeInfo, DescribesABakedFurnacesVerticesAndProbes) {
  const fs::path dir = scratch_dir();
  const std::string scene = test::source_dir() + "/scenes/furnace/furnace-050.obj";
  const std::string ply = (dir / "furnace.ply").string(), vdb = (dir / "furnace.vdb").string();
  const std::string bake = std::string(SHBAKE_BINARY) + " " + scene + " --out " + ply + " --out " + vdb +
                           " --max-edge 0.25 --voxel 0.2 --order 2 --paths 2000 --seed 3 --quiet";
  const test::CommandRun run = test::run_command(bake, dir / "log.txt");
  ASSERT_EQ(run.code, 0) << bake << "\n" << run.output;
  const ShMesh mesh = read_sh_ply(ply);
  const ShVolume volume = read_sh_vdb(vdb);

  const BakeFileInfo v = describe_bake_file(ply);
  EXPECT_EQ(v.path, ply);
  EXPECT_EQ(v.kind, BakeFileKind::Vertices);
  EXPECT_EQ(v.file_bytes, fs::file_size(ply));
  EXPECT_EQ(v.sh_order, 2);
  EXPECT_EQ(v.coefficients, 9);
  EXPECT_EQ(v.sh_function, "outgoing radiance");
  EXPECT_EQ(v.sh_basis, kShBasisSentence);
  ASSERT_TRUE(v.units.has_value());
  EXPECT_EQ(*v.units, mesh.meta("units"));
  EXPECT_EQ(v.scene, scene);
  ASSERT_TRUE(v.paths.has_value());
  EXPECT_GE(*v.paths, 2000u) << "--paths 2000, rounded up to whole batches";
  EXPECT_EQ(std::to_string(*v.paths), mesh.meta("paths"));
  ASSERT_TRUE(v.estimated_relative_error.has_value());
  EXPECT_EQ(format_double(*v.estimated_relative_error), mesh.meta("estimated_relative_error")) << "read back bit for bit";
  EXPECT_GT(*v.estimated_relative_error, 0.0);
  EXPECT_EQ(v.vertices, 246u) << "the unit cube at max edge 0.25";
  EXPECT_EQ(v.vertices, mesh.vertex_count());
  EXPECT_EQ(v.back_copies, 0u) << "nothing reaches the outside of a closed furnace";
  EXPECT_EQ(v.mirror_vertices, 0u);
  EXPECT_EQ(v.faces, mesh.faces.size());
  for (const auto& [key, value] : v.settings) {
    EXPECT_NE(key, "paths") << "a named field is not a setting";
    EXPECT_EQ(value, mesh.meta(key)) << key;
  }
  EXPECT_NE(std::find(v.settings.begin(), v.settings.end(), std::pair<std::string, std::string>{"max_edge", "0.25"}), v.settings.end());
  EXPECT_NE(std::find(v.settings.begin(), v.settings.end(), std::pair<std::string, std::string>{"estimator", "local"}), v.settings.end());

  const BakeFileInfo p = describe_bake_file(vdb);
  EXPECT_EQ(p.kind, BakeFileKind::Probes);
  EXPECT_EQ(p.file_bytes, fs::file_size(vdb));
  EXPECT_EQ(p.sh_order, 2);
  EXPECT_EQ(p.sh_function, "incident radiance");
  EXPECT_EQ(p.scene, scene);
  EXPECT_EQ(p.paths, v.paths) << "the same light paths";
  ASSERT_TRUE(p.estimated_relative_error.has_value());
  EXPECT_EQ(format_double(*p.estimated_relative_error), volume.meta("estimated_relative_error"));
  EXPECT_EQ(p.probes, 216u) << "6 x 6 x 6 voxel centres at spacing 0.2, from 0 to 1";
  EXPECT_EQ(p.probes, volume.probe_count());
  EXPECT_EQ(p.moved_probes, 216u - 64u) << "every centre on a wall is moved off it; the 4 x 4 x 4 inside stay";
  EXPECT_EQ(p.moved_probes, size_t(std::count(volume.moved.begin(), volume.moved.end(), uint8_t(1))));
  EXPECT_NEAR(p.voxel_size, 0.2, 1e-12);
  EXPECT_NE(std::find(p.settings.begin(), p.settings.end(), std::pair<std::string, std::string>{"voxel_size", "0.2"}), p.settings.end());

  // The text: one line per field, every value in the column after the longest name.
  const std::string text = format_bake_info_text(v);
  const std::string first = text.substr(0, text.find('\n'));
  const size_t column = first.find(ply);
  ASSERT_NE(column, std::string::npos) << text;
  EXPECT_EQ(first, aligned_line("file", column, ply));
  EXPECT_EQ(line_of(text, "kind"), aligned_line("kind", column, "vertices (PLY)")) << text;
  EXPECT_EQ(line_of(text, "sh_order"), aligned_line("sh_order", column, "2 (9 coefficients per channel)")) << text;
  EXPECT_EQ(line_of(text, "paths"), aligned_line("paths", column, mesh.meta("paths"))) << text;
  EXPECT_EQ(line_of(text, "estimated_relative_error"), aligned_line("estimated_relative_error", column, mesh.meta("estimated_relative_error")));
  EXPECT_EQ(line_of(text, "vertices"),
            aligned_line("vertices", column, std::to_string(v.vertices) + " (0 back copies, 0 mirror)")) << text;
  EXPECT_EQ(line_of(text, "  max_edge"), aligned_line("  max_edge", column, "0.25")) << text;
  const std::string probe_text = format_bake_info_text(p);
  std::printf("%s%s", text.c_str(), probe_text.c_str());
  EXPECT_NE(probe_text.find("probes (VDB)"), std::string::npos) << probe_text;
  EXPECT_NE(probe_text.find(std::to_string(p.probes) + " active voxels"), std::string::npos) << probe_text;

  // The JSON: the same fields, and it survives a dump and a parse.
  const nlohmann::json j = nlohmann::json::parse(bake_info_json(v).dump());
  EXPECT_EQ(j["kind"], "vertices");
  EXPECT_EQ(j["file_bytes"], v.file_bytes);
  EXPECT_EQ(j["sh_order"], 2);
  EXPECT_EQ(j["paths"], *v.paths);
  EXPECT_EQ(j["estimated_relative_error"].get<double>(), *v.estimated_relative_error);
  EXPECT_EQ(j["scene"], scene);
  EXPECT_EQ(j["vertices"], v.vertices);
  EXPECT_EQ(j["back_copies"], 0);
  EXPECT_EQ(j["faces"], v.faces);
  EXPECT_EQ(j["settings"]["max_edge"], "0.25");
  EXPECT_FALSE(j.contains("probes"));
  const nlohmann::json jp = bake_info_json(p);
  EXPECT_EQ(jp["kind"], "probes");
  EXPECT_EQ(jp["probes"], p.probes);
  EXPECT_EQ(jp["moved_probes"], p.moved_probes);
  EXPECT_EQ(jp["settings"]["voxel_size"], "0.2");
  EXPECT_FALSE(jp.contains("vertices"));
  if (!HasFailure()) fs::remove_all(dir);  // kept for a look when a check failed
}

// A card in the middle of the furnace receives light on both sides, so its four vertices are
// written twice; describe_bake_file counts the copies the bake made.
TEST(BakeInfo, CountsTheBackCopiesOfACardLitFromBothSides) {
  const fs::path dir = scratch_dir();
  const fs::path furnace = fs::path(test::source_dir()) / "scenes" / "furnace";
  fs::copy_file(furnace / "furnace-050.obj", dir / "furnace-050.obj");
  fs::copy_file(furnace / "furnace-050.mtl", dir / "furnace-050.mtl");
  std::ofstream(dir / "furnace-050.mtl", std::ios::app) << "newmtl card\nKd 0.5 0.5 0.5\n";
  std::ofstream(dir / "furnace-050.obj", std::ios::app)
      << "usemtl card\nv 0.5 0.25 0.25\nv 0.5 0.75 0.25\nv 0.5 0.75 0.75\nv 0.5 0.25 0.75\nf 25 26 27 28\n";
  const test::BakedScene b = test::bake_file((dir / "furnace-050.obj").string(), 0.0, short_bake_params());
  const size_t copies = b.mesh.vertex_count() - b.points->surface_count;
  ASSERT_EQ(copies, 4u) << "the card's four vertices, once per side";
  const std::string ply = (dir / "card.ply").string();
  write_sh_ply(ply, b.mesh);
  const BakeFileInfo info = describe_bake_file(ply);
  EXPECT_EQ(info.vertices, b.mesh.vertex_count());
  EXPECT_EQ(info.back_copies, copies);
  EXPECT_NE(format_bake_info_text(info).find("(4 back copies, 0 mirror)"), std::string::npos) << format_bake_info_text(info);
  if (!HasFailure()) fs::remove_all(dir);  // kept for a look when a check failed
}

// Bad files: the readers' InputError with their message (every .ply and .vdb of the malformed
// battery), and describe_bake_file's own for what the readers do not see.
TEST(BakeInfo, BadFilesThrowAnInputErrorNamingTheFile) {
  const fs::path dir = scratch_dir();
  const auto battery = battery_sh_files();
  EXPECT_GE(battery.size(), 30u) << "the battery's .ply and .vdb files";
  for (const auto& [path, message] : battery) EXPECT_NE(refusal(path).find(message), std::string::npos) << path << ": " << refusal(path);

  const std::string missing = (dir / "missing.vdb").string();
  EXPECT_EQ(refusal(missing), missing + ": cannot open file");
  const std::string obj = test::source_dir() + "/scenes/furnace/furnace-050.obj";
  EXPECT_EQ(refusal(obj), obj + ": expected a .ply (vertices) or .vdb (probes) file");
  fs::create_directories(dir / "folder.ply");
  EXPECT_EQ(refusal((dir / "folder.ply").string()), (dir / "folder.ply").string() + ": is a directory, not a baked file");

  // Metadata numbers that are not numbers.
  ShMesh mesh;
  mesh.order = 0;
  mesh.positions = {{0.f, 0.f, 0.f}};
  mesh.normals = {{0.f, 0.f, 1.f}};
  mesh.coeffs = {1.f, 1.f, 1.f};
  mesh.kinds = {0};
  mesh.rel_errors = {0.01f};
  const std::string bad = (dir / "bad.ply").string();
  mesh.metadata = {{"paths", "many"}};
  write_sh_ply(bad, mesh);
  EXPECT_EQ(refusal(bad), bad + ": metadata paths is 'many', expected a whole number");
  mesh.metadata = {{"paths", "-3"}};
  write_sh_ply(bad, mesh);
  EXPECT_EQ(refusal(bad), bad + ": metadata paths is '-3', expected a whole number");
  mesh.metadata = {{"estimated_relative_error", "low"}};
  write_sh_ply(bad, mesh);
  EXPECT_EQ(refusal(bad), bad + ": metadata estimated_relative_error is 'low', expected a number");
  // Without the metadata the file is still described, the missing fields empty.
  mesh.metadata = {{"made_by", "hand"}};
  write_sh_ply(bad, mesh);
  const BakeFileInfo info = describe_bake_file(bad);
  EXPECT_FALSE(info.paths.has_value());
  EXPECT_FALSE(info.scene.has_value());
  EXPECT_EQ(info.vertices, 1u);
  EXPECT_TRUE(bake_info_json(info)["paths"].is_null());
  EXPECT_EQ(bake_info_json(info)["settings"]["made_by"], "hand");
  EXPECT_NE(format_bake_info_text(info).find("(absent)"), std::string::npos);
  if (!HasFailure()) fs::remove_all(dir);  // kept for a look when a check failed
}

}  // namespace shbake
