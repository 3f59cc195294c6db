// Helpers shared by the end-to-end tests: bake a scene file in-process, locate ../shared.
#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include "bake.h"
#include "sample_points.h"

namespace shbake::test {

/// Everything a bake needs, owned together (TraceContext holds references).
struct BakedScene {
  std::unique_ptr<Scene> scene;
  std::unique_ptr<RayTracer> tracer;
  std::unique_ptr<EmitterSet> emitters;
  std::unique_ptr<TraceContext> ctx;
  std::unique_ptr<SamplePoints> points;
  BakeResult result;
  ShMesh mesh;
};

inline BakedScene bake_file(const std::string& path, double max_edge, const BakeParams& params, double clamp_fraction = 0.05) {
  BakedScene b;
  b.scene = std::make_unique<Scene>(load_obj_scene(path));
  if (max_edge > 0) subdivide_scene(*b.scene, max_edge);
  b.tracer = std::make_unique<RayTracer>(*b.scene);
  b.emitters = std::make_unique<EmitterSet>(*b.scene);
  b.ctx = std::make_unique<TraceContext>(TraceContext{*b.scene, *b.tracer, *b.emitters, params.max_depth});
  b.points = std::make_unique<SamplePoints>(build_surface_points(*b.scene, params.order));
  BakeParams p = params;
  p.kernel.clamp_radius = clamp_fraction * b.scene->bounds.diagonal();
  b.result = bake(*b.ctx, *b.points, p);
  b.mesh = make_sh_mesh(*b.points, b.result);
  return b;
}

inline std::string source_dir() { return SHBAKE_SOURCE_DIR; }
/// ../shared beside the checkout, or "" when it is absent (tests that need it skip).
inline std::string shared_dir() {
  const std::filesystem::path p = std::filesystem::path(SHBAKE_SOURCE_DIR) / ".." / "shared";
  return std::filesystem::exists(p) ? p.lexically_normal().string() : std::string();
}

/// Two-sided z value for a family of `count` comparisons at overall false-alarm rate alpha
/// (Sidak: per-test rate 1 - (1 - alpha)^(1/count)), by bisection on the normal tail.
inline double sidak_z(double alpha, size_t count) {
  const double per_test = 1.0 - std::pow(1.0 - alpha, 1.0 / double(count));
  double lo = 0, hi = 40;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (std::erfc(mid / std::sqrt(2.0)) > per_test ? lo : hi) = mid;
  }
  return hi;
}

}  // namespace shbake::test
