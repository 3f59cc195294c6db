// shview's three ways to run: the interactive fly-through, one offscreen screenshot, and the benchmark.
#pragma once

#include <optional>
#include <string>

#include "camera.h"
#include "view_settings.h"

namespace shview {

struct AppOptions {
  std::string argv0;
  std::string ply_path, vdb_path, scene_path;
  std::optional<shbake::Camera> camera;
  int width = 1280, height = 720;
  std::string screenshot;  // .exr or .png: render one frame offscreen and exit
  int benchmark_frames = 0;
  /// With benchmark_frames: "" renders the start view still; "orbit" or a file of cameras (one
  /// --camera per line) flies that path with dynamic resolution on.
  std::string benchmark_path;
  /// The frame time dynamic resolution holds while the camera moves (seconds; 0: always full).
  double frame_target = 1.0 / 30.0;
  int quit_after_frames = 0;  // interactive: close the window after this many frames (0: never)
  ViewSettings settings;
  bool hud_in_screenshot = false;  // draw the heads-up line into a PNG screenshot too
  bool quiet = false;
};

/// The key list printed by --help.
const char* key_help();

/// Loads the files, opens the window (hidden for a screenshot or the benchmark) and runs. Progress
/// and results go to the given callback (main prints them; --quiet drops the progress). Throws
/// shbake::InputError for bad files, gl::GlError and std::runtime_error for GL or window failures.
void run_app(const AppOptions& options, void (*say)(const std::string& line, bool is_progress));

}  // namespace shview
