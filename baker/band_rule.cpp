// Which bands each point keeps. See band_rule.h.
#include "band_rule.h"

#include <cmath>
#include <stdexcept>

#include "number_format.h"
#include "sh.h"

namespace shbake {

BandRule parse_band_rule(const std::string& name) {
  if (name == "all") return BandRule::All;
  if (name == "material") return BandRule::Material;
  if (name == "significant") return BandRule::Significant;
  throw std::invalid_argument("unknown band rule '" + name + "' (expected all, material or significant)");
}

std::string band_rule_name(BandRule rule) {
  switch (rule) {
    case BandRule::All: return "all";
    case BandRule::Material: return "material";
    case BandRule::Significant: return "significant";
  }
  return "all";
}

std::string band_rule_sentence(BandRule rule) {
  // Short: the .vdb carries it on every grid (a sentence of 200 characters cost 20 KB on 150 grids).
  // docs/LEAVE-OUT.md and the report's bands.definition have the rule in full.
  const std::string phong = "Phong vertices to " + format_double(100 * kPhongTruncationTolerance) + "% L2 of their lobe";
  switch (rule) {
    case BandRule::All: return "all: every point to sh_order";
    case BandRule::Material: return "material: " + phong + " (docs/LEAVE-OUT.md)";
    case BandRule::Significant:
      return "significant: " + phong + ", probes to their highest band above noise at " + format_double(100 * kBandSignificanceAlpha) +
             "% (docs/LEAVE-OUT.md)";
  }
  return "";
}

int material_order(const Reflectance& m, int order, BandRule rule) {
  if (m.mirror) return order;
  if (!m.has_phong()) return 0;
  if (rule == BandRule::All) return order;
  return phong_bands_needed(m.ns, order, kPhongTruncationTolerance);
}

/// The standard normal quantile of p in (0, 1), by Acklam's rational approximation refined with
/// one Newton step on erfc (relative error under 1e-9 over the range the band test uses).
double normal_quantile(double p) {
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                             1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01,  -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00, 3.754408661907416e+00};
  double x;
  if (p < 0.02425) {
    const double q = std::sqrt(-2 * std::log(p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) / ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  } else if (p > 1 - 0.02425) {
    const double q = std::sqrt(-2 * std::log(1 - p));
    x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) / ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  } else {
    const double q = p - 0.5, r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
  }
  // Newton on Phi(x) = p, Phi(x) = erfc(-x / sqrt 2) / 2.
  const double e = 0.5 * std::erfc(-x / std::sqrt(2.0)) - p;
  x -= e * std::sqrt(2 * std::numbers::pi) * std::exp(x * x / 2);
  return x;
}

double student_t_quantile(double p, double nu) {
  const double z = normal_quantile(p), z2 = z * z;
  const double g1 = (z2 + 1) * z / 4;
  const double g2 = ((5 * z2 + 16) * z2 + 3) * z / 96;
  const double g3 = (((3 * z2 + 19) * z2 + 17) * z2 - 15) * z / 384;
  const double g4 = ((((79 * z2 + 776) * z2 + 1482) * z2 - 1920) * z2 - 945) * z / 92160;
  return z + g1 / nu + g2 / (nu * nu) + g3 / (nu * nu * nu) + g4 / (nu * nu * nu * nu);
}

int probe_significant_order(int order, std::span<const double> mean, std::span<const double> se, uint64_t batches, double alpha) {
  if (batches < kMinBatchesForBandTest) return order;
  int highest = 0;
  for (int l = 1; l <= order; ++l) {
    const int count = 3 * (2 * l + 1);
    // Two-sided, Bonferroni over the band's coefficients, Student's t of the batch means.
    const double z = student_t_quantile(1 - alpha / (2.0 * count), double(batches - 1));
    bool significant = false;
    for (int k = l * l; k < (l + 1) * (l + 1) && !significant; ++k)
      for (int c = 0; c < 3; ++c) {
        const double m = mean[size_t(3 * k + c)], s = se[size_t(3 * k + c)];
        if (s > 0 ? std::abs(m) > z * s : m != 0) significant = true;
      }
    if (significant) highest = l;
  }
  return highest;
}

}  // namespace shbake
