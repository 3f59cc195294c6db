// Vertex mode upload and draw. See vertex_mode.h.
#include "vertex_mode.h"

#include <algorithm>
#include <vector>

#include "sh.h"

#include "shader_library.h"

namespace shview {

VertexMode::VertexMode(const shbake::ShMesh& mesh, const std::string& shader_dir, const std::vector<shbake::Texture>& textures)
    : order_(mesh.order), face_count_(static_cast<int>(mesh.faces.size())), textured_(mesh.textured() && !textures.empty()) {
  program_ = load_program(shader_dir, "fullscreen.vert", "vertex_mode.frag", mesh.order, {}, {"mesh_face.glsl", "albedo.glsl"});
  id_program_ = load_program(shader_dir, "mesh.vert", "face_id.frag", 0);
  positions_ = gl::StorageBuffer(mesh.positions.data(), mesh.positions.size() * sizeof(mesh.positions[0]));
  faces_ = gl::StorageBuffer(mesh.faces.data(), mesh.faces.size() * sizeof(mesh.faces[0]));
  coeffs_ = gl::StorageBuffer(mesh.coeffs.data(), mesh.coeffs.size() * sizeof(float));
  const std::vector<int32_t> kinds(mesh.kinds.begin(), mesh.kinds.end());
  kinds_ = gl::StorageBuffer(kinds.data(), kinds.size() * sizeof(int32_t));
  std::vector<float> errors = mesh.rel_errors;
  errors.resize(mesh.vertex_count(), 0.0f);
  errors_ = gl::StorageBuffer(errors.data(), errors.size() * sizeof(float));
  const int nk = mesh.coeff_count();
  std::vector<int32_t> top(mesh.vertex_count(), 0);
  for (size_t v = 0; v < mesh.vertex_count(); ++v)
    for (int k = 1; k < nk; ++k)
      for (int c = 0; c < 3; ++c)
        if (mesh.coeff(v, k, c) != 0.0f) top[v] = std::max(top[v], shbake::sh_band(k));
  top_band_ = gl::StorageBuffer(top.data(), top.size() * sizeof(int32_t));
  // Per face: its corners' (u, v) and its texture index (as a float: exact below 2^24), 7 floats;
  // per vertex D.
  std::vector<float> face_tex(textured_ ? 7 * mesh.faces.size() : 7, 0.0f);
  std::vector<float> diffuse(textured_ ? mesh.diffuse : std::vector<float>(3, 0.0f));
  if (textured_)
    for (size_t f = 0; f < mesh.faces.size(); ++f) {
      for (int j = 0; j < 6; ++j) face_tex[7 * f + size_t(j)] = mesh.face_uv[f][size_t(j)];
      face_tex[7 * f + 6] = float(mesh.face_texture[f]);
    }
  face_textures_ = gl::StorageBuffer(face_tex.data(), face_tex.size() * sizeof(float));
  diffuse_ = gl::StorageBuffer(diffuse.data(), diffuse.size() * sizeof(float));
  static const std::vector<shbake::Texture> none;  // (both lvalues: the ternary copies nothing)
  albedo_ = AlbedoTextures(textured_ ? textures : none, warnings_);
}

void VertexMode::draw_face_ids(const FrameView& view) const {
  gl::set_state(gl::Depth::Test, gl::Cull::Back);
  id_program_.use();
  id_program_.set_mat4("view_proj", view.view_proj.data());
  positions_.bind(0);
  gl::draw_indexed_triangles(faces_, 3 * face_count_);
}

void VertexMode::shade(const FrameView& view) const {
  gl::set_state(gl::Depth::Covered, gl::Cull::None);
  program_.use();
  program_.set_vec3("eye", view.eye.data());
  view.set_pixel_rays(program_);
  program_.set("display", static_cast<int>(view.settings.display));
  program_.set("error_scale", static_cast<float>(view.settings.error_scale));
  const std::vector<float> window = window_factors(view.settings.window, order_);
  program_.set_floats("sh_window", window.data(), static_cast<int>(window.size()));
  positions_.bind(0);
  faces_.bind(1);
  coeffs_.bind(2);
  kinds_.bind(3);
  errors_.bind(4);
  top_band_.bind(5);
  albedo_.bind();
  face_textures_.bind(8);
  diffuse_.bind(9);
  program_.set("textured", textured_ ? 1 : 0);
  gl::draw_triangles(3);
}

}  // namespace shview
