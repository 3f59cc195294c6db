// The equirectangular sky map and its importance sampling. See environment_map.h.
//
// P(pixel) is proportional to the pixel's brightest channel times its solid angle, which on row y
// (polar angles theta_0 = pi y / H to theta_1 = pi (y + 1) / H) is
//     dOmega = (2 pi / W) (cos theta_0 - cos theta_1).
// Within the chosen pixel the direction is uniform in solid angle (u linear, cos theta linear
// across the band), so the density is exactly p(w) = P(pixel) / dOmega(pixel): piecewise
// constant like the radiance, and radiance / pdf is the same everywhere in a pixel (for a
// single-colour map, the same over the whole sphere: zero variance for the unoccluded sky).
#include "environment_map.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "error.h"
#include "sky_frame.h"

namespace shbake {

EnvironmentMap::EnvironmentMap(const std::string& path, const Vec3& up, double rotate_deg, double scale)
    : EnvironmentMap(read_exr(path), up, rotate_deg, scale, path) {}

EnvironmentMap::EnvironmentMap(ImageRgb image, const Vec3& up, double rotate_deg, double scale, const std::string& name)
    : image_(std::move(image)), rotate_(rotate_deg * std::numbers::pi / 180.0), scale_(scale) {
  if (!(glm::length(up) > 0) || !std::isfinite(glm::length(up))) throw InputError(name, "the sky's up axis must be a nonzero vector");
  const SkyFrame f = sky_frame(up);
  up_ = f.up;
  right_ = f.right;
  forward_ = f.forward;
  build(name);
}

void EnvironmentMap::build(const std::string& name) {
  const int w = image_.width, h = image_.height;
  if (w <= 0 || h <= 0 || image_.rgb.size() != size_t(w) * size_t(h) * 3) throw InputError(name, "the sky map has no pixels");
  if (!(scale_ >= 0) || !std::isfinite(scale_)) throw InputError(name, "--sky-scale must be finite and non-negative");
  row_cdf_.assign(size_t(h) + 1, 0.0);
  col_cdf_.assign(size_t(h) * (size_t(w) + 1), 0.0);
  pixel_pdf_.assign(size_t(w) * size_t(h), 0.0);
  double total = 0;
  for (int y = 0; y < h; ++y) {
    const double band = std::cos(std::numbers::pi * y / h) - std::cos(std::numbers::pi * (y + 1) / h);
    const double omega = 2.0 * std::numbers::pi / w * band;
    double row = 0;
    for (int x = 0; x < w; ++x) {
      const float* px = &image_.rgb[(size_t(y) * w + x) * 3];
      for (int c = 0; c < 3; ++c)
        if (!(px[c] >= 0) || !std::isfinite(px[c]))
          throw InputError(name, "pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") of the sky map is negative or not finite");
      const double f = std::max({px[0], px[1], px[2]}) * omega;
      for (int c = 0; c < 3; ++c) integral_[c] += px[c] * omega * scale_;
      pixel_pdf_[size_t(y) * w + x] = f;
      row += f;
      col_cdf_[size_t(y) * (w + 1) + x + 1] = row;
    }
    for (int x = 1; x <= w; ++x) col_cdf_[size_t(y) * (w + 1) + x] = row > 0 ? col_cdf_[size_t(y) * (w + 1) + x] / row : double(x) / w;
    total += row;
    row_cdf_[size_t(y) + 1] = total;
  }
  if (!(total > 0)) throw InputError(name, "the sky map is black: it gives no light");
  for (double& c : row_cdf_) c /= total;
  row_cdf_.back() = 1.0;
  for (double& p : pixel_pdf_) p /= total;
}

Vec3 EnvironmentMap::direction(double u, double cos_theta) const {
  const double sin_theta = std::sqrt(std::max(0.0, 1.0 - cos_theta * cos_theta));
  const double phi = 2.0 * std::numbers::pi * u + rotate_;
  return sin_theta * std::sin(phi) * right_ + cos_theta * up_ + sin_theta * std::cos(phi) * forward_;
}

int EnvironmentMap::pixel_of(const Vec3& w) const {
  const double cos_theta = std::clamp(glm::dot(w, up_), -1.0, 1.0);
  double phi = std::atan2(glm::dot(w, right_), glm::dot(w, forward_)) - rotate_;
  double u = phi / (2.0 * std::numbers::pi);
  u -= std::floor(u);
  const int x = std::min(image_.width - 1, std::max(0, int(u * image_.width)));
  const int y = std::min(image_.height - 1, std::max(0, int(std::acos(cos_theta) / std::numbers::pi * image_.height)));
  return y * image_.width + x;
}

Vec3 EnvironmentMap::radiance(const Vec3& w) const {
  const float* px = &image_.rgb[size_t(pixel_of(w)) * 3];
  return Vec3(px[0], px[1], px[2]) * scale_;
}

double EnvironmentMap::pdf(const Vec3& w) const {
  const int i = pixel_of(w);
  const int y = i / image_.width;
  const double omega =
      2.0 * std::numbers::pi / image_.width * (std::cos(std::numbers::pi * y / image_.height) - std::cos(std::numbers::pi * (y + 1) / image_.height));
  return pixel_pdf_[size_t(i)] / omega;
}

Vec3 EnvironmentMap::sample(double u1, double u2, double& pdf_out) const {
  const int w = image_.width, h = image_.height;
  // Row by the marginal, reusing u2's position within the row's interval as the band's share.
  const int y = std::clamp(int(std::upper_bound(row_cdf_.begin(), row_cdf_.end(), u2) - row_cdf_.begin()) - 1, 0, h - 1);
  const double rlo = row_cdf_[size_t(y)], rhi = row_cdf_[size_t(y) + 1];
  const double sv = rhi > rlo ? std::clamp((u2 - rlo) / (rhi - rlo), 0.0, 1.0) : 0.5;
  const double* cdf = &col_cdf_[size_t(y) * (w + 1)];
  const int x = std::clamp(int(std::upper_bound(cdf, cdf + w + 1, u1) - cdf) - 1, 0, w - 1);
  const double clo = cdf[x], chi = cdf[x + 1];
  const double su = chi > clo ? std::clamp((u1 - clo) / (chi - clo), 0.0, 1.0) : 0.5;
  // Uniform in solid angle within the pixel: u linear, cos theta linear across the row's band.
  const double c0 = std::cos(std::numbers::pi * y / h), c1 = std::cos(std::numbers::pi * (y + 1) / h);
  const Vec3 dir = direction((x + su) / w, c0 + sv * (c1 - c0));
  const double omega = 2.0 * std::numbers::pi / w * (c0 - c1);
  pdf_out = pixel_pdf_[size_t(y) * w + x] / omega;
  return dir;
}

}  // namespace shbake
