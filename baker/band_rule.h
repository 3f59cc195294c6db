// Which SH bands each sample point keeps: those its material can show, and for probes those above noise.
//
// Issue 18 ("leave out what a scene does not need"). A point keeps bands 0..l_p; what lies above is
// exactly zero in memory and absent from the files (sh_ply.h, sh_vdb.h store each point up to its
// highest nonzero band).
//   - Lambertian vertex: band 0 (its outgoing radiance is constant over directions: nothing is lost);
//   - Phong vertex of exponent n: the lowest order whose truncation of the stored lobe has at most
//     kPhongTruncationTolerance relative L2 error (phong_truncation_error, exact from the closed-form
//     zonal factors; about 3 sqrt(n) for n >= 10). A vertex's stored radiance is the lobe convolved with
//     its incident field, band by band, so the error it adds is at most the lobe's own (equal under a
//     point light, less under a smooth field). The bake does not even accumulate the bands it drops;
//   - mirror vertex and probe: every band up to --order (they store the incident field itself);
//   - probe, under BandRule::Significant: bands above the highest band that stands out of noise are
//     set to zero (probe_significant_order).
#pragma once

#include <span>
#include <string>

#include "scene.h"

namespace shbake {

enum class BandRule {
  All,          // every point at --order (Lambertian vertices still band 0: their upper bands are zero)
  Material,     // by material (above)
  Significant,  // by material, and probes drop the bands within noise (the default)
};

/// Relative L2 truncation error of a Phong lobe that BandRule::Material accepts (DESIGN.md's "1%").
inline constexpr double kPhongTruncationTolerance = 0.01;
/// One-sided false-alarm rate of the test that keeps a probe's band (probe_significant_order).
inline constexpr double kBandSignificanceAlpha = 0.01;

/// "all", "material", "significant"; throws std::invalid_argument on anything else.
BandRule parse_band_rule(const std::string& name);
std::string band_rule_name(BandRule rule);
/// The sentence the files' sh_bands metadata holds: the rule in words, with its constants.
std::string band_rule_sentence(BandRule rule);

/// The highest band a surface point of material m keeps at file order `order`.
int material_order(const Reflectance& m, int order, BandRule rule);

/// The highest band of a probe that stands out of noise. Band l is significant if any of its
/// 3 (2l + 1) coefficients (2l + 1 per channel) lies more than z standard errors from zero, with
/// z the two-sided normal quantile at alpha / (3 (2l + 1)) (Bonferroni): if the whole band were zero,
/// the chance of a false keep is at most alpha, whatever the correlation between its coefficients
/// (the three channels of a grey scene carry the same noise; a sum-of-squares test that takes
/// them as independent kept a band at 22% of the probes of a constant field, against its 1%). The
/// probe keeps bands 0..l*, l* the highest significant band (0 if none). A coefficient with se = 0
/// and C != 0 (a bake of one batch has no standard errors) is significant. se is each mean's
/// standard error from the batch means. Why alpha = 1%: a band dropped by error is one whose
/// coefficients all lie within about 3.4 (l = 2) to 3.7 (l = 8) standard errors of zero; one kept
/// by error costs only its noise, at 1% of the probes' bands in a field that has none.
/// `mean` and `se` hold (order + 1)^2 x 3 values, coefficient-major (k * 3 + c).
int probe_significant_order(int order, std::span<const double> mean, std::span<const double> se,
                            double alpha = kBandSignificanceAlpha);

/// The standard normal quantile of p in (0, 1).
double normal_quantile(double p);

}  // namespace shbake
