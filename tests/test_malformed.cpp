// The malformed-file battery: every file in tests/malformed/ is refused by its reader and its command with the message EXPECTED.tsv gives.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "error.h"
#include "gltf_scene.h"
#include "lights.h"
#include "scene.h"
#include "sh_ply.h"
#include "sh_vdb.h"
#include "test_util.h"

#include <unistd.h>  // getpid: a folder per test process, so that ctest -j runs do not collide

namespace shbake {

namespace {

namespace fs = std::filesystem;

struct Case {
  std::string file, reader, expect;
  long line;
};

fs::path battery_dir() { return fs::path(test::source_dir()) / "tests" / "malformed"; }

/// Reads EXPECTED.tsv; a line that is not three tab-separated fields fails the test.
std::vector<Case> read_manifest() {
  std::ifstream in(battery_dir() / "EXPECTED.tsv");
  EXPECT_TRUE(in) << "cannot open " << (battery_dir() / "EXPECTED.tsv");
  std::vector<Case> cases;
  std::string line;
  long n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#') continue;
    const size_t a = line.find('\t'), b = a == std::string::npos ? a : line.find('\t', a + 1);
    if (b == std::string::npos || line.find('\t', b + 1) != std::string::npos) {
      ADD_FAILURE() << "EXPECTED.tsv:" << n << ": expected 3 tab-separated fields: " << line;
      continue;
    }
    cases.push_back({line.substr(0, a), line.substr(a + 1, b - a - 1), line.substr(b + 1), n});
  }
  return cases;
}

/// What the in-process reader says: the InputError's message, or a description of what went wrong.
std::string reader_error(const Case& c, const std::string& path) {
  try {
    if (c.reader == "scene") {
      const SceneFile file = load_scene_file(path);
      const LightSet lights(file.scene, file.lights);  // a scene with no light is refused here
    }
    else if (c.reader == "ply") read_sh_ply(path);
    else if (c.reader == "vdb") read_sh_vdb(path);
    else return "(unknown reader '" + c.reader + "')";
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("(not an InputError: ") + e.what() + ")";
  }
  return "(accepted)";
}


}  // namespace

TEST(Malformed, EveryFileIsListedAndEveryListedFileExists) {
  const std::vector<Case> cases = read_manifest();
  ASSERT_GE(cases.size(), 40u) << "the battery shrank";
  std::set<std::string> listed;
  for (const Case& c : cases) {
    EXPECT_TRUE(listed.insert(c.file).second) << "listed twice: " << c.file;
    EXPECT_TRUE(fs::exists(battery_dir() / c.file)) << "EXPECTED.tsv:" << c.line << ": no file " << c.file;
  }
  for (const auto& entry : fs::directory_iterator(battery_dir())) {
    const std::string ext = entry.path().extension().string();
    if (ext == ".obj" || ext == ".ply" || ext == ".vdb" || ext == ".gltf" || ext == ".glb")
      {
        EXPECT_TRUE(listed.count(entry.path().filename().string())) << entry.path().filename() << " has no expected message";
      }
  }
}

TEST(Malformed, ReadersRefuseEachFileWithItsMessage) {
  for (const Case& c : read_manifest()) {
    const std::string path = (battery_dir() / c.file).string();
    const std::string message = reader_error(c, path);
    EXPECT_NE(message.find(c.expect), std::string::npos) << c.file << " (EXPECTED.tsv:" << c.line << ")\n  expected: " << c.expect
                                                         << "\n  got:      " << message;
    // The message names a file of the case (the OBJ or its MTL).
    const std::string stem = fs::path(c.file).stem().string();
    EXPECT_NE(message.find(stem), std::string::npos) << c.file << ": the message does not name the file: " << message;
  }
}

TEST(Malformed, CommandsExitNonZeroWithTheMessageAndWriteNothing) {
  const fs::path dir = test::scratch_dir("shbake-malformed-tests");
  for (const Case& c : read_manifest()) {
    fs::remove_all(dir);
    fs::create_directories(dir / "out");
    const std::string path = (battery_dir() / c.file).string();
    std::string command;
    if (c.reader == "scene") command = std::string(SHBAKE_BINARY) + " " + path + " --out " + (dir / "out" / "o.ply").string() + " --paths 10 --quiet";
    else command = std::string(SHDERING_BINARY) + " " + path + " " + (dir / "out" / ("o." + c.reader)).string() + " --quiet";
    const test::CommandRun r = test::run_command(command, dir / "log.txt");
    ASSERT_NE(r.code, -1) << c.file << ": the command died of a signal: " << r.output;
    EXPECT_EQ(r.code, 1) << c.file << ": " << r.output;
    EXPECT_NE(r.output.find("error: "), std::string::npos) << c.file << ": " << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.file << "\n  expected: " << c.expect << "\n  got:      " << r.output;
    EXPECT_TRUE(fs::is_empty(dir / "out")) << c.file << ": the command left a file behind";
  }
}

}  // namespace shbake
