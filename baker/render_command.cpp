// The render command. See render_command.h.
#include "render_command.h"

#include <cstdio>

#include "cli_checks.h"
#include "progress_bar.h"
#include "report.h"

namespace shbake {

namespace {
constexpr int kBadArgument = 2;

/// IMAGE.exr -> IMAGE.png, beside it.
std::string preview_path_of(const std::string& exr) { return exr.substr(0, exr.size() - 4) + ".png"; }
}  // namespace

void add_render_options(CLI::App& app, RenderCli& o) {
  RenderJob& job = o.job;
  app.add_option("scene", job.scene, "Scene to render (Wavefront OBJ with its MTL, or glTF 2.0: .gltf, .glb)")->required()->check(CLI::ExistingFile);
  app.add_option("--camera", o.camera, "ex,ey,ez,tx,ty,tz,ux,uy,uz,fovy_degrees: eye, target, up and vertical field of view (shview's)")
      ->required();
  app.add_option("--size", o.size, "Image size WxH")->capture_default_str();
  add_light_options(app, o.lights);
  app.add_option("--out", job.exr_path, "Linear radiance, float RGB OpenEXR (.exr)")->required();
  o.preview_opt = app.add_option("--preview", job.png_path, "Tone-mapped preview PNG (default: the --out name with .png)");
  app.add_flag("--no-preview", o.no_preview, "Write no preview PNG");
  app.add_option("--error-image", job.error_path, "Per-pixel standard error of the radiance (EXR, from the spread of batch means)");
  app.add_option("--reference", job.reference_path, "An EXR of the same view and size: the true error at every checkpoint of --report")
      ->check(CLI::ExistingFile);
  app.add_option("--multiplicity", job.view.multiplicity,
                 "Keep only the light reflected exactly K times between its emitter and the eye (0: emitters seen directly; "
                 "1: direct light; the seed's figs. 3-5 with --paths 1)")
      ->check(cli::between(0, 1e6));
  app.add_option("--max-mirrors", job.view.max_mirrors, "Mirror reflections a camera ray follows before it sees black")
      ->check(cli::between(0, 1000))
      ->capture_default_str();
  o.paths_opt = app.add_option("--paths", job.params.paths, "Stop after this many light paths (forward: samples per pixel)");
  app.add_option("--time", job.params.seconds, "Stop after this many seconds (default 10 when --paths is not given)")->check(cli::positive());
  app.add_option("--target-error", job.params.target_error, "Stop once the estimated relative error over lit pixels is at most this")
      ->check(cli::positive());
  app.add_option("--estimator", job.estimator_name,
                 "local: the double local estimate, light paths connected to every pixel; forward: path tracing from the eye "
                 "(next-event estimation and MIS)")
      ->check(CLI::IsMember({"local", "forward"}))
      ->capture_default_str();
  app.add_option("--seed", job.params.seed, "Random seed; with --paths the image is the same for any --threads")->capture_default_str();
  app.add_option("--threads", job.params.threads, "Worker threads (0: all cores)")->check(cli::non_negative())->capture_default_str();
  app.add_option("--clamp-radius", job.params.kernel.clamp_fraction,
                 "Kernel clamp radius as a fraction of the scene's diagonal (Kollig-Keller gathers inside it; 0: off)")
      ->check(cli::non_negative())
      ->capture_default_str();
  app.add_option("--gathers", job.params.kernel.gathers_per_path, "Compensation gather rays per pixel, per light path")
      ->check(cli::non_negative())
      ->capture_default_str();
  app.add_option("--rr-threshold", job.params.rr_threshold, "Russian roulette starts once a path's throughput falls below this")
      ->check(cli::between(1e-6, 1))
      ->capture_default_str();
  app.add_option("--max-depth", job.params.max_depth, "Safety cap on bounces per path")->check(cli::between(1, 1e8))->capture_default_str();
  app.add_option("--batch-paths", job.params.batch_paths, "Light paths (forward: samples per pixel) per batch (0: chosen from the budget)")
      ->check(cli::non_negative())
      ->capture_default_str();
  app.add_option("--light-paths", o.light_paths, "Light paths' emission and first bounce: sobol or independent")
      ->check(CLI::IsMember({"sobol", "independent"}))
      ->capture_default_str();
  app.add_option("--tone", o.tone, "Tone map of the preview: aces, clamp or reinhard (shview's)")->capture_default_str();
  app.add_option("--exposure", job.exposure_stops, "Exposure of the preview in stops (radiance times 2^stops)")->capture_default_str();
  app.add_option("--report", o.report_path, "Write a JSON report: paths, time, rays, estimated (and true) error against time");
  app.add_flag("--quiet,-q", o.quiet, "No progress bar or summary");
}

int finish_render_job(RenderCli& o) {
  RenderJob& job = o.job;
  auto bad = [](const std::string& what) {
    std::fprintf(stderr, "shbake render: %s\n", what.c_str());
    return kBadArgument;
  };
  if (const std::string e = finish_light_options(o.lights, job.lights); !e.empty()) return bad(e);
  try {
    job.view.camera = parse_camera(o.camera);
  } catch (const std::invalid_argument& e) {
    return bad("--camera " + o.camera + ": " + e.what());
  }
  char x = 0, extra = 0;
  if (std::sscanf(o.size.c_str(), "%d%c%d%c", &job.view.width, &x, &job.view.height, &extra) != 3 || x != 'x' || job.view.width <= 0 ||
      job.view.height <= 0 || job.view.width > 16384 || job.view.height > 16384)
    return bad("--size " + o.size + ": expected WxH, each from 1 to 16384, for example 512x512");
  if (!job.exr_path.ends_with(".exr")) return bad("--out " + job.exr_path + ": expected an .exr file name");
  if (!job.error_path.empty() && !job.error_path.ends_with(".exr")) return bad("--error-image " + job.error_path + ": expected an .exr file name");
  if (o.no_preview && o.preview_opt->count()) return bad("--preview and --no-preview contradict each other");
  if (o.no_preview) job.png_path.clear();
  else if (job.png_path.empty()) job.png_path = preview_path_of(job.exr_path);
  if (!job.png_path.empty() && !job.png_path.ends_with(".png")) return bad("--preview " + job.png_path + ": expected a .png file name");
  try {
    job.tone = parse_tone(o.tone);
  } catch (const std::invalid_argument& e) {
    return bad(std::string("--tone: ") + e.what());
  }
  if (o.paths_opt->count() && job.params.paths == 0) return bad("--paths must be at least 1");
  if (job.params.paths == 0 && job.params.seconds == 0 && job.params.target_error == 0) job.params.seconds = 10.0;
  job.params.estimator = job.estimator_name == "forward" ? EstimatorKind::Forward : EstimatorKind::Local;
  job.params.kernel.sobol_light_paths = o.light_paths == "sobol";
  return 0;
}

int run_render_command(const RenderCli& o, const std::atomic<bool>& interrupted) {
  const RenderJob& job = o.job;
  try {
    ProgressBar bar(!o.quiet);
    BakeCallbacks cb;
    if (!o.quiet) {
      cb.warning = [&](const std::string& w) { std::fprintf(stderr, "shbake render: %s: warning: %s\n", job.scene.c_str(), w.c_str()); };
      cb.loaded = [&](const BakeSetup& s) {
        std::fprintf(stderr, "shbake render: %s: %zu triangles; lights: %s; %dx%d pixels, %s\n", job.scene.c_str(), s.triangles, s.lights.c_str(),
                     job.view.width, job.view.height,
                     job.params.estimator == EstimatorKind::Forward ? "path tracing from the eye" : "double local estimate");
      };
    }
    cb.progress = [&](const BakeProgress& p) {
      bar.update(p);
      return !interrupted.load();
    };
    const RenderOutcome outcome = run_render(job, cb);
    bar.finish();
    if (outcome.interrupted()) {
      std::fprintf(stderr, "shbake render: interrupted after %llu paths; nothing written\n",
                   static_cast<unsigned long long>(outcome.result.stats.counts.paths));
      return 130;
    }
    if (!o.report_path.empty()) write_bake_report(o.report_path, render_report(job, outcome));
    if (!o.quiet) {
      const BakeStats& st = outcome.result.stats;
      const bool forward = job.params.estimator == EstimatorKind::Forward;
      std::fprintf(stderr, "shbake render: %llu %s in %.1f s (%.2f M rays/s), estimated error %.2f%% (median pixel %.2f%%)\n",
                   static_cast<unsigned long long>(st.counts.paths), forward ? "samples per pixel" : "light paths", st.seconds,
                   double(st.counts.rays()) / st.seconds * 1e-6, 100 * st.relative_error, 100 * st.point_error_median);
      if (!forward)
        std::fprintf(stderr, "shbake render: %.1f%% of the energy came through the near-field compensation\n", 100 * st.counts.compensation_share());
      if (st.has_true_error)
        std::fprintf(stderr, "shbake render: true error against %s: %.3f%% (relative MSE %.3g)\n", outcome.reference.description.c_str(),
                     100 * st.truth.relative_error, st.truth.rel_mse);
      std::string wrote = job.exr_path;
      if (!job.png_path.empty()) wrote += ", " + job.png_path;
      if (!job.error_path.empty()) wrote += ", " + job.error_path;
      std::fprintf(stderr, "shbake render: wrote %s\n", wrote.c_str());
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "shbake render: error: %s\n", e.what());
    return 1;
  }
}

}  // namespace shbake
