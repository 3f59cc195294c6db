// `shbake render` as one library call: load the scene, image it from a camera (double local estimate or path tracing), write the images.
#pragma once

#include <memory>
#include <string>

#include "image_file.h"
#include "run_bake.h"
#include "render_view.h"
#include "tone_map.h"

namespace shbake {

/// Everything a render needs, with the command line's defaults (docs/RENDER.md).
struct RenderJob {
  std::string scene;  // Wavefront OBJ with its MTL, or glTF 2.0 (gltf_scene.h)
  RenderView view;
  LightSpecs lights;  // besides the scene's emissive triangles (lights.h)
  /// The stop rule, seed, threads, batch size, path limits and kernel (clamp radius, gathers,
  /// Sobol' light paths) as for a bake. params.estimator Local is the double local estimate,
  /// Forward path tracing from the eye (then params.paths counts samples per pixel).
  BakeParams params;
  std::string estimator_name = "local";
  /// Outputs, each written atomically ("" writes none): the linear radiance (EXR, float RGB), a
  /// preview through the viewer's tone map (PNG), and the per-pixel standard error of the mean
  /// (EXR, from the spread of batch means).
  std::string exr_path, png_path, error_path;
  ToneMap tone = ToneMap::Aces;
  double exposure_stops = 0;
  /// An EXR of the same view and size: the true error against it at every checkpoint.
  std::string reference_path;
};

struct RenderOutcome {
  std::unique_ptr<Scene> scene;
  std::unique_ptr<RayTracer> tracer;
  std::unique_ptr<LightSet> lights;
  std::unique_ptr<TraceContext> ctx;
  SamplePoints pixels;  // render_view.h
  Reference reference;
  BakeSetup setup;      // triangles, emitter triangles and load time
  BakeResult result;    // per pixel and channel: the mean, its standard error; the stats
  ImageRgb image, error;
  double clamp_radius = 0;  // in scene units (0 for the forward estimator)
  bool interrupted() const { return result.stats.interrupted; }
};

/// Loads, renders and writes. Bad input throws InputError (file and line where known); an
/// interrupted render writes nothing.
RenderOutcome run_render(const RenderJob& job, const BakeCallbacks& callbacks = {});

}  // namespace shbake
