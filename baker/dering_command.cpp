// The dering command: reads a baked .ply or .vdb, deringes every point, writes it atomically and prints what changed. See dering_command.h.
#include "dering_command.h"

#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>

#include <CLI/CLI.hpp>

#include "error.h"
#include "sh_ply.h"
#include "sh_vdb.h"

namespace shbake {

namespace {

void print_stats(const char* program, const DeringStats& s, double total_seconds) {
  std::printf("%s: %zu points, %zu changed (%zu channels), %zu not converged\n", program, s.points, s.points_changed, s.channels_changed,
              s.not_converged);
  std::printf("%s: worst radiance on the %zu constraint directions: %.6g before, %.6g after\n", program, s.directions, s.worst_before,
              s.worst_after);
  if (s.check_directions)
    std::printf("%s: worst radiance on %zu independent random directions: %.6g before, %.6g after; relative to the "
                "point's peak: %.3g before, %.3g after\n",
                program, s.check_directions, s.worst_before_check, s.worst_after_check, s.worst_relative_before_check,
                s.worst_relative_after_check);
  std::printf("%s: L2 change per point: mean %.6g over all points, %.6g over the changed ones (%.3g%% of their norm), max %.6g\n",
              program, s.mean_l2_change, s.mean_l2_change_changed, 100 * s.mean_relative_l2_change_changed, s.max_l2_change);
  std::printf("%s: deringing took %.3f s (%.1f points/s), %.3f s in all; max KKT residual %.2g\n", program, s.seconds,
              s.seconds > 0 ? s.points / s.seconds : 0.0, total_seconds, s.max_kkt_residual);
}

/// Deringes one file's points in place and notes it in its metadata. ShMesh and ShVolume hold the
/// same interleaved coefficients (coeffs[(p * (L+1)^2 + k) * 3 + c]).
template <typename ShFile>
DeringStats dering_file(const std::string& in_path, ShFile& file, size_t points, const DeringParams& params) {
  if (file.order > kMaxDeringOrder)
    throw InputError(in_path, "sh_order " + std::to_string(file.order) + ": deringing supports orders up to " +
                                  std::to_string(kMaxDeringOrder));
  const DeringStats stats = dering_points(file.order, file.coeffs, points, params);
  file.metadata.emplace_back("sh_dering", dering_note(stats));
  return stats;
}

/// Reads IN, deringes it and writes OUT, of IN's kind (.ply when `ply`, else .vdb).
DeringStats dering_and_write(const DeringCommandOptions& o, bool ply) {
  if (ply) {
    ShMesh mesh = read_sh_ply(o.in_path);
    const DeringStats stats = dering_file(o.in_path, mesh, mesh.vertex_count(), o.params);
    // TextureFile names are relative to the file's folder: the same images from OUT's.
    namespace fs = std::filesystem;
    const fs::path in_dir = fs::absolute(o.in_path).parent_path(), out_dir = fs::absolute(o.out_path).parent_path();
    if (in_dir != out_dir)
      for (std::string& t : mesh.texture_files)
        if (!fs::path(t).is_absolute()) {
          std::error_code ec;
          const fs::path rel = fs::relative(in_dir / t, out_dir, ec);
          t = ec || rel.empty() ? (in_dir / t).lexically_normal().string() : rel.generic_string();
        }
    write_sh_ply(o.out_path, mesh, mesh.layout);
    return stats;
  }
  ShVolume volume = read_sh_vdb(o.in_path);
  const DeringStats stats = dering_file(o.in_path, volume, volume.probe_count(), o.params);
  write_sh_vdb(o.out_path, volume);
  return stats;
}

}  // namespace

void add_dering_options(CLI::App& app, DeringCommandOptions& o) {
  app.add_option("in", o.in_path, "Baked file (.ply vertices or .vdb probes)")->required();
  app.add_option("out", o.out_path, "Output file, of the same kind")->required();
  app.add_option("--directions-per-coefficient", o.params.directions_per_coefficient,
                 "Constraint directions per SH coefficient ((L+1)^2 of them)")
      ->check(CLI::Range(1.0, 64.0))
      ->capture_default_str();
  app.add_option("--threads", o.params.threads, "Worker threads (0: all cores)")->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_flag("--quiet,-q", o.quiet, "No summary");
}

int run_dering_command(const DeringCommandOptions& o) {
  const char* program = o.program.c_str();
  const bool ply = o.in_path.ends_with(".ply"), vdb = o.in_path.ends_with(".vdb");
  if (!ply && !vdb) {
    std::fprintf(stderr, "%s: %s: expected a .ply or .vdb file\n", program, o.in_path.c_str());
    return 2;
  }
  if (!o.out_path.ends_with(ply ? ".ply" : ".vdb")) {
    std::fprintf(stderr, "%s: %s: the output must be a %s like the input\n", program, o.out_path.c_str(), ply ? ".ply" : ".vdb");
    return 2;
  }
  try {
    const auto t0 = std::chrono::steady_clock::now();
    const DeringStats stats = dering_and_write(o, ply);
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!o.quiet) print_stats(program, stats, total);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", program, e.what());
    return 1;
  }
}

int dering_main(int argc, char** argv) {
  CLI::App app{std::string("shdering: ") + kDeringCommandDescription};
  DeringCommandOptions options;
  add_dering_options(app, options);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return run_dering_command(options);
}

}  // namespace shbake
