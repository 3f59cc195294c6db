// Helpers shared by the end-to-end tests: bake a scene file in-process, locate ../shared.
#pragma once

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <memory>
#include <string>
#include <vector>

#include <set>

#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "run_bake.h"
#include "test_constants.h"

namespace shbake::test {

/// A scratch folder of this test process, TMPDIR/NAME-PID, made on the first call. It is removed
/// when the process exits if every test passed, and kept for a look otherwise (ctest runs each
/// test in a process of its own, so folders left behind would pile up run after run).
inline std::filesystem::path scratch_dir(const std::string& name) {
  struct Made {
    std::vector<std::filesystem::path> dirs;
    ~Made() {
      if (!::testing::UnitTest::GetInstance()->Passed()) return;
      for (const auto& d : dirs) {
        std::error_code ec;
        std::filesystem::remove_all(d, ec);
      }
    }
  };
  static Made made;
  const std::filesystem::path d = std::filesystem::temp_directory_path() / (name + "-" + std::to_string(::getpid()));
  if (std::filesystem::create_directories(d)) made.dirs.push_back(d);
  return d;
}

/// A bake and everything it was made from (run_bake.h).
using BakedScene = BakeOutcome;

/// An empty folder of the system's temporary directory, named after the test group, the case and
/// this process (so that parallel test processes do not meet).
inline std::filesystem::path fresh_dir(const std::string& group, const std::string& name) {
  const std::filesystem::path d = std::filesystem::temp_directory_path() / ("shbake-" + group + "-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

/// The probes above the middle of a 10 x 10 ground at y = 0 centred on the origin (|x|, |z| <= 3,
/// 0.5 < y < 2.5): away from its edges and from the probe grid's top and bottom, where the tests
/// of a ground under a sky or a sun compare against quadrature.
inline std::vector<uint32_t> probes_over_ground_middle(const SamplePoints& pts) {
  std::vector<uint32_t> use;
  for (uint32_t i = pts.surface_count; i < pts.size(); ++i) {
    const Vec3& p = pts.sample_position[i];
    if (std::abs(p.x) <= 3 && std::abs(p.z) <= 3 && p.y > 0.5 && p.y < 2.5) use.push_back(i);
  }
  return use;
}

/// The bake parameters most tests use: order 2, a path budget, a seed and an estimator.
inline BakeParams bake_params(uint64_t paths, EstimatorKind kind, uint64_t seed) {
  BakeParams p;
  p.order = 2;
  p.paths = paths;
  p.seed = seed;
  p.estimator = kind;
  return p;
}

/// What to bake: vertices, probes (voxel > 0), or both.
struct BakeSpec {
  double max_edge = 0;
  bool vertices = true;
  double voxel = 0;
  double clearance_fraction = ProbeParams{}.clearance_fraction;
  /// The plain allocation of gathers (KernelParams's default) unless a test asks for the adaptive
  /// one (kAdaptiveGatherBoost).
  double max_gather_boost = KernelParams{}.max_gather_boost;
  /// Boxes to place probes in (ProbeParams::regions; empty: the whole scene).
  std::vector<Bounds> probe_regions;
  int probe_levels = 1;  // ProbeParams::levels
  /// References to measure the true error against (reference.h), e.g. "uniform:2".
  std::vector<std::string> references;
};

/// Bakes in-process through the pipeline the command line uses, writing no file.
inline BakedScene bake_file(const std::string& path, const BakeSpec& spec, const BakeParams& params) {
  BakeJob job;
  job.scene = path;
  job.max_edge = spec.max_edge;
  job.vertices = spec.vertices;
  job.probes = spec.voxel > 0;
  job.probe.voxel = spec.voxel;
  job.probe.clearance_fraction = spec.clearance_fraction;
  job.probe.regions = spec.probe_regions;
  job.probe.levels = spec.probe_levels;
  job.params = params;
  job.params.kernel.max_gather_boost = spec.max_gather_boost;
  job.references = spec.references;
  return run_bake(job);
}

inline BakedScene bake_file(const std::string& path, double max_edge, const BakeParams& params) {
  BakeSpec spec;
  spec.max_edge = max_edge;
  return bake_file(path, spec, params);
}

inline std::string source_dir() { return SHBAKE_SOURCE_DIR; }

/// What a command printed (stdout and stderr together) and its exit status (-1 if it did not exit).
struct CommandRun {
  int code;
  std::string output;
};

/// Runs `command` through the shell, its output into `log` (a path of the test's own), as a user
/// would run it: the one runner of the tests that drive shbake, shdering and shview.
inline CommandRun run_command(const std::string& command, const std::filesystem::path& log) {
  const int status = std::system((command + " > " + log.string() + " 2>&1").c_str());
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ss.str()};
}
/// ../shared beside the checkout, or "" when it is absent (tests that need it skip).
inline std::string shared_dir() {
  const std::filesystem::path p = std::filesystem::path(SHBAKE_SOURCE_DIR) / ".." / "shared";
  return std::filesystem::exists(p) ? p.lexically_normal().string() : std::string();
}

/// The Student t quantile matching a normal quantile z at `dof` degrees of freedom (Cornish-Fisher
/// expansion, Abramowitz and Stegun 26.7.5, to the 1/dof^2 term): a standard error from n batch means
/// has n - 1 degrees of freedom, and its heavier tail needs the wider bound.
inline double student_bound(double z, double dof) {
  const double z3 = z * z * z, z5 = z3 * z * z;
  return z + (z3 + z) / (4 * dof) + (5 * z5 + 16 * z3 + 3 * z) / (96 * dof * dof);
}

/// Two-sided z value for a family of `count` comparisons at overall false-alarm rate alpha
/// (Sidak: per-test rate 1 - (1 - alpha)^(1/count)), by bisection on the normal tail.
inline double sidak_z(double alpha, size_t count) {
  const double per_test = 1.0 - std::pow(1.0 - alpha, 1.0 / double(count));
  double lo = 0, hi = 40;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (std::erfc(mid / std::sqrt(2.0)) > per_test ? lo : hi) = mid;
  }
  return hi;
}

/// Every key of a JSON report as parent.key (and parent[].key inside arrays of objects), the
/// objects themselves left out: what docs/REPORT.md must list.
inline void json_key_paths(const nlohmann::json& j, const std::string& prefix, std::set<std::string>& out) {
  if (j.is_object()) {
    for (const auto& [k, v] : j.items()) {
      const std::string path = prefix.empty() ? k : prefix + "." + k;
      if (!v.is_object() && !(v.is_array() && !v.empty() && v.front().is_object())) out.insert(path);
      json_key_paths(v, path, out);
    }
  } else if (j.is_array()) {
    for (const auto& v : j) json_key_paths(v, prefix + "[]", out);
  }
}

}  // namespace shbake::test
