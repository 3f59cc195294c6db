// Farm partials, shbake merge and resume (run_bake.h, partial_file.h): a bake split any way gives the files of one bake.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "error.h"
#include "partial_file.h"
#include "run_bake.h"
#include "test_util.h"

namespace shbake {

namespace {

namespace fs = std::filesystem;
using test::source_dir;

/// A fresh directory for one test's files.
fs::path distributed_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("shbake-distributed-" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// The built-in box, vertices and probes at a coarse spacing, 64 batches of 8 paths: the adaptive
/// probes' pilots run too, so a partial that adapted differently would show.
BakeJob box_job(const fs::path& dir, const std::string& name) {
  BakeJob job;
  job.scene = source_dir() + "/scenes/cornell-box/cornell-box.obj";
  job.vertices = job.probes = true;
  job.probe.voxel = 100;
  job.params.paths = 512;
  job.params.seed = 5;
  job.params.threads = 2;
  job.ply_path = (dir / (name + ".ply")).string();
  job.vdb_path = (dir / (name + ".vdb")).string();
  return job;
}

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

/// The two outcomes hold the same files: the .ply byte for byte (metadata included), the volume
/// value for value (the .vdb's header has a fresh UUID in every file, so not its bytes).
void expect_same_files(const BakeOutcome& a, const BakeJob& ja, const BakeOutcome& b, const BakeJob& jb) {
  EXPECT_EQ(file_bytes(ja.ply_path), file_bytes(jb.ply_path));
  EXPECT_EQ(a.volume.coeffs, b.volume.coeffs);
  EXPECT_EQ(a.volume.rel_errors, b.volume.rel_errors);
  EXPECT_EQ(a.volume.metadata, b.volume.metadata);
  EXPECT_EQ(a.result.state.stats.limbs(), b.result.state.stats.limbs());
}

/// Partials of batches lo-hi of the job, written to dir/name.part.
std::string make_partial_file(const fs::path& dir, const std::string& name, uint64_t lo, uint64_t hi, int order = 2) {
  BakeJob job = box_job(dir, name);
  job.params.order = order;
  job.params.first_batch = lo;
  job.params.last_batch = hi;
  job.partial_path = (dir / (name + ".part")).string();
  run_bake(job);
  return job.partial_path;
}

}  // namespace

// Three partials of one bake's 64 batches, merged in a shuffled order (and with different thread
// counts), give the files of the one bake: the sums are exact integers (exact_statistics.h), so
// there is no tolerance.
TEST(Distributed, PartialsMergeIntoTheFilesOfOneBake) {
  const fs::path dir = distributed_dir("merge");
  const BakeJob whole = box_job(dir, "whole");
  const BakeOutcome one = run_bake(whole);
  ASSERT_EQ(one.result.stats.batches, 64u);
  const std::string a = make_partial_file(dir, "a", 0, 20), b = make_partial_file(dir, "b", 21, 40), c = make_partial_file(dir, "c", 41, 63);
  BakeJob merged = box_job(dir, "merged");
  merged.params.threads = 1;
  MergeReport report;
  const BakeOutcome m = merge_partials(merged, {c, a, b}, false, report);
  EXPECT_EQ(report.merged.to_string(), "0-63");
  EXPECT_TRUE(report.missing.empty());
  EXPECT_EQ(m.result.stats.counts.paths, one.result.stats.counts.paths);
  expect_same_files(one, whole, m, merged);
}

// What must not be added: overlapping batches, partials of another bake (another --order, another
// seed), a truncated or damaged file, and missing batches unless --allow-gaps says so. Each is
// refused with the file's name and what is wrong.
TEST(Distributed, MergeRefusesWhatDoesNotAddUp) {
  const fs::path dir = distributed_dir("refuse");
  const std::string a = make_partial_file(dir, "a", 0, 40), b = make_partial_file(dir, "b", 30, 63), c = make_partial_file(dir, "c", 41, 63);
  const std::string order3 = make_partial_file(dir, "order3", 41, 63, 3);
  BakeJob job = box_job(dir, "merged");
  MergeReport report;
  auto message = [&](const std::vector<std::string>& parts, bool gaps = false) {
    try {
      merge_partials(job, parts, gaps, report);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  EXPECT_NE(message({a, b}).find("overlap those of " + a + ": 30-40"), std::string::npos) << message({a, b});
  EXPECT_NE(message({a, order3}).find("--order: 3 in " + order3), std::string::npos) << message({a, order3});
  EXPECT_NE(message({a}).find("batches 41-63 of the plan's 64 are in no partial"), std::string::npos) << message({a});
  EXPECT_EQ(message({a}, true), "(accepted)");
  EXPECT_EQ(report.missing.to_string(), "41-63");
  EXPECT_FALSE(fs::exists(job.ply_path + ".tmp")) << "a refused merge leaves no file";
  // Truncated: the last 100 bytes gone.
  const std::string truncated = (dir / "truncated.part").string();
  fs::copy_file(c, truncated);
  fs::resize_file(truncated, fs::file_size(c) - 100);
  EXPECT_NE(message({a, truncated}).find(truncated + ": truncated"), std::string::npos) << message({a, truncated});
  // Damaged: one byte of the sums flipped.
  const std::string damaged = (dir / "damaged.part").string();
  fs::copy_file(c, damaged);
  {
    std::fstream f(damaged, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(-200, std::ios::end);
    f.put('\x5a');
  }
  EXPECT_NE(message({a, damaged}).find("closing hash"), std::string::npos) << message({a, damaged});
  // Another seed: the settings differ, and the message says which.
  BakeJob other = box_job(dir, "seed");
  other.params.seed = 6;
  other.partial_path = (dir / "seed.part").string();
  other.params.first_batch = 41;
  run_bake(other);
  EXPECT_NE(message({a, other.partial_path}).find("--seed: 6"), std::string::npos) << message({a, other.partial_path});
  // Another scene with the same settings: its geometry and points differ.
  BakeJob furnace = box_job(dir, "furnace");
  furnace.scene = source_dir() + "/scenes/furnace/furnace-050.obj";
  furnace.probe.voxel = 0.2;
  furnace.partial_path = (dir / "furnace.part").string();
  furnace.params.first_batch = 41;
  run_bake(furnace);
  const std::string scene_message = message({a, furnace.partial_path});
  EXPECT_NE(scene_message.find("the scene's geometry or materials differ"), std::string::npos) << scene_message;
}

// A bake stopped between batches (as Ctrl-C stops it) leaves a checkpoint; the same bake resumed
// from it gives the files of an uninterrupted bake, bit for bit. tests/distributed/ does the same
// with kill -9 through the command line.
TEST(Distributed, InterruptedAndResumedBakeEqualsAnUninterruptedOne) {
  const fs::path dir = distributed_dir("resume");
  const BakeJob whole = box_job(dir, "whole");
  const BakeOutcome one = run_bake(whole);
  BakeJob job = box_job(dir, "resumed");
  job.checkpoint_path = (dir / "state.part").string();
  job.params.checkpoint_every = 1e-3;
  BakeCallbacks cb;
  int reports = 0;
  cb.progress = [&](const BakeProgress& p) { return p.pilot_round != 0 || ++reports < 5; };  // stop after 5 windows
  const BakeOutcome stopped = run_bake(job, cb);
  ASSERT_TRUE(stopped.interrupted());
  ASSERT_FALSE(fs::exists(job.ply_path));
  const PartialFile state = read_partial(job.checkpoint_path);
  EXPECT_EQ(state.kind, "checkpoint");
  EXPECT_EQ(state.state.done.to_string(), "0-19") << "5 windows of 4 batches (2 threads)";
  job.resume_path = job.checkpoint_path;
  job.checkpoint_path.clear();
  const BakeOutcome resumed = run_bake(job);
  EXPECT_EQ(resumed.result.stats.batches, 64u);
  expect_same_files(one, whole, resumed, job);
  // A checkpoint of another bake is refused.
  BakeJob other = box_job(dir, "other");
  other.params.order = 3;
  other.resume_path = state.kind.empty() ? "" : (dir / "state.part").string();
  try {
    run_bake(other);
    ADD_FAILURE() << "resumed another bake's checkpoint";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not a checkpoint of this bake: --order: 2"), std::string::npos) << e.what();
  }
}

}  // namespace shbake
