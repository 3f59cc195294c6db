// The frame: the bake's sky, the current mode's radiance over it into a linear float target, probe spheres on top, then the tone-mapping pass.
//
// The modes' frames are deferred through a visibility buffer (Burns and Hunt, "The Visibility
// Buffer", JCGT 2(2), 2013): one geometry pass with a trivial fragment shader writes each
// pixel's nearest face and depth, then one full-screen pass shades each pixel once from its face
// (mesh_face.glsl). A software rasteriser such as llvmpipe runs a fragment shader over whole
// blocks of pixels for every triangle that touches them, so a scene of many small triangles paid
// for its expensive shading many times over per pixel, even behind a depth pre-pass.
#pragma once

#include <array>
#include <memory>
#include <string>

#include "camera.h"
#include "gl.h"
#include "sky_background.h"
#include "volume_mode.h"
#include "vertex_mode.h"

namespace shview {

class Renderer {
 public:
  /// Either file may be absent (nullptr); a volume needs its scene. `mesh_textures` are the
  /// mesh's TextureFiles (load_mesh_textures). Throws gl::GlError.
  Renderer(const std::string& shader_dir, const shbake::ShMesh* mesh, const shbake::ShVolume* volume, const SceneMesh* scene,
           const std::vector<shbake::Texture>& mesh_textures = {});
  bool has(Mode m) const { return m == Mode::Vertex ? bool(vertex_) : bool(volume_); }
  int order(Mode m) const;
  /// Why the bake's sky is not drawn behind the scene ("" when it is, or when the bake had none).
  const std::string& sky_warning() const { return sky_warning_; }
  /// The modes' upload warnings (textures halved to fit this GL).
  std::vector<std::string> upload_warnings() const {
    std::vector<std::string> w;
    if (vertex_) w.insert(w.end(), vertex_->warnings().begin(), vertex_->warnings().end());
    if (volume_) w.insert(w.end(), volume_->warnings().begin(), volume_->warnings().end());
    return w;
  }
  const std::array<float, 3>& bounds_lo() const { return lo_; }
  const std::array<float, 3>& bounds_hi() const { return hi_; }
  /// Linear radiance of the settings' mode (and the probe spheres if asked for) into target, a
  /// Float one (its face-id layer holds the geometry pass). `moving`: a reduced frame of dynamic
  /// resolution, which the modes may draw with their lean programs (FrameView::moving).
  void render_linear(const gl::RenderTarget& target, const shbake::Camera& camera, const ViewSettings& settings,
                     bool moving = false) const;
  /// Draws one small moving frame offscreen, so that the first move does not stall while the GL
  /// builds the moving frames' programs (llvmpipe compiles a program's code at its first draw:
  /// 0.4 s for Sponza's lean volume program, docs/bench-viewer.md).
  void warm_up(const shbake::Camera& camera, const ViewSettings& settings) const;
  /// Exposure, tone map and sRGB from linear into the bound framebuffer: of linear's size, pixel
  /// for pixel, or with `upscale` of any size: then linear is tone-mapped at its own pixels into a
  /// byte target of its size and stretched bilinearly over the bound framebuffer's viewport (the
  /// window's pixels, up to 64 times as many as the frame's, then pay for one filtered byte fetch
  /// each: Sponza at scale 1/8 under llvmpipe, docs/bench-viewer.md).
  void tone_map(const gl::RenderTarget& linear, const ViewSettings& settings, bool upscale = false) const;

 private:
  std::unique_ptr<VertexMode> vertex_;
  std::unique_ptr<VolumeMode> volume_;
  std::unique_ptr<SkyBackground> sky_;
  std::string sky_warning_;
  gl::Program tone_program_, upscale_program_;
  mutable std::unique_ptr<gl::RenderTarget> small_bytes_;  // upscale's tone-mapped frame, remade when the size changes
  std::array<float, 3> lo_{}, hi_{};
};

}  // namespace shview
