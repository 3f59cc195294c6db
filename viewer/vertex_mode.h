// Vertex mode: a baked PLY (per-vertex SH) in storage buffers, drawn with the SH interpolated and evaluated per fragment.
#pragma once

#include <string>
#include <vector>

#include "albedo_textures.h"
#include "frame_view.h"
#include "gl.h"
#include "sh_ply.h"

namespace shview {

class VertexMode {
 public:
  /// Uploads the mesh and compiles the shaders for its order. `textures` are the mesh's
  /// TextureFiles, in order, when it has albedo textures (sh_ply.h): the fragment then adds
  /// (T(uv) - 1) D to the stored radiance. Throws gl::GlError.
  VertexMode(const shbake::ShMesh& mesh, const std::string& shader_dir, const std::vector<shbake::Texture>& textures = {});
  /// The geometry pass into the bound face-id layer (depth tested, back faces culled: a vertex's
  /// stored radiance leaves its front side; two-sided walls were written twice by the baker).
  void draw_face_ids(const FrameView& view) const;
  /// The shading pass into the bound colour, at every pixel with a face (the ids bound to unit 7).
  void shade(const FrameView& view) const;
  int order() const { return order_; }
  /// What the upload could not do as asked (textures halved to fit the GL's limits).
  const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  std::vector<std::string> warnings_;
  int order_ = 0, face_count_ = 0;
  bool textured_ = false;
  gl::Program program_, id_program_;
  gl::StorageBuffer positions_, faces_, coeffs_, kinds_, errors_, top_band_, face_textures_, diffuse_;
  AlbedoTextures albedo_;
};

}  // namespace shview
