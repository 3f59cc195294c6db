// shview: the command line. Parses, then runs the viewer; every error ends here with a message and a non-zero exit.
#include <cstdio>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "app.h"
#include "error.h"
#include "gl.h"

using namespace shview;

namespace {
bool g_quiet = false;
void say(const std::string& line, bool is_progress) {
  if (is_progress && g_quiet) return;
  std::fprintf(is_progress ? stderr : stdout, "%s%s\n", is_progress ? "shview: " : "", line.c_str());
  std::fflush(is_progress ? stderr : stdout);
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"shview: flies through a baked scene and reconstructs the radiance toward the camera from the SH\n"
               "coefficients, L(r, w) = sum_k C_k(r) Y_k(w). Give a .ply (vertex mode), a .vdb with its --scene\n"
               "(volume mode), or both (Tab switches)."};
  AppOptions o;
  o.argv0 = argv[0];
  std::vector<std::string> files;
  std::string camera_text, size_text = "1280x720", window_text = "none", tone_text = "aces", mode_text, display_text = "radiance";
  app.add_option("files", files, "FILE.ply (per-vertex SH) and/or FILE.vdb (probes)")->required()->expected(1, 2);
  app.add_option("--scene", o.scene_path, "The scene's OBJ or glTF (needed with a .vdb: the mesh the probes light)");
  app.add_option("--camera", camera_text, "Start view: ex,ey,ez,tx,ty,tz,ux,uy,uz,fovy_degrees (gluLookAt + gluPerspective)");
  app.add_option("--size", size_text, "Window or image size WxH")->capture_default_str();
  app.add_option("--screenshot", o.screenshot, "Render one frame offscreen to OUT.exr (linear float) or OUT.png (tone mapped) and exit");
  app.add_option("--benchmark", o.benchmark_frames, "Render N frames offscreen at --size and print frames per second")->check(CLI::PositiveNumber);
  app.add_option("--path", o.benchmark_path,
                 "With --benchmark: fly 'orbit' (30 degrees either way about the start's target) or a file of --camera lines, "
                 "with dynamic resolution on, and print fps, the mean and least scale and the p99 frame time");
  double frame_ms = 1e3 * o.frame_target;
  app.add_option("--frame-time", frame_ms,
                 "Frame time in ms that dynamic resolution holds while the camera moves (0: always full resolution)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--mode", mode_text, "vertex or volume (default: the first file's)");
  app.add_option("--display", display_text, "radiance, irradiance, error or validity")->capture_default_str();
  app.add_option("--window", window_text, "Ringing window on the SH bands: none, hann or lanczos")->capture_default_str();
  app.add_option("--tone", tone_text, "Tone map for the screen and PNG: aces, clamp or reinhard")->capture_default_str();
  app.add_option("--exposure", o.settings.exposure_stops, "Exposure in stops (radiance times 2^stops)")->capture_default_str();
  app.add_flag("--probes", o.settings.probes, "Draw the probe spheres");
  app.add_option("--error-scale", o.settings.error_scale, "Relative error shown as full red in the error display")->capture_default_str();
  app.add_option("--frames", o.quit_after_frames, "Interactive: quit after N frames (for scripted checks of the window)")
      ->check(CLI::PositiveNumber);
  app.add_flag("--hud", o.hud_in_screenshot, "Draw the heads-up line into a PNG screenshot too (fps shows as 0)");
  app.add_flag("--quiet,-q", o.quiet, "No progress messages");
  app.footer(key_help());
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  g_quiet = o.quiet;
  try {
    for (const std::string& f : files) {
      if (!f.ends_with(".ply") && !f.ends_with(".vdb"))
        throw std::invalid_argument(f + ": expected a .ply (vertices) or .vdb (probes) file");
      std::string& slot = f.ends_with(".ply") ? o.ply_path : o.vdb_path;
      if (!slot.empty()) throw std::invalid_argument(f + ": at most one .ply and one .vdb");
      slot = f;
    }
    if (!o.vdb_path.empty() && o.scene_path.empty())
      throw std::invalid_argument(o.vdb_path + ": a volume needs --scene SCENE.obj (the mesh its probes light)");
    if (!camera_text.empty()) {
      try {
        o.camera = shbake::parse_camera(camera_text);
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(std::string("--camera: ") + e.what());
      }
    }
    if (std::sscanf(size_text.c_str(), "%dx%d", &o.width, &o.height) != 2 || o.width <= 0 || o.height <= 0 || o.width > 16384 ||
        o.height > 16384)
      throw std::invalid_argument("--size " + size_text + ": expected WxH, for example 1280x720");
    if (!o.screenshot.empty() && !o.screenshot.ends_with(".exr") && !o.screenshot.ends_with(".png"))
      throw std::invalid_argument("--screenshot " + o.screenshot + ": expected a .exr or .png file name");
    o.frame_target = frame_ms * 1e-3;
    if (!o.benchmark_path.empty() && o.benchmark_frames == 0)
      throw std::invalid_argument("--path " + o.benchmark_path + ": needs --benchmark N (the frames to fly)");
    o.settings.window = parse_window(window_text);
    o.settings.tone = parse_tone(tone_text);
    if (mode_text.empty()) o.settings.mode = o.ply_path.empty() ? Mode::Volume : Mode::Vertex;
    else if (mode_text == "vertex") o.settings.mode = Mode::Vertex;
    else if (mode_text == "volume") o.settings.mode = Mode::Volume;
    else throw std::invalid_argument("--mode " + mode_text + ": expected vertex or volume");
    if ((o.settings.mode == Mode::Vertex && o.ply_path.empty()) || (o.settings.mode == Mode::Volume && o.vdb_path.empty()))
      throw std::invalid_argument(std::string("--mode ") + mode_text + ": no such file given");
    bool display_ok = false;
    for (Display d : kDisplays)
      if (display_text == display_name(d)) {
        o.settings.display = d;
        display_ok = true;
      }
    if (!display_ok) throw std::invalid_argument("--display " + display_text + ": expected radiance, irradiance, error or validity");
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "shview: %s\n", e.what());
    return 2;
  }
  try {
    run_app(o, say);
    return 0;
  } catch (const shbake::InputError& e) {
    std::fprintf(stderr, "shview: error: %s\n", e.what());
    return 1;
  } catch (const gl::GlError& e) {
    std::fprintf(stderr, "shview: OpenGL error: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "shview: error: %s\n", e.what());
    return 1;
  }
}
