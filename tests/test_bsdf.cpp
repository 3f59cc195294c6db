// Tests of the reflection models (baker/bsdf.h): white furnace of the normalised Phong lobe,
// agreement of the sampler's weights and pdf with deterministic quadrature of bsdf_eval and
// bsdf_pdf, a chi-square test of the sampled directions, and the Lambertian and mirror special
// cases.
#include <gtest/gtest.h>

#include "quadrature.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "bsdf.h"
#include "rng.h"
#include "test_constants.h"

namespace shbake {
namespace {

using test::kPi;

// ---------------------------------------------------------------------------------------------
// Deterministic quadrature, independent of the sampler.

using test::Rule;
using test::gauss_legendre;

/// Any unit vector perpendicular to the unit vector v.
Vec3 any_perpendicular(const Vec3& v) {
  const Vec3 e = std::abs(v.x) < 0.6 ? Vec3(1, 0, 0) : (std::abs(v.y) < 0.6 ? Vec3(0, 1, 0) : Vec3(0, 0, 1));
  return glm::normalize(e - glm::dot(e, v) * v);
}

/// Integral of g(wo) over the half sphere {wo : side . wo > 0}, in spherical coordinates about
/// the axis r (u = r . wo, phi around r, dw = du dphi). For each u the visible arc of the
/// u-circle is computed exactly, |phi| < acos(-u c / (s s_r)), so no cell straddles the horizon;
/// u is split at the places where that arc changes shape (u = +-s_r) and at u = 0 (the Phong
/// lobe's own clamp), and each piece is graded geometrically toward both ends (a lobe of exponent
/// 10^4 is 10^-4 wide in u), with Gauss-Legendre nodes in every cell.
template <class G>
auto integrate_half_sphere_about(const Vec3& r, const Vec3& side, G g) {
  using Result = decltype(g(Vec3(0.0)));
  Result sum = Result(0.0);
  const double cr = glm::dot(side, r);
  Vec3 tvec = side - cr * r;
  const double sr = glm::length(tvec);
  const bool aligned = sr < 1e-12;
  const Vec3 t1 = aligned ? any_perpendicular(r) : tvec / sr;
  const Vec3 t2 = glm::cross(r, t1);

  std::vector<double> breaks = {-1.0, 1.0, 0.0};
  if (!aligned) breaks.insert(breaks.end(), {-sr, sr});
  std::sort(breaks.begin(), breaks.end());
  breaks.erase(std::unique(breaks.begin(), breaks.end(), [](double a, double b) { return std::abs(a - b) < 1e-15; }),
               breaks.end());

  constexpr int kLevels = 40, kNodesU = 12, kNodesPhi = 32;
  std::vector<std::pair<double, double>> cells;
  for (size_t p = 0; p + 1 < breaks.size(); ++p) {
    const double a = breaks[p], b = breaks[p + 1], mid = 0.5 * (a + b);
    // [a, mid] graded toward a, [mid, b] graded toward b.
    for (int side_end = 0; side_end < 2; ++side_end) {
      const double end = side_end ? b : a, h = side_end ? b - mid : mid - a;
      const double dir = side_end ? -1.0 : 1.0;
      double inner = h;
      for (int k = 0; k < kLevels; ++k) {
        const double outer = inner * 0.5;
        cells.emplace_back(end + dir * std::min(inner, outer), end + dir * std::max(inner, outer));
        inner = outer;
      }
      cells.emplace_back(end, end + dir * inner);
    }
  }
  const Rule unit_phi = gauss_legendre(kNodesPhi, -1.0, 1.0);
  const Rule unit_u = gauss_legendre(kNodesU, -1.0, 1.0);
  for (auto [lo, hi] : cells) {
    if (lo > hi) std::swap(lo, hi);
    for (int i = 0; i < kNodesU; ++i) {
      const double u = 0.5 * (lo + hi) + 0.5 * (hi - lo) * unit_u.x[i];
      const double wu = 0.5 * (hi - lo) * unit_u.w[i];
      const double s = std::sqrt(std::max(0.0, 1.0 - u * u));
      double phi0;  // visible arc |phi| < phi0
      if (aligned || s == 0.0) {
        phi0 = u * cr > 0.0 ? kPi : 0.0;
      } else {
        phi0 = std::acos(std::clamp(-u * cr / (s * sr), -1.0, 1.0));
      }
      if (phi0 <= 0.0) continue;
      for (int j = 0; j < kNodesPhi; ++j) {
        const double phi = phi0 * unit_phi.x[j];
        const Vec3 wo = u * r + s * (std::cos(phi) * t1 + std::sin(phi) * t2);
        sum += g(wo) * (wu * phi0 * unit_phi.w[j]);
      }
    }
  }
  return sum;
}

/// Directional albedo integral of bsdf_eval * cos over the upper hemisphere, per channel.
Vec3 quadrature_albedo(const Material& m, const Vec3& n, const Vec3& wi) {
  const Vec3 r = reflect_about(wi, n);
  return integrate_half_sphere_about(r, n, [&](const Vec3& wo) {
    const double c = glm::dot(n, wo);
    return c > 0.0 ? bsdf_eval(m, n, wi, wo) * c : Vec3(0.0);
  });
}

/// Incident direction at polar angle theta from n (azimuth fixed by n's own frame).
Vec3 incident(const Vec3& n, double theta) {
  return std::cos(theta) * n + std::sin(theta) * any_perpendicular(n);
}

struct McEstimate {
  Vec3 mean{0.0}, stderr_{0.0};
  size_t invalid = 0;
};

/// Mean of bsdf_sample's weights (0 for absorbed samples) and its standard error per channel.
McEstimate mc_albedo(const Material& m, const Vec3& n, const Vec3& wi, int count, uint64_t seed) {
  Pcg32 rng(seed, 17);
  Vec3 s1(0.0), s2(0.0);
  McEstimate e;
  for (int i = 0; i < count; ++i) {
    const double ul = rng.uniform(), u1 = rng.uniform(), u2 = rng.uniform();
    const BsdfSample s = bsdf_sample(m, n, wi, ul, u1, u2);
    if (!s.valid) {
      ++e.invalid;
      continue;
    }
    s1 += s.weight;
    s2 += s.weight * s.weight;
  }
  e.mean = s1 / double(count);
  const Vec3 var = glm::max(Vec3(0.0), s2 / double(count) - e.mean * e.mean);
  e.stderr_ = glm::sqrt(var / double(count - 1));
  return e;
}

const Vec3 kNormal = glm::normalize(Vec3(0.3, -0.5, 0.8));  // not an axis: exercises the frames

// Monte Carlo agreement: 200k samples with a fixed seed; 5 standard errors is a two-sided false
// alarm rate of 6e-7 per comparison for a Gaussian mean (200k samples are far into the CLT regime).
constexpr int kSamples = 200000;
constexpr double kSigmas = 5.0;
// The quadrature (graded Gauss-Legendre, exact visible arcs) converges to ~1e-13; 1e-9 allows for
// summing ~1e5 terms while staying well below the smallest standard error met (~2e-7 at Ns 1e4).
constexpr double kQuadTol = 1e-9;

// ---------------------------------------------------------------------------------------------

TEST(BsdfFurnace, PhongLobeConservesEnergyAndSamplerAgreesWithQuadrature) {
  for (double ns : {1.0, 10.0, 100.0, 1000.0, 10000.0}) {
    Material m;
    m.ks = Vec3(1.0);
    m.ns = ns;
    for (double theta_deg : {0.0, 30.0, 60.0, 85.0}) {
      const Vec3 wi = incident(kNormal, theta_deg * kPi / 180.0);
      const Vec3 q = quadrature_albedo(m, kNormal, wi);
      const McEstimate e = mc_albedo(m, kNormal, wi, kSamples, uint64_t(ns) * 100 + uint64_t(theta_deg));
      const std::string where = "Ns " + std::to_string(ns) + " theta_i " + std::to_string(theta_deg);
      for (int c = 0; c < 3; ++c) {
        EXPECT_LE(q[c], 1.0 + kQuadTol) << where << ": the lobe creates energy";
        EXPECT_LE(e.mean[c], 1.0 + kSigmas * e.stderr_[c]) << where << ": the sampled weights create energy";
        EXPECT_NEAR(e.mean[c], q[c], kSigmas * e.stderr_[c] + kQuadTol)
            << where << " channel " << c << " (standard error " << e.stderr_[c] << ")";
      }
    }
  }
}

TEST(BsdfFurnace, PhongAlbedoIsOneAtNormalIncidence) {
  // integral over the hemisphere of (n + 2) / (2 pi) cos^n(theta) cos(theta) = 1 exactly.
  for (double ns : {1.0, 10.0, 100.0, 1000.0, 10000.0}) {
    Material m;
    m.ks = Vec3(1.0);
    m.ns = ns;
    const Vec3 q = quadrature_albedo(m, kNormal, kNormal);
    EXPECT_NEAR(q.x, 1.0, kQuadTol) << "Ns " << ns;
    const McEstimate e = mc_albedo(m, kNormal, kNormal, kSamples, 7 + uint64_t(ns));
    EXPECT_NEAR(e.mean.x, 1.0, kSigmas * e.stderr_.x) << "Ns " << ns;
  }
}

// ---------------------------------------------------------------------------------------------

std::vector<Material> mixed_materials() {
  Material gray;
  gray.kd = Vec3(0.3);
  gray.ks = Vec3(0.6);
  gray.ns = 20.0;
  Material colour;  // different channels: the lobe choice uses mean(Kd) : mean(Ks)
  colour.kd = Vec3(0.3, 0.25, 0.1);
  colour.ks = Vec3(0.6, 0.5, 0.7);
  colour.ns = 20.0;
  return {gray, colour};
}

TEST(BsdfMixed, SampleWeightsMatchQuadratureAlbedo) {
  int mi = 0;
  for (const Material& m : mixed_materials()) {
    for (double theta_deg : {0.0, 45.0, 80.0}) {
      const Vec3 wi = incident(kNormal, theta_deg * kPi / 180.0);
      const Vec3 q = quadrature_albedo(m, kNormal, wi);
      const McEstimate e = mc_albedo(m, kNormal, wi, kSamples, 1000 + 10 * mi + uint64_t(theta_deg));
      for (int c = 0; c < 3; ++c) {
        EXPECT_LE(q[c], m.kd[c] + m.ks[c] + kQuadTol) << "albedo above Kd + Ks";
        EXPECT_NEAR(e.mean[c], q[c], kSigmas * e.stderr_[c] + kQuadTol)
            << "material " << mi << " theta_i " << theta_deg << " channel " << c;
      }
    }
    ++mi;
  }
}

// The mixture pdf integrates to exactly 1 over the sphere; quadrature rounding only.
constexpr double kPdfNormTol = 1e-9;

TEST(BsdfMixed, PdfIsNormalisedAndAtMostOneOverTheHemisphere) {
  for (const Material& m : mixed_materials()) {
    for (double theta_deg : {0.0, 45.0, 80.0}) {
      const Vec3 wi = incident(kNormal, theta_deg * kPi / 180.0);
      const Vec3 r = reflect_about(wi, kNormal);
      auto pdf = [&](const Vec3& wo) { return bsdf_pdf(m, kNormal, wi, wo); };
      const double upper = integrate_half_sphere_about(r, kNormal, pdf);
      const double lower = integrate_half_sphere_about(r, -kNormal, pdf);
      EXPECT_LE(upper, 1.0 + kPdfNormTol) << "theta_i " << theta_deg;
      // The sampler's density over all directions it can produce (some Phong samples fall below
      // the horizon and are absorbed) is a probability density: total mass 1.
      EXPECT_NEAR(upper + lower, 1.0, kPdfNormTol) << "theta_i " << theta_deg;
    }
  }
}

// Chi-square test threshold: Wilson-Hilferty upper quantile with z = 4.75 (p ~ 1e-6), so a
// correct sampler fails with probability ~1e-6 (and the seed is fixed, so the outcome is stable).
constexpr double kChiSquareZ = 4.75;
// Pearson's statistic needs every expected count reasonably large.
constexpr double kMinExpected = 5.0;

TEST(BsdfMixed, SampledDirectionsFollowThePdf) {
  constexpr int kBinsCos = 10, kBinsPhi = 16;
  constexpr int kN = kSamples;
  const Vec3 t = any_perpendicular(kNormal), b = glm::cross(kNormal, t);
  const Rule unit = gauss_legendre(16, 0.0, 1.0);
  int mi = 0;
  for (const Material& m : mixed_materials()) {
    for (double theta_deg : {20.0, 50.0, 75.0}) {
      const Vec3 wi = incident(kNormal, theta_deg * kPi / 180.0);
      auto local = [&](double cz, double phi) {
        const double sz = std::sqrt(std::max(0.0, 1.0 - cz * cz));
        return sz * std::cos(phi) * t + sz * std::sin(phi) * b + cz * kNormal;
      };
      // Expected probability of each (cos theta, phi) bin: integral of bsdf_pdf, dw = dcos dphi.
      std::vector<double> prob(kBinsCos * kBinsPhi + 1, 0.0);
      double in_hemisphere = 0;
      for (int i = 0; i < kBinsCos; ++i)
        for (int j = 0; j < kBinsPhi; ++j) {
          double p = 0;
          for (int a = 0; a < 16; ++a)
            for (int c = 0; c < 16; ++c) {
              const double cz = (i + unit.x[a]) / kBinsCos, phi = 2.0 * kPi * (j + unit.x[c]) / kBinsPhi;
              p += unit.w[a] * unit.w[c] * bsdf_pdf(m, kNormal, wi, local(cz, phi));
            }
          p *= (1.0 / kBinsCos) * (2.0 * kPi / kBinsPhi);
          prob[i * kBinsPhi + j] = p;
          in_hemisphere += p;
        }
      // Cross-check the bin integration against the independent hemisphere quadrature.
      const double hemi = integrate_half_sphere_about(reflect_about(wi, kNormal), kNormal,
                                                      [&](const Vec3& wo) { return bsdf_pdf(m, kNormal, wi, wo); });
      ASSERT_NEAR(in_hemisphere, hemi, 1e-7);
      prob.back() = 1.0 - in_hemisphere;  // absorbed samples (sampled below the horizon)

      std::vector<double> count(prob.size(), 0.0);
      Pcg32 rng(4242 + 100 * mi + uint64_t(theta_deg), 3);
      for (int s = 0; s < kN; ++s) {
        const double ul = rng.uniform(), u1 = rng.uniform(), u2 = rng.uniform();
        const BsdfSample smp = bsdf_sample(m, kNormal, wi, ul, u1, u2);
        if (!smp.valid) {
          count.back() += 1;
          continue;
        }
        const double cz = glm::dot(kNormal, smp.wo);
        double phi = std::atan2(glm::dot(b, smp.wo), glm::dot(t, smp.wo));
        if (phi < 0) phi += 2.0 * kPi;
        const int i = std::min(kBinsCos - 1, int(cz * kBinsCos));
        const int j = std::min(kBinsPhi - 1, int(phi / (2.0 * kPi) * kBinsPhi));
        count[i * kBinsPhi + j] += 1;
      }
      double chi2 = 0;
      int dof = -1;  // counts sum to kN
      for (size_t k = 0; k < prob.size(); ++k) {
        const double expected = kN * prob[k];
        if (k + 1 == prob.size() && expected < kMinExpected) {
          // Almost nothing should be absorbed: then just require almost nothing was.
          EXPECT_LE(count[k], 3.0 * kMinExpected) << "absorbed samples";
          continue;
        }
        ASSERT_GE(expected, kMinExpected) << "bin " << k << ": make the bins coarser";
        chi2 += (count[k] - expected) * (count[k] - expected) / expected;
        ++dof;
      }
      const double h = 2.0 / (9.0 * dof);
      const double limit = dof * std::pow(1.0 - h + kChiSquareZ * std::sqrt(h), 3.0);
      EXPECT_LE(chi2, limit) << "material " << mi << " theta_i " << theta_deg << ": chi2 " << chi2 << " on " << dof
                             << " degrees of freedom";
    }
    ++mi;
  }
}

// ---------------------------------------------------------------------------------------------

// f = Kd / pi and pdf = cos / pi are rounded separately, so weight = f cos / pdf is Kd to within
// a few ulp rather than bit for bit; 8 ulp.
constexpr double kUlpTol = 8.0 * std::numeric_limits<double>::epsilon();

TEST(BsdfLambert, WeightIsKdAndPdfIsCosOverPi) {
  Material m;
  m.kd = Vec3(0.5, 0.3, 0.2);
  Pcg32 rng(99, 1);
  for (double theta_deg : {0.0, 40.0, 89.0}) {
    const Vec3 wi = incident(kNormal, theta_deg * kPi / 180.0);
    for (int s = 0; s < 20000; ++s) {
      const BsdfSample smp = bsdf_sample(m, kNormal, wi, rng.uniform(), rng.uniform(), rng.uniform());
      ASSERT_TRUE(smp.valid) << "a cosine-hemisphere sample is always above the horizon";
      ASSERT_FALSE(smp.delta);
      const double c = glm::dot(kNormal, smp.wo);
      ASSERT_GT(c, 0.0);
      ASSERT_NEAR(glm::length(smp.wo), 1.0, 1e-12);
      for (int k = 0; k < 3; ++k) ASSERT_NEAR(smp.weight[k], m.kd[k], kUlpTol * m.kd[k]);
      ASSERT_DOUBLE_EQ(bsdf_pdf(m, kNormal, wi, smp.wo), c / kPi);
      const Vec3 f = bsdf_eval(m, kNormal, wi, smp.wo);
      for (int k = 0; k < 3; ++k) ASSERT_DOUBLE_EQ(f[k], m.kd[k] / kPi);
    }
    // Below the horizon the cosine lobe has no density.
    EXPECT_EQ(bsdf_pdf(m, kNormal, wi, -kNormal), 0.0);
  }
  // Quadrature: the Lambertian albedo is Kd.
  const Vec3 q = quadrature_albedo(m, kNormal, incident(kNormal, 0.7));
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(q[k], m.kd[k], kQuadTol);
}

TEST(BsdfMirror, SampleIsDeltaReflectionWithWeightKs) {
  Material m;
  m.mirror = true;
  m.ks = Vec3(0.9, 0.8, 0.7);
  Pcg32 rng(5, 9);
  for (int s = 0; s < 1000; ++s) {
    // wi: any direction on the normal's side.
    const double cz = std::max(1e-3, rng.uniform()), phi = 2.0 * kPi * rng.uniform();
    const Vec3 t = any_perpendicular(kNormal), b = glm::cross(kNormal, t);
    const double sz = std::sqrt(1.0 - cz * cz);
    const Vec3 wi = sz * std::cos(phi) * t + sz * std::sin(phi) * b + cz * kNormal;
    const BsdfSample smp = bsdf_sample(m, kNormal, wi, rng.uniform(), rng.uniform(), rng.uniform());
    ASSERT_TRUE(smp.valid);
    ASSERT_TRUE(smp.delta);
    EXPECT_EQ(smp.weight, m.ks);
    // Reflection: same angle to n, in the plane of wi and n, on the other side.
    const Vec3 expected = 2.0 * glm::dot(wi, kNormal) * kNormal - wi;
    EXPECT_NEAR(glm::length(smp.wo - expected), 0.0, 1e-15);
    EXPECT_NEAR(glm::dot(smp.wo, kNormal), glm::dot(wi, kNormal), 1e-15);
    EXPECT_NEAR(glm::length(glm::cross(smp.wo + wi, kNormal)), 0.0, 1e-14);
    EXPECT_NEAR(glm::length(smp.wo), 1.0, 1e-15);
    // A delta has no finite density or value.
    EXPECT_EQ(bsdf_eval(m, kNormal, wi, smp.wo), Vec3(0.0));
    EXPECT_EQ(bsdf_pdf(m, kNormal, wi, smp.wo), 0.0);
  }
}

TEST(BsdfEval, ZeroBelowTheHorizon) {
  std::vector<Material> mats = mixed_materials();
  Material lambert;
  lambert.kd = Vec3(0.8);
  Material phong;
  phong.ks = Vec3(1.0);
  phong.ns = 3.0;
  mats.push_back(lambert);
  mats.push_back(phong);
  Pcg32 rng(1, 1);
  const Vec3 t = any_perpendicular(kNormal), b = glm::cross(kNormal, t);
  for (const Material& m : mats) {
    for (double theta_deg : {0.0, 60.0, 89.0}) {
      // At grazing incidence the Phong lobe extends well below the horizon: eval must still be 0.
      const Vec3 wi = incident(kNormal, theta_deg * kPi / 180.0);
      for (int s = 0; s < 5000; ++s) {
        const double cz = -rng.uniform(), phi = 2.0 * kPi * rng.uniform();  // cz in (-1, 0]
        const double sz = std::sqrt(1.0 - cz * cz);
        const Vec3 wo = sz * std::cos(phi) * t + sz * std::sin(phi) * b + cz * kNormal;
        if (glm::dot(kNormal, wo) > 0.0) continue;  // rounding at cz = 0
        ASSERT_EQ(bsdf_eval(m, kNormal, wi, wo), Vec3(0.0)) << "cos " << glm::dot(kNormal, wo);
      }
      // Just below the horizon, right under the mirror direction.
      const Vec3 r = reflect_about(wi, kNormal);
      const Vec3 under = glm::normalize(r - (glm::dot(r, kNormal) + 1e-6) * kNormal);
      ASSERT_LT(glm::dot(under, kNormal), 0.0);
      EXPECT_EQ(bsdf_eval(m, kNormal, wi, under), Vec3(0.0));
    }
    // Exactly on the horizon (n = +z, wo = +x: the dot product is exactly 0).
    EXPECT_EQ(bsdf_eval(m, Vec3(0, 0, 1), glm::normalize(Vec3(-1, 0, 0.05)), Vec3(1, 0, 0)), Vec3(0.0));
  }
}

}  // namespace
}  // namespace shbake
