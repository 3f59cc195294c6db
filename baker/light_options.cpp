// Parsing of the command line's lights. See light_options.h and docs/LIGHTS.md.
#include "light_options.h"

#include <filesystem>

#include "cli_checks.h"

namespace shbake {

void add_light_options(CLI::App& app, LightCli& o) {
  app.add_option("--sun", o.suns,
                 "A sun: DX,DY,DZ,R,G,B[,ANGLE_DEG], the direction toward it, the RGB irradiance on a surface facing it, and its "
                 "angular diameter (default 0.53; 0: a delta light). Repeatable")
      ->group("Lights");
  app.add_option("--sky", o.sky, "A sky on the whole sphere: a constant R,G,B radiance, or an equirectangular FILE.exr")->group("Lights");
  app.add_option("--sky-rotate", o.sky_rotate, "Turn the sky map about the up axis by this many degrees")
      ->check(cli::number(-1e6, 1e6, false, "a number of degrees"))
      ->group("Lights");
  app.add_option("--sky-scale", o.sky_scale, "Multiply the sky's radiance by this")->check(cli::non_negative())->group("Lights");
  app.add_option("--up", o.up, "X,Y,Z: the up axis of the sky map")->capture_default_str()->group("Lights");
  app.add_option("--point-light", o.points, "A point lamp: X,Y,Z,R,G,B, its position and RGB intensity (radiance times area per steradian). Repeatable")
      ->group("Lights");
  app.add_option("--spot-light", o.spots,
                 "A spot: X,Y,Z,DX,DY,DZ,R,G,B,INNER,OUTER, position, the direction it shines, RGB intensity on its axis, and "
                 "the cone angles in degrees (full inside INNER, t^2 falloff to 0 at OUTER). Repeatable")
      ->group("Lights");
}

std::string finish_light_options(const LightCli& o, LightSpecs& specs) {
  std::vector<double> v;
  if (!cli::parse_list(o.up, v, {3}) || !(v[0] != 0 || v[1] != 0 || v[2] != 0)) return "--up " + o.up + ": expected X,Y,Z, a nonzero vector";
  specs.up = Vec3(v[0], v[1], v[2]);
  for (const std::string& s : o.suns) {
    if (!cli::parse_list(s, v, {6, 7})) return "--sun " + s + ": expected DX,DY,DZ,R,G,B or DX,DY,DZ,R,G,B,ANGLE_DEG (numbers)";
    SunLight sun;
    sun.direction = Vec3(v[0], v[1], v[2]);
    sun.irradiance = Vec3(v[3], v[4], v[5]);
    if (v.size() == 7) sun.angle_deg = v[6];
    if (!(glm::length(sun.direction) > 0)) return "--sun " + s + ": the direction toward the sun must be nonzero";
    if (v[3] < 0 || v[4] < 0 || v[5] < 0) return "--sun " + s + ": the irradiance must be non-negative";
    if (!(sun.angle_deg >= 0 && sun.angle_deg < 180)) return "--sun " + s + ": the angular diameter must be from 0 to below 180 degrees";
    specs.suns.push_back(sun);
  }
  for (const std::string& s : o.points) {
    if (!cli::parse_list(s, v, {6})) return "--point-light " + s + ": expected X,Y,Z,R,G,B (numbers)";
    if (v[3] < 0 || v[4] < 0 || v[5] < 0) return "--point-light " + s + ": the intensity must be non-negative";
    specs.points.push_back({Vec3(v[0], v[1], v[2]), Vec3(v[3], v[4], v[5])});
  }
  for (const std::string& s : o.spots) {
    if (!cli::parse_list(s, v, {11})) return "--spot-light " + s + ": expected X,Y,Z,DX,DY,DZ,R,G,B,INNER,OUTER (numbers; angles in degrees)";
    SpotLight spot;
    spot.position = Vec3(v[0], v[1], v[2]);
    spot.axis = Vec3(v[3], v[4], v[5]);
    spot.intensity = Vec3(v[6], v[7], v[8]);
    spot.inner_deg = v[9];
    spot.outer_deg = v[10];
    if (!(glm::length(spot.axis) > 0)) return "--spot-light " + s + ": the direction must be nonzero";
    if (v[6] < 0 || v[7] < 0 || v[8] < 0) return "--spot-light " + s + ": the intensity must be non-negative";
    if (!(spot.outer_deg > 0 && spot.outer_deg <= 180 && spot.inner_deg >= 0 && spot.inner_deg <= spot.outer_deg))
      return "--spot-light " + s + ": the cone angles must satisfy 0 <= INNER <= OUTER <= 180, OUTER > 0";
    specs.spots.push_back(spot);
  }
  if (!o.sky.empty()) {
    SkyLight sky;
    sky.rotate_deg = o.sky_rotate;
    sky.scale = o.sky_scale;
    if (cli::parse_list(o.sky, v, {3})) {
      if (v[0] < 0 || v[1] < 0 || v[2] < 0) return "--sky " + o.sky + ": the radiance must be non-negative";
      sky.radiance = Vec3(v[0], v[1], v[2]);
    } else {
      if (!o.sky.ends_with(".exr")) return "--sky " + o.sky + ": expected R,G,B (a constant radiance) or an equirectangular .exr file";
      if (!std::filesystem::is_regular_file(o.sky)) return "--sky " + o.sky + ": no such file";
      sky.map_path = o.sky;
    }
    specs.sky = sky;
  }
  return {};
}

}  // namespace shbake
