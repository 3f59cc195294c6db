// The frame. See renderer.h.
#include "renderer.h"

#include <algorithm>
#include <cmath>

#include "shader_library.h"

namespace shview {

namespace {
/// The texture unit of the face-id layer (mesh_face.glsl's face_ids).
constexpr int kFaceIdUnit = 7;
}  // namespace

Renderer::Renderer(const std::string& shader_dir, const shbake::ShMesh* mesh, const shbake::ShVolume* volume, const SceneMesh* scene,
                   const std::vector<shbake::Texture>& mesh_textures) {
  bool first = true;
  auto extend = [&](const std::array<float, 3>& p) {
    for (int i = 0; i < 3; ++i) {
      lo_[i] = first ? p[i] : std::min(lo_[i], p[i]);
      hi_[i] = first ? p[i] : std::max(hi_[i], p[i]);
    }
    first = false;
  };
  if (mesh) {
    vertex_ = std::make_unique<VertexMode>(*mesh, shader_dir, mesh_textures);
    for (const auto& p : mesh->positions) extend(p);
  }
  if (volume && scene) {
    volume_ = std::make_unique<VolumeMode>(*volume, *scene, shader_dir);
    extend(scene->lo);
    extend(scene->hi);
  }
  tone_program_ = load_program(shader_dir, "fullscreen.vert", "tonemap.frag", 0);
  upscale_program_ = load_program(shader_dir, "fullscreen.vert", "upscale.frag", 0);
  if (mesh || volume) sky_ = SkyBackground::from_metadata(mesh ? mesh->metadata : volume->metadata, shader_dir, sky_warning_);
}

int Renderer::order(Mode m) const {
  if (m == Mode::Vertex) return vertex_ ? vertex_->order() : -1;
  return volume_ ? volume_->order() : -1;
}

void Renderer::render_linear(const gl::RenderTarget& target, const shbake::Camera& camera, const ViewSettings& settings,
                             bool moving) const {
  target.bind();
  gl::clear(0, 0, 0, 1);
  FrameView view = make_frame_view(camera, target.width(), target.height(), lo_, hi_, settings);
  view.moving = moving;
  if (sky_ && settings.display == Display::Radiance) sky_->draw(view);
  const bool vertex = settings.mode == Mode::Vertex && vertex_, volume = settings.mode == Mode::Volume && volume_;
  if (vertex || volume) {
    target.bind_face_ids();
    if (vertex) vertex_->draw_face_ids(view);
    if (volume) volume_->draw_face_ids(view);
    target.bind();
    target.bind_face_id_texture(kFaceIdUnit);
    if (vertex) vertex_->shade(view);
    if (volume) volume_->shade(view);
  }
  // The probe spheres, depth tested against the geometry pass's depth (shared by both layers).
  if (settings.probes && volume_) volume_->draw_probes(view);
}

void Renderer::warm_up(const shbake::Camera& camera, const ViewSettings& settings) const {
  const gl::BoundFramebuffer destination = gl::bound_framebuffer();
  // Sizes that are not powers of two: llvmpipe builds separate code for textures of such sizes,
  // and a reduced frame's rarely are.
  const gl::RenderTarget small(65, 37, gl::RenderTarget::Format::Float, gl::RenderTarget::Filter::Linear);
  const gl::RenderTarget bytes(130, 74, gl::RenderTarget::Format::Byte);
  render_linear(small, camera, settings, /*moving=*/true);
  bytes.bind();
  tone_map(small, settings, /*upscale=*/true);
  gl::finish();
  gl::bind_framebuffer(destination);
}

void Renderer::tone_map(const gl::RenderTarget& linear, const ViewSettings& settings, bool upscale) const {
  gl::set_state(gl::Depth::Off, gl::Cull::None);
  gl::BoundFramebuffer destination;  // where the stretch goes, when there is one
  if (upscale) {
    destination = gl::bound_framebuffer();
    if (!small_bytes_ || small_bytes_->width() != linear.width() || small_bytes_->height() != linear.height())
      small_bytes_ = std::make_unique<gl::RenderTarget>(linear.width(), linear.height(), gl::RenderTarget::Format::Byte,
                                                        gl::RenderTarget::Filter::Linear);
    small_bytes_->bind();
  }
  tone_program_.use();
  tone_program_.set("exposure", static_cast<float>(std::exp2(settings.exposure_stops)));
  tone_program_.set("tone", static_cast<int>(settings.tone));
  linear.bind_color_texture(0);
  gl::draw_triangles(3);
  if (!upscale) return;
  gl::bind_framebuffer(destination);
  upscale_program_.use();
  small_bytes_->bind_color_texture(0);
  gl::draw_triangles(3);
}

}  // namespace shview
