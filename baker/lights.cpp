// The lights' sampling: next events toward a point, the starts of light paths, and the densities
// that multiple importance sampling needs. See lights.h and docs/LIGHTS.md.
//
// Light paths (docs/LIGHTS.md has the derivations):
//   area:  a point by p(triangle) / area, a cosine direction: flux pi Le / pdf_area, the same as
//          the node's that is connected (with f = 1/pi toward a point, and the emitter's cosine);
//   lamp:  its position; a direction uniform on the sphere (point) or in the outer cone (spot):
//          flux I profile(w) / pdf(w); its node, connected with G = cos_p / d^2, carries I (the
//          profile is applied toward each point);
//   sun, sky: a direction w toward the light by its density p(w), a point uniform on the disk of
//          radius R across w at distance R from the bounding sphere's centre (R the sphere's
//          radius, so the disk covers every line that can meet the scene), the ray toward -w:
//          flux L(w) / (p(w) / (pi R^2)); a delta sun gives E pi R^2. There is no node to connect:
//          a point sees the sun and the sky by next-event sampling at the point (the gathers).
// Every density below includes the light's pick, by power (lights.h total_power()).
#include "lights.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <optional>

#include "error.h"
#include "number_format.h"
#include "sampling.h"

namespace shbake {

namespace {

bool finite_non_negative(const Vec3& v) {
  for (int c = 0; c < 3; ++c)
    if (!(v[c] >= 0) || !std::isfinite(v[c])) return false;
  return true;
}

/// d made unit, or an empty optional when it is zero or not finite.
std::optional<Vec3> unit_direction(const Vec3& d) {
  const double len = glm::length(d);
  if (!(len > 0) || !std::isfinite(len)) return std::nullopt;
  return d / len;
}

/// 1 - cos(a) without cancellation for tiny a (the sun's 0.27 degrees gives 1.1e-5).
double one_minus_cos(double a) {
  const double s = std::sin(0.5 * a);
  return 2.0 * s * s;
}

/// A direction uniform in solid angle within the cone of axis `axis` and 1 - cos(half angle) =
/// omc: pdf 1 / (2 pi omc).
Vec3 sample_cone(const Vec3& axis, double omc, double u1, double u2) {
  const double t = u1 * omc;  // 1 - cos theta
  const double cos_theta = 1.0 - t;
  const double sin_theta = std::sqrt(std::max(0.0, t * (2.0 - t)));
  const double phi = 2.0 * std::numbers::pi * u2;
  return Frame(axis).to_world(Vec3(sin_theta * std::cos(phi), sin_theta * std::sin(phi), cos_theta));
}

}  // namespace

LightSet::LightSet(const Scene& scene, const LightSpecs& specs) : area_(scene) {
  // The lights come from the scene file (glTF) or the command line, whose own parser refuses bad
  // values first with the option's name (light_options.cpp); what reaches here names the light.
  auto bad = [&](const char* kind, size_t i, const std::string& what) {
    return InputError(scene.path, std::string(kind) + " " + std::to_string(i + 1) + ": " + what);
  };
  centre_ = 0.5 * (scene.bounds.lo + scene.bounds.hi);
  // A little beyond the bounding sphere, so that no path starts on the scene's outermost surface.
  radius_ = 0.5 * scene.bounds.diagonal() * 1.01 + 1e-9;
  const double disk_area = std::numbers::pi * radius_ * radius_;

  struct Candidate {
    Kind kind;
    int index;
    double power;
  };
  std::vector<Candidate> candidates;
  {
    const Vec3 p = area_.total_power();
    if (area_.size() > 0 && channel_mean(p) > 0) candidates.push_back({Kind::Area, 0, channel_mean(p)});
    total_power_ += p;
  }
  for (size_t i = 0; i < specs.points.size(); ++i) {
    const PointLight& l = specs.points[i];
    if (!finite_non_negative(l.intensity)) throw bad("point light", i, "the intensity must be finite and non-negative");
    if (!std::isfinite(glm::length(l.position))) throw bad("point light", i, "the position must be finite");
    if (!(channel_mean(l.intensity) > 0)) continue;
    lamps_.push_back({l.position, Vec3(0.0), l.intensity, -1.0, -1.0, false});
    candidates.push_back({Kind::Lamp, int(lamps_.size()) - 1, 4.0 * std::numbers::pi * channel_mean(l.intensity)});
    total_power_ += 4.0 * std::numbers::pi * l.intensity;
  }
  for (size_t i = 0; i < specs.spots.size(); ++i) {
    const SpotLight& l = specs.spots[i];
    if (!finite_non_negative(l.intensity)) throw bad("spot light", i, "the intensity must be finite and non-negative");
    if (!std::isfinite(glm::length(l.position))) throw bad("spot light", i, "the position must be finite");
    if (!(l.outer_deg > 0 && l.outer_deg <= 180 && l.inner_deg >= 0 && l.inner_deg <= l.outer_deg))
      throw bad("spot light", i,
                "the cone angles must satisfy 0 <= inner <= outer <= 180 degrees, outer > 0 (got inner " + format_double(l.inner_deg) +
                    ", outer " + format_double(l.outer_deg) + ")");
    const std::optional<Vec3> axis = unit_direction(l.axis);
    if (!axis) throw bad("spot light", i, "the direction must be a finite nonzero vector");
    if (!(channel_mean(l.intensity) > 0)) continue;
    Lamp lamp{l.position, *axis, l.intensity, std::cos(l.inner_deg * std::numbers::pi / 180.0),
              std::cos(l.outer_deg * std::numbers::pi / 180.0), true};
    lamps_.push_back(lamp);
    const double cone = 2.0 * std::numbers::pi * one_minus_cos(l.outer_deg * std::numbers::pi / 180.0);
    candidates.push_back({Kind::Lamp, int(lamps_.size()) - 1, cone * channel_mean(l.intensity)});
    total_power_ += cone * l.intensity;
  }
  for (size_t i = 0; i < specs.suns.size(); ++i) {
    const SunLight& l = specs.suns[i];
    if (!finite_non_negative(l.irradiance)) throw bad("sun", i, "the irradiance must be finite and non-negative");
    if (!(l.angle_deg >= 0 && l.angle_deg < 180)) throw bad("sun", i, "the angular diameter must be in [0, 180) degrees");
    const std::optional<Vec3> toward = unit_direction(l.direction);
    if (!toward) throw bad("sun", i, "the direction must be a finite nonzero vector");
    if (!(channel_mean(l.irradiance) > 0)) continue;
    Sun s;
    s.direction = *toward;
    const double half = 0.5 * l.angle_deg * std::numbers::pi / 180.0;
    s.delta = !(half > 0);
    s.cos_half = std::cos(half);
    s.one_minus_cos = one_minus_cos(half);
    // E = integral over the cone of L cos = pi L sin^2(half).
    s.radiance = s.delta ? l.irradiance : l.irradiance / (std::numbers::pi * std::sin(half) * std::sin(half));
    suns_.push_back(s);
    candidates.push_back({Kind::Sun, int(suns_.size()) - 1, channel_mean(l.irradiance) * disk_area});
    total_power_ += l.irradiance * disk_area;
  }
  if (specs.sky) {
    const SkyLight& sky = *specs.sky;
    Vec3 integral;
    if (!sky.map_path.empty()) {
      sky_map_ = std::make_shared<EnvironmentMap>(sky.map_path, specs.up, sky.rotate_deg, sky.scale);
      integral = sky_map_->integral();
    } else {
      if (!finite_non_negative(sky.radiance) || !(sky.scale >= 0) || !std::isfinite(sky.scale))
        throw InputError(scene.path, "the sky's radiance and scale must be finite and non-negative");
      sky_constant_ = sky.radiance * sky.scale;
      integral = 4.0 * std::numbers::pi * sky_constant_;
    }
    if (channel_mean(integral) > 0) {
      has_sky_ = true;
      candidates.push_back({Kind::Sky, 0, channel_mean(integral) * disk_area});
      total_power_ += integral * disk_area;
    }
  }
  double total = 0;
  for (const Candidate& c : candidates) total += c.power;
  if (candidates.empty() || !(total > 0) || !std::isfinite(total))
    throw InputError(scene.path,
                     "the scene has no light: give a material Ke > 0, or add one on the command line: --sun DX,DY,DZ,R,G,B, "
                     "--sky R,G,B (or --sky FILE.exr), --point-light X,Y,Z,R,G,B or --spot-light X,Y,Z,DX,DY,DZ,R,G,B,INNER,OUTER");
  double lo = 0;
  for (const Candidate& c : candidates) {
    const double p = candidates.size() == 1 ? 1.0 : c.power / total;
    picks_.push_back({c.kind, c.index, p, lo});
    lo += p;
    if (c.kind == Kind::Area) area_p_ = p;
    if (c.kind == Kind::Sun) suns_[size_t(c.index)].p = p;
    if (c.kind == Kind::Sky) sky_p_ = p;
  }
  has_infinite_ = has_sky_ || !suns_.empty();

  auto v3 = [](const Vec3& v) { return "(" + format_double(v.x) + ", " + format_double(v.y) + ", " + format_double(v.z) + ")"; };
  std::vector<std::string> parts;
  if (area_.size() > 0) parts.push_back(std::to_string(area_.size()) + " emitter triangles");
  for (const PointLight& l : specs.points) parts.push_back("point lamp at " + v3(l.position) + ", I " + v3(l.intensity));
  for (const SpotLight& l : specs.spots)
    parts.push_back("spot at " + v3(l.position) + " along " + v3(l.axis) + ", I " + v3(l.intensity) + ", cones " + format_double(l.inner_deg) +
                    "-" + format_double(l.outer_deg) + " degrees");
  for (const SunLight& l : specs.suns)
    parts.push_back("sun toward " + v3(l.direction) + ", E " + v3(l.irradiance) + ", " + format_double(l.angle_deg) + " degrees");
  if (specs.sky) {
    const SkyLight& s = *specs.sky;
    parts.push_back(s.map_path.empty() ? "sky " + v3(s.radiance) + (s.scale != 1 ? " times " + format_double(s.scale) : "")
                                       : "sky map " + s.map_path + " rotated " + format_double(s.rotate_deg) + " degrees about " + v3(specs.up) +
                                             ", scaled " + format_double(s.scale));
  }
  for (size_t i = 0; i < parts.size(); ++i) description_ += (i ? "; " : "") + parts[i];
  if (has_sky_) {
    auto v3s = [](const Vec3& v) { return format_double(v.x) + " " + format_double(v.y) + " " + format_double(v.z); };
    if (sky_map_) {
      const SkyLight& s = *specs.sky;
      sky_metadata_ = {{"sky_map", std::filesystem::absolute(s.map_path).lexically_normal().string()},
                       {"sky_map_rotate", format_double(s.rotate_deg)},
                       {"sky_map_scale", format_double(s.scale)},
                       {"sky_up", v3s(specs.up)}};
    } else {
      sky_metadata_ = {{"sky_radiance", v3s(sky_constant_)}};
    }
  }
}

LightSpecs merge_lights(const LightSpecs& a, const LightSpecs& b) {
  LightSpecs m = a;
  m.points.insert(m.points.end(), b.points.begin(), b.points.end());
  m.spots.insert(m.spots.end(), b.spots.begin(), b.spots.end());
  m.suns.insert(m.suns.end(), b.suns.begin(), b.suns.end());
  if (b.sky) {
    m.sky = b.sky;
    m.up = b.up;
  }
  return m;
}

const LightSet::Pick& LightSet::pick(double u, double& u_within) const {
  if (picks_.size() == 1) {
    u_within = u;  // unchanged: an area-only scene draws exactly as before the other lights came
    return picks_[0];
  }
  size_t i = 0;
  while (i + 1 < picks_.size() && u >= picks_[i + 1].cdf_lo) ++i;
  const Pick& pk = picks_[i];
  u_within = std::clamp((u - pk.cdf_lo) / pk.p, 0.0, std::nextafter(1.0, 0.0));
  return pk;
}

double LightSet::lamp_profile(int lamp, const Vec3& w) const {
  const Lamp& l = lamps_[size_t(lamp)];
  if (!l.spot) return 1.0;
  const double c = glm::dot(l.axis, w);
  if (c < l.cos_outer) return 0.0;
  if (!(l.cos_inner > l.cos_outer)) return 1.0;
  const double t = std::min(1.0, (c - l.cos_outer) / (l.cos_inner - l.cos_outer));
  return t * t;
}

Vec3 LightSet::sky_radiance(const Vec3& w) const {
  if (!has_sky_) return Vec3(0.0);
  return sky_map_ ? sky_map_->radiance(w) : sky_constant_;
}

double LightSet::sky_pdf(const Vec3& w) const { return sky_map_ ? sky_map_->pdf(w) : 1.0 / (4.0 * std::numbers::pi); }

Vec3 LightSet::sample_sky(double u1, double u2, double& pdf) const {
  if (sky_map_) return sky_map_->sample(u1, u2, pdf);
  pdf = 1.0 / (4.0 * std::numbers::pi);
  return sample_uniform_sphere(u1, u2);
}

Vec3 LightSet::sample_sun(const Sun& s, double u1, double u2) const {
  return s.delta ? s.direction : sample_cone(s.direction, s.one_minus_cos, u1, u2);
}

LightSample LightSet::sample(const Vec3& x, double u_pick, double u1, double u2) const {
  LightSample s;
  double u;
  const Pick& pk = pick(u_pick, u);
  switch (pk.kind) {
    case Kind::Area: {
      const EmitterSample e = area_.sample(u, u1, u2);
      const Vec3 to = e.position - x;
      const double d2 = glm::dot(to, to);
      if (!(d2 > 0)) return s;
      s.wi = to / std::sqrt(d2);
      s.cos_light = -glm::dot(e.normal, s.wi);
      if (!(s.cos_light > 0)) return s;
      s.li = e.radiance;
      s.pdf = area_p_ * e.pdf_area * d2 / s.cos_light;
      s.d2 = d2;
      s.target = e.position;
      s.target_normal = e.normal;
      s.valid = true;
      return s;
    }
    case Kind::Lamp: {
      const Lamp& l = lamps_[size_t(pk.index)];
      const Vec3 to = l.position - x;
      const double d2 = glm::dot(to, to);
      if (!(d2 > 0)) return s;
      s.wi = to / std::sqrt(d2);
      const double profile = lamp_profile(pk.index, -s.wi);
      if (!(profile > 0)) return s;
      s.li = l.intensity * (profile / d2);
      s.pdf = pk.p;
      s.delta = true;
      s.cos_light = 1.0;
      s.d2 = d2;
      s.target = l.position;
      s.valid = true;
      return s;
    }
    case Kind::Sun: {
      const Sun& sun = suns_[size_t(pk.index)];
      s.wi = sample_sun(sun, u1, u2);
      s.li = sun.radiance;
      s.delta = sun.delta;
      s.pdf = sun.delta ? pk.p : pk.p / (2.0 * std::numbers::pi * sun.one_minus_cos);
      s.infinite = true;
      s.valid = true;
      return s;
    }
    case Kind::Sky: {
      double pdf = 0;
      s.wi = sample_sky(u1, u2, pdf);
      s.li = sky_radiance(s.wi);
      s.pdf = pk.p * pdf;
      s.infinite = true;
      s.valid = s.pdf > 0 && (s.li.x > 0 || s.li.y > 0 || s.li.z > 0);
      return s;
    }
  }
  return s;
}

double LightSet::pdf_hit(uint32_t t, double d2, double cos_y) const {
  if (!(area_p_ > 0)) return 0.0;
  return area_p_ * area_.pdf_area(t) * d2 / std::max(cos_y, 1e-300);
}

Vec3 LightSet::escaped(const Vec3& w) const {
  Vec3 l = sky_radiance(w);
  for (const Sun& s : suns_)
    if (!s.delta && glm::dot(w, s.direction) >= s.cos_half) l += s.radiance;
  return l;
}

double LightSet::pdf_escaped(const Vec3& w) const {
  double p = has_sky_ ? sky_p_ * sky_pdf(w) : 0.0;
  for (const Sun& s : suns_)
    if (!s.delta && glm::dot(w, s.direction) >= s.cos_half) p += s.p / (2.0 * std::numbers::pi * s.one_minus_cos);
  return p;
}

EmittedRay LightSet::emit(double u_pick, double u1, double u2) const {
  EmittedRay r;
  double u;
  const Pick& pk = pick(u_pick, u);
  r.kind = int(pk.kind);
  r.index = pk.index;
  r.p = pk.p;
  switch (pk.kind) {
    case Kind::Area: {
      const EmitterSample e = area_.sample(u, u1, u2);
      r.has_node = true;
      r.node_position = e.position;
      r.node_normal = e.normal;
      // Flux: Le cos / (pdf_area cos / pi) = pi Le / pdf_area.
      r.node_beta = e.radiance * (std::numbers::pi / (area_p_ * e.pdf_area));
      r.triangle = e.triangle;
      r.origin = e.position;
      r.offset_normal = e.normal;
      return r;
    }
    case Kind::Lamp: {
      const Lamp& l = lamps_[size_t(pk.index)];
      r.has_node = true;
      r.node_position = l.position;
      r.node_beta = l.intensity / pk.p;
      r.lamp = pk.index;
      r.origin = l.position;
      return r;
    }
    case Kind::Sun:
    case Kind::Sky:
      r.disk_u1 = u1;
      r.disk_u2 = u2;
      return r;
  }
  return r;
}

void LightSet::emit_direction(EmittedRay& r, double u1, double u2) const {
  switch (Kind(r.kind)) {
    case Kind::Area:
      r.dir = Frame(r.node_normal).to_world(sample_cosine_hemisphere(u1, u2));
      r.beta = r.node_beta;
      return;
    case Kind::Lamp: {
      const Lamp& l = lamps_[size_t(r.index)];
      double pdf;
      if (!l.spot) {
        r.dir = sample_uniform_sphere(u1, u2);
        pdf = 1.0 / (4.0 * std::numbers::pi);
      } else {
        const double omc = 1.0 - l.cos_outer;
        r.dir = sample_cone(l.axis, omc, u1, u2);
        pdf = 1.0 / (2.0 * std::numbers::pi * omc);
      }
      r.beta = l.intensity * (lamp_profile(r.index, r.dir) / (r.p * pdf));
      return;
    }
    case Kind::Sun:
    case Kind::Sky: {
      Vec3 w;
      Vec3 l;
      double pdf;
      if (Kind(r.kind) == Kind::Sun) {
        const Sun& s = suns_[size_t(r.index)];
        w = sample_sun(s, u1, u2);
        l = s.radiance;
        pdf = s.delta ? 1.0 : 1.0 / (2.0 * std::numbers::pi * s.one_minus_cos);
      } else {
        w = sample_sky(u1, u2, pdf);
        l = sky_radiance(w);
      }
      const Frame f(w);
      const double rr = radius_ * std::sqrt(r.disk_u1), phi = 2.0 * std::numbers::pi * r.disk_u2;
      r.origin = centre_ + radius_ * w + rr * std::cos(phi) * f.t + rr * std::sin(phi) * f.b;
      r.dir = -w;
      r.beta = pdf > 0 ? l * (std::numbers::pi * radius_ * radius_ / (r.p * pdf)) : Vec3(0.0);
      return;
    }
  }
}

}  // namespace shbake
