// The bake pipeline. See run_bake.h.
#include "run_bake.h"

#include <algorithm>
#include <chrono>

#include "error.h"
#include "number_format.h"

namespace shbake {

namespace {

/// Loads and subdivides the scene, builds the ray tracer and the emitters, and places the points.
void load_and_place(const BakeJob& job, const BakeCallbacks& cb, BakeOutcome& out) {
  const auto t0 = std::chrono::steady_clock::now();
  out.scene = std::make_unique<Scene>(load_obj_scene(job.scene));
  Scene& scene = *out.scene;
  if (job.max_edge > 0) subdivide_scene(scene, job.max_edge);
  if (cb.warning)
    for (const auto& w : scene.warnings) cb.warning(w);
  out.tracer = std::make_unique<RayTracer>(scene);
  out.emitters = std::make_unique<EmitterSet>(scene);
  out.ctx = std::make_unique<TraceContext>(TraceContext{scene, *out.tracer, *out.emitters, job.params.max_depth, job.params.rr_threshold});
  out.points = std::make_unique<SamplePoints>();
  out.points->order = job.params.order;
  if (job.vertices) *out.points = build_surface_points(scene, job.params.order);
  ProbeParams pp = job.probe;
  if (job.probes) {
    if (pp.voxel == 0) {
      const Vec3 extent = scene.bounds.hi - scene.bounds.lo;
      pp.voxel = std::max({extent.x, extent.y, extent.z}) / 32.0;
    }
    out.probes = place_probes(scene, *out.tracer, pp);
    append_probes(*out.points, out.probes.position);
    if (out.probes.position.empty())
      throw InputError(job.scene, "no valid probe at voxel size " + format_double(pp.voxel) +
                                      " (every voxel centre is inside a solid, outside the scene or too close to a surface)");
  }
  if (!job.references.empty())
    out.reference = load_references(job.references, scene, *out.points, job.probes ? &out.probes : nullptr);
  out.setup.triangles = scene.triangles.size();
  out.setup.emitter_triangles = out.emitters->size();
  out.setup.sample_vertices = out.points->surface_count;
  out.setup.probes = job.probes ? &out.probes : nullptr;
  out.setup.voxel = pp.voxel;
  out.setup.load_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// The files' contents from the bake, with their metadata, deringed if the job asks.
void build_outputs(const BakeJob& job, BakeOutcome& out) {
  const BakeStats& st = out.result.stats;
  const std::vector<std::pair<std::string, std::string>> common_meta = {
      {"sh_basis", kShBasisSentence},
      {"units", "radiance in the scene's Ke units (linear RGB); positions in the OBJ's units"},
      {"scene", job.scene},
      {"estimator", job.estimator_name},
      {"paths", std::to_string(st.counts.paths)}};
  auto dering_output = [&](int order, std::vector<float>& coeffs, size_t count, std::vector<std::pair<std::string, std::string>>& meta) {
    out.dering.push_back(dering_points(order, coeffs, count, job.dering_params));
    meta.emplace_back("sh_dering", dering_note(out.dering.back()));
  };
  if (job.vertices) {
    ShMesh& mesh = out.mesh;
    mesh = make_sh_mesh(*out.points, out.result);
    mesh.metadata = common_meta;
    mesh.metadata.insert(mesh.metadata.begin() + 1, {"sh_function", "outgoing radiance"});
    mesh.metadata.push_back({"estimated_relative_error", format_double(st.vertex_error)});
    mesh.metadata.push_back({"max_edge", format_double(job.max_edge)});
    if (job.dering) dering_output(mesh.order, mesh.coeffs, mesh.vertex_count(), mesh.metadata);
  }
  if (job.probes) {
    ShVolume& volume = out.volume;
    volume = make_sh_volume(*out.points, out.probes, out.result);
    volume.metadata = common_meta;
    volume.metadata.insert(volume.metadata.begin() + 1, {"sh_function", "incident radiance"});
    volume.metadata.push_back({"estimated_relative_error", format_double(st.probe_error)});
    volume.metadata.push_back({"voxel_size", format_double(out.setup.voxel)});
    volume.metadata.push_back({"probe_clearance", format_double(out.probes.clearance)});
    if (job.dering) dering_output(volume.order, volume.coeffs, volume.probe_count(), volume.metadata);
  }
}

}  // namespace

BakeOutcome run_bake(const BakeJob& job, const BakeCallbacks& cb) {
  if (!job.ply_path.empty() && !job.vertices) throw InputError(job.ply_path, "a .ply output needs the vertices baked");
  if (!job.vdb_path.empty() && !job.probes) throw InputError(job.vdb_path, "a .vdb output needs the probes baked");
  if (job.dering && job.params.order > kMaxDeringOrder)
    throw InputError(job.scene, "deringing supports orders up to " + std::to_string(kMaxDeringOrder) + " (order " +
                                    std::to_string(job.params.order) + ")");
  BakeOutcome out;
  load_and_place(job, cb, out);
  if (cb.loaded) cb.loaded(out.setup);
  BakeParams params = job.params;
  if (!job.references.empty()) params.reference = &out.reference;
  out.result = bake(*out.ctx, *out.points, params, cb.progress);
  if (out.interrupted()) return out;
  build_outputs(job, out);
  if (!job.ply_path.empty()) write_sh_ply(job.ply_path, out.mesh);
  if (!job.vdb_path.empty()) out.vdb_write = write_sh_vdb(job.vdb_path, out.volume, job.compress_vdb);
  return out;
}

}  // namespace shbake
