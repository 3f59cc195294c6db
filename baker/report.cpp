// Builds the JSON report of a bake from its job and outcome. See report.h; every key is in docs/REPORT.md.
#include "report.h"

#include "atomic_file.h"

namespace shbake {

namespace {

nlohmann::json probes_json(const BakeJob& job, const BakeOutcome& o) {
  const BakeStats& st = o.result.stats;
  return {{"voxel", o.setup.voxel},
          {"clearance", o.probes.clearance},
          {"candidates", o.probes.candidates},
          {"valid", o.probes.position.size()},
          {"moved", o.probes.moved_count},
          {"levels", o.probes.levels},
          {"interpolated", o.probes.filled_coord.size()},
          {"kept_for_light", o.probes.kept_for_light},
          {"light_test_rays", o.probes.light_test_rays},
          {"left_out", {{"inside_solid_or_outside_scene", o.probes.inside_solid},
                        {"no_geometry_around", o.probes.no_geometry},
                        {"too_close_to_a_surface", o.probes.too_close}}},
          {"estimated_relative_error", st.probe_error},
          {"file_bytes", o.vdb_write.bytes},
          {"write_seconds", o.vdb_write.seconds},
          {"compressed", job.compress_vdb}};
}

nlohmann::json pilot_json(const BakeStats& st) {
  return {{"paths", st.pilot.paths},
          {"rays", st.pilot.rays()},
          {"shadow_rays", st.pilot.shadow_rays},
          {"gather_rays", st.pilot.gather_rays},
          {"path_rays", st.pilot.path_rays},
          {"boosted_points", st.adaptation.boosted},
          {"gathers_only_points", st.adaptation.gathers_only},
          {"mean_gather_boost", st.adaptation.mean_boost},
          {"roulette_sides", st.adaptation.roulette_sides},
          {"unlit_sides", st.adaptation.unlit_sides},
          {"definition",
           "a pilot of light paths, thrown away, measures each point side's error and received light (the probes' "
           "alone unless one of the vertices' settings below reads theirs); with "
           "--connection-roulette, each lit side's roulette threshold is kappa times its received C_0 per path; with "
           "--max-gather-boost, probes above the median error get up to that many times the gathers, and the worst are "
           "estimated by their gathers alone; with --unlit-sides, a surface point side that received nothing while its "
           "other side was lit, and that sees no surface's front, takes that share of its connections and gathers; with --point-target-error, each point's number of batches"}};
}

nlohmann::json truth_json(const TrueError& t, double seconds) {
  nlohmann::json j = {{"true_relative_error", t.relative_error},
                      {"rel_mse", t.rel_mse},
                      {"reference_rel_mse", t.reference_rel_mse},
                      {"compared_sides", t.sides}};
  if (t.vertex_sides)
    j.update({{"vertex_rel_mse", t.vertex_rel_mse}, {"vertex_reference_rel_mse", t.vertex_reference_rel_mse}, {"vertex_compared_sides", t.vertex_sides}});
  if (t.probe_sides)
    j.update({{"probe_rel_mse", t.probe_rel_mse}, {"probe_reference_rel_mse", t.probe_reference_rel_mse}, {"probe_compared_sides", t.probe_sides}});
  if (t.rel_mse > 0 && seconds > 0) j["figure_of_merit"] = 1.0 / (t.rel_mse * seconds);
  return j;
}

/// The error against time: the bake's state at checkpoints spaced by a constant factor in time.
nlohmann::json checkpoints_json(const BakeStats& st) {
  nlohmann::json hist = nlohmann::json::array();
  for (const auto& c : st.history) {
    nlohmann::json j = {{"seconds", c.seconds}, {"paths", c.paths}, {"rays", c.rays}, {"batches", c.batches},
                        {"estimated_relative_error", c.relative_error}};
    if (c.has_true_error) j.update(truth_json(c.truth, c.seconds));
    hist.push_back(j);
  }
  return hist;
}

void add_dering(nlohmann::json& r, const BakeOutcome& o) {
  nlohmann::json d = nlohmann::json::array();
  for (const DeringStats& ds : o.dering)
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
  r["dering_definition"] =
      "per output (.ply first): radiance made non-negative on the constraint directions with the smallest L2 change; "
      "worst_* are the most negative radiance before and after, *_relative_*_check the worst dip relative to the "
      "point's peak on an independent random set; the estimated and true errors are of the bake before it";
  r["dering"] = d;
}

nlohmann::json band_counts_json(const BandCounts& b) {
  return {{"points_by_max_band", b.points_by_max_band},
          {"stored_coefficients", b.stored_coefficients},
          {"dense_coefficients", b.dense_coefficients},
          {"stored_share", b.dense_coefficients > 0 ? double(b.stored_coefficients) / double(b.dense_coefficients) : 1.0},
          {"file_bytes", b.file_bytes}};
}

}  // namespace

nlohmann::json bake_report(const BakeJob& job, const BakeOutcome& o) {
  const BakeStats& st = o.result.stats;
  const double rays = double(st.counts.rays());
  std::vector<std::string> outs;
  if (!job.ply_path.empty()) outs.push_back(job.ply_path);
  if (!job.vdb_path.empty()) outs.push_back(job.vdb_path);
  nlohmann::json r;
  r["scene"] = job.scene;
  r["out"] = outs;
  r["estimator"] = job.estimator_name;
  r["stopped_by"] = st.stopped_by;
  if (job.params.target_error > 0) r["target_error"] = job.params.target_error;
  r["order"] = job.params.order;
  if (job.refine.enabled && !o.setup.refine.ran) {
    r["max_edge"] = "auto, not run: no vertices to bake";
  } else if (job.refine.enabled) {
    const RefineStats& rs = o.setup.refine;
    r["max_edge"] = max_edge_text(job, rs);
    r["refine"] = {{"coarse", rs.coarse},
                   {"fine", rs.fine},
                   {"tolerance", job.refine.tolerance},
                   {"light_samples", job.refine.light_samples},
                   {"gathers", job.refine.gathers},
                   {"rounds", rs.rounds},
                   {"coarse_triangles", rs.coarse_triangles},
                   {"coarse_vertices", rs.coarse_vertices},
                   {"triangles", rs.triangles},
                   {"vertices", rs.vertices},
                   {"triangles_tested", rs.tested},
                   {"triangles_split", rs.split_for_light},
                   {"triangles_split_covered", rs.split_for_cover},
                   {"shadow_rays", rs.shadow_rays},
                   {"irradiance_floor", rs.floor},
                   {"seconds", rs.seconds}};
  } else {
    r["max_edge"] = job.max_edge;
  }
  r["triangles"] = o.setup.triangles;
  r["lights"] = o.setup.lights;
  r["sample_points"] = o.points->size();
  r["sample_vertices"] = o.points->surface_count;
  r["output_vertices"] = job.vertices ? o.mesh.vertex_count() : 0;
  if (job.probes) r["probes"] = probes_json(job, o);
  r["threads"] = st.threads;
  r["ranks"] = st.ranks;
  r["collective_seconds"] = st.collective_seconds;
  r["collectives"] = st.collectives;
  r["reduction_seconds"] = st.reduction_seconds;
  r["reductions"] = st.reductions;
  r["reduction_bytes"] = st.reduction_bytes;
  r["seed"] = job.params.seed;
  r["paths"] = st.counts.paths;
  r["batches"] = st.batches;
  r["batch_paths"] = st.batch_paths;
  r["path_nodes"] = st.counts.nodes;
  r["load_seconds"] = o.setup.load_seconds;
  r["seconds"] = st.seconds;
  r["paths_per_second"] = st.counts.paths / st.seconds;
  r["shadow_rays"] = st.counts.shadow_rays;
  r["shadow_rays_per_second"] = st.counts.shadow_rays / st.seconds;
  r["path_rays"] = st.counts.path_rays;
  r["connection_roulette"] = job.params.estimator == EstimatorKind::Local ? job.params.kernel.connection_roulette : 0.0;
  r["roulette_skipped"] = st.counts.roulette_skipped;
  r["unlit_side_share"] = job.params.estimator == EstimatorKind::Local ? job.params.kernel.unlit_side_share : 1.0;
  r["unlit_skipped"] = st.counts.unlit_skipped;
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
  r["light_paths"] = job.params.estimator == EstimatorKind::Local ? (job.params.kernel.sobol_light_paths ? "sobol" : "independent") : "independent";
  r["sobol_bounces"] = job.params.estimator == EstimatorKind::Local && job.params.kernel.sobol_light_paths ? job.params.kernel.sobol_bounces : 0;
  r["gather_directions"] = job.params.estimator == EstimatorKind::Local ? (job.params.kernel.stratified_gathers ? "sobol" : "independent") : "none";
  r["gather_numbers"] = job.params.estimator == EstimatorKind::Local ? (job.params.kernel.shared_gather_numbers ? "shared" : "per-point") : "none";
  r["weights"] = job.params.estimator == EstimatorKind::Local ? (job.params.kernel.balance_weights ? "balance" : "clamp") : "none";
  if (job.params.estimator == EstimatorKind::Local) {
    const KernelParams& k = job.params.kernel;
    const GatherRate& g = st.gather_rate;
    nlohmann::json rate = {{"rule", k.auto_gathers ? "auto" : "fixed"}, {"base", k.gathers_per_path}};
    if (g.chosen) {
      rate["seconds"] = g.seconds;
      for (const auto& [name, kind] : {std::pair{"vertices", &g.surfaces}, std::pair{"probes", &g.probes}})
        if (kind->points > 0)
          rate[name] = {{"points", kind->points},
                        {"chosen", kind->rate},
                        {"connection_rays_per_path", kind->connection_rays_per_path},
                        {"gather_rays_per_path", kind->gather_rays_per_path}};
    }
    rate["near_gathers"] = k.near_gathers;
    rate["enclosed_sides"] = g.enclosed_sides;
    rate["definition"] =
        "compensation gathers per point side and light path before a probe's boost: fixed, the base as given (--gathers X); "
        "auto (--gathers auto, the default), for the vertices the base times sqrt(connection rays / gather rays per light path "
        "at the base) of the vertices, within [base / 16, base], both counted on a fixed pilot stream and a subset of the "
        "points; the probes keep the base, their gathers allocated probe by probe after the pilots, and their costs are "
        "given for the record (local_estimator.cpp, choose_gather_rate); with --near-gathers M, an enclosed vertex side (its "
        "hemisphere closed within 1% of the diagonal) is estimated by its gathers alone at M times its rate (set_near_boosts)";
    r["gather_rate"] = rate;
  }
  r["pilot"] = pilot_json(st);
  if (st.point_stops.target > 0)
    r["point_stops"] = {{"target", st.point_stops.target},
                        {"safety", st.point_stops.safety},
                        {"points", st.point_stops.points},
                        {"median_batches", st.point_stops.median_batches},
                        {"max_batches", st.point_stops.max_batches},
                        {"share", st.point_stops.share},
                        {"definition",
                         "--point-target-error: the points given a last batch before the end (from the pilot's error: its "
                         "predicted batches to reach the target, times the safety factor, at least 16), the median and largest "
                         "of those counts, and the share of points x batches that ran"}};
  r["estimated_relative_error"] = st.relative_error;
  if (job.vertices) r["vertex_estimated_relative_error"] = st.vertex_error;
  r["estimated_relative_error_definition"] =
      "RMS over lit vertices (and sides) of sqrt(sum of squared standard errors of the coefficient means / (sum of "
      "squared means less the sum of squared standard errors, at least 1% of the former)), channels and "
      "coefficients summed: by Parseval, the relative RMS standard error of each vertex's radiance over "
      "directions, averaged in the RMS sense over vertices (docs/ERROR.md)";
  r["point_relative_error_median"] = st.point_error_median;
  r["point_relative_error_p95"] = st.point_error_p95;
  r["checkpoints"] = checkpoints_json(st);
  if (job.dering) add_dering(r, o);
  {
    nlohmann::json b = {{"rule", band_rule_name(job.bands)}, {"definition", band_rule_sentence(job.bands)}};
    if (job.vertices) {
      b["vertices"] = band_counts_json(o.vertex_bands);
      b["vertices"]["ply_layout"] = job.ply_layout == PlyLayout::Sparse ? "sparse" : "dense";
      b["vertices"]["dense_file_bytes"] = o.vertex_bands.dense_file_bytes;
    }
    if (job.probes) b["probes"] = band_counts_json(o.probe_bands);
    r["bands"] = b;
  }
  if (st.has_true_error) {
    r["reference"] = o.reference.description;
    r["reference_unmatched_probes"] = o.reference.unmatched;
    r.update(truth_json(st.truth, st.seconds));
    r["true_error_definition"] =
        "sqrt of rel_mse, the mean over compared point sides of sum_kc (x - r)^2 / (sum_kc r^2 + eps): each point's "
        "squared L2 error over directions relative to its mean square radiance (docs/ERROR.md); "
        "reference_rel_mse is the reference's own estimated share of it";
  }
  return r;
}

nlohmann::json render_report(const RenderJob& job, const RenderOutcome& o) {
  const BakeStats& st = o.result.stats;
  std::vector<std::string> outs;
  for (const std::string* f : {&job.exr_path, &job.png_path, &job.error_path})
    if (!f->empty()) outs.push_back(*f);
  nlohmann::json r;
  r["command"] = "render";
  r["scene"] = job.scene;
  r["out"] = outs;
  r["estimator"] = job.estimator_name;
  r["camera"] = format_camera(job.view.camera);
  r["width"] = job.view.width;
  r["height"] = job.view.height;
  r["multiplicity"] = job.view.multiplicity;
  r["max_mirrors"] = job.view.max_mirrors;
  r["stopped_by"] = st.stopped_by;
  if (job.params.target_error > 0) r["target_error"] = job.params.target_error;
  r["triangles"] = o.setup.triangles;
  r["lights"] = o.setup.lights;
  r["threads"] = st.threads;
  r["seed"] = job.params.seed;
  r["paths"] = st.counts.paths;
  r["paths_definition"] = job.params.estimator == EstimatorKind::Forward ? "samples per pixel" : "light paths, each connected to every pixel";
  r["batches"] = st.batches;
  r["batch_paths"] = st.batch_paths;
  r["path_nodes"] = st.counts.nodes;
  r["load_seconds"] = o.setup.load_seconds;
  r["seconds"] = st.seconds;
  r["shadow_rays"] = st.counts.shadow_rays;
  r["path_rays"] = st.counts.path_rays;
  r["gather_rays"] = st.counts.gather_rays;
  r["rays_per_second"] = double(st.counts.rays()) / st.seconds;
  r["clamp_radius"] = o.clamp_radius;
  r["compensation_share"] = st.counts.compensation_share();
  r["rr_threshold"] = st.rr_threshold;
  r["max_depth"] = st.max_depth;
  r["estimated_relative_error"] = st.relative_error;
  r["estimated_relative_error_definition"] =
      "RMS over lit pixels of each pixel's relative standard error, sqrt(sum_c se_c^2 / (sum_c m_c^2 - sum_c se_c^2)), "
      "se from the spread of batch means (docs/ERROR.md, docs/RENDER.md)";
  r["pixel_relative_error_median"] = st.point_error_median;
  r["pixel_relative_error_p95"] = st.point_error_p95;
  r["checkpoints"] = checkpoints_json(st);
  if (st.has_true_error) {
    r["reference"] = o.reference.description;
    r.update(truth_json(st.truth, st.seconds));
    r["true_error_definition"] = "sqrt of rel_mse, the mean over the reference's lit pixels of sum_c (x - r)^2 / (sum_c r^2 + eps)";
  }
  return r;
}

void write_bake_report(const std::string& path, const nlohmann::json& report) {
  AtomicFile file(path);
  file.stream() << report.dump(2) << "\n";
  file.commit();
}

}  // namespace shbake
