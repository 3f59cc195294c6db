// An equirectangular sky map: radiance per direction, and directions sampled in proportion to it.
#pragma once

#include <string>
#include <vector>

#include "image_file.h"
#include "vec3.h"

namespace shbake {

/// Pixel (column x, row y) of a W x H map covers the directions of polar angle theta from the up
/// axis in [pi y / H, pi (y + 1) / H] (row 0 at the zenith) and azimuth phi = 2 pi u with u in
/// [x / W, (x + 1) / W]: direction = sin theta sin phi right + cos theta up + sin theta cos phi
/// forward, where forward is -Z made perpendicular to up (+Y when up is along Z) and right =
/// forward x up. With up = +Y that is (sin theta sin phi, cos theta, -sin theta cos phi), Mitsuba
/// 3's envmap convention: u = 0 looks toward -Z, u = 1/4 toward +X, u = 1/2 toward +Z. The radiance
/// is piecewise constant, the pixel's value times `scale`, so that the sampling density below is
/// exactly proportional to what it samples where the map is nonzero. `rotate_deg` turns the map
/// about up: a feature at azimuth phi appears at phi + rotation (u + rotation / 360).
class EnvironmentMap {
 public:
  /// Throws InputError(path, ...) when the file cannot be read, has a zero or non-finite size, a
  /// negative or non-finite pixel, or no light at all.
  EnvironmentMap(const std::string& path, const Vec3& up, double rotate_deg, double scale);
  /// For tests: the same from an image in memory.
  EnvironmentMap(ImageRgb image, const Vec3& up, double rotate_deg, double scale, const std::string& name = "map");

  Vec3 radiance(const Vec3& w) const;
  /// Density per unit solid angle of sample(): p(pixel) / (pixel's solid angle).
  double pdf(const Vec3& w) const;
  /// A direction with density pdf(w): a row by its marginal, a column by its conditional, then
  /// uniform in (u, v) within the pixel.
  Vec3 sample(double u1, double u2, double& pdf_out) const;
  /// Integral of the radiance over the sphere (per channel).
  Vec3 integral() const { return integral_; }

 private:
  void build(const std::string& name);
  int pixel_of(const Vec3& w) const;
  Vec3 direction(double u, double cos_theta) const;

  ImageRgb image_;
  Vec3 up_, right_, forward_;
  double rotate_ = 0, scale_ = 1;
  std::vector<double> row_cdf_;   // H + 1 values, 0 ... 1
  std::vector<double> col_cdf_;   // H rows of W + 1 values
  std::vector<double> pixel_pdf_; // probability of each pixel
  Vec3 integral_{0.0};
};

}  // namespace shbake
