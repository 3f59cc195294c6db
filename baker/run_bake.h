// The whole bake as one library call: load the scene, place the points, bake, dering and write.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "bake.h"
#include "mesh_refine.h"
#include "probe_depth.h"
#include "probe_grid.h"
#include "reference.h"
#include "sh_dering.h"
#include "sh_vdb.h"

namespace shbake {

/// Everything a bake needs, with the command line's defaults. The command line, the tests and any
/// later driver (distribution, the camera-bound renderer) fill one and call run_bake.
struct BakeJob {
  std::string scene;  // Wavefront OBJ with its MTL, or glTF 2.0 (gltf_scene.h)
  /// Where a relative `scene` is found ("": the working directory); the files' metadata still
  /// names `scene` as given (a merge bakes its points where the partials' bake ran).
  std::string scene_dir;
  /// Subdivide (crack-free) until no edge is longer than this, in scene units; 0: as loaded.
  double max_edge = 0;
  /// `--max-edge auto`: subdivide to refine.coarse, then refine where the light varies
  /// (mesh_refine.h); max_edge is then unused.
  RefineParams refine;
  /// Which points to bake: the mesh vertices (outgoing radiance) and/or probes in free space
  /// (incident radiance), from the same light paths.
  bool vertices = true;
  bool probes = false;
  /// Probe placement; a voxel of 0 means 1/32 of the scene's longest side.
  ProbeParams probe;
  /// The probes' depth moments for the viewer's test against light through walls (probe_depth.h;
  /// resolution 0: none).
  DepthParams depth;
  /// Lights besides the scene's emissive triangles: sun, sky, lamps (lights.h).
  LightSpecs lights;
  /// Estimator, order, stop rule, kernel, seed and threads (bake.h).
  BakeParams params;
  /// References to measure the true error against (reference.h: a .ply, a .vdb, "uniform:L").
  std::vector<std::string> references;
  /// Which bands each point keeps (band_rule.h), and how the .ply lays them out (sh_ply.h).
  BandRule bands = BandRule::Significant;
  PlyLayout ply_layout = PlyLayout::Sparse;
  /// Make every point's radiance non-negative before writing (sh_dering.h).
  bool dering = false;
  DeringParams dering_params;
  /// Output files, written atomically once the bake is done; "" writes nothing (the result is
  /// still in the outcome). A .ply needs `vertices`, a .vdb needs `probes`.
  std::string ply_path, vdb_path;
  bool compress_vdb = true;
  /// Metadata written into both files besides the bake's own (e.g. the estimator's name).
  std::string estimator_name = "local";
  /// Farm partial (partial_file.h): the state of batches params.first_batch..last_batch goes to
  /// this file, and no output is written. "" for a plain bake.
  std::string partial_path;
  /// Checkpoint every params.checkpoint_every seconds, and when interrupted, to this file ("": none).
  std::string checkpoint_path;
  /// A checkpoint of this same bake to continue from ("": start afresh).
  std::string resume_path;
  /// The command line after `shbake bake`, recorded in partials and checkpoints (shbake merge
  /// bakes the points again from it).
  std::vector<std::string> command_line;
};

/// What the scene and the points came to, before the bake starts.
struct BakeSetup {
  size_t triangles = 0, emitter_triangles = 0;
  std::string lights;  // LightSet::description()
  std::vector<std::pair<std::string, std::string>> sky;  // LightSet::sky_metadata()
  size_t sample_vertices = 0;
  const ProbeSet* probes = nullptr;  // null when no probes are baked
  double voxel = 0;                  // the probe spacing used
  double load_seconds = 0;
  RefineStats refine;  // what --max-edge auto did (ran false otherwise)
  /// What a --resume checkpoint held: its batches (0 when not resuming) and paths.
  uint64_t resumed_batches = 0, resumed_paths = 0;
};

/// How run_bake talks to its caller; the library never prints.
struct BakeCallbacks {
  /// A warning about the input (e.g. skipped degenerate triangles).
  std::function<void(const std::string&)> warning;
  /// The scene is loaded and the points are placed.
  std::function<void(const BakeSetup&)> loaded;
  /// After each round of --max-edge auto's refinement.
  RefineProgress refining;
  /// Progress of the bake; return false to stop it (then nothing is written).
  ProgressCallback progress;
};

/// The bake and everything it was made from, owned together (the TraceContext holds references).
/// What the band rule left in one output (band_rule.h): points by the highest band they store, and
/// coefficients stored (per channel) against the dense (order + 1)^2 per point.
struct BandCounts {
  std::vector<uint64_t> points_by_max_band;  // index l = 0..order
  uint64_t stored_coefficients = 0, dense_coefficients = 0;
  uint64_t file_bytes = 0;  // of the file written (0: none written)
  uint64_t dense_file_bytes = 0;  // vertices: the same bake's .ply in the dense layout (sh_ply_bytes)
};

struct BakeOutcome {
  std::unique_ptr<Scene> scene;
  std::unique_ptr<RayTracer> tracer;
  std::unique_ptr<LightSet> lights;
  std::unique_ptr<TraceContext> ctx;
  std::unique_ptr<SamplePoints> points;
  ProbeSet probes;
  Reference reference;
  BakeSetup setup;
  BakeResult result;
  /// The files' contents (built whenever vertices or probes are baked, deringed if asked).
  ShMesh mesh;
  ShVolume volume;
  std::vector<DeringStats> dering;  // per output, .ply first
  /// Textures held inside a glTF file, written as PNG beside the PLY (its TextureFile names).
  std::vector<std::pair<std::string, const Texture*>> embedded_textures;
  VdbWriteStats vdb_write;
  BandCounts vertex_bands, probe_bands;
  bool interrupted() const { return result.stats.interrupted; }
};

/// What the files' metadata and the report say of the subdivision: the number, or --max-edge auto's
/// settings as used (refine_description).
std::string max_edge_text(const BakeJob& job, const RefineStats& stats);

/// Loads, places, bakes, derings and writes. Bad input throws InputError (file and line where
/// known); an interrupted bake writes nothing. Outputs go to a temporary file and are renamed.
BakeOutcome run_bake(const BakeJob& job, const BakeCallbacks& callbacks = {});

/// What merge_partials found in its partials besides their sums.
struct MergeReport {
  uint64_t plan_batches = 0;  // 0: open-ended bakes (--time)
  BatchSet merged;            // the batches the files hold
  BatchSet missing;           // of the plan (or below the last merged batch) that no partial holds
};

/// `shbake merge`: adds the partials' sums and writes the job's outputs as one bake of their
/// batches would have. The job is the partials' own (rebuilt from their command line), with the
/// merge's outputs; it is loaded and placed again and must have their fingerprint. Throws
/// InputError naming the partial when fingerprints differ (saying what differs), when batch ranges
/// overlap (saying which), or when batches are missing and `allow_gaps` is false.
BakeOutcome merge_partials(const BakeJob& job, const std::vector<std::string>& partials, bool allow_gaps, MergeReport& report,
                           const BakeCallbacks& callbacks = {});

}  // namespace shbake
