// The bake fingerprint. See fingerprint.h.
#include "fingerprint.h"

#include "fnv_hash.h"
#include "number_format.h"

namespace shbake {

std::string BakeFingerprint::digest() const {
  FnvHash h;
  for (const auto& [name, value] : settings) {
    h.bytes(name.data(), name.size() + 1);
    h.bytes(value.data(), value.size() + 1);
  }
  h.bytes(scene_hash.data(), scene_hash.size());
  h.bytes(points_hash.data(), points_hash.size());
  return h.hex();
}

namespace {

/// The probe regions, every number exact ("-" for none).
std::string region_text(const std::vector<Bounds>& regions) {
  std::string s;
  for (const Bounds& r : regions) {
    s += s.empty() ? "" : " ";
    for (int a = 0; a < 6; ++a) s += (a ? "," : "") + format_double(a < 3 ? r.lo[a] : r.hi[a - 3]);
  }
  return s.empty() ? "-" : s;
}

}  // namespace

BakeFingerprint make_fingerprint(const BakeJob& job, const Scene& scene, const SamplePoints& points, double voxel, const std::string& lights) {
  const BakeParams& p = job.params;
  const KernelParams& k = p.kernel;
  BakeFingerprint f;
  // A new BakeJob, BakeParams, KernelParams or ProbeParams field that changes the sums belongs here.
  f.settings = {
      {"--estimator", job.estimator_name},
      {"--order", std::to_string(p.order)},
      {"--seed", std::to_string(p.seed)},
      {"--paths", std::to_string(p.paths)},
      {"--batch-paths", std::to_string(p.batch_paths)},
      {"--max-edge", job.refine.enabled ? refine_setting(job.refine) : format_double(job.max_edge)},
      {"vertices (.ply)", job.vertices ? "yes" : "no"},
      {"probes (.vdb)", job.probes ? "yes" : "no"},
      {"--voxel", job.probes ? format_double(voxel) : "-"},
      {"--clearance", format_double(job.probe.clearance_fraction)},
      {"probe test rays", std::to_string(job.probe.test_rays)},
      {"probe back-face share", format_double(job.probe.back_face_share)},
      {"--probe-region", region_text(job.probe.regions)},
      {"--probe-levels", std::to_string(job.probe.levels)},
      {"--probe-level-tolerance", job.probe.levels > 1 ? format_double(job.probe.level_tolerance) : "-"},
      {"--clamp-radius", format_double(k.clamp_fraction)},
      {"--probe-clamp-radius", format_double(k.probe_clamp_fraction)},
      {"--gathers", k.auto_gathers ? "auto:" + format_double(k.gathers_per_path) : format_double(k.gathers_per_path)},
      {"--connected-nodes", format_double(k.connected_nodes_per_path)},
      {"--max-gather-boost", format_double(k.max_gather_boost)},
      {"--gather-boost-exponent", format_double(k.gather_boost_exponent)},
      {"--boost-vertices", k.boost_vertices ? "yes" : "no"},
      {"--vertex-boost-tail", format_double(k.vertex_boost_tail)},
      {"--light-paths", k.sobol_light_paths ? "sobol" : "independent"},
      {"--sobol-bounces", std::to_string(k.sobol_bounces)},
      {"--gather-directions", k.stratified_gathers ? "sobol" : "independent"},
      {"--gather-numbers", k.shared_gather_numbers ? "shared" : "per-point"},
      {"--connection-roulette", format_double(k.connection_roulette)},
      {"--unlit-sides", format_double(k.unlit_side_share)},
      {"--max-depth", std::to_string(p.max_depth)},
      {"--rr-threshold", format_double(p.rr_threshold)},
      {"--dering", job.dering ? "yes" : "no"},
      {"--bands", band_rule_name(job.bands)},
      {"--dering-directions", format_double(job.dering_params.directions_per_coefficient)},
  };
  // Only where it is not the default, so that partial files of the bakes before it still match.
  if (k.balance_weights) f.settings.push_back({"--weights", "balance"});
  if (k.near_gathers > 1) f.settings.push_back({"--near-gathers", format_double(k.near_gathers)});
  FnvHash s;
  s.vector(scene.positions);
  s.vector(scene.triangles);
  s.vector(scene.triangle_material);
  for (const Material& m : scene.materials) {
    s.value(m.kd);
    s.value(m.ks);
    s.value(m.ke);
    s.value(m.ns);
    s.value(m.mirror);
    if (m.textured()) s.value(m.kd_texture);  // (untextured scenes hash as they always did)
  }
  // Albedo textures: their texels, wrap modes and every corner's coordinates.
  for (const Texture& t : scene.textures) {
    s.value(t.width());
    s.value(t.height());
    s.vector(t.srgb8());
    s.value(t.wrap_u);
    s.value(t.wrap_v);
  }
  if (scene.has_textures()) s.vector(scene.triangle_uv);
  // The lights are part of the scene: all of them, a glTF file's too, as LightSet describes
  // them (every number in format_double's exact round-trip form).
  s.bytes(lights.data(), lights.size());
  f.scene_hash = s.hex();
  FnvHash q;
  q.value(points.order);
  q.vector(points.position);
  q.vector(points.normal);
  q.vector(points.kind);
  q.vector(points.coeff_count);
  q.vector(points.sides);
  q.value(points.slot_count);
  q.vector(points.faces);
  f.points_hash = q.hex();
  return f;
}

std::string fingerprint_difference(const BakeFingerprint& a, const std::string& name_a, const BakeFingerprint& b,
                                   const std::string& name_b) {
  std::string out;
  auto add = [&](const std::string& what) { out += (out.empty() ? "" : "; ") + what; };
  for (const auto& [name, va] : a.settings) {
    std::string vb = "(not set)";
    for (const auto& [nb, v] : b.settings)
      if (nb == name) vb = v;
    if (va != vb) add(name + ": " + va + " in " + name_a + ", " + vb + " in " + name_b);
  }
  if (out.empty() && a.settings.size() != b.settings.size()) add("the settings recorded (another shbake version?)");
  if (a.scene_hash != b.scene_hash) add("the scene's geometry or materials differ");
  if (a.points_hash != b.points_hash) add("the sample points differ");
  return out;
}

}  // namespace shbake
