// shbake: the command line. Subcommands bake, merge, render, dering and info; parses, runs the library, prints.
//
// Exit status, the same for every subcommand: 0 done, 1 a bad input file or a failure (the message
// names the file and what was expected), 2 a bad argument (what was expected, in words), 130
// interrupted (nothing written).
#include <atomic>
#include <cmath>
#include <memory>
#include <optional>
#include <csignal>
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "bake_info.h"
#include "cli_checks.h"
#include "collective.h"
#include "dering_command.h"
#include "error.h"
#include "light_options.h"
#include "partial_file.h"
#include "progress_bar.h"
#include "render_command.h"
#include "report.h"
#include "run_bake.h"
#include "sh.h"

#ifdef SHBAKE_WITH_MPI
#include <mpi.h>

#include "mpi_collective.h"
#endif

using namespace shbake;

namespace {

/// The exit status of a bad argument, for every subcommand (as shview's).
constexpr int kBadArgument = 2;

std::atomic<bool> g_interrupted{false};
void on_signal(int) { g_interrupted = true; }

/// What the bake command line holds besides the job itself.
struct BakeCli {
  BakeJob job;
  std::vector<std::string> outs;
  std::string report_path;
  bool quiet = false, no_compress = false;
  bool speaks = true;  // false on MPI ranks other than 0, which print nothing
  std::string light_paths = "sobol";  // --light-paths, sobol or independent
  std::string gather_directions = "sobol";  // --gather-directions, sobol or independent
  std::string weights = "clamp";            // --weights, clamp or balance
  std::string gather_numbers = "shared";     // --gather-numbers, shared or per-point
  std::string gathers = "auto";              // --gathers: auto, or a rate
  std::string batches;                // --batches A-B
  std::string bands_name = "significant", ply_layout_name = "sparse";
  std::vector<std::string> probe_regions;  // --probe-region X0,Y0,Z0,X1,Y1,Z1
  std::string max_edge = "0";              // --max-edge: a length, or auto[:COARSE[:FINE]]
  LightCli lights;
  CLI::Option* paths_opt = nullptr;
};

/// Registers the bake's options on `app`, bound to the job's fields (whose defaults are the job's).
/// `check_scene` false leaves the scene's existence to the loader (shbake merge: a recorded
/// command line's relative path is relative to where it ran).
void add_bake_options(CLI::App& app, BakeCli& o, bool check_scene = true) {
  CLI::Option* scene = app.add_option("scene", o.job.scene, "Scene to bake (Wavefront OBJ with its MTL, or glTF 2.0: .gltf, .glb)")->required();
  if (check_scene) scene->check(CLI::ExistingFile);
  app.add_option("--out", o.outs,
                 "Output file: .ply bakes the mesh vertices (outgoing radiance), .vdb probes in free space (incident "
                 "radiance); give one of each to bake both from the same light paths")
      ->required();
  add_light_options(app, o.lights);
  app.add_option("--order", o.job.params.order, "SH order L: (L+1)^2 coefficients per channel")->check(cli::between(0, kMaxShOrder))->capture_default_str();
  app.add_option("--voxel", o.job.probe.voxel, "Probe spacing for .vdb output, in scene units (default: 1/32 of the longest side)")
      ->check(cli::positive());
  app.add_option("--clearance", o.job.probe.clearance_fraction,
                 "Probes nearer a surface than this fraction of --voxel are moved off it or left out")
      ->check(cli::between(0, 0.5))
      ->capture_default_str();
  app.add_option("--probe-levels", o.job.probe.levels,
                 "Probe levels: with N > 1, voxels far from every surface are not baked but interpolated from every 2nd (to "
                 "every 2^(N-1)-th) voxel's probe, which the shaded surfaces never read (docs/LEAVE-OUT.md; 1: bake every voxel)")
      ->check(cli::between(1, 4))
      ->capture_default_str();
  app.add_option("--probe-level-tolerance", o.job.probe.level_tolerance,
                 "With --probe-levels: a far voxel is interpolated only where the direct light's field departs from the blend of its "
                 "cell's corners by at most this share of its own (0: by the distance to the surfaces alone)")
      ->check(cli::between(0, 1))
      ->capture_default_str();
  app.add_option("--probe-region", o.probe_regions,
                 "Place probes only inside this box, X0,Y0,Z0,X1,Y1,Z1 in scene units (repeatable: the union; default: the whole scene)");
  app.add_option("--visibility-resolution", o.job.depth.resolution,
                 "Probes: texels per side of each probe's octahedral map of depth moments, which shview uses against light "
                 "through walls (0: none)")
      ->check(cli::between(0, 64))
      ->capture_default_str();
  app.add_option("--max-edge", o.max_edge,
                 "Subdivide the mesh until no edge is longer than this (scene units; 0: as loaded), or auto[:COARSE[:FINE]]: "
                 "to COARSE (default 1/8 of the longest side), then finer where the light (direct and first bounce) varies, down to FINE "
                 "(default COARSE/16)")
      ->default_str("0");
  app.add_option("--refine-tolerance", o.job.refine.tolerance,
                 "--max-edge auto: split a triangle where the light departs from the linear interpolation of its "
                 "corners by more than this share of its brightest value")
      ->check(cli::between(0.001, 1))
      ->capture_default_str();
  app.add_option("--refine-samples", o.job.refine.light_samples, "--max-edge auto: light samples per test point")
      ->check(cli::between(1, 4096))
      ->capture_default_str();
  app.add_option("--refine-gathers", o.job.refine.gathers,
                 "--max-edge auto: directions per side of each test point for the light after one bounce (0: direct light only)")
      ->check(cli::between(0, 4096))
      ->capture_default_str();
  app.add_option("--refine-cover", o.job.refine.cover,
                 "--max-edge auto: split also where something stands on a face (a wall on a floor), whose covered part is dark (1: on, 0: off; "
                 "off by default: what it refines is hidden)")
      ->capture_default_str();
  o.paths_opt = app.add_option("--paths", o.job.params.paths, "Stop after this many light paths");
  app.add_option("--time", o.job.params.seconds, "Stop after this many seconds (default 10 when --paths is not given)")->check(cli::positive());
  app.add_option("--target-error", o.job.params.target_error,
                 "Stop once the estimated relative error (docs/ERROR.md) is at most this, e.g. 0.02; --time and --paths "
                 "still bound the run")
      ->check(cli::positive());
  app.add_option("--point-target-error", o.job.params.point_target_error,
                 "Converged points stop: after a pilot, each point takes part only in the batches its pilot error says it needs "
                 "for its lit sides to reach this relative error, and the time goes to the others (unbiased; 0: off; "
                 "docs/LEAVE-OUT.md)")
      ->check(cli::non_negative());
  app.add_option("--point-stop-safety", o.job.params.point_stop_safety,
                 "--point-target-error: the factor on each point's predicted batches, against the pilot's noise")
      ->check(cli::between(0.01, 1e6))
      ->capture_default_str();
  app.add_option("--estimator", o.job.estimator_name,
                 "local: light paths connected to every point (the paper's local estimates); forward: paths traced from "
                 "every point, as per-probe bakers do (--paths then counts paths per point)")
      ->check(CLI::IsMember({"local", "forward"}))
      ->capture_default_str();
  app.add_option("--reference", o.job.references,
                 "Measure the true error against a baked .ply and/or .vdb of the same points, or uniform:L (a furnace): "
                 "shown while it runs and written to the --report checkpoints");
  app.add_option("--seed", o.job.params.seed, "Random seed; with --paths the result is the same for any --threads")->capture_default_str();
  app.add_option("--threads", o.job.params.threads, "Worker threads (0: all cores)")->check(cli::non_negative())->capture_default_str();
  app.add_option("--report", o.report_path, "Write a JSON report: paths, time, rays per second, estimated error");
  app.add_flag("--dering", o.job.dering,
               "Make every point's radiance non-negative with the smallest L2 change of its coefficients before writing "
               "(Sloan 2017; docs/DERINGING.md; orders up to 32)");
  app.add_option("--dering-directions", o.job.dering_params.directions_per_coefficient,
                 "Deringing constraint directions per coefficient (more: smaller dips between them, slower)")
      ->check(cli::between(1, 64))
      ->capture_default_str();
  app.add_flag("--no-compress", o.no_compress, "Write the .vdb without Blosc compression");
  app.add_option("--bands", o.bands_name,
                 "Bands each point keeps: all (every point at --order), material (Lambertian 0, Phong by its exponent, mirrors "
                 "all), significant (material, and probes drop the bands within noise)")
      ->check(CLI::IsMember({"all", "material", "significant"}))
      ->capture_default_str();
  app.add_option("--ply-layout", o.ply_layout_name,
                 "sparse: each vertex up to its highest nonzero band (format 2); dense: every vertex at --order (format 1)")
      ->check(CLI::IsMember({"sparse", "dense"}))
      ->capture_default_str();
  app.add_flag("--quiet,-q", o.quiet, "No progress bar or summary");
}

/// Registers the options that split a bake over a farm or over time (docs/DISTRIBUTED.md).
void add_distribution_options(CLI::App& app, BakeCli& o) {
  app.add_option("--batches", o.batches,
                 "Trace only batches A-B (inclusive, from 0) of the bake's plan, into --partial; needs --paths or "
                 "--batch-paths, so that every partial has the same plan");
  app.add_option("--partial", o.job.partial_path,
                 "Write the batches' sums to this partial file for `shbake merge` instead of writing --out (which still "
                 "says what is baked)");
  app.add_option("--checkpoint", o.job.checkpoint_path,
                 "Save the bake's state to this file every --checkpoint-every seconds and on Ctrl-C, for --resume");
  app.add_option("--checkpoint-every", o.job.params.checkpoint_every, "Seconds between checkpoints")
      ->check(cli::positive())
      ->default_val(60.0);
  app.add_option("--resume", o.job.resume_path,
                 "Continue from a checkpoint of this same bake (same scene and settings; --time counts the time before it)")
      ->check(CLI::ExistingFile);
}

/// "A-B" or "A" into params.first_batch, last_batch; false if it is neither.
bool parse_batches(const std::string& text, BakeParams& p) {
  unsigned long long a = 0, b = 0;
  char dash = 0, extra = 0;
  const int n = std::sscanf(text.c_str(), "%llu%c%llu%c", &a, &dash, &b, &extra);
  if (n == 1 && text.find_first_not_of("0123456789") == std::string::npos) b = a;
  else if (!(n == 3 && dash == '-' && b >= a && text.find_first_not_of("0123456789-") == std::string::npos)) return false;
  p.first_batch = a;
  p.last_batch = b;
  return true;
}

/// Registers the estimator's settings (kernel, paths, adaptive allocation), bound to the job's
/// BakeParams (whose defaults are the bake's).
void add_estimator_options(CLI::App& app, BakeCli& o) {
  app.add_option("--clamp-radius", o.job.params.kernel.clamp_fraction,
                 "Kernel clamp radius as a fraction of the scene's diagonal (Kollig-Keller compensation inside it; 0: off)")
      ->check(cli::non_negative())
      ->capture_default_str();
  app.add_option("--probe-clamp-radius", o.job.params.kernel.probe_clamp_fraction, "The same for probes (fraction of the diagonal; 0: off)")
      ->check(cli::non_negative())
      ->capture_default_str();
  app.add_option("--gathers", o.gathers,
                 "Compensation gathers per point and side, per light path: a rate, or auto (0.25 scaled per scene by "
                 "sqrt(connection rays / gather rays per light path) for the vertices, down to 1/16 of it, never above; the report's gather_rate)")
      ->capture_default_str();
  app.add_option("--rr-threshold", o.job.params.rr_threshold,
                 "Russian roulette starts once a path's throughput falls below this (1: from the first bounce)")
      ->check(cli::between(1e-6, 1))
      ->capture_default_str();
  app.add_option("--max-depth", o.job.params.max_depth,
                 "Safety cap on bounces per path (at albedo rho a cap of K loses about rho^K of the light; docs/bench-depth-cap.md)")
      ->check(cli::between(1, 1e8))
      ->capture_default_str();
  app.add_option("--connected-nodes", o.job.params.kernel.connected_nodes_per_path,
                 "Long light paths connect only every m-th point per node, m = nodes per path / this (0: all)")
      ->check(cli::non_negative())
      ->capture_default_str();
  app.add_option("--max-gather-boost", o.job.params.kernel.max_gather_boost,
                 "Adaptive probes: after two pilots, a probe whose error is e times the median gets min(e^a, this) times the "
                 "gathers (a: --gather-boost-exponent), and from 4 on is estimated by its gathers alone (1: off; docs/ERROR.md)")
      ->check(cli::between(1, 1e6))
      ->capture_default_str();
  app.add_option("--gather-boost-exponent", o.job.params.kernel.gather_boost_exponent,
                 "With --max-gather-boost: a point e times the median error gets e^this times the gathers (1: least mean "
                 "error, Neyman; 2: equal errors)")
      ->check(cli::between(0.25, 4))
      ->capture_default_str();
  app.add_flag("--boost-vertices", o.job.params.kernel.boost_vertices,
               "With --max-gather-boost: adapt the vertices' gathers too, against --vertex-boost-tail times the vertices' median error");
  app.add_option("--vertex-boost-tail", o.job.params.kernel.vertex_boost_tail, "Vertices above this many times the median error get more gathers")
      ->check(cli::between(1, 1e6))
      ->capture_default_str();
  app.add_option("--near-gathers", o.job.params.kernel.near_gathers,
                 "Enclosed vertex sides (a thin gap, a deep crease: the hemisphere closed within 1% of the scene's diagonal) "
                 "are estimated by their gathers alone, at this many times the rate (1: off)")
      ->check(cli::between(1, 1024))
      ->capture_default_str();
  app.add_option("--connection-roulette", o.job.params.kernel.connection_roulette,
                 "Connection roulette: after a pilot, a connection worth less than this times its point's mean received light "
                 "per path is traced with probability value/threshold and weighted up (unbiased; 0: off)")
      ->check(cli::non_negative())
      ->capture_default_str();
  app.add_option("--sobol-bounces", o.job.params.kernel.sobol_bounces,
                 "--light-paths sobol: of each light path's bounces, the first this many take their numbers from its Sobol' point")
      ->check(cli::between(0, 3))
      ->capture_default_str();
  app.add_option("--unlit-sides", o.job.params.kernel.unlit_side_share,
                 "After a pilot, a surface point side that received no light while its other side did, and that sees no surface's "
                 "front (the inside of a closed solid, or the void), takes this share of its connections and gathers, weighted up "
                 "(unbiased; 1: all, the default; docs/PERFORMANCE.md says why it is off)")
      ->check(cli::between(1.0 / 1024, 1))
      ->capture_default_str();
  app.add_option("--batch-paths", o.job.params.batch_paths,
                 "Light paths per batch (0: about 1/64 of the budget; the error estimate needs 16 batches or more)")
      ->check(cli::non_negative())
      ->capture_default_str();
  app.add_option("--light-paths", o.light_paths,
                 "Light paths' emission and first bounce: sobol (Owen-scrambled Sobol' points, one scramble per batch) or "
                 "independent (plain pseudo-random numbers)")
      ->check(CLI::IsMember({"sobol", "independent"}))
      ->capture_default_str();
  app.add_option("--weights", o.weights,
                 "How a reflected node's connection and a vertex's gathers share the light near it: clamp (the hard clamp at "
                 "--clamp-radius) or balance (that clamp, lowered where the balance heuristic against the light paths' node density, "
                 "from a pilot, gives less: the gathers carry more where few nodes land)")
      ->check(CLI::IsMember({"clamp", "balance"}))
      ->capture_default_str();
  app.add_option("--gather-directions", o.gather_directions,
                 "Directions of the compensation gathers: sobol (each point side's gathers in a batch stratified, a digitally shifted "
                 "2D Sobol' sequence) or independent (plain pseudo-random numbers)")
      ->check(CLI::IsMember({"sobol", "independent"}))
      ->capture_default_str();
  app.add_option("--gather-numbers", o.gather_numbers,
                 "Numbers of the compensation gathers: shared (every point side's g-th gather in a batch takes the same numbers, so "
                 "neighbouring points' errors are alike: smooth, not streaks; each point's estimate is unchanged in distribution) or "
                 "per-point (each draws its own)")
      ->check(CLI::IsMember({"shared", "per-point"}))
      ->capture_default_str();
}

/// --max-edge: a length (0: as loaded), or auto[:COARSE[:FINE]] (mesh_refine.h). False if malformed.
bool parse_max_edge(const std::string& text, BakeJob& job) {
  if (text.rfind("auto", 0) != 0) {
    const std::optional<double> v = parse_double(text);
    if (!v || !(*v >= 0) || !std::isfinite(*v)) return false;
    job.max_edge = *v;
    return true;
  }
  job.refine.enabled = true;
  if (text == "auto") return true;
  if (text[4] != ':') return false;
  std::vector<double> parts;
  std::string list = text.substr(5);
  for (char& ch : list)
    if (ch == ':') ch = ',';
  if (!cli::parse_list(list, parts, {1, 2}) || !(parts[0] > 0)) return false;
  job.refine.coarse = parts[0];
  if (parts.size() == 2) {
    if (!(parts[1] > 0) || parts[1] > parts[0]) return false;
    job.refine.fine = parts[1];
  }
  return true;
}

/// Checks what CLI11 cannot and completes the job; returns 0, or 2 with a message for a bad argument.
int finish_job(BakeCli& o) {
  BakeJob& job = o.job;
  job.dering_params.threads = job.params.threads;
  job.compress_vdb = !o.no_compress;
  job.bands = parse_band_rule(o.bands_name);
  for (const std::string& r : o.probe_regions) {
    std::vector<double> v;
    if (!cli::parse_list(r, v, {6}) || !(v[0] <= v[3] && v[1] <= v[4] && v[2] <= v[5])) {
      std::fprintf(stderr, "shbake: --probe-region %s: expected X0,Y0,Z0,X1,Y1,Z1 (numbers, each low corner at most its high one)\n", r.c_str());
      return kBadArgument;
    }
    job.probe.regions.push_back(Bounds{Vec3(v[0], v[1], v[2]), Vec3(v[3], v[4], v[5])});
  }
  job.ply_layout = o.ply_layout_name == "dense" ? PlyLayout::Dense : PlyLayout::Sparse;
  if (!parse_max_edge(o.max_edge, job)) {
    std::fprintf(stderr,
                 "shbake: --max-edge %s: expected a length of at least 0, or auto, auto:COARSE or auto:COARSE:FINE (lengths "
                 "greater than 0, FINE at most COARSE)\n",
                 o.max_edge.c_str());
    return kBadArgument;
  }
  if (job.dering && job.params.order > kMaxDeringOrder) {
    std::fprintf(stderr, "shbake: --dering supports orders up to %d (--order %d)\n", kMaxDeringOrder, job.params.order);
    return kBadArgument;
  }
  if (const std::string bad = finish_light_options(o.lights, job.lights); !bad.empty()) {
    std::fprintf(stderr, "shbake: %s\n", bad.c_str());
    return kBadArgument;
  }
  if (job.params.paths == 0 && job.params.seconds == 0 && job.params.target_error == 0) job.params.seconds = 10.0;
  job.params.estimator = job.estimator_name == "forward" ? EstimatorKind::Forward : EstimatorKind::Local;
  job.params.kernel.sobol_light_paths = o.light_paths == "sobol";
  job.params.kernel.stratified_gathers = o.gather_directions == "sobol";
  job.params.kernel.balance_weights = o.weights == "balance";
  job.params.kernel.shared_gather_numbers = o.gather_numbers == "shared";
  job.params.kernel.auto_gathers = o.gathers == "auto";
  if (!job.params.kernel.auto_gathers) {
    const std::optional<double> g = parse_double(o.gathers);
    if (!g || !(*g >= 0) || !std::isfinite(*g)) {
      std::fprintf(stderr, "shbake: --gathers %s: expected auto, or a rate of at least 0 (gathers per point side and light path)\n",
                   o.gathers.c_str());
      return kBadArgument;
    }
    job.params.kernel.gathers_per_path = *g;
  }
  if (o.paths_opt->count() && job.params.paths == 0) {
    std::fprintf(stderr, "shbake: --paths must be at least 1\n");
    return kBadArgument;
  }
  for (const std::string& out : o.outs) {
    const bool ply = out.ends_with(".ply");
    if (!ply && !out.ends_with(".vdb")) {
      std::fprintf(stderr, "shbake: --out %s: expected a .ply (vertices) or .vdb (probes) file\n", out.c_str());
      return kBadArgument;
    }
    std::string& slot = ply ? job.ply_path : job.vdb_path;
    if (!slot.empty()) {
      std::fprintf(stderr, "shbake: --out %s: at most one .ply and one .vdb output\n", out.c_str());
      return kBadArgument;
    }
    slot = out;
  }
  job.vertices = !job.ply_path.empty();
  job.probes = !job.vdb_path.empty();
  if (!o.batches.empty()) {
    if (!parse_batches(o.batches, job.params)) {
      std::fprintf(stderr, "shbake: --batches %s: expected A-B (first and last batch, A <= B) or A\n", o.batches.c_str());
      return kBadArgument;
    }
    if (job.partial_path.empty()) {
      std::fprintf(stderr, "shbake: --batches needs --partial FILE (a share of a bake is merged with `shbake merge`)\n");
      return kBadArgument;
    }
    if (job.params.paths == 0 && job.params.batch_paths == 0) {
      std::fprintf(stderr, "shbake: --batches needs --paths or --batch-paths: with a time budget each partial would choose its own batch size\n");
      return kBadArgument;
    }
  }
  if (!job.checkpoint_path.empty() && job.checkpoint_path == job.partial_path) {
    std::fprintf(stderr, "shbake: --checkpoint and --partial must be different files\n");
    return kBadArgument;
  }
  if (job.checkpoint_path.empty()) job.params.checkpoint_every = 0;
  return 0;
}

void print_setup(const BakeJob& job, const BakeSetup& s) {
  std::fprintf(stderr, "shbake: %s: %zu triangles, %zu emitter triangles, order %d\n", job.scene.c_str(), s.triangles, s.emitter_triangles,
               job.params.order);
  std::fprintf(stderr, "shbake: lights: %s\n", s.lights.c_str());
  if (s.refine.ran)
    std::fprintf(stderr,
                 "shbake: --max-edge auto: %zu triangles at coarse %g, %zu after %d rounds down to %g (%.1f s, %.2f M shadow rays)\n",
                 s.refine.coarse_triangles, s.refine.coarse, s.refine.triangles, s.refine.rounds, s.refine.fine, s.refine.seconds,
                 double(s.refine.shadow_rays) * 1e-6);
  if (job.vertices) std::fprintf(stderr, "shbake: %zu sample vertices\n", s.sample_vertices);
  if (const ProbeSet* p = s.probes)
    std::fprintf(stderr,
                 "shbake: %zu probes at voxel %g (%llu candidates: %llu inside solids or outside the scene, %llu with no "
                 "geometry around, %llu too close to a surface; %llu moved off a surface)\n",
                 p->position.size(), s.voxel, (unsigned long long)p->candidates, (unsigned long long)p->inside_solid,
                 (unsigned long long)p->no_geometry, (unsigned long long)p->too_close, (unsigned long long)p->moved_count);
  if (const ProbeSet* p = s.probes; p && p->levels > 1)
    std::fprintf(stderr,
                 "shbake: probe levels %d: %zu voxels far from the surfaces are interpolated, not baked (%.0f%% of the %zu valid; %llu "
                 "kept finer where the direct light varies)\n",
                 p->levels, p->filled_coord.size(), 100.0 * double(p->filled_coord.size()) / double(p->filled_coord.size() + p->position.size()),
                 p->filled_coord.size() + p->position.size(), (unsigned long long)p->kept_for_light);
  if (s.resumed_batches > 0)
    std::fprintf(stderr, "shbake: resuming from %s: %llu batches (%llu paths) already done\n", job.resume_path.c_str(),
                 (unsigned long long)s.resumed_batches, (unsigned long long)s.resumed_paths);
}

void print_summary(const BakeJob& job, const BakeOutcome& o) {
  const BakeStats& st = o.result.stats;
  if (job.params.estimator == EstimatorKind::Local)
    std::fprintf(stderr, "shbake: %.1f%% of the energy came through the near-field compensation\n", 100 * st.counts.compensation_share());
  if (st.pilot.paths > 0)
    std::fprintf(stderr,
                 "shbake: adaptive probes: %zu of %zu got more gathers (%zu by gathers alone), mean boost %.2f, after two "
                 "pilots of %llu paths in all (not kept)\n",
                 st.adaptation.boosted, o.probes.position.size(), st.adaptation.gathers_only, st.adaptation.mean_boost,
                 static_cast<unsigned long long>(st.pilot.paths));
  for (const DeringStats& ds : o.dering)
    std::fprintf(stderr,
                 "shbake: deringing: %zu of %zu points changed, worst radiance %.4g before, %.4g after; L2 change %.3g%% "
                 "of the changed points' norm; %.1f s\n",
                 ds.points_changed, ds.points, ds.worst_before, ds.worst_after, 100 * ds.mean_relative_l2_change_changed, ds.seconds);
  auto band_line = [](const char* what, const BandCounts& b) {
    std::string by;
    for (size_t l = 0; l < b.points_by_max_band.size(); ++l)
      if (b.points_by_max_band[l] > 0) by += (by.empty() ? "" : ", ") + std::to_string(b.points_by_max_band[l]) + " to band " + std::to_string(l);
    const std::string bytes = b.dense_file_bytes > 0 && b.file_bytes > 0
                                  ? "; " + std::to_string(b.file_bytes) + " bytes, " + std::to_string(b.dense_file_bytes) + " in the dense layout"
                                  : "";
    std::fprintf(stderr, "shbake: bands: %s store %.1f%% of the dense coefficients (%s)%s\n", what,
                 b.dense_coefficients > 0 ? 100.0 * double(b.stored_coefficients) / double(b.dense_coefficients) : 100.0, by.c_str(),
                 bytes.c_str());
  };
  if (job.vertices) band_line("vertices", o.vertex_bands);
  if (job.probes) band_line("probes", o.probe_bands);
  if (st.has_true_error)
    std::fprintf(stderr, "shbake: true error against %s: %.3f%% (relative MSE %.3g, reference's own %.3g)\n",
                 o.reference.description.c_str(), 100 * st.truth.relative_error, st.truth.rel_mse, st.truth.reference_rel_mse);
  const std::string& ply = job.ply_path;
  const std::string& vdb = job.vdb_path;
  const std::string wrote = job.partial_path.empty()
                                ? ply + (ply.empty() || vdb.empty() ? "" : " and ") + vdb
                                : job.partial_path + " (partial: batches " + o.result.state.done.to_string() + ")";
  std::fprintf(stderr, "shbake: %llu paths in %.1f s (%.0f paths/s, %.2f M shadow rays/s), estimated error %.2f%%\nshbake: wrote %s\n",
               static_cast<unsigned long long>(st.counts.paths), st.seconds, st.counts.paths / st.seconds,
               st.counts.shadow_rays / st.seconds * 1e-6, 100 * st.relative_error, wrote.c_str());
}

/// Runs a parsed bake command: 0 on success, 1 on bad input or a failure, 130 when interrupted.
int run_bake_command(const BakeCli& o) {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    ProgressBar bar(!o.quiet);
    BakeCallbacks cb;
    if (!o.quiet) {
      cb.warning = [&](const std::string& w) { std::fprintf(stderr, "shbake: %s: warning: %s\n", o.job.scene.c_str(), w.c_str()); };
      cb.loaded = [&](const BakeSetup& s) { print_setup(o.job, s); };
      // One line, rewritten each round as the progress bar is, ended by the last round.
      cb.refining = [&](int round, size_t tested, size_t split, size_t triangles) {
        std::fprintf(stderr, "\rshbake: --max-edge auto: round %d, %zu of %zu triangles split for the light, %zu triangles   %s", round + 1,
                     split, tested, triangles, split == 0 ? "\n" : "");
      };
    }
    cb.progress = [&](const BakeProgress& p) {
      bar.update(p);
      return !g_interrupted.load();
    };
    const BakeOutcome outcome = run_bake(o.job, cb);
    bar.finish();
    if (outcome.interrupted()) {
      if (o.speaks && o.job.checkpoint_path.empty())
        std::fprintf(stderr, "shbake: interrupted after %llu paths; nothing written\n",
                     static_cast<unsigned long long>(outcome.result.stats.counts.paths));
      else if (o.speaks)
        std::fprintf(stderr, "shbake: interrupted; state saved to %s (the same command with --resume %s continues)\n",
                     o.job.checkpoint_path.c_str(), o.job.checkpoint_path.c_str());
      return 130;
    }
    if (!o.report_path.empty()) write_bake_report(o.report_path, bake_report(o.job, outcome));
    if (!o.quiet) print_summary(o.job, outcome);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "shbake: error: %s\n", e.what());
    return 1;
  }
}

/// `shbake info FILE [--json]`: what a baked file holds.
int run_info_command(const std::string& path, bool json) {
  try {
    const BakeFileInfo info = describe_bake_file(path);
    if (json)
      std::printf("%s\n", bake_info_json(info).dump(2).c_str());
    else
      std::printf("%s", format_bake_info_text(info).c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "shbake info: error: %s\n", e.what());
    return 1;
  }
}

/// What `shbake merge` is given.
struct MergeCli {
  std::vector<std::string> partials, outs;
  std::string report_path;
  bool allow_gaps = false, quiet = false;
};

/// The bake job a partial was made by: its recorded command line parsed as `shbake bake` parses
/// it, with the merge's outputs in place of its own. 0, or 2 (a bad argument) with a message.
int job_of_partial(const PartialFile& p, const MergeCli& m, BakeCli& o) {
  CLI::App app{"shbake bake (as recorded in a partial)"};
  add_bake_options(app, o, false);
  add_estimator_options(app, o);
  add_distribution_options(app, o);
  std::vector<std::string> words{"shbake-bake"};
  words.insert(words.end(), p.args.begin(), p.args.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  try {
    app.parse(static_cast<int>(argv.size()), argv.data());
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "shbake merge: %s: its recorded command line does not parse: %s\n", m.partials.front().c_str(), e.what());
    return 1;
  }
  if (const int bad = finish_job(o)) return bad;
  BakeJob& job = o.job;
  const bool vertices = job.vertices, probes = job.probes;
  job.ply_path.clear();
  job.vdb_path.clear();
  for (const std::string& out : m.outs) {
    const bool ply = out.ends_with(".ply");
    if (!ply && !out.ends_with(".vdb")) {
      std::fprintf(stderr, "shbake merge: --out %s: expected a .ply (vertices) or .vdb (probes) file\n", out.c_str());
      return kBadArgument;
    }
    if (ply ? !vertices : !probes) {
      std::fprintf(stderr, "shbake merge: --out %s: the partials hold no %s\n", out.c_str(), ply ? "vertices" : "probes");
      return kBadArgument;
    }
    (ply ? job.ply_path : job.vdb_path) = out;
  }
  job.partial_path.clear();
  job.checkpoint_path.clear();
  job.resume_path.clear();
  job.references.clear();
  job.command_line = p.args;
  job.scene_dir = p.cwd;
  return 0;
}

/// `shbake merge PART... --out FILE...`: adds farm partials into the files of one bake.
int run_merge_command(const MergeCli& m) {
  try {
    const PartialFile first = read_partial(m.partials.front(), true);  // its command line; merge_partials reads the sums
    BakeCli o;
    if (const int bad = job_of_partial(first, m, o)) return bad;
    MergeReport report;
    BakeCallbacks cb;
    if (!m.quiet) cb.loaded = [&](const BakeSetup& s) { print_setup(o.job, s); };
    const BakeOutcome outcome = merge_partials(o.job, m.partials, m.allow_gaps, report, cb);
    if (!m.report_path.empty()) write_bake_report(m.report_path, bake_report(o.job, outcome));
    if (!m.quiet) {
      const BakeStats& st = outcome.result.stats;
      std::fprintf(stderr, "shbake merge: %zu partials, batches %s (%llu paths), estimated error %.2f%%\n", m.partials.size(),
                   report.merged.to_string().c_str(), static_cast<unsigned long long>(st.counts.paths), 100 * st.relative_error);
      if (!report.missing.empty()) std::fprintf(stderr, "shbake merge: warning: batches %s are missing (--allow-gaps)\n", report.missing.to_string().c_str());
      const std::string& ply = o.job.ply_path;
      const std::string& vdb = o.job.vdb_path;
      std::fprintf(stderr, "shbake merge: wrote %s\n", (ply + (ply.empty() || vdb.empty() ? "" : " and ") + vdb).c_str());
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "shbake merge: error: %s\n", e.what());
    return 1;
  }
}

/// Help and version go to stdout with status 0; any other parse error is a bad argument: its
/// message, where to find the options, and kBadArgument.
int parse_failure(const CLI::App& app, const CLI::ParseError& e) {
  if (e.get_exit_code() == 0) return app.exit(e);
  std::string where = "shbake --help";
  for (const CLI::App* sub : app.get_subcommands()) where = "shbake " + sub->get_name() + " --help";
  std::fprintf(stderr, "shbake: %s\nshbake: '%s' lists what is expected\n", e.what(), where.c_str());
  return kBadArgument;
}

/// `shbake SCENE --out ...` (no subcommand) is the shorthand of `shbake bake SCENE --out ...`.
std::vector<char*> with_default_subcommand(int argc, char** argv) {
  static char bake_word[] = "bake";
  std::vector<char*> args(argv, argv + argc);
  const std::string first = argc > 1 ? argv[1] : "";
  const bool named = first == "bake" || first == "merge" || first == "render" || first == "dering" || first == "info" || first == "--help" ||
                     first == "-h";
  if (argc > 1 && !named) args.insert(args.begin() + 1, bake_word);
  return args;
}

}  // namespace

/// The MPI ranks when shbake runs under mpirun (null for a plain run, or a build without MPI).
struct MpiSession {
#ifdef SHBAKE_WITH_MPI
  std::unique_ptr<MpiCollective> collective;
  MpiSession(int& argc, char**& argv) {
    if (!launched_by_mpi()) return;
    int provided = 0;
    MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);  // only the main thread calls MPI
    collective = std::make_unique<MpiCollective>();
  }
  ~MpiSession() {
    if (collective) {
      collective.reset();
      MPI_Finalize();
    }
  }
  /// Ends every rank: one rank's failure must not leave the others waiting in a collective.
  void abort(int status) const {
    if (collective && collective->size() > 1) MPI_Abort(MPI_COMM_WORLD, status);
  }
  const Collective* get() const { return collective.get(); }
#else
  MpiSession(int&, char**&) {}
  void abort(int) const {}
  const Collective* get() const { return nullptr; }
#endif
};

int main(int argc, char** argv) {
  MpiSession mpi(argc, argv);
  CLI::App app{"shbake: bakes the global illumination of an OBJ scene into spherical-harmonic coefficients of radiance,\n"
               "by Monte Carlo local estimates from light paths (README.md). `shbake SCENE --out ...` is short for\n"
               "`shbake bake SCENE --out ...`. Exit status: 0 done, 1 a bad file or a failure, 2 a bad argument,\n"
               "130 interrupted."};
  app.name("shbake");
  app.require_subcommand(1);
  CLI::App* bake = app.add_subcommand("bake", "Bake a scene: vertices to a .ply, probes to a .vdb, or both from the same light paths");
  BakeCli o;
  add_bake_options(*bake, o);
  add_estimator_options(*bake, o);
  add_distribution_options(*bake, o);
  CLI::App* merge = app.add_subcommand("merge", "Add farm partials (bake --batches A-B --partial FILE) into the files of one bake");
  MergeCli m;
  merge->add_option("partials", m.partials, "Partial files of one bake")->required()->check(CLI::ExistingFile);
  merge->add_option("--out", m.outs, "Output files: a .ply and/or a .vdb, as the partials' bake baked")->required();
  merge->add_flag("--allow-gaps", m.allow_gaps, "Merge even when some batches of the plan are in no partial");
  merge->add_option("--report", m.report_path, "Write a JSON report of the merged bake");
  merge->add_flag("--quiet,-q", m.quiet, "No summary");
  CLI::App* dering = app.add_subcommand("dering", std::string("Dering a baked file: ") + kDeringCommandDescription);
  DeringCommandOptions d;
  d.program = "shbake dering";
  add_dering_options(*dering, d);
  CLI::App* info = app.add_subcommand("info", "What a baked .ply or .vdb holds: order, function, points, paths, error, scene, settings, size");
  std::string info_path;
  bool info_json = false;
  info->add_option("file", info_path, "A .ply or .vdb written by shbake")->required();
  info->add_flag("--json", info_json, "Print it as JSON");
  CLI::App* render = app.add_subcommand("render", "Render an image from a camera by the seed's double local estimate (or path tracing), "
                                                  "as an exact, camera-bound reference for the bakes (docs/RENDER.md)");
  RenderCli r;
  add_render_options(*render, r);
  std::vector<char*> args = with_default_subcommand(argc, argv);
  try {
    app.parse(static_cast<int>(args.size()), args.data());
  } catch (const CLI::ParseError& e) {
    return parse_failure(app, e);
  }
  if (*dering) return run_dering_command(d);
  if (*merge) return run_merge_command(m);
  if (*render && !mpi.get()) {
    if (const int bad = finish_render_job(r)) return bad;
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    return run_render_command(r, g_interrupted);
  }
  if (mpi.get() && !*bake) {
    std::fprintf(stderr, "shbake: only `shbake bake` runs under mpirun\n");
    return kBadArgument;
  }
  if (*info) return run_info_command(info_path, info_json);
  if (const int bad = finish_job(o)) return bad;
  // The command line after `bake`, for partials and checkpoints (shbake merge parses it again).
  for (size_t i = 2; i < args.size(); ++i) o.job.command_line.emplace_back(args[i]);
  if (const Collective* c = mpi.get()) {
    o.job.params.collective = c;
    if (c->rank() != 0) {  // rank 0 speaks and writes for all
      o.quiet = true;
      o.speaks = false;
      o.report_path.clear();
    }
  }
  const int status = run_bake_command(o);
  if (status == 1) mpi.abort(status);
  return status;
}
