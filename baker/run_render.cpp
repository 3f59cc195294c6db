// The render pipeline. See run_render.h.
#include "gltf_scene.h"
#include "run_render.h"

#include <chrono>

#include "camera_estimators.h"
#include "error.h"

namespace shbake {

namespace {

/// Per pixel, channel c of slot 3 i + c, as a float image.
ImageRgb image_of(const RenderView& view, const std::vector<double>& slots) {
  ImageRgb img;
  img.width = view.width;
  img.height = view.height;
  img.rgb.assign(slots.begin(), slots.end());
  return img;
}

}  // namespace

RenderOutcome run_render(const RenderJob& job, const BakeCallbacks& cb) {
  RenderOutcome out;
  const auto t0 = std::chrono::steady_clock::now();
  if (job.view.width <= 0 || job.view.height <= 0) throw InputError(job.exr_path, "the image size must be positive");
  SceneFile file = load_scene_file(job.scene);
  out.scene = std::make_unique<Scene>(std::move(file.scene));
  if (cb.warning)
    for (const auto& w : out.scene->warnings) cb.warning(w);
  out.tracer = std::make_unique<RayTracer>(*out.scene);
  out.lights = std::make_unique<LightSet>(*out.scene, merge_lights(file.lights, job.lights));
  out.ctx = std::make_unique<TraceContext>(TraceContext{*out.scene, *out.tracer, *out.lights, job.params.max_depth, job.params.rr_threshold});
  out.pixels = image_points(job.view);
  BakeParams params = job.params;
  params.order = 0;
  if (!job.reference_path.empty()) {
    const ImageRgb ref = read_exr(job.reference_path);
    if (ref.width != job.view.width || ref.height != job.view.height)
      throw InputError(job.reference_path, "the reference is " + std::to_string(ref.width) + "x" + std::to_string(ref.height) +
                                               ", the render " + std::to_string(job.view.width) + "x" + std::to_string(job.view.height));
    out.reference = reference_from_values(job.reference_path, std::vector<double>(ref.rgb.begin(), ref.rgb.end()), out.pixels);
    params.reference = &out.reference;
  }
  out.setup.triangles = out.scene->triangles.size();
  out.setup.emitter_triangles = out.lights->emitter_triangles();
  out.setup.lights = out.lights->description();
  out.setup.load_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (cb.loaded) cb.loaded(out.setup);

  std::unique_ptr<Estimator> estimator;
  if (params.estimator == EstimatorKind::Forward) {
    estimator = std::make_unique<CameraPathEstimator>(*out.ctx, job.view);
  } else {
    auto local = std::make_unique<DoubleLocalEstimator>(*out.ctx, job.view, params.kernel);
    out.clamp_radius = local->clamp_radius();
    estimator = std::move(local);
  }
  out.result = bake(*out.ctx, out.pixels, *estimator, params, cb.progress);
  if (out.interrupted()) return out;
  out.image = image_of(job.view, out.result.mean);
  out.error = image_of(job.view, out.result.std_error);
  if (!job.exr_path.empty()) write_exr(job.exr_path, out.image);
  if (!job.png_path.empty()) write_png(job.png_path, out.image.width, out.image.height, tone_map_rgba(out.image, job.exposure_stops, job.tone));
  if (!job.error_path.empty()) write_exr(job.error_path, out.error);
  return out;
}

}  // namespace shbake
