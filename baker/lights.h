// Every light of a scene behind one sampling interface: emissive triangles, point and spot lamps, the sun and the sky.
#pragma once

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "emitters.h"
#include "environment_map.h"

namespace shbake {

/// A point lamp: intensity I (the scene's radiance units times area, per steradian), the same in
/// every direction. Irradiance at distance d, at incidence theta: I cos(theta) / d^2.
struct PointLight {
  Vec3 position{0.0};
  Vec3 intensity{0.0};
};

/// A spot: intensity I along its axis, I t^2 off it with t = (cos a - cos outer) / (cos inner -
/// cos outer) clamped to [0, 1] (a the angle from the axis; glTF's KHR_lights_punctual falloff),
/// nothing outside the outer cone.
struct SpotLight {
  Vec3 position{0.0};
  Vec3 axis{0.0, 0.0, -1.0};  // unit, the direction it shines
  Vec3 intensity{0.0};
  double inner_deg = 0.0, outer_deg = 45.0;
};

/// The sun: the direction toward it, the irradiance it gives a surface that faces it, and its
/// angular diameter (0: a delta light; 0.53 degrees is the real sun's). As a disk of uniform
/// radiance L over a cone of half-angle a, E = pi L sin^2 a.
struct SunLight {
  Vec3 direction{0.0, 1.0, 0.0};  // unit, toward the sun
  Vec3 irradiance{0.0};
  double angle_deg = 0.53;
};

/// The sky, on the whole sphere of directions at infinity: a constant radiance, or an
/// equirectangular EXR map (environment_map.h) rotated about the up axis and scaled.
struct SkyLight {
  Vec3 radiance{0.0};    // the constant sky (ignored with a map)
  std::string map_path;  // "" for the constant sky
  double rotate_deg = 0.0, scale = 1.0;
};

/// The lights a scene has besides its emissive triangles (the command line's --sun, --sky,
/// --point-light, --spot-light; later glTF's KHR_lights_punctual).
struct LightSpecs {
  std::vector<PointLight> points;
  std::vector<SpotLight> spots;
  std::vector<SunLight> suns;
  std::optional<SkyLight> sky;
  Vec3 up{0.0, 1.0, 0.0};  // the sky map's up axis
};

/// The lights of both: a scene file's (glTF) and the command line's. The sky and the up axis are
/// `b`'s where it has a sky, else `a`'s.
LightSpecs merge_lights(const LightSpecs& a, const LightSpecs& b);

/// One next-event sample of the light arriving at a point x.
struct LightSample {
  bool valid = false;
  Vec3 wi{0.0};     // unit, from x toward the light
  Vec3 li{0.0};     // radiance arriving along wi; for a delta light (a lamp, a sun of angle 0) the irradiance it gives at normal incidence, I / d^2 or E
  double pdf = 0;   // density of wi per unit solid angle, the pick of the light included; for a delta light, the pick's probability alone
  bool delta = false;
  bool infinite = false;  // the sun or the sky: the shadow ray runs to infinity
  /// What the light paths' connection of the light's own point to x has in its geometry term G
  /// besides x's cosine, G = cos_light c(w) / d2: cos_light is the emitter's cosine (1 for a
  /// lamp); infinite lights are never connected (their light paths start off the scene), so
  /// their cos_light is 0 and their light is the gathers' whole.
  double cos_light = 0;
  double d2 = std::numeric_limits<double>::infinity();
  Vec3 target{0.0}, target_normal{0.0};  // a finite light's point (and an emitter's front normal, to step off it)
};

/// Where a light path starts: the light's own point (a depth-0 node, connected to the sample
/// points) where it has one, then (emit_direction) the first ray with the flux it carries.
struct EmittedRay {
  bool has_node = false;  // false for the sun and the sky (their start is a disk off the scene)
  Vec3 node_position{0.0}, node_normal{0.0};
  Vec3 node_beta{0.0};     // area: pi Le / pdf_area; lamp: I / p(pick)
  uint32_t triangle = 0;   // area emitters
  int lamp = -1;           // index of a lamp (lamp_profile), -1 otherwise
  Vec3 origin{0.0}, offset_normal{0.0};  // the first ray starts at origin + epsilon offset_normal
  Vec3 dir{0.0};
  Vec3 beta{0.0};          // flux of the first ray, every sampling density divided out
  // The light picked, for emit_direction.
  int kind = 0, index = 0;
  double p = 1, disk_u1 = 0, disk_u2 = 0;
};

class LightSet {
 public:
  /// Throws InputError(scene.path, ...) when the scene and specs hold no light at all or a light
  /// is malformed (naming it, e.g. "spot light 2"), and InputError(map, ...) when a sky map cannot
  /// be read.
  LightSet(const Scene& scene, const LightSpecs& specs);

  /// Next-event sample toward x: a light by power (u_pick; the area emitters as one light, within
  /// which a triangle by power and a point uniform on it, as light paths pick theirs), then a
  /// point or direction on it from (u1, u2).
  LightSample sample(const Vec3& x, double u_pick, double u1, double u2) const;
  /// The solid-angle density with which sample() finds the point of emitter triangle t seen at
  /// squared distance d2 and emitter cosine cos_y (0 if t does not emit).
  double pdf_hit(uint32_t t, double d2, double cos_y) const;
  /// Radiance reaching a ray that leaves the scene in direction w (the sky, a sun disk), and the
  /// density with which sample() picks w.
  Vec3 escaped(const Vec3& w) const;
  double pdf_escaped(const Vec3& w) const;
  bool has_infinite() const { return has_infinite_; }

  /// The start of a light path: u_pick picks the light (as sample() does), (u1, u2) the point on
  /// it (an emitter's triangle point, or the point on the disk that spans the scene's bounding
  /// sphere across the sun's or the sky's direction).
  EmittedRay emit(double u_pick, double u1, double u2) const;
  /// Then the first ray's direction from (u1, u2), and its flux.
  void emit_direction(EmittedRay& r, double u1, double u2) const;
  /// A lamp's intensity toward w as a share of its I (1 for a point lamp; a spot's falloff).
  double lamp_profile(int lamp, const Vec3& w) const;

  /// The lights' total power, the pick's weights: area pi A Ke; point 4 pi I; spot 2 pi (1 - cos
  /// outer) I; sun E pi R^2 and sky pi R^2 times its radiance integrated over the sphere (R the
  /// bounding sphere's radius: the flux through the disk their paths start on).
  Vec3 total_power() const { return total_power_; }
  /// What the scene is lit by, in words and numbers, for the files' metadata, the report and the
  /// log: e.g. "12 emitter triangles; sun toward (0.33, 0.9, 0.24), E (6, 5.6, 5), 0.53 degrees;
  /// sky (0.25, 0.35, 0.55)".
  const std::string& description() const { return description_; }
  /// The sky as metadata for the files, so that a viewer can draw it behind the scene: none without
  /// a sky; else sky_radiance "R G B" (the constant sky, scale applied), or sky_map (its absolute
  /// path), sky_map_rotate (degrees), sky_map_scale and sky_up "X Y Z".
  const std::vector<std::pair<std::string, std::string>>& sky_metadata() const { return sky_metadata_; }
  size_t emitter_triangles() const { return area_.size(); }

 private:
  enum class Kind { Area, Lamp, Sun, Sky };
  struct Lamp {
    Vec3 position, axis, intensity;
    double cos_inner = -1, cos_outer = -1;
    bool spot = false;  // false: a point lamp, the same in every direction
  };
  struct Sun {
    Vec3 direction{0.0}, radiance{0.0};  // radiance: L of the disk, or E for a delta sun
    double cos_half = 1, one_minus_cos = 0;
    bool delta = true;
    double p = 0;
  };
  struct Pick {
    Kind kind;
    int index;
    double p, cdf_lo;
  };
  /// The light u picks, and u's position within its share, rescaled to [0, 1).
  const Pick& pick(double u, double& u_within) const;
  Vec3 sky_radiance(const Vec3& w) const;
  double sky_pdf(const Vec3& w) const;
  Vec3 sample_sky(double u1, double u2, double& pdf) const;
  Vec3 sample_sun(const Sun& s, double u1, double u2) const;

  EmitterSet area_;
  std::vector<Lamp> lamps_;
  std::vector<Sun> suns_;
  bool has_sky_ = false, has_infinite_ = false;
  Vec3 sky_constant_{0.0};
  std::shared_ptr<const EnvironmentMap> sky_map_;
  std::vector<Pick> picks_;
  double area_p_ = 0, sky_p_ = 0;  // pick probabilities
  Vec3 centre_{0.0};
  double radius_ = 0;  // the disk of the sun's and the sky's paths
  Vec3 total_power_{0.0};
  std::string description_;
  std::vector<std::pair<std::string, std::string>> sky_metadata_;
};

}  // namespace shbake
