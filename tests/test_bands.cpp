// Bands per point (band_rule.h): what each material keeps, what the probes' significance test
// keeps and drops, and that the sparse files read back as the dense ones.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <numbers>

#include "band_rule.h"
#include "quadrature.h"
#include "scene_variants.h"
#include "sh.h"
#include "sh_ply.h"
#include "sh_vdb.h"
#include "test_util.h"

namespace shbake {

namespace {

/// ||f_L - h|| / ||h|| of the Phong lobe h(t) = (n + 2) / (2 pi) max(0, t)^n by direct
/// quadrature over t in [-1, 1] (split at the kink t = 0), f_L its band-L reconstruction from
/// the closed-form factors: an independent check of phong_truncation_error's Parseval sum.
double truncation_by_quadrature(double n, int order) {
  const std::vector<double> a = cosine_power_lobe_factors(n, order);
  const test::Rule rule = test::gauss_legendre(400);
  double e2 = 0, h2 = 0;
  for (int half = 0; half < 2; ++half)
    for (size_t i = 0; i < rule.x.size(); ++i) {
      const double t = half == 0 ? 0.5 * (rule.x[i] - 1) : 0.5 * (rule.x[i] + 1), w = 0.5 * rule.w[i];
      const double h = t > 0 ? (n + 2) / (2 * std::numbers::pi) * std::pow(t, n) : 0.0;
      double f = 0, previous = 0, p = 1;  // P_{l-1}(t), P_l(t) by the three-term recurrence
      for (int l = 0; l <= order; ++l) {
        if (l > 0) {
          const double next = l == 1 ? t : ((2 * l - 1) * t * p - (l - 1) * previous) / l;
          previous = p;
          p = next;
        }
        f += (n + 2) / (n + 1) * a[size_t(l)] * (2 * l + 1) / (4 * std::numbers::pi) * p;
      }
      e2 += 2 * std::numbers::pi * w * (f - h) * (f - h);
      h2 += 2 * std::numbers::pi * w * h * h;
    }
  return std::sqrt(e2 / h2);
}

/// A bake of `scene` through run_bake with the given rule, writing nothing.
BakeOutcome bake_with(const std::string& scene, BandRule rule, int order, uint64_t paths, double voxel, bool vertices) {
  BakeJob job;
  job.scene = scene;
  job.vertices = vertices;
  job.probes = voxel > 0;
  job.probe.voxel = voxel;
  job.params.order = order;
  job.params.paths = paths;
  job.params.seed = 5;
  job.bands = rule;
  return run_bake(job);
}

/// Writes `volume` (sparse in the bands: sh_vdb.h) and checks that it reads back coefficient for
/// coefficient; returns how many probes stored fewer bands than the order.
size_t expect_vdb_round_trip(const ShVolume& volume, const std::string& vdb) {
  write_sh_vdb(vdb, volume);
  const ShVolume r = read_sh_vdb(vdb);  // in OpenVDB's order of the voxels
  EXPECT_EQ(r.probe_count(), volume.probe_count());
  std::map<std::array<int32_t, 3>, size_t> at;
  for (size_t p = 0; p < r.probe_count(); ++p) at[r.coords[p]] = p;
  size_t truncated = 0;
  for (size_t p = 0; p < volume.probe_count(); ++p) {
    if (!at.count(volume.coords[p])) {
      ADD_FAILURE() << "probe " << p << " is not in the file";
      continue;
    }
    const size_t q = at[volume.coords[p]];
    for (int k = 0; k < r.coeff_count(); ++k)
      for (int c = 0; c < 3; ++c) EXPECT_EQ(r.coeff(q, k, c), volume.coeff(p, k, c)) << "probe " << p << " k " << k;
    truncated += probe_max_band(volume, p) < volume.order;
  }
  return truncated;
}

}  // namespace

// The order a Phong vertex keeps is the lowest within 1% L2 of its lobe, checked against direct
// quadrature of the truncated lobe; above n = 10 it is about 3 sqrt(n) (DESIGN.md).
TEST(Bands, PhongKeepsTheLowestOrderWithinOnePercentOfItsLobe) {
  for (double n : {1.0, 3.0, 10.0, 20.0, 100.0, 400.0}) {
    const int l = phong_bands_needed(n, kMaxShOrder);
    ASSERT_LT(l, kMaxShOrder) << "n " << n;
    // Quadrature and the Parseval sum agree to 1e-6 (the quadrature's own error at 400 nodes).
    EXPECT_NEAR(truncation_by_quadrature(n, l), phong_truncation_error(n, l), 1e-6) << "n " << n;
    EXPECT_LE(truncation_by_quadrature(n, l), kPhongTruncationTolerance + 1e-6) << "n " << n;
    if (l > 0) EXPECT_GT(truncation_by_quadrature(n, l - 1), kPhongTruncationTolerance - 1e-6) << "n " << n;
    if (n >= 10) EXPECT_NEAR(l / std::sqrt(n), 3.0, 0.5) << "n " << n;
    std::printf("  n %4.0f: order %2d (%.2f sqrt(n)), truncation error %.4f%%\n", n, l, l / std::sqrt(n),
                100 * phong_truncation_error(n, l));
  }
  EXPECT_EQ(phong_bands_needed(100.0, 8), 8);  // capped at the bake's order
}

// The quantiles the band test uses, against printed tables (normal; Student's t, e.g. Abramowitz
// and Stegun table 26.10) and, in the far tail at 15 degrees of freedom, scipy 1.10.1's t.ppf.
TEST(Bands, StudentQuantileMatchesTheTables) {
  EXPECT_NEAR(normal_quantile(0.975), 1.959964, 1e-6);
  EXPECT_NEAR(normal_quantile(0.9999), 3.719016, 1e-6);
  EXPECT_NEAR(normal_quantile(0.01), -2.326348, 1e-6);
  struct Row {
    double p, nu, t;
  };
  for (const Row r : {Row{0.975, 5, 2.5706}, Row{0.995, 10, 3.1693}, Row{0.999, 20, 3.5518}, Row{0.9995, 30, 3.6460},
                      Row{0.9995, 60, 3.4602}, Row{1 - 0.01 / 102, 15, 4.8901}})
    EXPECT_NEAR(student_t_quantile(r.p, r.nu) / r.t, 1.0, 2e-4) << "p " << r.p << " nu " << r.nu;
}

// The glossy box at order 16: Lambertian (red) vertices store band 0, the Phong walls (Ns 20) the
// bands of their exponent, the mirror every band; what a Phong vertex keeps is bit for bit what
// the same bake with every band gives (the dropped bands were never accumulated, and no other
// coefficient changes); and the file stores each vertex up to that band.
TEST(Bands, LambertianVerticesStoreBandZeroAndPhongTheBandsOfItsExponent) {
  const auto dir = test::fresh_dir("Bands", "Materials");
  const std::string scene = test::write_glossy_mirror_box(test::source_dir(), dir);
  const int order = 16, phong = phong_bands_needed(20, order);
  ASSERT_EQ(phong, 13);
  const BakeOutcome kept = bake_with(scene, BandRule::Material, order, 2000, 0, true);
  const BakeOutcome all = bake_with(scene, BandRule::All, order, 2000, 0, true);
  const SamplePoints& pts = *kept.points;
  int counted[3] = {0, 0, 0};
  for (size_t i = 0; i < pts.surface_count; ++i) {
    const Material& m = kept.scene->materials[pts.material[i]];
    const int want = m.mirror ? order : m.has_phong() ? phong : 0;
    EXPECT_EQ(pts.coeff_count[i], uint32_t(sh_count(want))) << "point " << i << " (" << m.name << ")";
    counted[m.mirror ? 2 : m.has_phong() ? 1 : 0] += 1;
  }
  EXPECT_GT(counted[0], 0);
  EXPECT_GT(counted[1], 0);
  EXPECT_GT(counted[2], 0);
  ASSERT_EQ(kept.mesh.vertex_count(), all.mesh.vertex_count());
  const int nk = sh_count(order);
  size_t phong_vertices_at_their_band = 0;
  for (size_t v = 0; v < kept.mesh.vertex_count(); ++v) {
    const int band = vertex_max_band(kept.mesh, v);
    for (int k = 0; k < nk; ++k)
      for (int c = 0; c < 3; ++c) {
        const float a = kept.mesh.coeff(v, k, c), b = all.mesh.coeff(v, k, c);
        if (sh_band(k) <= band) EXPECT_EQ(a, b) << "vertex " << v << " k " << k;
        else EXPECT_EQ(a, 0.0f);
      }
    if (band == phong) ++phong_vertices_at_their_band;
    EXPECT_TRUE(band == 0 || band == phong || band == order) << "vertex " << v << " stores up to band " << band;
  }
  EXPECT_GT(phong_vertices_at_their_band, 0u);
  // The file: band 0 and sh_max_band per vertex, rows of bands 13 and 16, none of 1..12.
  const std::string path = (dir / "kept.ply").string();
  write_sh_ply(path, kept.mesh);
  std::ifstream in(path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  const std::string header = text.substr(0, text.find("end_header"));
  EXPECT_NE(header.find("element sh_order_13 "), std::string::npos);
  EXPECT_NE(header.find("element sh_order_16 "), std::string::npos);
  for (int l = 1; l < 13; ++l) EXPECT_EQ(header.find("element sh_order_" + std::to_string(l) + " "), std::string::npos) << l;
  EXPECT_EQ(read_sh_ply(path).coeffs, kept.mesh.coeffs);
  std::filesystem::remove_all(dir);
}

// A constant field (the albedo-0.5 furnace, radiance 2 everywhere): no band above 0 is there, so a
// probe keeps one only by a false alarm, at most alpha per band (Bonferroni), 4% of the probes
// at order 4 by the union bound. The test allows 2.5 times that (false alarms of probes that share
// light paths are correlated); a test of the bands' sums of squares that took the channels as
// independent kept bands at 22% of these probes.
TEST(Bands, ProbesOfAConstantFieldKeepBandZero) {
  const BakeOutcome b = bake_with(test::source_dir() + "/scenes/furnace/furnace-050.obj", BandRule::Significant, 4, 5000, 0.125, false);
  const ShVolume& v = b.volume;
  ASSERT_GT(v.probe_count(), 200u);
  size_t above = 0;
  for (size_t p = 0; p < v.probe_count(); ++p) above += probe_max_band(v, p) > 0;
  const double bound = 4 * kBandSignificanceAlpha * double(v.probe_count());
  EXPECT_LT(double(above), 2.5 * bound) << above << " of " << v.probe_count() << " probes kept a band above 0";
  std::printf("  %zu of %zu probes kept a band above 0 (union bound %.1f)\n", above, v.probe_count(), bound);
  const auto dir = test::fresh_dir("Bands", "Furnace");
  EXPECT_GE(expect_vdb_round_trip(v, (dir / "f.vdb").string()), v.probe_count() - above);
  std::filesystem::remove_all(dir);
  // Band 0 is the exact answer within the bake's noise, untouched by the rule.
  const double exact_c0 = 2.0 * std::sqrt(std::numbers::pi) * 2.0;
  for (size_t p = 0; p < v.probe_count(); ++p) EXPECT_NEAR(v.coeff(p, 0, 0) / exact_c0, 1.0, 0.05) << "probe " << p;
}

// A directional field (a probe grid around a lone emitter quad, exact coefficients by quadrature):
// every band whose exact coefficients stand far above the bake's noise (some |C_k| over z + 5
// standard errors, so that a miss has a chance under 3e-7) is kept, and the probe's kept
// coefficients are the bake's means.
TEST(Bands, ProbesKeepTheBandsWellAboveTheirNoise) {
  const int order = 4, nk = sh_count(order);
  const BakeOutcome b = bake_with(test::source_dir() + "/scenes/furnace/lone-emitter.obj", BandRule::Significant, order, 20000, 0.5, false);
  const ShVolume& v = b.volume;
  const test::Rule rule = test::gauss_legendre(48);
  int checked = 0;
  for (size_t p = 0; p < v.probe_count(); p += 5) {
    const Vec3 x = v.voxel * Vec3(v.coords[p][0], v.coords[p][1], v.coords[p][2]) + Vec3(v.offsets[p][0], v.offsets[p][1], v.offsets[p][2]);
    if (x.z <= 0.05) continue;  // the emitter (the square |x|, |y| <= 0.5 at z = 0, normal +z) lights z > 0
    std::vector<double> exact(size_t(nk), 0.0), y(static_cast<size_t>(nk), 0.0);
    for (size_t a = 0; a < rule.x.size(); ++a)
      for (size_t c = 0; c < rule.x.size(); ++c) {
        const Vec3 d = Vec3(0.5 * rule.x[a], 0.5 * rule.x[c], 0.0) - x;
        const double dist = glm::length(d);
        const Vec3 w = d / dist;
        sh_eval(order, w.x, w.y, w.z, y);
        const double weight = 0.25 * rule.w[a] * rule.w[c] * (-w.z) / (dist * dist);
        for (int k = 0; k < nk; ++k) exact[size_t(k)] += weight * y[size_t(k)];
      }
    const size_t i = b.points->surface_count + p;
    const int kept = probe_max_band(v, p);
    for (int l = 1; l <= order; ++l) {
      const double z = student_t_quantile(1 - kBandSignificanceAlpha / (2.0 * 3 * (2 * l + 1)), double(b.result.stats.batches - 1));
      double strongest = 0;
      for (int k = l * l; k < (l + 1) * (l + 1); ++k) {
        const double se = b.result.std_error[b.points->slot(i, 0, k, 0)];
        if (se > 0) strongest = std::max(strongest, std::abs(exact[size_t(k)]) / se);
      }
      if (strongest < z + 5) continue;
      EXPECT_GE(kept, l) << "probe at " << x.x << " " << x.y << " " << x.z << " dropped band " << l << " (exact " << strongest << " standard errors)";
      ++checked;
    }
    for (int k = 0; k < nk; ++k)
      for (int c = 0; c < 3; ++c)
        EXPECT_EQ(v.coeff(p, k, c), sh_band(k) <= kept ? float(b.result.mean[b.points->slot(i, 0, k, c)]) : 0.0f);
  }
  EXPECT_GE(checked, 20) << "too few bands stood far above noise to test";
  std::printf("  %d probe bands far above noise, all kept\n", checked);
}

// A bake with vertices and probes written in the sparse layouts reads back exactly as the dense
// layout and the in-memory result: the same coefficients, so the same radiance everywhere.
TEST(Bands, SparseFilesReadAsTheDenseOnes) {
  const auto dir = test::fresh_dir("Bands", "Sparse");
  const BakeOutcome b = bake_with(test::source_dir() + "/scenes/cornell-box/cornell-box.obj", BandRule::Significant, 4, 3000, 150, true);
  const std::string sparse = (dir / "s.ply").string(), dense = (dir / "d.ply").string(), vdb = (dir / "p.vdb").string();
  write_sh_ply(sparse, b.mesh, PlyLayout::Sparse);
  write_sh_ply(dense, b.mesh, PlyLayout::Dense);
  EXPECT_LT(std::filesystem::file_size(sparse), std::filesystem::file_size(dense) / 4);  // Lambertian box: band 0 of 25
  EXPECT_EQ(read_sh_ply(sparse).coeffs, read_sh_ply(dense).coeffs);
  EXPECT_EQ(read_sh_ply(sparse).coeffs, b.mesh.coeffs);
  expect_vdb_round_trip(b.volume, vdb);
  std::filesystem::remove_all(dir);
}

}  // namespace shbake
