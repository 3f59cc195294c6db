// The sky behind the scene. See sky_background.h; shaders/sky.frag looks the map up.
#include "sky_background.h"

#include <cmath>
#include <numbers>
#include <sstream>

#include <glm/glm.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "error.h"
#include "image_file.h"
#include "shader_library.h"
#include "sky_frame.h"

namespace shview {

namespace {

std::string find(const SkyBackground::Metadata& meta, const std::string& key) {
  for (const auto& [k, v] : meta)
    if (k == key) return v;
  return {};
}

bool parse3(const std::string& s, float out[3]) {
  std::istringstream in(s);
  return bool(in >> out[0] >> out[1] >> out[2]);
}

}  // namespace

std::unique_ptr<SkyBackground> SkyBackground::from_metadata(const Metadata& meta, const std::string& shader_dir, std::string& warning) {
  const std::string radiance = find(meta, "sky_radiance"), map = find(meta, "sky_map");
  if (radiance.empty() && map.empty()) return nullptr;
  std::unique_ptr<SkyBackground> sky(new SkyBackground());
  if (!map.empty()) {
    shbake::ImageRgb image;
    try {
      image = shbake::read_exr(map);
    } catch (const shbake::InputError& e) {
      warning = std::string("the sky map is not drawn: ") + e.what();
      return nullptr;
    }
    sky->kind_ = 2;
    sky->scale_ = std::stof(find(meta, "sky_map_scale").empty() ? "1" : find(meta, "sky_map_scale"));
    sky->rotate_ = float(std::stod(find(meta, "sky_map_rotate").empty() ? "0" : find(meta, "sky_map_rotate")) * std::numbers::pi / 180.0);
    float up[3] = {0, 1, 0};
    parse3(find(meta, "sky_up"), up);
    const shbake::SkyFrame f = shbake::sky_frame(shbake::Vec3(up[0], up[1], up[2]));  // the baker's own axes
    for (int i = 0; i < 3; ++i) {
      sky->up_[i] = float(f.up[i]);
      sky->forward_[i] = float(f.forward[i]);
      sky->right_[i] = float(f.right[i]);
    }
    sky->size_[0] = image.width;
    sky->size_[1] = image.height;
    sky->map_ = gl::Texture3D(image.width, image.height, 1, 3, image.rgb.data());
  } else {
    if (!parse3(radiance, sky->radiance_)) {
      warning = "the sky is not drawn: sky_radiance '" + radiance + "' is not three numbers";
      return nullptr;
    }
    sky->kind_ = 1;
  }
  sky->program_ = load_program(shader_dir, "fullscreen.vert", "sky.frag", 0);
  return sky;
}

void SkyBackground::draw(const FrameView& view) const {
  gl::set_state(gl::Depth::Off, gl::Cull::None);
  program_.use();
  const glm::mat4 inv = glm::inverse(glm::make_mat4(view.view_proj.data()));
  program_.set_mat4("inv_view_proj", glm::value_ptr(inv));
  program_.set_vec3("eye", view.eye.data());
  program_.set("sky_kind", kind_);
  program_.set_vec3("sky_radiance", radiance_);
  program_.set("sky_scale", scale_);
  program_.set("sky_rotate", rotate_);
  program_.set_vec3("sky_up", up_);
  program_.set_vec3("sky_right", right_);
  program_.set_vec3("sky_forward", forward_);
  program_.set_ivec2("sky_size", size_);
  if (kind_ == 2) map_.bind(0);
  gl::draw_triangles(3);
}

}  // namespace shview
