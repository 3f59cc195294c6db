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

#include <cstdint>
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
/// The rate at which the test of probe_significant_order keeps a band that is all noise (two-sided,
/// per band).
inline constexpr double kBandSignificanceAlpha = 0.01;

/// "all", "material", "significant"; throws std::invalid_argument on anything else.
BandRule parse_band_rule(const std::string& name);
std::string band_rule_name(BandRule rule);
/// The sentence the files' sh_bands metadata holds: the rule in words, with its constants.
std::string band_rule_sentence(BandRule rule);

/// The highest band a surface point of material m keeps at file order `order`.
int material_order(const Reflectance& m, int order, BandRule rule);

/// Fewest batch means whose spread probe_significant_order trusts; with fewer a probe keeps every band.
inline constexpr uint64_t kMinBatchesForBandTest = 16;

/// The highest band of a probe that stands out of noise. Band l is significant if any of its
/// 3 (2l + 1) coefficients (2l + 1 per channel) lies more than t standard errors from zero, with
/// t the two-sided quantile at alpha / (3 (2l + 1)) (Bonferroni) of Student's t with batches - 1
/// degrees of freedom (a mean over its standard error from B batch means is t-distributed, not
/// normal: with 64 batches the normal quantile at l = 8 would keep noise 2.2 times too often,
/// with 8 batches far more). If the whole band were zero,
/// the chance of a false keep is at most alpha, whatever the correlation between its coefficients
/// (the three channels of a grey scene carry the same noise; a sum-of-squares test that takes
/// them as independent kept a band at 22% of the probes of a constant field, against its 1%). The
/// probe keeps bands 0..l*, l* the highest significant band (0 if none). A coefficient with se = 0
/// and C != 0 is significant; with fewer than kMinBatchesForBandTest batches every band is kept.
/// Why alpha = 1%: a band dropped by error is one whose coefficients all lie within about 3.5 (l = 2)
/// to 3.9 (l = 8, 64 batches) standard errors of zero; one kept by error costs only its noise, at
/// 1% of the probes' bands in a field that has none.
/// `mean` and `se` hold (order + 1)^2 x 3 values, coefficient-major (k * 3 + c).
int probe_significant_order(int order, std::span<const double> mean, std::span<const double> se, uint64_t batches,
                            double alpha = kBandSignificanceAlpha);

/// The standard normal quantile of p in (0, 1).
double normal_quantile(double p);

/// The quantile of p of Student's t with nu degrees of freedom, by the Cornish-Fisher expansion
/// about the normal quantile z (Abramowitz and Stegun 26.7.5, four terms in 1/nu). Against scipy's
/// exact quantiles at the band test's rates (1 - 0.01 / (6l + 3), l = 1 to 16): within 0.02% for
/// nu >= 15 (hence kMinBatchesForBandTest), low by 0.1% to 0.4% at nu = 7 and by 1% to 4% at nu = 4
/// (Bands.StudentQuantileMatchesTheTables).
double student_t_quantile(double p, double nu);

}  // namespace shbake
