// Volume mode: probe SH in 3D textures, the scene's mesh shaded from them in SH by its materials, and the probe spheres.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "albedo_textures.h"
#include "frame_view.h"
#include "gl.h"
#include "scene_mesh.h"
#include "sh_vdb.h"

namespace shview {

class VolumeMode {
 public:
  /// Uploads the probes and the scene, compiles the shaders for the volume's order. Throws
  /// gl::GlError (a grid too large for this GL's 3D textures among others).
  VolumeMode(const shbake::ShVolume& volume, const SceneMesh& scene, const std::string& shader_dir);
  /// The geometry pass into the bound face-id layer (depth tested; no culling, reflectors are
  /// two-sided).
  void draw_face_ids(const FrameView& view) const;
  /// The shading pass into the bound colour, at every pixel with a face (the ids bound to unit 7).
  /// A moving frame (FrameView::moving) is shaded by the lean program, which leaves out the wide
  /// fallback (shaders/volume_mode.frag, WIDE_FALLBACK): a pixel none of its eight probes can
  /// light, a few in a hundred thousand, takes the eight without the visibility test at once.
  /// Its code alone had cost a third of Sponza's shading at 1/8 scale (docs/bench-viewer.md);
  /// still frames and screenshots keep it.
  void shade(const FrameView& view) const;
  /// Draws a sphere at every probe (and at invalid grid cells in the validity display).
  void draw_probes(const FrameView& view) const;
  int order() const { return order_; }
  /// What the upload could not do as asked (textures halved to fit the GL's limits).
  const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  std::vector<std::string> warnings_;
  int order_ = 0, face_count_ = 0;
  float voxel_ = 0;
  std::array<int, 3> grid_min_{}, grid_size_{};
  std::array<int, 2> tiles_{};
  gl::Program surface_program_, moving_program_, id_program_, sphere_program_;
  gl::StorageBuffer positions_, faces_, materials_, face_material_, phong_factors_, face_uv_;
  AlbedoTextures albedo_;
  gl::Texture3D coeffs_, info_, depth_;  // depth_: the probes' depth moments (an empty texture without them)
  int vis_res_ = 0;
};

}  // namespace shview
