// shbake_ray_rate: how many rays per second Embree answers on a scene when nothing else is done,
// the yardstick for the bake's own ray rate (issue 11's goal 4; bench/efficiency.sh, docs/PERFORMANCE.md).
//
//   shbake_ray_rate SCENE [--max-edge E] [--threads T] [--seconds S] [--gather-length F]
//
// The scene is loaded and subdivided exactly as `shbake bake --max-edge E` does it, and its
// triangles go into an Embree scene built with the bake's settings (high build quality, robust
// traversal, coordinates relative to the scene's centre). Rays of the two kinds the bake traces are
// drawn in advance, so that the timed loops do nothing but call Embree:
// - connections: shadow rays between two points on the surfaces, drawn by area, each offset off its
//   surface by the bake's epsilon. As in the bake's connection loop, each chunk of 512 rays shares
//   one end (a light path's node) and takes its other ends from consecutive points of a pool sorted
//   by triangle (the bake's points are in mesh order); the rays are answered by rtcOccluded1M.
//   "pairs" draws both ends independently instead, the incoherent extreme;
// - gathers: closest hits by rtcIntersect1 from a point on the surfaces in a cosine-distributed
//   direction, stopped at F times the scene's diagonal (the bake's default clamp radius, 0.2);
// - path rays: the same from the same points, unbounded (light paths, the paths that gathers and
//   `--estimator forward` trace on);
// - single shadow rays: the connections one by one through rtcOccluded1, as next-event estimation
//   tests its light samples.
// Each kind is timed twice: calling Embree directly ("bare"), and through shbake's RayTracer
// (which converts its double-precision rays to Embree's), so the interface's own cost shows.
// Every thread runs its own loop over its own rays for S seconds. Prints one JSON object, rays per
// second for each loop.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <memory>
#include <numbers>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <embree3/rtcore.h>

#include "gltf_scene.h"
#include "ray_tracer.h"
#include "rng.h"
#include "sampling.h"
#include "scene.h"

using namespace shbake;

namespace {

constexpr size_t kChunk = 512;       // rays per rtcOccluded1M call, as the bake's connection loop (local_estimator.cpp)
constexpr size_t kRaysPerThread = 1 << 18;

struct SurfacePoint {
  Vec3 position, normal;
  uint32_t triangle;
};

/// Draws points uniformly by area over the scene's triangles.
class SurfaceSampler {
 public:
  explicit SurfaceSampler(const Scene& scene) : scene_(scene) {
    double sum = 0;
    for (size_t t = 0; t < scene.triangles.size(); ++t) {
      sum += 0.5 * glm::length(scene.triangle_cross(t));
      cdf_.push_back(sum);
    }
  }
  SurfacePoint draw(Pcg32& rng) const {
    const double u = rng.uniform() * cdf_.back();
    const auto t = static_cast<uint32_t>(std::min<size_t>(std::upper_bound(cdf_.begin(), cdf_.end(), u) - cdf_.begin(), cdf_.size() - 1));
    const auto [u1, u2] = rng.uniform2();
    const glm::dvec2 b = sample_triangle(u1, u2);
    const auto& tri = scene_.triangles[t];
    const Vec3& a = scene_.positions[tri[0]];
    SurfacePoint s;
    s.position = a + b.x * (scene_.positions[tri[1]] - a) + b.y * (scene_.positions[tri[2]] - a);
    s.normal = glm::normalize(scene_.triangle_cross(t));
    s.triangle = t;
    return s;
  }

 private:
  const Scene& scene_;
  std::vector<double> cdf_;
};

/// The bake's Embree scene, built again here so that the loops can call Embree directly.
struct BareScene {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  Vec3 centre{0.0};
  explicit BareScene(const Scene& s) {
    device = rtcNewDevice(nullptr);
    if (!device) throw std::runtime_error("Embree: cannot create a device");
    scene = rtcNewScene(device);
    rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    centre = 0.5 * (s.bounds.lo + s.bounds.hi);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), s.positions.size()));
    for (size_t i = 0; i < s.positions.size(); ++i)
      for (int c = 0; c < 3; ++c) vb[3 * i + c] = static_cast<float>(s.positions[i][c] - centre[c]);
    auto* ib = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), s.triangles.size()));
    for (size_t t = 0; t < s.triangles.size(); ++t)
      for (int c = 0; c < 3; ++c) ib[3 * t + c] = s.triangles[t][c];
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(scene);
    if (rtcGetDeviceError(device) != RTC_ERROR_NONE) throw std::runtime_error("Embree: building the scene failed");
  }
  ~BareScene() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
  RTCRay to_embree(const ShadowRay& r) const {
    RTCRay e{};
    const Vec3 o = r.org - centre;
    e.org_x = float(o.x), e.org_y = float(o.y), e.org_z = float(o.z);
    e.dir_x = float(r.dir.x), e.dir_y = float(r.dir.y), e.dir_z = float(r.dir.z);
    e.tnear = float(r.tnear);
    e.tfar = float(r.tfar);
    e.mask = 0xFFFFFFFFu;
    return e;
  }
};

struct Rays {
  std::vector<ShadowRay> shadow;  // chunks of kChunk
  std::vector<ShadowRay> gather;  // org, unit dir, tfar
};

/// One thread's rays. fan: each chunk shares one end (see the header comment).
Rays draw_rays(const Scene& scene, const SurfaceSampler& sampler, double eps, double gather_length, bool fan, uint64_t seed) {
  Pcg32 rng(seed, 11);
  Rays r;
  std::vector<SurfacePoint> pool(kRaysPerThread);
  for (auto& p : pool) p = sampler.draw(rng);
  std::sort(pool.begin(), pool.end(), [](const SurfacePoint& a, const SurfacePoint& b) { return a.triangle < b.triangle; });
  auto offset_toward = [&](const SurfacePoint& p, const Vec3& q) {
    return p.position + (glm::dot(p.normal, q - p.position) >= 0 ? eps : -eps) * p.normal;
  };
  r.shadow.reserve(kRaysPerThread);
  for (size_t c = 0; c < kRaysPerThread / kChunk; ++c) {
    const SurfacePoint node = sampler.draw(rng);
    const size_t start = static_cast<size_t>(rng.uniform() * double(kRaysPerThread - kChunk));
    for (size_t j = 0; j < kChunk; ++j) {
      const SurfacePoint a = fan ? node : sampler.draw(rng);
      const SurfacePoint& b = fan ? pool[start + j] : pool[static_cast<size_t>(rng.uniform() * double(kRaysPerThread))];
      ShadowRay s;
      s.org = offset_toward(b, a.position);
      const Vec3 to = offset_toward(a, b.position);
      s.dir = to - s.org;
      s.tnear = 0;
      s.tfar = 1;
      s.blocked = false;
      r.shadow.push_back(s);
    }
  }
  r.gather.reserve(kRaysPerThread);
  for (size_t i = 0; i < kRaysPerThread; ++i) {
    const SurfacePoint p = pool[i];
    const auto [u1, u2] = rng.uniform2();
    const Vec3 l = sample_cosine_hemisphere(u1, u2);
    const Vec3 n = rng.uniform() < 0.5 ? p.normal : -p.normal;  // either side, as two-sided points gather
    const Vec3 t = glm::normalize(std::abs(n.x) > 0.9 ? glm::cross(n, Vec3(0, 1, 0)) : glm::cross(n, Vec3(1, 0, 0)));
    const Vec3 dir = l.x * t + l.y * glm::cross(n, t) + l.z * n;
    ShadowRay g;
    g.org = p.position + eps * n;
    g.dir = dir;
    g.tnear = 0;
    g.tfar = gather_length * scene.bounds.diagonal();
    g.blocked = false;
    r.gather.push_back(g);
  }
  return r;
}

/// Runs body(thread, rays_done_so_far) -> rays traced in one step, on `threads` threads for
/// `seconds`; returns rays per second over all threads.
template <class Body>
double timed(int threads, double seconds, Body body) {
  std::atomic<uint64_t> total{0};
  std::vector<std::thread> pool;
  const auto t0 = std::chrono::steady_clock::now();
  for (int t = 0; t < threads; ++t)
    pool.emplace_back([&, t] {
      uint64_t n = 0, step = 0;
      while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < seconds) n += body(t, step++);
      total += n;
    });
  for (auto& th : pool) th.join();
  return double(total) / std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"shbake_ray_rate: Embree's rays per second on a scene with nothing else done (bench/efficiency.sh)"};
  std::string path;
  double max_edge = 0, seconds = 3, gather_length = 0.2;
  int threads = 1;
  app.add_option("scene", path, "Scene (OBJ or glTF)")->required()->check(CLI::ExistingFile);
  app.add_option("--max-edge", max_edge, "Subdivide as shbake bake --max-edge does (scene units; 0: as loaded)")->check(CLI::NonNegativeNumber);
  app.add_option("--threads", threads, "Threads, each with its own rays")->check(CLI::PositiveNumber);
  app.add_option("--seconds", seconds, "Seconds per loop")->check(CLI::PositiveNumber);
  app.add_option("--gather-length", gather_length, "Gather rays stop at this fraction of the diagonal")->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  try {
    Scene scene = load_scene_file(path).scene;
    if (max_edge > 0) subdivide_scene(scene, max_edge);
    if (scene.triangles.empty()) throw std::runtime_error(path + ": no triangles");
    const RayTracer tracer(scene);
    const BareScene bare(scene);
    const SurfaceSampler sampler(scene);
    const double eps = tracer.epsilon();

    std::vector<Rays> fan(threads), pairs(threads);
    for (int t = 0; t < threads; ++t) {
      fan[t] = draw_rays(scene, sampler, eps, gather_length, true, 1000 + t);
      pairs[t] = draw_rays(scene, sampler, eps, gather_length, false, 2000 + t);
    }
    // Embree's own rays, converted before the clock starts.
    auto embree_rays = [&](const std::vector<Rays>& rays) {
      std::vector<std::vector<RTCRay>> out(threads);
      for (int t = 0; t < threads; ++t)
        for (const ShadowRay& r : rays[t].shadow) out[t].push_back(bare.to_embree(r));
      return out;
    };
    const auto fan_e = embree_rays(fan), pairs_e = embree_rays(pairs);
    std::vector<std::vector<RTCRay>> work(threads);
    for (int t = 0; t < threads; ++t) work[t].resize(kChunk);
    std::vector<uint64_t> blocked(threads, 0);

    auto bare_occluded = [&](const std::vector<std::vector<RTCRay>>& src) {
      return timed(threads, seconds, [&](int t, uint64_t step) -> uint64_t {
        const size_t at = (step % (kRaysPerThread / kChunk)) * kChunk;
        std::copy(src[t].begin() + at, src[t].begin() + at + kChunk, work[t].begin());  // Embree overwrites tfar
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
        rtcOccluded1M(bare.scene, &ctx, work[t].data(), kChunk, sizeof(RTCRay));
        for (const RTCRay& r : work[t]) blocked[t] += r.tfar < 0;
        return kChunk;
      });
    };
    auto tracer_occluded = [&](std::vector<Rays>& src) {
      return timed(threads, seconds, [&](int t, uint64_t step) -> uint64_t {
        const size_t at = (step % (kRaysPerThread / kChunk)) * kChunk;
        tracer.occluded(std::span<ShadowRay>(src[t].shadow.data() + at, kChunk));
        return kChunk;
      });
    };
    // Closest hits from the gather rays' origins and directions: bounded at the gather length, or
    // unbounded as a path's rays are.
    auto bare_intersect = [&](bool unbounded) {
      return timed(threads, seconds, [&](int t, uint64_t step) -> uint64_t {
        const size_t at = (step * kChunk) % kRaysPerThread;
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        for (size_t j = 0; j < kChunk; ++j) {
          RTCRayHit rh{};
          rh.ray = bare.to_embree(fan[t].gather[at + j]);
          if (unbounded) rh.ray.tfar = std::numeric_limits<float>::infinity();
          rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
          rtcIntersect1(bare.scene, &ctx, &rh);
          blocked[t] += rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
        }
        return kChunk;
      });
    };
    auto bare_single = [&]() {
      return timed(threads, seconds, [&](int t, uint64_t step) -> uint64_t {
        const size_t at = (step % (kRaysPerThread / kChunk)) * kChunk;
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        for (size_t j = 0; j < kChunk; ++j) {
          RTCRay r = pairs_e[t][at + j];
          rtcOccluded1(bare.scene, &ctx, &r);
          blocked[t] += r.tfar < 0;
        }
        return kChunk;
      });
    };
    auto tracer_gather = [&]() {
      return timed(threads, seconds, [&](int t, uint64_t step) -> uint64_t {
        const size_t at = (step * kChunk) % kRaysPerThread;
        Hit hit;
        for (size_t j = 0; j < kChunk; ++j) {
          const ShadowRay& g = fan[t].gather[at + j];
          blocked[t] += tracer.intersect(g.org, g.dir, g.tnear, g.tfar, hit);
        }
        return kChunk;
      });
    };

    // The share of connections blocked, for the record (it sets how early a shadow ray ends).
    uint64_t fan_blocked = 0;
    for (int t = 0; t < threads; ++t) {
      std::vector<ShadowRay> copy = fan[t].shadow;
      tracer.occluded(copy);
      for (const auto& r : copy) fan_blocked += r.blocked;
    }
    const double share_blocked = double(fan_blocked) / double(threads * kRaysPerThread);

    const double r_bare_fan = bare_occluded(fan_e);
    const double r_bare_pairs = bare_occluded(pairs_e);
    const double r_tracer_fan = tracer_occluded(fan);
    const double r_bare_gather = bare_intersect(false);
    const double r_tracer_gather = tracer_gather();
    const double r_bare_path = bare_intersect(true);
    const double r_bare_single = bare_single();
    uint64_t sink = 0;
    for (auto b : blocked) sink += b;
    std::printf(
        "{\"scene\": \"%s\", \"max_edge\": %g, \"triangles\": %zu, \"threads\": %d, \"seconds_per_loop\": %g, "
        "\"connections_blocked_share\": %.4f, \"gather_length\": %g, "
        "\"bare_occluded_fan\": %.6g, \"bare_occluded_pairs\": %.6g, \"tracer_occluded_fan\": %.6g, "
        "\"bare_intersect_gather\": %.6g, \"tracer_intersect_gather\": %.6g, \"bare_intersect_path\": %.6g, "
        "\"bare_occluded_single\": %.6g, \"checksum\": %llu}\n",
        path.c_str(), max_edge, scene.triangles.size(), threads, seconds, share_blocked, gather_length, r_bare_fan, r_bare_pairs,
        r_tracer_fan, r_bare_gather, r_tracer_gather, r_bare_path, r_bare_single, static_cast<unsigned long long>(sink % 1000));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "shbake_ray_rate: %s\n", e.what());
    return 1;
  }
  return 0;
}
