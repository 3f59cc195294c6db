// Volume mode upload and draw. See volume_mode.h.
#include "volume_mode.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "sh.h"
#include "shader_library.h"

namespace shview {

namespace {
/// The probe sphere, a UV sphere of this many rings and segments built in probe_sphere.vert
/// (PROBE_SPHERE_RINGS, PROBE_SPHERE_SEGMENTS) from gl_VertexID: two triangles per quad.
constexpr int kSphereRings = 8, kSphereSegments = 16;
}  // namespace

VolumeMode::VolumeMode(const shbake::ShVolume& v, const SceneMesh& scene, const std::string& shader_dir)
    : order_(v.order), face_count_(static_cast<int>(scene.faces.size())), voxel_(static_cast<float>(v.voxel)) {
  // The coefficient texture's tiles: coefficient k of every probe in tile (k % tiles x, k / tiles x).
  const int nk = v.coeff_count();
  tiles_[0] = static_cast<int>(std::ceil(std::sqrt(double(nk))));
  tiles_[1] = (nk + tiles_[0] - 1) / tiles_[0];
  // The tiles per row go to the shaders as a constant: their loops over k are unrolled, so each
  // fetch's tile is then folded at compile time, where a uniform cost an integer division and a
  // remainder per fetch (Sponza at order 8, 1280x720 under llvmpipe: 0.79 frames per second in
  // place of 0.57).
  const std::vector<GlslDefine> tiling{{"PROBE_TILES_X", tiles_[0]}};
  // The surface program, and its lean twin for moving frames: without the wide fallback, whose
  // code cost every pixel of a 1/8-scale frame though hardly any takes it (volume_mode.h).
  std::vector<GlslDefine> full = tiling, lean = tiling;
  full.push_back({"WIDE_FALLBACK", 1});
  lean.push_back({"WIDE_FALLBACK", 0});
  surface_program_ = load_program(shader_dir, "fullscreen.vert", "volume_mode.frag", v.order, full, {"mesh_face.glsl", "albedo.glsl"});
  moving_program_ = load_program(shader_dir, "fullscreen.vert", "volume_mode.frag", v.order, lean, {"mesh_face.glsl", "albedo.glsl"});
  id_program_ = load_program(shader_dir, "mesh.vert", "face_id.frag", 0);
  sphere_program_ = load_program(shader_dir, "probe_sphere.vert", "probe_sphere.frag", v.order,
                                 {{"PROBE_SPHERE_RINGS", kSphereRings}, {"PROBE_SPHERE_SEGMENTS", kSphereSegments}, tiling[0]});

  // The probe grid: the bounding box of the active voxels.
  std::array<int, 3> lo{0, 0, 0}, hi{0, 0, 0};
  for (size_t p = 0; p < v.probe_count(); ++p)
    for (int i = 0; i < 3; ++i) {
      lo[i] = p ? std::min(lo[i], v.coords[p][i]) : v.coords[p][i];
      hi[i] = p ? std::max(hi[i], v.coords[p][i]) : v.coords[p][i];
    }
  for (int i = 0; i < 3; ++i) {
    grid_min_[i] = lo[i];
    grid_size_[i] = v.probe_count() ? hi[i] - lo[i] + 1 : 1;
  }
  const int nx = grid_size_[0], ny = grid_size_[1], nz = grid_size_[2];
  const size_t tw = size_t(tiles_[0]) * nx, th = size_t(tiles_[1]) * ny;
  std::vector<float> coeffs(tw * th * nz * 3, 0.0f);
  std::vector<float> info(size_t(nx) * ny * nz * 4, 0.0f);
  for (size_t c = 0; c < info.size() / 4; ++c) info[4 * c + 3] = -1.0f;  // invalid unless a probe is there
  for (size_t p = 0; p < v.probe_count(); ++p) {
    const int x = v.coords[p][0] - lo[0], y = v.coords[p][1] - lo[1], z = v.coords[p][2] - lo[2];
    float* in = &info[((size_t(z) * ny + y) * nx + x) * 4];
    for (int i = 0; i < 3; ++i) in[i] = v.moved[p] ? v.offsets[p][i] : 0.0f;
    in[3] = std::max(v.rel_errors[p], 0.0f);
    for (int k = 0; k < nk; ++k) {
      const size_t tx = size_t(k % tiles_[0]) * nx + x, ty = size_t(k / tiles_[0]) * ny + y;
      for (int ch = 0; ch < 3; ++ch) coeffs[((size_t(z) * th + ty) * tw + tx) * 3 + ch] = v.coeff(p, k, ch);
    }
  }
  coeffs_ = gl::Texture3D(static_cast<int>(tw), static_cast<int>(th), nz, 3, coeffs.data());
  info_ = gl::Texture3D(nx, ny, nz, 4, info.data());
  // Depth moments, texel (tx, ty) of probe (x, y, z)'s octahedral map at (tx nx + x, ty ny + y, z).
  vis_res_ = v.visibility_resolution;
  const int vr = std::max(vis_res_, 1);
  std::vector<float> depth(size_t(vr) * nx * vr * ny * nz * 2, 0.0f);
  if (vis_res_ > 0)
    for (size_t p = 0; p < v.probe_count(); ++p) {
      const int x = v.coords[p][0] - lo[0], y = v.coords[p][1] - lo[1], z = v.coords[p][2] - lo[2];
      for (int ty = 0; ty < vr; ++ty)
        for (int tx = 0; tx < vr; ++tx)
          for (int i = 0; i < 2; ++i)
            depth[((size_t(z) * vr * ny + size_t(ty) * ny + y) * vr * nx + size_t(tx) * nx + x) * 2 + i] = v.visibility_moment(p, tx, ty, i);
    }
  depth_ = gl::Texture3D(vr * nx, vr * ny, nz, 2, depth.data());

  positions_ = gl::StorageBuffer(scene.positions.data(), scene.positions.size() * sizeof(scene.positions[0]));
  faces_ = gl::StorageBuffer(scene.faces.data(), scene.faces.size() * sizeof(scene.faces[0]));
  face_material_ = gl::StorageBuffer(scene.face_material.data(), scene.face_material.size() * sizeof(int32_t));
  std::vector<float> mats, phong;
  for (const SceneMaterial& m : scene.materials) {
    // kd's fourth float: the material's texture index (-1 none), as the shader's Material reads it.
    mats.insert(mats.end(), {m.kd[0], m.kd[1], m.kd[2], float(scene.face_uv.empty() ? -1 : m.texture)});
    for (const auto* c : {&m.ks, &m.ke}) mats.insert(mats.end(), {(*c)[0], (*c)[1], (*c)[2], 0.0f});
    // The normalised lobe (n+1)/(2 pi) cos^n has zonal factors a_l; the modified Phong lobe
    // (n+2)/(2 pi) cos^n is (n+2)/(n+1) times it. Where its odd bands vanish above some band
    // (an odd integer n), the shader reads only the even bands above it (params.z).
    const std::vector<double> a = shbake::cosine_power_lobe_factors(m.ns, order_);
    mats.insert(mats.end(), {m.ns, m.mirror ? 1.0f : 0.0f, float(shbake::even_bands_above(a)), 0.0f});
    for (double f : a) phong.push_back(static_cast<float>(f * (m.ns + 2.0) / (m.ns + 1.0)));
  }
  materials_ = gl::StorageBuffer(mats.data(), mats.size() * sizeof(float));
  const std::vector<std::array<float, 6>> no_uv(1);
  const auto& uv = scene.face_uv.empty() ? no_uv : scene.face_uv;
  face_uv_ = gl::StorageBuffer(uv.data(), uv.size() * sizeof(uv[0]));
  albedo_ = AlbedoTextures(scene.textures, warnings_);
  phong_factors_ = gl::StorageBuffer(phong.data(), phong.size() * sizeof(float));
}

void VolumeMode::draw_face_ids(const FrameView& view) const {
  gl::set_state(gl::Depth::Test, gl::Cull::None);
  id_program_.use();
  id_program_.set_mat4("view_proj", view.view_proj.data());
  positions_.bind(0);
  gl::draw_indexed_triangles(faces_, 3 * face_count_);
}

void VolumeMode::shade(const FrameView& view) const {
  gl::set_state(gl::Depth::Covered, gl::Cull::None);
  const gl::Program& p = view.moving ? moving_program_ : surface_program_;
  p.use();
  p.set_vec3("eye", view.eye.data());
  view.set_pixel_rays(p);
  p.set("display", static_cast<int>(view.settings.display));
  p.set("voxel", voxel_);
  p.set_ivec3("grid_min", grid_min_.data());
  p.set_ivec3("grid_size", grid_size_.data());
  const std::vector<float> window = window_factors(view.settings.window, order_);
  p.set_floats("sh_window", window.data(), static_cast<int>(window.size()));
  positions_.bind(0);
  faces_.bind(1);
  materials_.bind(2);
  face_material_.bind(3);
  phong_factors_.bind(4);
  albedo_.bind();
  face_uv_.bind(8);
  p.set("vis_res", vis_res_);
  coeffs_.bind(0);
  info_.bind(1);
  depth_.bind(2);
  gl::draw_triangles(3);
}

void VolumeMode::draw_probes(const FrameView& view) const {
  gl::set_state(gl::Depth::Test, gl::Cull::None);
  const gl::Program& p = sphere_program_;
  p.use();
  p.set_mat4("view_proj", view.view_proj.data());
  p.set("display", static_cast<int>(view.settings.display));
  p.set("error_scale", static_cast<float>(view.settings.error_scale));
  p.set("voxel", voxel_);
  p.set("radius", 0.15f * voxel_);
  p.set_ivec3("grid_min", grid_min_.data());
  p.set_ivec3("grid_size", grid_size_.data());
  p.set("show_invalid", view.settings.display == Display::Validity ? 1 : 0);
  const std::vector<float> window = window_factors(view.settings.window, order_);
  p.set_floats("sh_window", window.data(), static_cast<int>(window.size()));
  coeffs_.bind(0);
  info_.bind(1);
  gl::draw_triangles(6 * kSphereRings * kSphereSegments, grid_size_[0] * grid_size_[1] * grid_size_[2]);
}

}  // namespace shview
