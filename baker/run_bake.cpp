// The bake pipeline. See run_bake.h.
#include "run_bake.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <optional>

#include "collective.h"
#include "error.h"
#include "fingerprint.h"
#include "gltf_scene.h"
#include "image_file.h"
#include "number_format.h"
#include "partial_file.h"
#include "probe_levels.h"
#include "sh.h"

namespace shbake {

namespace {

/// Loads and subdivides the scene, builds the ray tracer and the emitters, and places the points.
void load_and_place(const BakeJob& job, const BakeCallbacks& cb, BakeOutcome& out) {
  const auto t0 = std::chrono::steady_clock::now();
  std::filesystem::path scene_path(job.scene);
  if (!job.scene_dir.empty() && scene_path.is_relative()) scene_path = std::filesystem::path(job.scene_dir) / scene_path;
  SceneFile file = load_scene_file(scene_path.string());
  out.scene = std::make_unique<Scene>(std::move(file.scene));
  Scene& scene = *out.scene;
  LightSpecs given = job.lights;  // a relative sky map is where the bake ran, as the scene is (shbake merge)
  if (given.sky && !given.sky->map_path.empty() && !job.scene_dir.empty() && std::filesystem::path(given.sky->map_path).is_relative())
    given.sky->map_path = (std::filesystem::path(job.scene_dir) / given.sky->map_path).string();
  const LightSpecs specs = merge_lights(file.lights, given);
  // The refinement only places vertices (the tests' rays, and every ray of the bake, meet the same
  // surfaces on the refined mesh), so a bake without vertices leaves it out.
  if (job.refine.enabled) {
    if (job.vertices) out.setup.refine = refine_mesh(scene, specs, job.refine, job.params.threads, cb.refining);
  } else if (job.max_edge > 0) {
    subdivide_scene(scene, job.max_edge);
  }
  if (cb.warning)
    for (const auto& w : scene.warnings) cb.warning(w);
  out.tracer = std::make_unique<RayTracer>(scene);
  out.lights = std::make_unique<LightSet>(scene, specs);
  out.ctx = std::make_unique<TraceContext>(TraceContext{scene, *out.tracer, *out.lights, job.params.max_depth, job.params.rr_threshold});
  out.points = std::make_unique<SamplePoints>();
  out.points->order = job.params.order;
  if (job.vertices) *out.points = build_surface_points(scene, job.params.order, job.bands);
  ProbeParams pp = job.probe;
  // Under the sun or the sky, a probe that sees no geometry at all still sees light.
  pp.keep_open = pp.keep_open || out.lights->has_infinite();
  if (job.probes) {
    if (pp.voxel == 0) {
      const Vec3 extent = scene.bounds.hi - scene.bounds.lo;
      pp.voxel = std::max({extent.x, extent.y, extent.z}) / 32.0;
    }
    out.probes = place_probes(scene, *out.tracer, pp, out.lights.get());
    append_probes(*out.points, out.probes.position);
    if (out.probes.position.empty())
      throw InputError(job.scene, "no valid probe at voxel size " + format_double(pp.voxel) +
                                      " (every voxel centre is inside a solid, outside the scene or too close to a surface)");
  }
  if (!job.references.empty())
    out.reference = load_references(job.references, scene, *out.points, job.probes ? &out.probes : nullptr);
  out.setup.triangles = scene.triangles.size();
  out.setup.emitter_triangles = out.lights->emitter_triangles();
  out.setup.lights = out.lights->description();
  out.setup.sky = out.lights->sky_metadata();
  out.setup.sample_vertices = out.points->surface_count;
  out.setup.probes = job.probes ? &out.probes : nullptr;
  out.setup.voxel = pp.voxel;
  out.setup.load_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// The PLY's TextureFile names of the scene's textures: an image file as a path relative to the
/// PLY's folder; an image held inside a glTF file as a PNG to be written beside the PLY
/// (<stem>.texture<N>.png, its decoded sRGB bytes unchanged), listed in `embedded`.
std::vector<std::string> texture_file_names(const Scene& scene, const std::string& ply_path,
                                            std::vector<std::pair<std::string, const Texture*>>& embedded) {
  namespace fs = std::filesystem;
  std::vector<std::string> names;
  const fs::path folder = fs::absolute(fs::path(ply_path)).parent_path();
  for (size_t i = 0; i < scene.textures.size(); ++i) {
    const Texture& t = scene.textures[i];
    if (!t.file.empty()) {
      std::error_code ec;
      const fs::path rel = fs::relative(fs::absolute(t.file), folder, ec);
      names.push_back(ec || rel.empty() ? fs::absolute(t.file).string() : rel.generic_string());
    } else {
      const std::string name = fs::path(ply_path).stem().string() + ".texture" + std::to_string(i) + ".png";
      names.push_back(name);
      embedded.emplace_back((folder / name).string(), &t);
    }
  }
  return names;
}

/// The bands the points of one output store (after deringing, which may fill bands back in).
template <typename MaxBand>
BandCounts count_bands(int order, size_t points, MaxBand max_band) {
  BandCounts b;
  b.points_by_max_band.assign(size_t(order) + 1, 0);
  for (size_t p = 0; p < points; ++p) {
    const int l = max_band(p);
    ++b.points_by_max_band[size_t(l)];
    b.stored_coefficients += uint64_t(sh_count(l));
  }
  b.dense_coefficients = uint64_t(points) * uint64_t(sh_count(order));
  return b;
}

/// The files' contents from the bake, with their metadata, deringed if the job asks.
void build_outputs(const BakeJob& job, BakeOutcome& out) {
  const BakeStats& st = out.result.stats;
  std::vector<std::pair<std::string, std::string>> common_meta = {
      {"sh_basis", kShBasisSentence},
      {"units", "radiance in the scene's Ke units (linear RGB); positions in the scene file's units"},
      {"scene", job.scene},
      {"lights", out.setup.lights},
      {"estimator", job.estimator_name},
      {"paths", std::to_string(st.counts.paths)},
      {"sh_bands", band_rule_sentence(job.bands)}};
  common_meta.insert(common_meta.end(), out.setup.sky.begin(), out.setup.sky.end());
  auto dering_output = [&](int order, std::vector<float>& coeffs, size_t count, std::vector<std::pair<std::string, std::string>>& meta) {
    out.dering.push_back(dering_points(order, coeffs, count, job.dering_params));
    meta.emplace_back("sh_dering", dering_note(out.dering.back()));
  };
  if (job.vertices) {
    ShMesh& mesh = out.mesh;
    mesh = make_sh_mesh(*out.points, out.result, out.scene.get());
    mesh.metadata = common_meta;
    mesh.metadata.insert(mesh.metadata.begin() + 1, {"sh_function", mesh.textured() ? kShFunctionTextured : "outgoing radiance"});
    if (mesh.textured()) {
      mesh.metadata.push_back({"albedo_textures", "the SH hold the radiance with every albedo texture white; add (T(uv) - 1) * diffuse_rgb, T the face's "
                                                  "TextureFile at the point in linear RGB (README, 'What the PLY holds')"});
      mesh.texture_files = texture_file_names(*out.scene, job.ply_path, out.embedded_textures);
    }
    mesh.metadata.push_back({"estimated_relative_error", format_double(st.vertex_error)});
    mesh.metadata.push_back({"max_edge", max_edge_text(job, out.setup.refine)});
    if (job.dering) dering_output(mesh.order, mesh.coeffs, mesh.vertex_count(), mesh.metadata);
  }
  if (job.probes) {
    ShVolume& volume = out.volume;
    volume = make_sh_volume(*out.points, out.probes, out.result, job.bands);
    volume.metadata = common_meta;
    volume.metadata.insert(volume.metadata.begin() + 1, {"sh_function", "incident radiance"});
    volume.metadata.push_back({"estimated_relative_error", format_double(st.probe_error)});
    volume.metadata.push_back({"voxel_size", format_double(out.setup.voxel)});
    volume.metadata.push_back({"probe_clearance", format_double(out.probes.clearance)});
    volume.visibility_resolution = job.depth.resolution;
    volume.visibility = bake_probe_depth(*out.tracer, out.probes, job.depth);
    if (out.probes.levels > 1) volume.metadata.push_back({"probe_levels", probe_levels_sentence(out.probes)});
    if (job.depth.resolution > 0)
      volume.metadata.push_back({"visibility", "per probe, an octahedral map of " + std::to_string(job.depth.resolution) + "x" +
                                                   std::to_string(job.depth.resolution) +
                                                   " texels: the atlases visibility_mean and visibility_mean2 hold the mean and mean "
                                                   "square distance to the first surface, capped at " +
                                                   format_double(job.depth.max_distance_voxels) + " voxels (docs/VOLUMES.md)"});
    if (job.dering) dering_output(volume.order, volume.coeffs, volume.probe_count(), volume.metadata);
    // After deringing: a trilinear blend of non-negative corners is non-negative.
    const std::vector<float> filled_depth =
        out.probes.filled_coord.empty() ? std::vector<float>{} : bake_probe_depth(*out.tracer, filled_probe_centres(out.probes), job.depth);
    fill_interpolated_probes(volume, out.probes, filled_depth);
    out.probe_bands = count_bands(volume.order, volume.probe_count(), [&](size_t p) { return probe_max_band(volume, p); });
  }
  if (job.vertices) {
    out.vertex_bands = count_bands(out.mesh.order, out.mesh.vertex_count(), [&](size_t v) { return vertex_max_band(out.mesh, v); });
    if (job.ply_layout == PlyLayout::Dense) out.vertex_bands.stored_coefficients = out.vertex_bands.dense_coefficients;  // the file holds them all
    out.vertex_bands.dense_file_bytes = sh_ply_bytes(out.mesh, PlyLayout::Dense);
  }
}

/// Checks that can be made before loading anything.
void check_job(const BakeJob& job) {
  if (!job.ply_path.empty() && !job.vertices) throw InputError(job.ply_path, "a .ply output needs the vertices baked");
  if (!job.vdb_path.empty() && !job.probes) throw InputError(job.vdb_path, "a .vdb output needs the probes baked");
  if (job.dering && job.params.order > kMaxDeringOrder)
    throw InputError(job.scene, "deringing supports orders up to " + std::to_string(kMaxDeringOrder) + " (order " +
                                    std::to_string(job.params.order) + ")");
}

/// A partial or checkpoint of this bake's state, ready to write.
PartialFile make_partial(const BakeJob& job, const BakeFingerprint& f, const char* kind, const BakeState& state) {
  PartialFile p;
  p.kind = kind;
  p.fingerprint = f;
  p.args = job.command_line;
  p.cwd = job.scene_dir.empty() ? std::filesystem::current_path().string() : job.scene_dir;
  p.plan_batches = plan_batches(job.params.paths, state.batch_paths);
  p.state = state;
  return p;
}

/// Builds the outputs' contents and writes them (atomically).
void write_outputs(const BakeJob& job, BakeOutcome& out) {
  build_outputs(job, out);
  for (const auto& [file, texture] : out.embedded_textures) {
    std::vector<uint8_t> rgba;
    for (size_t p = 0; p < texture->srgb8().size(); p += 3) rgba.insert(rgba.end(), {texture->srgb8()[p], texture->srgb8()[p + 1], texture->srgb8()[p + 2], 255});
    write_png(file, texture->width(), texture->height(), rgba);
  }
  if (!job.ply_path.empty()) {
    write_sh_ply(job.ply_path, out.mesh, job.ply_layout);
    out.vertex_bands.file_bytes = std::filesystem::file_size(job.ply_path);
  }
  if (!job.vdb_path.empty()) {
    out.vdb_write = write_sh_vdb(job.vdb_path, out.volume, job.compress_vdb);
    out.probe_bands.file_bytes = out.vdb_write.bytes;
  }
}

}  // namespace

std::string max_edge_text(const BakeJob& job, const RefineStats& stats) {
  return job.refine.enabled ? refine_description(job.refine, stats) : format_double(job.max_edge);
}

BakeOutcome run_bake(const BakeJob& job, const BakeCallbacks& cb) {
  check_job(job);
  BakeOutcome out;
  load_and_place(job, cb, out);
  BakeParams params = job.params;
  if (!job.references.empty()) params.reference = &out.reference;
  const bool keeps_state = !job.partial_path.empty() || !job.checkpoint_path.empty() || !job.resume_path.empty();
  const BakeFingerprint fingerprint =
      keeps_state ? make_fingerprint(job, *out.scene, *out.points, out.setup.voxel, out.setup.lights) : BakeFingerprint{};
  std::optional<PartialFile> resume;
  if (!job.resume_path.empty()) {
    resume = read_partial(job.resume_path);
    const std::string diff = fingerprint_difference(resume->fingerprint, job.resume_path, fingerprint, "this bake");
    if (!diff.empty()) throw InputError(job.resume_path, "not a checkpoint of this bake: " + diff);
    params.resume = &resume->state;
    out.setup.resumed_batches = resume->state.done.size();
    out.setup.resumed_paths = resume->state.counts.paths;
  }
  if (cb.loaded) cb.loaded(out.setup);
  StateCallback on_state;
  if (!job.checkpoint_path.empty())
    on_state = [&](const BakeState& state) { write_partial(job.checkpoint_path, make_partial(job, fingerprint, "checkpoint", state)); };
  out.result = bake(*out.ctx, *out.points, params, cb.progress, on_state);
  if (out.interrupted()) return out;
  if (params.collective && params.collective->rank() != 0) return out;  // rank 0 writes for all ranks
  if (!job.partial_path.empty()) {
    write_partial(job.partial_path, make_partial(job, fingerprint, "partial", out.result.state));
    return out;
  }
  write_outputs(job, out);
  return out;
}

BakeOutcome merge_partials(const BakeJob& job, const std::vector<std::string>& partials, bool allow_gaps, MergeReport& report,
                           const BakeCallbacks& cb) {
  check_job(job);
  if (partials.empty()) throw InputError("", "no partial to merge");
  BakeOutcome out;
  load_and_place(job, cb, out);
  if (cb.loaded) cb.loaded(out.setup);
  const BakeFingerprint fingerprint = make_fingerprint(job, *out.scene, *out.points, out.setup.voxel, out.setup.lights);
  BakeState total;
  std::vector<std::pair<std::string, BatchSet>> held;
  for (const std::string& path : partials) {
    PartialFile p = read_partial(path);
    const std::string diff = fingerprint_difference(p.fingerprint, path, fingerprint, "the bake it names (" + job.scene + ")");
    if (!diff.empty()) throw InputError(path, "not a partial of the same bake as " + partials.front() + ": " + diff);
    for (const auto& [other, batches] : held) {
      const BatchSet both = batches.intersection(p.state.done);
      if (!both.empty()) throw InputError(path, "its batches overlap those of " + other + ": " + both.to_string());
    }
    if (held.empty()) {
      total.stats = ExactStatistics(p.state.stats.slots(), p.state.stats.scale_exponent());
      total.batch_paths = p.state.batch_paths;
      report.plan_batches = p.plan_batches;
    } else if (p.state.batch_paths != total.batch_paths) {
      throw InputError(path, std::to_string(p.state.batch_paths) + " paths per batch where " + partials.front() + " has " +
                                 std::to_string(total.batch_paths));
    }
    if (p.state.stats.slots() != total.stats.slots() || p.state.stats.scale_exponent() != total.stats.scale_exponent())
      throw InputError(path, "its sums do not fit the points of " + partials.front());
    total.stats.merge(p.state.stats);
    total.counts += p.state.counts;
    total.done.add(p.state.done);
    total.seconds += p.state.seconds;
    held.emplace_back(path, std::move(p.state.done));
  }
  report.merged = total.done;
  const uint64_t end = report.plan_batches > 0 ? report.plan_batches
                                               : (total.done.empty() ? 0 : total.done.ranges().back().second);
  report.missing = total.done.missing(end);
  if (!report.missing.empty() && !allow_gaps)
    throw InputError("", "batches " + report.missing.to_string() + " of the plan's " + std::to_string(end) +
                             " are in no partial (--allow-gaps merges what there is)");
  BakeParams params = job.params;
  out.result = summarise_state(*out.ctx, *out.points, params, std::move(total));
  write_outputs(job, out);
  return out;
}

}  // namespace shbake
