// The interactive loop, screenshots and the benchmark. See app.h.
#include "app.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numeric>

#include "dynamic_resolution.h"
#include "error.h"
#include "fly_camera.h"
#include "hud.h"
#include "image_file.h"
#include "renderer.h"
#include "scene_mesh.h"
#include "sh_glsl.h"
#include "sh_ply.h"
#include "sh_vdb.h"
#include "shader_library.h"
#include "window.h"

namespace shview {

const char* key_help() {
  return "Keys:\n"
         "  mouse drag (left or right button)  look around\n"
         "  W A S D                            fly forward, left, back, right\n"
         "  Q E                                down, up\n"
         "  Shift                              four times faster\n"
         "  scroll wheel, - =                  flying speed down, up (x1.25)\n"
         "  [ ]                                exposure down, up (half a stop)\n"
         "  T                                  tone map: aces, clamp, reinhard\n"
         "  Tab                                vertex or volume mode (when both files are given)\n"
         "  I                                  radiance or irradiance\n"
         "  P                                  probe spheres on or off\n"
         "  V                                  probe validity (green valid, yellow moved, red invalid)\n"
         "  X                                  estimated error (vertex mode: on the surface; volume: on the probes)\n"
         "  N                                  ringing window: none, hann, lanczos\n"
         "  H                                  print the current view as a --camera argument\n"
         "  F1                                 heads-up line on or off\n"
         "  F12                                save shview-screenshot.png and .exr\n"
         "  Esc                                quit\n"
         "The heads-up line (top left, and the title bar): frames per second, the render scale and frame time\n"
         "(while the camera moves, frames are drawn at the scale that holds --frame-time, and at full\n"
         "resolution once it stops), mode, display, order, window, exposure, tone map.";
}

namespace {

/// The default view: from the -z side of the bounds, looking along +z, the whole box in view.
shbake::Camera default_camera(const std::array<float, 3>& lo, const std::array<float, 3>& hi) {
  shbake::Camera c;
  const double cx = 0.5 * (lo[0] + hi[0]), cy = 0.5 * (lo[1] + hi[1]);
  const double half = 0.5 * std::max(hi[0] - lo[0], hi[1] - lo[1]);
  c.fovy_degrees = 40;
  const double d = half / std::tan(0.5 * c.fovy_degrees * 3.14159265358979 / 180.0) * 1.05;
  c.eye = {cx, cy, lo[2] - d};
  c.target = {cx, cy, 0.5 * (lo[2] + hi[2])};
  c.up = {0, 1, 0};
  return c;
}

/// `scale` and `frame_ms` (dynamic resolution) are shown when scale > 0.
std::string hud_line(double fps, const ViewSettings& s, int order, double scale = 0, double frame_ms = 0) {
  char buf[320];
  char res[64] = "";
  if (scale > 0) std::snprintf(res, sizeof res, "  scale %.2f  %.1f ms", scale, frame_ms);
  std::snprintf(buf, sizeof buf, "%.1f fps%s  %s  %s  order %d  window %s  exposure %+.1f  %s%s", fps, res, mode_name(s.mode),
                display_name(s.display), order, window_name(s.window), s.exposure_stops, tone_name(s.tone), s.probes ? "  probes" : "");
  return buf;
}

/// Renders a frame of the window's size at `scale` of its resolution: into `full` at scale 1, else
/// into `low` (made, or remade when the size changes, with bilinear sampling); returns the target
/// drawn into. The caller tone-maps it, upscaling when it is `low`.
const gl::RenderTarget& render_scaled(const Renderer& r, const shbake::Camera& camera, const ViewSettings& s, double scale, int w,
                                      int h, std::unique_ptr<gl::RenderTarget>& full, std::unique_ptr<gl::RenderTarget>& low) {
  if (scale >= 1) {
    if (!full || full->width() != w || full->height() != h) full = std::make_unique<gl::RenderTarget>(w, h, gl::RenderTarget::Format::Float);
    r.render_linear(*full, camera, s);
    return *full;
  }
  const int lw = std::max(1, int(std::lround(w * scale))), lh = std::max(1, int(std::lround(h * scale)));
  if (!low || low->width() != lw || low->height() != lh)
    low = std::make_unique<gl::RenderTarget>(lw, lh, gl::RenderTarget::Format::Float, gl::RenderTarget::Filter::Linear);
  r.render_linear(*low, camera, s, /*moving=*/true);
  return *low;
}

bool same_camera(const shbake::Camera& a, const shbake::Camera& b) {
  return a.eye == b.eye && a.target == b.target && a.up == b.up && a.fovy_degrees == b.fovy_degrees;
}

void save_screenshot(const Renderer& r, const gl::RenderTarget& linear, const ViewSettings& s, const std::string& path,
                     const Hud* hud = nullptr, const std::string& hud_text = "") {
  if (path.ends_with(".exr")) {
    shbake::write_exr(path, linear.width(), linear.height(), linear.read_float());
  } else {
    gl::RenderTarget bytes(linear.width(), linear.height(), gl::RenderTarget::Format::Byte);
    bytes.bind();
    r.tone_map(linear, s);
    if (hud) hud->draw(hud_text, linear.width(), linear.height());
    shbake::write_png(path, linear.width(), linear.height(), bytes.read_bytes());
  }
}

/// shview draws SH of up to kMaxViewerOrder; a file of a higher order is refused.
void check_order(const std::string& path, int order) {
  if (order > kMaxViewerOrder)
    throw shbake::InputError(path, "SH order " + std::to_string(order) + " is more than shview renders (up to " +
                                       std::to_string(kMaxViewerOrder) + ")");
}

/// What the command line names: the per-vertex PLY, or the probe volume and the scene it is drawn
/// in (either may be empty).
struct Files {
  std::unique_ptr<shbake::ShMesh> mesh;
  std::unique_ptr<shbake::ShVolume> volume;
  std::unique_ptr<SceneMesh> scene;
  std::vector<shbake::Texture> mesh_textures;  // the PLY's TextureFiles
};

/// Reads the PLY: it must have faces, hold outgoing radiance and have an order shview renders.
std::unique_ptr<shbake::ShMesh> load_mesh(const std::string& path, void (*say)(const std::string&, bool)) {
  say("reading " + path, true);
  auto mesh = std::make_unique<shbake::ShMesh>(shbake::read_sh_ply(path));
  if (mesh->faces.empty()) throw shbake::InputError(path, "the PLY has no faces to draw");
  for (const auto& [k, v] : mesh->metadata)
    if (k == "sh_function" && v != "outgoing radiance" && v != shbake::kShFunctionTextured)
      throw shbake::InputError(path, "sh_function is '" + v + "', expected 'outgoing radiance' (or '" + shbake::kShFunctionTextured + "')");
  check_order(path, mesh->order);
  say(path + ": " + std::to_string(mesh->vertex_count()) + " vertices, " + std::to_string(mesh->faces.size()) + " faces, order " +
          std::to_string(mesh->order),
      true);
  return mesh;
}

/// Reads the volume (it must have probes, a positive voxel and an order shview renders), then the
/// scene, with a warning when the volume was baked from a scene of another name.
void load_volume_and_scene(const AppOptions& o, void (*say)(const std::string&, bool), Files& files) {
  say("reading " + o.vdb_path, true);
  files.volume = std::make_unique<shbake::ShVolume>(shbake::read_sh_vdb(o.vdb_path));
  const shbake::ShVolume& volume = *files.volume;
  if (volume.probe_count() == 0) throw shbake::InputError(o.vdb_path, "the volume has no active (valid) probe");
  if (!(volume.voxel > 0)) throw shbake::InputError(o.vdb_path, "the volume's voxel size is not positive");
  check_order(o.vdb_path, volume.order);
  say(o.vdb_path + ": " + std::to_string(volume.probe_count()) + " probes at voxel " + std::to_string(volume.voxel) + ", order " +
          std::to_string(volume.order),
      true);
  say("reading " + o.scene_path, true);
  files.scene = std::make_unique<SceneMesh>(load_scene_mesh(o.scene_path));
  for (const auto& w : files.scene->warnings) say(o.scene_path + ": warning: " + w, true);
  const std::string baked = std::filesystem::path(volume.meta("scene")).filename().string();
  if (!baked.empty() && baked != std::filesystem::path(o.scene_path).filename().string())
    say(o.vdb_path + ": warning: baked from " + volume.meta("scene") + ", drawn with " + o.scene_path, true);
}

/// Renders one frame offscreen from `start` and writes it to o.screenshot.
void take_screenshot(const AppOptions& o, const Renderer& renderer, const ViewSettings& settings, const shbake::Camera& start,
                     const std::string& shader_dir, void (*say)(const std::string&, bool)) {
  gl::RenderTarget linear(o.width, o.height, gl::RenderTarget::Format::Float);
  renderer.render_linear(linear, start, settings);
  std::unique_ptr<Hud> hud;
  if (o.hud_in_screenshot) hud = std::make_unique<Hud>(shader_dir);
  save_screenshot(renderer, linear, settings, o.screenshot, hud.get(), hud_line(0, settings, renderer.order(settings.mode)));
  say("wrote " + o.screenshot, false);
}

/// Renders o.benchmark_frames offscreen frames from `start` (after one warm-up frame) and reports
/// the frame rate, with progress about once a second.
void run_benchmark(const AppOptions& o, const Renderer& renderer, const ViewSettings& settings, const shbake::Camera& start,
                   void (*say)(const std::string&, bool)) {
  gl::RenderTarget linear(o.width, o.height, gl::RenderTarget::Format::Float);
  gl::RenderTarget bytes(o.width, o.height, gl::RenderTarget::Format::Byte);
  auto frame = [&] {
    renderer.render_linear(linear, start, settings);
    bytes.bind();
    renderer.tone_map(linear, settings);
    gl::finish();
  };
  frame();  // warm-up: shader compilation and first uploads are not frames
  const auto t0 = std::chrono::steady_clock::now();
  auto last = t0;
  for (int i = 0; i < o.benchmark_frames; ++i) {
    frame();
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last).count() > 1.0) {
      say("benchmark: frame " + std::to_string(i + 1) + " of " + std::to_string(o.benchmark_frames), true);
      last = now;
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  char buf[256];
  std::snprintf(buf, sizeof buf, "benchmark: %d frames at %dx%d, %s mode, order %d: %.3f s, %.2f frames per second", o.benchmark_frames,
                o.width, o.height, mode_name(settings.mode), renderer.order(settings.mode), seconds, o.benchmark_frames / seconds);
  say(buf, false);
}

/// The benchmark's scripted path: "orbit" swings the eye about the vertical line through the
/// start's target, 30 degrees either way and back over `frames` frames, at the start's distance,
/// looking at the target (inside a building it stays where the start is); a file holds one
/// --camera per line, flown in turn (blank lines and # comments skipped).
std::vector<shbake::Camera> benchmark_path(const std::string& path, const shbake::Camera& start, int frames) {
  std::vector<shbake::Camera> out;
  if (path == "orbit") {
    const double dx = start.eye[0] - start.target[0], dz = start.eye[2] - start.target[2];
    for (int i = 0; i < frames; ++i) {
      const double a = 0.5235987755982988 * std::sin(6.283185307179586 * (i + 0.5) / frames);  // +-30 degrees
      shbake::Camera c = start;
      c.eye[0] = start.target[0] + std::cos(a) * dx - std::sin(a) * dz;
      c.eye[2] = start.target[2] + std::sin(a) * dx + std::cos(a) * dz;
      out.push_back(c);
    }
    return out;
  }
  std::ifstream in(path);
  if (!in) throw shbake::InputError(path, "cannot open the camera path (expected 'orbit' or a file of --camera lines)");
  std::string line;
  for (long n = 1; std::getline(in, line); ++n) {
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[line.find_first_not_of(" \t")] == '#') continue;
    try {
      out.push_back(shbake::parse_camera(line));
    } catch (const std::invalid_argument& e) {
      throw shbake::InputError(path, n, std::string("expected ex,ey,ez,tx,ty,tz,ux,uy,uz,fovy: ") + e.what());
    }
  }
  if (out.empty()) throw shbake::InputError(path, "no camera in the path file");
  return out;
}

/// Renders the start view still at full resolution (timed), then flies o.benchmark_path for
/// o.benchmark_frames frames with dynamic resolution holding o.frame_target; reports the frame
/// rate, the mean and least scale, the 99th-percentile frame time and the still frame's time.
void run_path_benchmark(const AppOptions& o, const Renderer& renderer, const ViewSettings& settings, const shbake::Camera& start,
                        void (*say)(const std::string&, bool)) {
  const std::vector<shbake::Camera> path = benchmark_path(o.benchmark_path, start, o.benchmark_frames);
  std::unique_ptr<gl::RenderTarget> full, low;
  gl::RenderTarget bytes(o.width, o.height, gl::RenderTarget::Format::Byte);
  auto frame = [&](const shbake::Camera& c, double scale) {
    const gl::RenderTarget& t = render_scaled(renderer, c, settings, scale, o.width, o.height, full, low);
    bytes.bind();
    renderer.tone_map(t, settings, scale < 1);
    gl::finish();
  };
  frame(start, 1.0);  // warm-up: shader compilation and first uploads are not frames
  renderer.warm_up(start, settings);  // (the moving frames' programs, as the window does before its first frame)
  // A still full-resolution frame, timed (as a user looks before moving: it seeds the scale).
  DynamicResolution dyn(o.frame_target > 0 ? o.frame_target : 1e9);
  dyn.next(false);
  const auto s0 = std::chrono::steady_clock::now();
  frame(start, 1.0);
  const double still = std::chrono::duration<double>(std::chrono::steady_clock::now() - s0).count();
  dyn.frame_done(still);
  std::vector<double> times, scales;
  const auto t0 = std::chrono::steady_clock::now();
  auto last = t0;
  for (int i = 0; i < o.benchmark_frames; ++i) {
    const double scale = o.frame_target > 0 ? dyn.next(true) : 1.0;
    const auto f0 = std::chrono::steady_clock::now();
    frame(path[size_t(i) % path.size()], scale);
    const auto now = std::chrono::steady_clock::now();
    times.push_back(std::chrono::duration<double>(now - f0).count());
    scales.push_back(scale);
    dyn.frame_done(times.back());
    if (std::chrono::duration<double>(now - last).count() > 1.0) {
      say("benchmark: frame " + std::to_string(i + 1) + " of " + std::to_string(o.benchmark_frames), true);
      last = now;
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::vector<double> sorted = times;
  std::sort(sorted.begin(), sorted.end());
  const double p99 = sorted[std::min(sorted.size() - 1, size_t(std::ceil(0.99 * double(sorted.size()))) - 1)];
  const double mean_scale = std::accumulate(scales.begin(), scales.end(), 0.0) / double(scales.size());
  const double min_scale = *std::min_element(scales.begin(), scales.end());
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "benchmark: %d frames at %dx%d moving (%s), %s mode, order %d: %.3f s, %.2f frames per second; scale mean %.3f, "
                "least %.3f; frame time p99 %.1f ms; still full-resolution frame %.3f s",
                o.benchmark_frames, o.width, o.height, o.benchmark_path == "orbit" ? "orbit" : "camera path", mode_name(settings.mode),
                renderer.order(settings.mode), seconds, o.benchmark_frames / seconds, mean_scale, min_scale, 1e3 * p99, still);
  say(buf, false);
}

/// The length of the diagonal of the renderer's bounds.
double bounds_diagonal(const Renderer& renderer) {
  const auto& lo = renderer.bounds_lo();
  const auto& hi = renderer.bounds_hi();
  return std::sqrt(double(hi[0] - lo[0]) * (hi[0] - lo[0]) + double(hi[1] - lo[1]) * (hi[1] - lo[1]) +
                   double(hi[2] - lo[2]) * (hi[2] - lo[2]));
}

/// The interactive fly-through: keys change the settings, WASD/QE, the mouse and the scroll wheel
/// move the camera, and the heads-up line and the title show the frame rate.
class Interactive {
 public:
  Interactive(const AppOptions& o, Window& window, const Renderer& renderer, const ViewSettings& settings, const shbake::Camera& start,
              const std::string& shader_dir, void (*say)(const std::string&, bool))
      : o_(o),
        window_(window),
        renderer_(renderer),
        settings_(settings),
        say_(say),
        fly_(start, 0.25 * bounds_diagonal(renderer)),
        hud_(shader_dir),
        dyn_(o.frame_target > 0 ? o.frame_target : 1e9),
        last_time_(window.time_seconds()),
        fps_time_(last_time_) {}

  void run() {
    window_.set_title(hud_line(0, settings_, renderer_.order(settings_.mode)));
    renderer_.warm_up(fly_.camera(), settings_);
    while (!window_.should_close()) {
      window_.poll_events();
      for (Key k : window_.presses()) press(k);
      const double now = move();
      if (!draw()) continue;  // minimised
      ++fps_frames_;
      if (o_.quit_after_frames > 0 && ++frames_ >= o_.quit_after_frames) window_.request_close();
      if (now - fps_time_ > 0.5) {
        fps_ = fps_frames_ / (now - fps_time_);
        fps_frames_ = 0;
        fps_time_ = now;
        window_.set_title(hud_line(fps_, settings_, renderer_.order(settings_.mode)));
      }
    }
  }

 private:
  /// What a key press does (the list in key_help).
  void press(Key k) {
    ViewSettings& s = settings_;
    switch (k) {
      case Key::Escape: window_.request_close(); break;
      case Key::Tab: {
        const Mode other = s.mode == Mode::Vertex ? Mode::Volume : Mode::Vertex;
        if (renderer_.has(other)) s.mode = other;
        break;
      }
      case Key::I: s.display = s.display == Display::Irradiance ? Display::Radiance : Display::Irradiance; break;
      case Key::P: s.probes = !s.probes; break;
      case Key::V:
        s.display = s.display == Display::Validity ? Display::Radiance : Display::Validity;
        if (s.display == Display::Validity) s.probes = true;
        break;
      case Key::X:
        s.display = s.display == Display::Error ? Display::Radiance : Display::Error;
        if (s.display == Display::Error && s.mode == Mode::Volume) s.probes = true;  // the error lives on the probes
        break;
      case Key::N: s.window = ShWindow((int(s.window) + 1) % 3); break;
      case Key::T: s.tone = ToneMap((int(s.tone) + 1) % 3); break;
      case Key::LeftBracket: s.exposure_stops -= 0.5; break;
      case Key::RightBracket: s.exposure_stops += 0.5; break;
      case Key::Minus: fly_.scale_speed(1 / 1.25); break;
      case Key::Equal: fly_.scale_speed(1.25); break;
      case Key::F1: show_hud_ = !show_hud_; break;
      case Key::H: say_("--camera " + shbake::format_camera(fly_.camera()), false); break;
      case Key::F12:
        if (linear_) {
          save_screenshot(renderer_, *linear_, s, "shview-screenshot.png");
          save_screenshot(renderer_, *linear_, s, "shview-screenshot.exr");
          say_("wrote shview-screenshot.png and shview-screenshot.exr (--camera " + shbake::format_camera(fly_.camera()) + ")", false);
        }
        break;
      default: break;
    }
  }

  /// Moves the camera by the scroll wheel, the keys held down and the mouse drag since the last
  /// frame; returns the time it moved to.
  double move() {
    const double scroll = window_.take_scroll();
    if (scroll != 0) fly_.scale_speed(std::pow(1.25, scroll));
    FlyInput in;
    in.forward = (window_.key_down(Key::W) ? 1 : 0) - (window_.key_down(Key::S) ? 1 : 0);
    in.right = (window_.key_down(Key::D) ? 1 : 0) - (window_.key_down(Key::A) ? 1 : 0);
    in.up = (window_.key_down(Key::E) ? 1 : 0) - (window_.key_down(Key::Q) ? 1 : 0);
    in.fast = window_.key_down(Key::Shift);
    window_.take_mouse_drag(in.look_dx, in.look_dy);
    const double now = window_.time_seconds();
    fly_.update(in, now - last_time_);
    last_time_ = now;
    return now;
  }

  /// Draws a frame into the window; false (nothing drawn) while it is minimised. While the camera
  /// moves, at the scale that holds the frame-time target (dynamic_resolution.h); when it stops,
  /// at full resolution.
  bool draw() {
    int w = 0, h = 0;
    window_.framebuffer_size(w, h);
    if (w <= 0 || h <= 0) return false;
    const shbake::Camera camera = fly_.camera();
    const bool moving = !same_camera(camera, last_camera_);
    last_camera_ = camera;
    const double scale = o_.frame_target > 0 ? dyn_.next(moving) : 1.0;
    const double t0 = window_.time_seconds();
    const gl::RenderTarget& target = render_scaled(renderer_, camera, settings_, scale, w, h, linear_, low_);
    gl::bind_window_framebuffer(w, h);
    renderer_.tone_map(target, settings_, scale < 1);
    if (show_hud_) hud_.draw(hud_line(fps_, settings_, renderer_.order(settings_.mode), scale, 1e3 * frame_seconds_), w, h);
    window_.swap_buffers();
    frame_seconds_ = window_.time_seconds() - t0;
    dyn_.frame_done(frame_seconds_);
    return true;
  }

  const AppOptions& o_;
  Window& window_;
  const Renderer& renderer_;
  ViewSettings settings_;
  void (*say_)(const std::string&, bool);
  FlyCamera fly_;
  const Hud hud_;
  bool show_hud_ = true;
  std::unique_ptr<gl::RenderTarget> linear_, low_;  // full-resolution frame (F12 saves it), lower-resolution one
  DynamicResolution dyn_;
  shbake::Camera last_camera_;
  double frame_seconds_ = 0;
  double last_time_, fps_time_, fps_ = 0;
  int fps_frames_ = 0, frames_ = 0;
};

}  // namespace

void run_app(const AppOptions& o, void (*say)(const std::string&, bool)) {
  // Files first: a bad file must fail before any window opens.
  Files files;
  if (!o.ply_path.empty()) {
    files.mesh = load_mesh(o.ply_path, say);
    std::vector<std::string> warnings;
    files.mesh_textures = load_mesh_textures(files.mesh->texture_files, o.ply_path, warnings);
    for (const auto& w : warnings) say(o.ply_path + ": warning: " + w, true);
  }
  if (!o.vdb_path.empty()) load_volume_and_scene(o, say, files);

  const bool headless = !o.screenshot.empty() || o.benchmark_frames > 0;
  Window window(o.width, o.height, "shview", !headless);
  const gl::ContextInfo info = gl::context_info();
  say("OpenGL " + info.version + " on " + info.renderer, true);
  const std::string shader_dir = find_shader_dir(o.argv0);
  Renderer renderer(shader_dir, files.mesh.get(), files.volume.get(), files.scene.get(), files.mesh_textures);
  if (!renderer.sky_warning().empty()) say("warning: " + renderer.sky_warning(), true);
  for (const std::string& w : renderer.upload_warnings()) say("warning: " + w, true);
  ViewSettings settings = o.settings;
  if (!renderer.has(settings.mode)) settings.mode = renderer.has(Mode::Vertex) ? Mode::Vertex : Mode::Volume;
  const shbake::Camera start = o.camera ? *o.camera : default_camera(renderer.bounds_lo(), renderer.bounds_hi());

  if (!o.screenshot.empty()) {
    take_screenshot(o, renderer, settings, start, shader_dir, say);
    return;
  }
  if (o.benchmark_frames > 0) {
    if (o.benchmark_path.empty())
      run_benchmark(o, renderer, settings, start, say);
    else
      run_path_benchmark(o, renderer, settings, start, say);
    return;
  }
  Interactive(o, window, renderer, settings, start, shader_dir, say).run();
}

}  // namespace shview
