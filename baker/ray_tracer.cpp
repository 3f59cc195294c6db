// Embree 3 implementation of RayTracer. Nothing else in shbake includes an Embree header.
#include "ray_tracer.h"

#include <algorithm>
#include <limits>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include <embree3/rtcore.h>

namespace shbake {

namespace {

const char* error_name(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE: return "no error";
    case RTC_ERROR_UNKNOWN: return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
  }
  return "unrecognised error code";
}

/// The point of triangle (a, b, c) nearest to p, by the triangle's Voronoi regions: the vertex,
/// edge or face region holding p is found from the signs of dot products of p - a (etc.) with the
/// edges, and the nearest point is that vertex, the foot on that edge, or the projection on the
/// face (written from the derivation in Ericson, Real-Time Collision Detection, sec. 5.1.5).
Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;  // signed area against edge ab
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const Vec3 cp = p - c;
  const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;  // against edge ac
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;  // against edge bc
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double sum = va + vb + vc;
  if (sum > 0) return a + ab * (vb / sum) + ac * (vc / sum);
  // A degenerate (zero-area) triangle is its longest edge: the nearest point of its three edges.
  auto on_segment = [&](const Vec3& s, const Vec3& e) {
    const Vec3 d = e - s;
    const double len2 = glm::dot(d, d);
    return len2 > 0 ? s + d * std::clamp(glm::dot(p - s, d) / len2, 0.0, 1.0) : s;
  };
  Vec3 best = a;
  for (const Vec3& q : {on_segment(a, b), on_segment(b, c), on_segment(c, a)})
    if (glm::length(q - p) < glm::length(best - p)) best = q;
  return best;
}

}  // namespace

struct RayTracer::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  Vec3 centre{0.0};  // Embree works in coordinates relative to the scene's centre
  const float* vertices = nullptr;    // the geometry's buffers (relative to centre), for point queries
  const uint32_t* indices = nullptr;
  // The first error Embree reported through the device's error function, with its message, until
  // check() takes it. Embree reports an error only by this callback and a per-thread error code:
  // a failed call returns as if it had worked (a scene whose build failed is left uncommitted and
  // every ray then misses it, unoccluded). The callback may run on any thread that met the error
  // (TBB workers during a build), hence the mutex; it records and never throws, since an exception
  // must not unwind through Embree's C interface.
  std::mutex error_mutex;
  std::string error;
  static void on_error(void* self, RTCError code, const char* message) {
    auto* impl = static_cast<Impl*>(self);
    const std::lock_guard lock(impl->error_mutex);
    if (impl->error.empty()) impl->error = std::string(error_name(code)) + ": " + (message ? message : "(no message)");
  }
  /// Throws std::runtime_error naming `step` if Embree reported an error since the last check, or
  /// if `failed` (the step's own result shows a failure, e.g. a null buffer).
  void check(const char* step, bool failed = false) {
    const RTCError code = rtcGetDeviceError(device);  // this thread's code; reading it clears it
    std::string message;
    {
      const std::lock_guard lock(error_mutex);
      message.swap(error);
    }
    if (code == RTC_ERROR_NONE && message.empty() && !failed) return;
    if (message.empty()) message = error_name(code);
    throw std::runtime_error(std::string("Embree: ") + step + " failed (" + message + ")");
  }
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

RayTracer::RayTracer(const Scene& scene, const std::string& device_config) : impl_(std::make_unique<Impl>()) {
  impl_->device = rtcNewDevice(device_config.empty() ? nullptr : device_config.c_str());
  if (!impl_->device)
    throw std::runtime_error(std::string("Embree: cannot create a device (") + error_name(rtcGetDeviceError(nullptr)) +
                             (device_config.empty() ? ")" : "; configuration \"" + device_config + "\")"));
  rtcSetDeviceErrorFunction(impl_->device, &Impl::on_error, impl_.get());
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  // Robust (watertight) traversal and triangle tests: without it a ray can slip between two
  // triangles that share an edge (the diagonal of a quad, a wall's edge on a floor) and light leaks
  // into a closed room. Measured on tests/scenes/two-rooms.obj (Transport.NoLightThroughContacts):
  // 5.4e-5 of the lit room's mean in the dark one without it, exactly 0 with it
  // (docs/STABILITY.md, "Light through contacts", for its cost).
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
  impl_->check("creating the scene", !impl_->scene);
  RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  impl_->check("creating the triangle geometry", !geom);
  // Released on every way out of here, an error's included (once attached, the scene holds its own reference).
  const std::unique_ptr<RTCGeometryTy, decltype(&rtcReleaseGeometry)> geom_ref(geom, &rtcReleaseGeometry);
  // Vertices are stored relative to the scene's centre so that float precision is spent on the
  // scene and not on its distance from the origin.
  const Vec3 centre = 0.5 * (scene.bounds.lo + scene.bounds.hi);
  impl_->centre = centre;
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                         scene.positions.size()));
  impl_->check("allocating the vertex buffer", !vb && !scene.positions.empty());
  for (size_t i = 0; i < scene.positions.size(); ++i)
    for (int c = 0; c < 3; ++c) vb[3 * i + c] = static_cast<float>(scene.positions[i][c] - centre[c]);
  auto* ib = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t),
                                                            scene.triangles.size()));
  impl_->check("allocating the index buffer", !ib && !scene.triangles.empty());
  for (size_t t = 0; t < scene.triangles.size(); ++t)
    for (int c = 0; c < 3; ++c) ib[3 * t + c] = scene.triangles[t][c];
  impl_->vertices = vb;
  impl_->indices = ib;
  rtcCommitGeometry(geom);
  rtcAttachGeometry(impl_->scene, geom);
  impl_->check("committing the triangle geometry");
  rtcCommitScene(impl_->scene);
  impl_->check("building the scene (rtcCommitScene)");
  // Float positions (relative to the centre) carry ~1e-7 relative error of the scene's extent.
  epsilon_ = 1e-5 * scene.bounds.diagonal();
}

RayTracer::~RayTracer() = default;

bool RayTracer::intersect(const Vec3& org, const Vec3& dir, double tnear, double tfar, Hit& hit) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh{};
  const Vec3 o = org - impl_->centre;
  rh.ray.org_x = static_cast<float>(o.x);
  rh.ray.org_y = static_cast<float>(o.y);
  rh.ray.org_z = static_cast<float>(o.z);
  rh.ray.dir_x = static_cast<float>(dir.x);
  rh.ray.dir_y = static_cast<float>(dir.y);
  rh.ray.dir_z = static_cast<float>(dir.z);
  rh.ray.tnear = static_cast<float>(tnear);
  rh.ray.tfar = tfar < std::numeric_limits<float>::max() ? static_cast<float>(tfar) : std::numeric_limits<float>::infinity();
  rh.ray.mask = 0xFFFFFFFFu;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
  hit.t = rh.ray.tfar;
  hit.triangle = rh.hit.primID;
  hit.u = rh.hit.u;
  hit.v = rh.hit.v;
  return true;
}

void RayTracer::occluded(std::span<ShadowRay> rays) const {
  if (rays.empty()) return;
  thread_local std::vector<RTCRay> buffer;
  buffer.resize(rays.size());
  for (size_t i = 0; i < rays.size(); ++i) {
    RTCRay& r = buffer[i];
    r = RTCRay{};
    const Vec3 o = rays[i].org - impl_->centre;
    r.org_x = static_cast<float>(o.x);
    r.org_y = static_cast<float>(o.y);
    r.org_z = static_cast<float>(o.z);
    r.dir_x = static_cast<float>(rays[i].dir.x);
    r.dir_y = static_cast<float>(rays[i].dir.y);
    r.dir_z = static_cast<float>(rays[i].dir.z);
    r.tnear = static_cast<float>(rays[i].tnear);
    r.tfar = static_cast<float>(rays[i].tfar);
    r.mask = 0xFFFFFFFFu;
    r.flags = 0;
  }
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  rtcOccluded1M(impl_->scene, &context, buffer.data(), static_cast<unsigned>(buffer.size()), sizeof(RTCRay));
  // Embree sets tfar to -inf for an occluded ray.
  for (size_t i = 0; i < rays.size(); ++i) rays[i].blocked = buffer[i].tfar < 0;
}

namespace {

struct PointQueryData {
  const float* vertices;
  const uint32_t* indices;
  Vec3 p;          // the query point, relative to the scene's centre
  double nearest;  // the nearest distance found so far
};

/// Embree's callback for each triangle whose bounds meet the query sphere: its exact distance,
/// and the sphere shrunk to it (returning true tells Embree the radius changed).
bool nearest_triangle(RTCPointQueryFunctionArguments* args) {
  auto* d = static_cast<PointQueryData*>(args->userPtr);
  const uint32_t* tri = d->indices + 3 * size_t(args->primID);
  auto vertex = [&](int i) {
    const float* v = d->vertices + 3 * size_t(tri[i]);
    return Vec3(v[0], v[1], v[2]);
  };
  const double dist = glm::length(closest_on_triangle(d->p, vertex(0), vertex(1), vertex(2)) - d->p);
  if (dist >= d->nearest) return false;
  d->nearest = dist;
  args->query->radius = static_cast<float>(dist);
  return true;
}

}  // namespace

double RayTracer::distance_to_surface(const Vec3& p, double max_distance) const {
  PointQueryData data{impl_->vertices, impl_->indices, p - impl_->centre, max_distance};
  if (!impl_->indices || !(max_distance > 0)) return max_distance;
  RTCPointQuery query;
  query.x = static_cast<float>(data.p.x);
  query.y = static_cast<float>(data.p.y);
  query.z = static_cast<float>(data.p.z);
  query.time = 0.0f;
  query.radius = static_cast<float>(max_distance);
  RTCPointQueryContext context;
  rtcInitPointQueryContext(&context);
  rtcPointQuery(impl_->scene, &query, &context, &nearest_triangle, &data);
  return data.nearest;
}

}  // namespace shbake
