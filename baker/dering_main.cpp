// shdering: reads a baked .ply or .vdb, makes every point's radiance non-negative with the smallest L2 change, writes it atomically.
#include <chrono>
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "error.h"
#include "sh_dering.h"
#include "sh_ply.h"
#include "sh_vdb.h"

using namespace shbake;

namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

void print_stats(const DeringStats& s, double total_seconds) {
  std::printf("shdering: %zu points, %zu changed (%zu channels), %zu not converged\n", s.points, s.points_changed, s.channels_changed,
              s.not_converged);
  std::printf("shdering: worst radiance on the %zu constraint directions: %.6g before, %.6g after\n", s.directions, s.worst_before,
              s.worst_after);
  if (s.check_directions)
    std::printf("shdering: worst radiance on %zu independent random directions: %.6g before, %.6g after; relative to the "
                "point's peak: %.3g before, %.3g after\n",
                s.check_directions, s.worst_before_check, s.worst_after_check, s.worst_relative_before_check,
                s.worst_relative_after_check);
  std::printf("shdering: L2 change per point: mean %.6g over all points, %.6g over the changed ones (%.3g%% of their norm), max %.6g\n",
              s.mean_l2_change, s.mean_l2_change_changed, 100 * s.mean_relative_l2_change_changed, s.max_l2_change);
  std::printf("shdering: deringing took %.3f s (%.1f points/s), %.3f s in all; max KKT residual %.2g\n", s.seconds,
              s.seconds > 0 ? s.points / s.seconds : 0.0, total_seconds, s.max_kkt_residual);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"shdering: makes the SH radiance of every point of a baked .ply or .vdb non-negative, with the smallest\n"
               "L2 change of its coefficients (Sloan 2017; docs/DERINGING.md). Writes OUT atomically."};
  std::string in_path, out_path;
  DeringParams params;
  bool quiet = false;
  app.add_option("in", in_path, "Baked file (.ply vertices or .vdb probes)")->required();
  app.add_option("out", out_path, "Output file, of the same kind")->required();
  app.add_option("--directions-per-coefficient", params.directions_per_coefficient,
                 "Constraint directions per SH coefficient ((L+1)^2 of them)")
      ->check(CLI::Range(1.0, 64.0))
      ->capture_default_str();
  app.add_option("--threads", params.threads, "Worker threads (0: all cores)")->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_flag("--quiet,-q", quiet, "No summary");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  const bool ply = ends_with(in_path, ".ply"), vdb = ends_with(in_path, ".vdb");
  if (!ply && !vdb) {
    std::fprintf(stderr, "shdering: %s: expected a .ply or .vdb file\n", in_path.c_str());
    return 2;
  }
  if (!ends_with(out_path, ply ? ".ply" : ".vdb")) {
    std::fprintf(stderr, "shdering: %s: the output must be a %s like the input\n", out_path.c_str(), ply ? ".ply" : ".vdb");
    return 2;
  }
  try {
    const auto t0 = std::chrono::steady_clock::now();
    DeringStats stats;
    // Both files hold the same interleaved coefficients (coeffs[(p * (L+1)^2 + k) * 3 + c]).
    auto dering_file = [&](auto& file, size_t points) {
      if (file.order > kMaxDeringOrder)
        throw InputError(in_path, "sh_order " + std::to_string(file.order) + ": deringing supports orders up to " +
                                      std::to_string(kMaxDeringOrder));
      stats = dering_points(file.order, file.coeffs, points, params);
      file.metadata.emplace_back("sh_dering", dering_note(stats));
    };
    if (ply) {
      ShMesh mesh = read_sh_ply(in_path);
      dering_file(mesh, mesh.vertex_count());
      write_sh_ply(out_path, mesh);
    } else {
      ShVolume volume = read_sh_vdb(in_path);
      dering_file(volume, volume.probe_count());
      write_sh_vdb(out_path, volume);
    }
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!quiet) print_stats(stats, total);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "shdering: error: %s\n", e.what());
    return 1;
  }
}
