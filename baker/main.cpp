// shbake: the command line. Parses, loads, bakes, writes; every error ends here with a message and a non-zero exit.
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "atomic_file.h"
#include "bake.h"
#include "error.h"
#include "number_format.h"
#include "progress_bar.h"
#include "probe_grid.h"
#include "reference.h"
#include "sh.h"
#include "sh_dering.h"
#include "sh_vdb.h"

using namespace shbake;

namespace {

std::atomic<bool> g_interrupted{false};
void on_signal(int) { g_interrupted = true; }

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

void write_report(const std::string& path, const nlohmann::json& report) {
  AtomicFile file(path);
  file.stream() << report.dump(2) << "\n";
  file.commit();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"shbake: bakes the global illumination of an OBJ scene into spherical-harmonic coefficients of radiance,\n"
               "by Monte Carlo local estimates from light paths (see README.md)."};
  std::string scene_path, report_path, estimator_name = "local";
  std::vector<std::string> outs, reference_specs;
  BakeParams params;
  ProbeParams probe_params;
  double max_edge = 0;
  bool quiet = false, no_compress = false, dering = false;
  DeringParams dering_params;
  app.add_option("scene", scene_path, "Scene to bake (Wavefront OBJ with its MTL)")->required()->check(CLI::ExistingFile);
  app.add_option("--out", outs,
                 "Output file: .ply bakes the mesh vertices (outgoing radiance), .vdb probes in free space (incident "
                 "radiance); give one of each to bake both from the same light paths")
      ->required();
  app.add_option("--order", params.order, "SH order L: (L+1)^2 coefficients per channel")->check(CLI::Range(0, kMaxShOrder))->capture_default_str();
  app.add_option("--voxel", probe_params.voxel, "Probe spacing for .vdb output, in scene units (default: 1/32 of the longest side)")
      ->check(CLI::PositiveNumber);
  app.add_option("--clearance", probe_params.clearance_fraction,
                 "Probes nearer a surface than this fraction of --voxel are moved off it or left out")
      ->check(CLI::Range(0.0, 0.5))
      ->capture_default_str();
  app.add_option("--max-edge", max_edge, "Subdivide the mesh until no edge is longer than this (scene units; 0: as loaded)")
      ->check(CLI::NonNegativeNumber);
  auto* paths_opt = app.add_option("--paths", params.paths, "Stop after this many light paths");
  app.add_option("--time", params.seconds, "Stop after this many seconds (default 10 when --paths is not given)")->check(CLI::PositiveNumber);
  app.add_option("--target-error", params.target_error,
                 "Stop once the estimated relative error (docs/ERROR.md) is at most this, e.g. 0.02; --time and --paths "
                 "still bound the run")
      ->check(CLI::PositiveNumber);
  app.add_option("--estimator", estimator_name,
                 "local: light paths connected to every point (the paper's local estimates); forward: paths traced from "
                 "every point, as per-probe bakers do (--paths then counts paths per point)")
      ->check(CLI::IsMember({"local", "forward"}))
      ->capture_default_str();
  app.add_option("--reference", reference_specs,
                 "Measure the true error against a baked .ply and/or .vdb of the same points, or uniform:L (a furnace): "
                 "shown while it runs and written to the --report checkpoints");
  app.add_option("--seed", params.seed, "Random seed; with --paths the result is the same for any --threads")->capture_default_str();
  app.add_option("--threads", params.threads, "Worker threads (0: all cores)")->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--report", report_path, "Write a JSON report: paths, time, rays per second, estimated error");
  app.add_option("--clamp-radius", params.kernel.clamp_fraction,
                 "Kernel clamp radius as a fraction of the scene's diagonal (Kollig-Keller compensation inside it; 0: off)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--probe-clamp-radius", params.kernel.probe_clamp_fraction, "The same for probes (fraction of the diagonal; 0: off)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--gathers", params.kernel.gathers_per_path, "Compensation gather rays per point and side, per light path")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--rr-threshold", params.rr_threshold,
                 "Russian roulette starts once a path's throughput falls below this (1: from the first bounce)")
      ->check(CLI::Range(1e-6, 1.0))
      ->capture_default_str();
  app.add_option("--max-depth", params.max_depth,
                 "Safety cap on bounces per path (at albedo rho a cap of K loses about rho^K of the light; docs/bench-depth-cap.md)")
      ->check(CLI::Range(1, 100000000))
      ->capture_default_str();
  app.add_option("--connected-nodes", params.kernel.connected_nodes_per_path,
                 "Long light paths connect only every m-th point per node, m = nodes per path / this (0: all)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--max-gather-boost", params.kernel.max_gather_boost,
                 "Adaptive probes: after two pilots, a probe whose error is e times the median gets min(e^2, this) times the "
                 "gathers, and from 4 on is estimated by its gathers alone; 64 evens the probes out (1: off; docs/ERROR.md)")
      ->check(CLI::Range(1.0, 1e6))
      ->capture_default_str();
  app.add_flag("--dering", dering,
               "Make every point's radiance non-negative with the smallest L2 change of its coefficients before writing "
               "(Sloan 2017; docs/DERINGING.md; orders up to 32)");
  app.add_option("--dering-directions", dering_params.directions_per_coefficient,
                 "Deringing constraint directions per coefficient (more: smaller dips between them, slower)")
      ->check(CLI::Range(1.0, 64.0))
      ->capture_default_str();
  app.add_flag("--no-compress", no_compress, "Write the .vdb without Blosc compression");
  app.add_flag("--quiet,-q", quiet, "No progress bar or summary");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  dering_params.threads = params.threads;
  if (dering && params.order > kMaxDeringOrder) {
    std::fprintf(stderr, "shbake: --dering supports orders up to %d (--order %d)\n", kMaxDeringOrder, params.order);
    return 2;
  }
  if (params.paths == 0 && params.seconds == 0 && params.target_error == 0) params.seconds = 10.0;
  params.estimator = estimator_name == "forward" ? EstimatorKind::Forward : EstimatorKind::Local;
  if (paths_opt->count() && params.paths == 0) {
    std::fprintf(stderr, "shbake: --paths must be at least 1\n");
    return 2;
  }
  std::string ply_path, vdb_path;
  for (const std::string& o : outs) {
    if (!ends_with(o, ".ply") && !ends_with(o, ".vdb")) {
      std::fprintf(stderr, "shbake: --out %s: expected a .ply (vertices) or .vdb (probes) file\n", o.c_str());
      return 2;
    }
    std::string& slot = ends_with(o, ".ply") ? ply_path : vdb_path;
    if (!slot.empty()) {
      std::fprintf(stderr, "shbake: --out %s: at most one .ply and one .vdb output\n", o.c_str());
      return 2;
    }
    slot = o;
  }

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    const auto t_load = std::chrono::steady_clock::now();
    Scene scene = load_obj_scene(scene_path);
    if (max_edge > 0) subdivide_scene(scene, max_edge);
    if (!quiet)
      for (const auto& w : scene.warnings) std::fprintf(stderr, "shbake: %s: warning: %s\n", scene_path.c_str(), w.c_str());
    RayTracer tracer(scene);
    EmitterSet emitters(scene);
    TraceContext ctx{scene, tracer, emitters, params.max_depth, params.rr_threshold};
    SamplePoints points;
    points.order = params.order;
    if (!ply_path.empty()) points = build_surface_points(scene, params.order);
    ProbeSet probes;
    if (!vdb_path.empty()) {
      if (probe_params.voxel == 0) {
        const Vec3 extent = scene.bounds.hi - scene.bounds.lo;
        probe_params.voxel = std::max({extent.x, extent.y, extent.z}) / 32.0;
      }
      probes = place_probes(scene, tracer, probe_params);
      append_probes(points, probes.position);
      if (probes.position.empty())
        throw InputError(scene_path, "no valid probe at voxel size " + std::to_string(probe_params.voxel) +
                                         " (every voxel centre is inside a solid, outside the scene or too close to a surface)");
    }
    Reference reference;
    if (!reference_specs.empty()) {
      reference = load_references(reference_specs, scene, points, vdb_path.empty() ? nullptr : &probes);
      params.reference = &reference;
    }
    const double load_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_load).count();
    if (!quiet) {
      std::fprintf(stderr, "shbake: %s: %zu triangles, %zu emitter triangles, order %d\n", scene_path.c_str(), scene.triangles.size(),
                   emitters.size(), params.order);
      if (!ply_path.empty()) std::fprintf(stderr, "shbake: %zu sample vertices\n", points.surface_count);
      if (!vdb_path.empty())
        std::fprintf(stderr,
                     "shbake: %zu probes at voxel %g (%llu candidates: %llu inside solids or outside the scene, %llu with no "
                     "geometry around, %llu too close to a surface; %llu moved off a surface)\n",
                     probes.position.size(), probe_params.voxel, (unsigned long long)probes.candidates,
                     (unsigned long long)probes.inside_solid, (unsigned long long)probes.no_geometry,
                     (unsigned long long)probes.too_close, (unsigned long long)probes.moved_count);
    }

    ProgressBar bar(!quiet);
    BakeResult result = bake(ctx, points, params, [&](const BakeProgress& p) {
      bar.update(p);
      return !g_interrupted.load();
    });
    bar.finish();
    if (result.stats.interrupted) {
      std::fprintf(stderr, "shbake: interrupted after %llu paths; nothing written\n",
                   static_cast<unsigned long long>(result.stats.counts.paths));
      return 130;
    }
    const BakeStats& st = result.stats;
    const std::vector<std::pair<std::string, std::string>> common_meta = {
        {"sh_basis", kShBasisSentence},
        {"units", "radiance in the scene's Ke units (linear RGB); positions in the OBJ's units"},
        {"scene", scene_path},
        {"estimator", estimator_name},
        {"paths", std::to_string(st.counts.paths)}};
    size_t output_vertices = 0;
    std::vector<DeringStats> dering_stats;  // per output, in the order written (.ply first)
    auto dering_output = [&](int order, std::vector<float>& coeffs, size_t count, std::vector<std::pair<std::string, std::string>>& meta) {
      dering_stats.push_back(dering_points(order, coeffs, count, dering_params));
      meta.emplace_back("sh_dering", dering_note(dering_stats.back()));
    };
    if (!ply_path.empty()) {
      ShMesh mesh = make_sh_mesh(points, result);
      mesh.metadata = common_meta;
      mesh.metadata.insert(mesh.metadata.begin() + 1, {"sh_function", "outgoing radiance"});
      mesh.metadata.push_back({"estimated_relative_error", format_double(st.vertex_error)});
      mesh.metadata.push_back({"max_edge", format_double(max_edge)});
      if (dering) dering_output(mesh.order, mesh.coeffs, mesh.vertex_count(), mesh.metadata);
      write_sh_ply(ply_path, mesh);
      output_vertices = mesh.vertex_count();
    }
    VdbWriteStats vdb_stats;
    if (!vdb_path.empty()) {
      ShVolume volume = make_sh_volume(points, probes, result);
      volume.metadata = common_meta;
      volume.metadata.insert(volume.metadata.begin() + 1, {"sh_function", "incident radiance"});
      volume.metadata.push_back({"estimated_relative_error", format_double(st.probe_error)});
      volume.metadata.push_back({"voxel_size", format_double(probe_params.voxel)});
      volume.metadata.push_back({"probe_clearance", format_double(probes.clearance)});
      if (dering) dering_output(volume.order, volume.coeffs, volume.probe_count(), volume.metadata);
      vdb_stats = write_sh_vdb(vdb_path, volume, !no_compress);
    }

    const double rays = double(st.counts.shadow_rays + st.counts.path_rays + st.counts.gather_rays);
    if (!report_path.empty()) {
      nlohmann::json r;
      r["scene"] = scene_path;
      r["out"] = outs;
      r["estimator"] = estimator_name;
      r["stopped_by"] = st.stopped_by;
      if (params.target_error > 0) r["target_error"] = params.target_error;
      r["order"] = params.order;
      r["max_edge"] = max_edge;
      r["triangles"] = scene.triangles.size();
      r["sample_points"] = points.size();
      r["sample_vertices"] = points.surface_count;
      r["output_vertices"] = output_vertices;
      if (!vdb_path.empty()) {
        r["probes"] = {{"voxel", probe_params.voxel},
                       {"clearance", probes.clearance},
                       {"candidates", probes.candidates},
                       {"valid", probes.position.size()},
                       {"moved", probes.moved_count},
                       {"left_out", {{"inside_solid_or_outside_scene", probes.inside_solid},
                                     {"no_geometry_around", probes.no_geometry},
                                     {"too_close_to_a_surface", probes.too_close}}},
                       {"estimated_relative_error", st.probe_error},
                       {"file_bytes", vdb_stats.bytes},
                       {"write_seconds", vdb_stats.seconds},
                       {"compressed", !no_compress}};
      }
      r["threads"] = st.threads;
      r["seed"] = params.seed;
      r["paths"] = st.counts.paths;
      r["batches"] = st.batches;
      r["batch_paths"] = st.batch_paths;
      r["path_nodes"] = st.counts.nodes;
      r["load_seconds"] = load_seconds;
      r["seconds"] = st.seconds;
      r["paths_per_second"] = st.counts.paths / st.seconds;
      r["shadow_rays"] = st.counts.shadow_rays;
      r["shadow_rays_per_second"] = st.counts.shadow_rays / st.seconds;
      r["path_rays"] = st.counts.path_rays;
      r["gather_rays"] = st.counts.gather_rays;
      r["rays_per_second"] = rays / st.seconds;
      r["clamp_radius"] = st.clamp_radius;
      r["compensation_share"] = st.counts.compensation_share();
      r["compensation_share_definition"] =
          "share of the band-0 energy of all points that came through the Kollig-Keller compensation gathers rather "
          "than the clamped connections (local estimator; 0 for forward)";
      // What the bake used: its TraceContext's path limits, and the clamp radii in scene units.
      r["rr_threshold"] = st.rr_threshold;
      r["max_depth"] = st.max_depth;
      r["probe_clamp_radius"] = st.probe_clamp_radius;
      r["pilot"] = {{"paths", st.pilot.paths},
                    {"rays", st.pilot.rays()},
                    {"boosted_points", st.adaptation.boosted},
                    {"gathers_only_points", st.adaptation.gathers_only},
                    {"mean_gather_boost", st.adaptation.mean_boost},
                    {"definition",
                     "a pilot of light paths, thrown away, measures each probe's error; probes above the median get up to "
                     "--max-gather-boost times the gathers, and the worst are estimated by their gathers alone"}};
      r["estimated_relative_error"] = st.relative_error;
      if (!ply_path.empty()) r["vertex_estimated_relative_error"] = st.vertex_error;
      r["estimated_relative_error_definition"] =
          "RMS over lit vertices (and sides) of sqrt(sum of squared standard errors of the coefficient means / (sum of "
          "squared means less the sum of squared standard errors, at least 1% of the former)), channels and "
          "coefficients summed: by Parseval, the relative RMS standard error of each vertex's radiance over "
          "directions, averaged in the RMS sense over vertices (docs/ERROR.md)";
      r["point_relative_error_median"] = st.point_error_median;
      r["point_relative_error_p95"] = st.point_error_p95;
      nlohmann::json hist = nlohmann::json::array();
      auto truth_json = [](const TrueError& t, double seconds) {
        nlohmann::json j = {{"true_relative_error", t.relative_error},
                            {"rel_mse", t.rel_mse},
                            {"reference_rel_mse", t.reference_rel_mse},
                            {"compared_sides", t.sides}};
        if (t.rel_mse > 0 && seconds > 0) j["figure_of_merit"] = 1.0 / (t.rel_mse * seconds);
        return j;
      };
      for (const auto& c : st.history) {
        nlohmann::json j = {{"seconds", c.seconds}, {"paths", c.paths}, {"rays", c.rays}, {"batches", c.batches},
                            {"estimated_relative_error", c.relative_error}};
        if (c.has_true_error) j.update(truth_json(c.truth, c.seconds));
        hist.push_back(j);
      }
      r["checkpoints"] = hist;
      if (dering) {
        nlohmann::json d = nlohmann::json::array();
        for (const DeringStats& ds : dering_stats)
          d.push_back({{"points", ds.points},
                       {"points_changed", ds.points_changed},
                       {"channels_changed", ds.channels_changed},
                       {"not_converged", ds.not_converged},
                       {"directions", ds.directions},
                       {"worst_before", ds.worst_before},
                       {"worst_after", ds.worst_after},
                       {"worst_relative_before_check", ds.worst_relative_before_check},
                       {"worst_relative_after_check", ds.worst_relative_after_check},
                       {"mean_relative_l2_change_changed", ds.mean_relative_l2_change_changed},
                       {"seconds", ds.seconds}});
        r["dering"] = d;
        r["dering_definition"] =
            "per output (.ply first): radiance made non-negative on the constraint directions with the smallest L2 change; "
            "worst_* are the most negative radiance before and after, *_relative_*_check the worst dip relative to the "
            "point's peak on an independent random set; the estimated and true errors are of the bake before it";
      }
      if (st.has_true_error) {
        r["reference"] = reference.description;
        r["reference_unmatched_probes"] = reference.unmatched;
        r.update(truth_json(st.truth, st.seconds));
        r["true_error_definition"] =
            "sqrt of rel_mse, the mean over compared point sides of sum_kc (x - r)^2 / (sum_kc r^2 + eps): each point's "
            "squared L2 error over directions relative to its mean square radiance (docs/ERROR.md); "
            "reference_rel_mse is the reference's own estimated share of it";
      }
      write_report(report_path, r);
    }
    if (!quiet && params.estimator == EstimatorKind::Local)
      std::fprintf(stderr, "shbake: %.1f%% of the energy came through the near-field compensation\n", 100 * st.counts.compensation_share());
    if (!quiet && st.pilot.paths > 0)
      std::fprintf(stderr,
                   "shbake: adaptive probes: %zu of %zu got more gathers (%zu by gathers alone), mean boost %.2f, after two "
                   "pilots of %llu paths in all (not kept)\n",
                   st.adaptation.boosted, probes.position.size(), st.adaptation.gathers_only, st.adaptation.mean_boost,
                   static_cast<unsigned long long>(st.pilot.paths));
    if (!quiet)
      for (const DeringStats& ds : dering_stats)
        std::fprintf(stderr,
                     "shbake: deringing: %zu of %zu points changed, worst radiance %.4g before, %.4g after; L2 change %.3g%% "
                     "of the changed points' norm; %.1f s\n",
                     ds.points_changed, ds.points, ds.worst_before, ds.worst_after, 100 * ds.mean_relative_l2_change_changed,
                     ds.seconds);
    if (!quiet && st.has_true_error)
      std::fprintf(stderr, "shbake: true error against %s: %.3f%% (relative MSE %.3g, reference's own %.3g)\n",
                   reference.description.c_str(), 100 * st.truth.relative_error, st.truth.rel_mse, st.truth.reference_rel_mse);
    if (!quiet)
      std::fprintf(stderr, "shbake: %llu paths in %.1f s (%.0f paths/s, %.2f M shadow rays/s), estimated error %.2f%%\nshbake: wrote %s\n",
                   static_cast<unsigned long long>(st.counts.paths), st.seconds, st.counts.paths / st.seconds,
                   st.counts.shadow_rays / st.seconds * 1e-6, 100 * st.relative_error,
                   (ply_path + (ply_path.empty() || vdb_path.empty() ? "" : " and ") + vdb_path).c_str());
    return 0;
  } catch (const InputError& e) {
    std::fprintf(stderr, "shbake: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "shbake: error: %s\n", e.what());
    return 1;
  }
}
