// shbake_image_compare: how far an image is from a reference image (bench/render.sh, docs/RENDER.md).
//
//   shbake_image_compare REFERENCE.exr IMAGE.exr [--block N] [--skip-above S] [--reference-error ERR.exr [--error-scale F]]
//
// Prints one JSON object: rel_mse, the mean over pixels of sum_c (x - r)^2 / (sum_c r^2 + eps),
// eps = 1e-4 of the median sum_c r^2 (of the mean where the median is 0) (the true error of the
// bakes and renders, docs/ERROR.md);
// mean_relative_difference, the mean over pixels of sum_c |x - r| / sum_c r (where sum_c r > 0);
// the pixels compared; and mean_ratio, the image's sum over the compared pixels and channels over
// the reference's (1 for an image as bright as the reference on the whole), leaving out also the
// pixels where the image sums to more than --skip-above (a light's edge, drawn whole in one image
// and averaged over the pixel in the other, would outweigh the rest). --block N averages
// both images over N x N blocks first (a box-filtered image of N times the pixel size: a 256x256
// reference against a 128x128 render); --skip-above S
// leaves out pixels whose reference sums to more than S over its channels (the light itself);
// --reference-error takes the reference's own per-pixel standard error (shbake render
// --error-image) and adds reference_rel_mse, the same mean of sum_c se^2 / (sum_c r^2 + eps): the
// share of rel_mse that is the reference's own noise. --error-scale F multiplies those variances by
// F: an error image of another render of the reference's kind, scaled by its samples over the
// reference's (a path tracer's variance per sample carried over to the reference's sample count).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "image_file.h"

using shbake::ImageRgb;

namespace {

ImageRgb block_average(const ImageRgb& in, int n) {
  ImageRgb out;
  out.width = in.width / n;
  out.height = in.height / n;
  out.rgb.assign(size_t(out.width) * out.height * 3, 0.0f);
  const float w = 1.0f / float(n * n);
  for (int y = 0; y < out.height * n; ++y)
    for (int x = 0; x < out.width * n; ++x)
      for (int c = 0; c < 3; ++c) out.rgb[(size_t(y / n) * out.width + x / n) * 3 + c] += w * in.rgb[(size_t(y) * in.width + x) * 3 + c];
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: shbake_image_compare REFERENCE.exr IMAGE.exr [--block N] [--skip-above S] [--reference-error ERR.exr [--error-scale F]]\n");
    return 2;
  }
  int block = 1;
  double skip_above = INFINITY;
  std::string reference_error;
  double error_scale = 1;
  for (int i = 3; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--block") block = std::max(1, std::atoi(argv[i + 1]));
    else if (a == "--skip-above") skip_above = std::atof(argv[i + 1]);
    else if (a == "--reference-error") reference_error = argv[i + 1];
    else if (a == "--error-scale") error_scale = std::atof(argv[i + 1]);
    else {
      std::fprintf(stderr, "shbake_image_compare: unknown option %s\n", a.c_str());
      return 2;
    }
  }
  try {
    ImageRgb ref = shbake::read_exr(argv[1]), img = shbake::read_exr(argv[2]);
    ImageRgb ref_err;
    if (!reference_error.empty()) ref_err = shbake::read_exr(reference_error);
    if (!reference_error.empty() && (ref_err.width != ref.width || ref_err.height != ref.height)) {
      std::fprintf(stderr, "shbake_image_compare: %s is not the size of %s\n", reference_error.c_str(), argv[1]);
      return 1;
    }
    if (block > 1) ref = block_average(ref, block);
    if (ref.width != img.width || ref.height != img.height) {
      std::fprintf(stderr, "shbake_image_compare: %s is %dx%d, %s %dx%d\n", argv[1], ref.width, ref.height, argv[2], img.width, img.height);
      return 1;
    }
    const size_t n = size_t(ref.width) * ref.height;
    std::vector<double> r2(n, 0.0);
    for (size_t i = 0; i < n; ++i)
      for (int c = 0; c < 3; ++c) r2[i] += double(ref.rgb[3 * i + c]) * ref.rgb[3 * i + c];
    std::vector<double> sorted = r2;
    std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.end());
    // (Where most of the reference is black, e.g. the direct light alone, the median is 0: then
    // 1e-4 of the mean, so that a black pixel matched by a black one counts as no error.)
    double eps = 1e-4 * sorted[n / 2];
    if (!(eps > 0)) {
      double mean = 0;
      for (double v : r2) mean += v / double(n);
      eps = 1e-4 * mean;
    }
    double rel_mse = 0, mean_rel = 0, ref_own = 0, sum_img = 0, sum_ref = 0;
    size_t pixels = 0, rel_pixels = 0;
    for (size_t i = 0; i < n; ++i) {
      double e2 = 0, ad = 0, rs = 0;
      for (int c = 0; c < 3; ++c) {
        const double d = double(img.rgb[3 * i + c]) - ref.rgb[3 * i + c];
        e2 += d * d;
        ad += std::abs(d);
        rs += ref.rgb[3 * i + c];
      }
      if (rs > skip_above) continue;
      rel_mse += e2 / (r2[i] + eps);
      if (const double is = double(img.rgb[3 * i]) + img.rgb[3 * i + 1] + img.rgb[3 * i + 2]; is <= skip_above) {
        sum_ref += rs;
        sum_img += is;
      }
      if (!ref_err.rgb.empty() && block == 1)
        for (int c = 0; c < 3; ++c) ref_own += error_scale * double(ref_err.rgb[3 * i + c]) * ref_err.rgb[3 * i + c] / (r2[i] + eps);
      ++pixels;
      if (rs > 0) {
        mean_rel += ad / rs;
        ++rel_pixels;
      }
    }
    std::printf("{\"rel_mse\": %.6g, \"mean_relative_difference\": %.6g, \"pixels\": %zu", pixels ? rel_mse / double(pixels) : 0.0,
                rel_pixels ? mean_rel / double(rel_pixels) : 0.0, pixels);
    std::printf(", \"mean_ratio\": %.6g", sum_ref > 0 ? sum_img / sum_ref : 0.0);
    if (!ref_err.rgb.empty() && block == 1) std::printf(", \"reference_rel_mse\": %.6g", pixels ? ref_own / double(pixels) : 0.0);
    std::printf("}\n");
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "shbake_image_compare: %s\n", e.what());
    return 1;
  }
}
