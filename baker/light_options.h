// The command line's lights (--sun, --sky, --sky-rotate, --sky-scale, --up, --point-light, --spot-light), shared by bake and render.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "lights.h"

namespace shbake {

/// The light options as given, before finish_light_options turns them into LightSpecs.
struct LightCli {
  std::vector<std::string> suns, points, spots;
  std::string sky, up = "0,1,0";
  double sky_rotate = 0, sky_scale = 1;
};

/// Registers the options on `app`, bound to `o`.
void add_light_options(CLI::App& app, LightCli& o);

/// Parses what add_light_options collected into `specs`. Returns "" or, for a bad value, what
/// was expected (the option named), for a bad-argument exit.
std::string finish_light_options(const LightCli& o, LightSpecs& specs);

}  // namespace shbake
