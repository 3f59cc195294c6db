// Albedo textures (texture.h, issue 12): sRGB decoding and bilinear lookup against their
// definitions, the OBJ and glTF loaders' texture coordinates, and a checker-textured ground under
// a sun whose albedo at the light paths' nodes the probes above it see, against quadrature.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>

#include <unistd.h>

#include "error.h"
#include "gltf_scene.h"
#include "image_file.h"
#include "sh.h"
#include "sh_ply.h"
#include "test_util.h"

namespace shbake {
namespace {

namespace fs = std::filesystem;
using test::kPi;
/// False-alarm rate of each Monte Carlo test's family of comparisons (Sidak-corrected).
using test::kFamilyAlpha;

fs::path textures_dir(const std::string& name) { return test::fresh_dir("textures", name); }

/// IEC 61966-2-1's decoding, written out here independently of texture.cpp's table.
double srgb_decode(int code) {
  const double c = code / 255.0;
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

/// An RGBA PNG of w x h pixels, pixel (i, j) (j from the top) of grey code `code(i, j)`.
template <class Code>
void write_grey_png(const fs::path& path, int w, int h, Code&& code) {
  std::vector<uint8_t> rgba;
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      const uint8_t c = uint8_t(code(i, j));
      rgba.insert(rgba.end(), {c, c, c, 255});
    }
  write_png(path.string(), w, h, rgba);
}

TEST(Textures, SrgbDecodingIsTheStandardsCurve) {
  for (int code : {0, 1, 10, 11, 12, 64, 128, 200, 254, 255}) EXPECT_NEAR(srgb8_to_linear(uint8_t(code)), srgb_decode(code), 1e-7) << code;
}

// Bilinear lookup in texture.h's convention: texel (i, j) centred at u = (i + 1/2) / W and
// v = 1 - (j + 1/2) / H; between centres the value is linear in each axis; at the edge a repeating
// texture blends the first and last texel, a clamped one holds the edge texel, a mirrored one
// reflects (so it too holds the edge texel there). The texel values are exact (codes), so the
// expected values are exact in float (within 1e-6).
TEST(Textures, BilinearLookupFollowsItsConvention) {
  // 3 x 2 RGB: distinct codes per texel and channel.
  std::vector<uint8_t> px;
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 3; ++i) px.insert(px.end(), {uint8_t(20 + 40 * i + 100 * j), uint8_t(5 + 30 * i), uint8_t(250 - 70 * j)});
  Texture t = Texture::from_srgb8("t", 3, 2, 3, px.data());
  auto lin = [&](int i, int j) { return Vec3(srgb_decode(px[size_t(3 * (3 * j + i))]), srgb_decode(px[size_t(3 * (3 * j + i) + 1)]), srgb_decode(px[size_t(3 * (3 * j + i) + 2)])); };
  auto near = [](const Vec3& a, const Vec3& b) { return glm::length(a - b) < 1e-6; };
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 3; ++i) EXPECT_TRUE(near(t.bilinear(Vec2((i + 0.5) / 3, 1.0 - (j + 0.5) / 2)), lin(i, j))) << i << " " << j;
  // Halfway between texels (0, 0) and (1, 0), a quarter of the way from row 0 to row 1.
  const Vec3 top = 0.5 * (lin(0, 0) + lin(1, 0)), bottom = 0.5 * (lin(0, 1) + lin(1, 1));
  EXPECT_TRUE(near(t.bilinear(Vec2(1.0 / 3, 1.0 - 0.75 / 2)), 0.75 * top + 0.25 * bottom));
  // u = 0 at row 0's centre: repeat blends texels 0 and 2; clamp and mirror hold texel 0.
  const Vec2 edge(0.0, 0.75);
  EXPECT_TRUE(near(t.bilinear(edge), 0.5 * (lin(0, 0) + lin(2, 0))));
  EXPECT_TRUE(near(t.bilinear(edge + Vec2(7.0, -3.0)), t.bilinear(edge)));  // repeat: whole periods
  t.wrap_u = TextureWrap::Clamp;
  EXPECT_TRUE(near(t.bilinear(edge), lin(0, 0)));
  EXPECT_TRUE(near(t.bilinear(Vec2(-1e12, 0.75)), lin(0, 0)));
  t.wrap_u = TextureWrap::Mirror;
  EXPECT_TRUE(near(t.bilinear(edge), lin(0, 0)));
  EXPECT_TRUE(near(t.bilinear(Vec2(-0.5 / 3, 0.75)), lin(0, 0)));        // mirrored centre of texel 0
  EXPECT_TRUE(near(t.bilinear(Vec2(-1.5 / 3, 0.75)), lin(1, 0)));        // and of texel 1
  EXPECT_TRUE(near(t.mean(), (lin(0, 0) + lin(1, 0) + lin(2, 0) + lin(0, 1) + lin(1, 1) + lin(2, 1)) / 6.0));
}

/// A 10 x 10 ground at y = 0, u = (x + 5) / 10 and v = (z + 5) / 10, material `ground` of Kd
/// `kd` with map_Kd `map` (no map line when empty), and a tiny black triangle at y = 3 in a corner,
/// which gives the bounds (and so the probe grid) their height.
std::string write_ground(const fs::path& dir, const std::string& map, const std::string& kd = "1 1 1", const std::string& extra = "") {
  std::ofstream(dir / "ground.mtl") << "newmtl ground\nKd " << kd << "\n" << (map.empty() ? "" : "map_Kd " + map + "\n") << extra
                                    << "newmtl black\nKd 0 0 0\n";
  std::ofstream(dir / "ground.obj") << "mtllib ground.mtl\nv -5 0 -5\nv 5 0 -5\nv 5 0 5\nv -5 0 5\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                                       "usemtl ground\nf 1/1 3/3 2/2\nf 1/1 4/4 3/3\n"
                                       "v 4.98 3 4.98\nv 4.99 3 4.98\nv 4.98 3 4.99\nusemtl black\nf 5 6 7\n";
  return (dir / "ground.obj").string();
}

/// The checker: 16 x 16 texels in 2 x 2 blocks of 8 x 8, code kBright where the block's column
/// and row are both first or both second, else kDark.
constexpr int kTexels = 16, kBright = 230, kDark = 40;
int checker_code(int i, int j) { return (i < kTexels / 2) == (j < kTexels / 2) ? kBright : kDark; }

/// The checker's albedo at (u, v) from its definition: with m, h the mean and half difference of
/// the two linear values, the texels are m + h s(i) s(j), s = +1 on the first half and -1 on the
/// second; bilinear interpolation of a product of 1D sequences is the product of their linear
/// interpolations, repeated past the edges.
double checker_albedo(double u, double v) {
  const double a = srgb_decode(kBright), b = srgb_decode(kDark), m = 0.5 * (a + b), h = 0.5 * (a - b);
  auto s = [](double x) {  // x in texel units, centres at integers + 1/2
    const double f = std::floor(x - 0.5), w = x - 0.5 - f;
    auto sign = [](long i) {
      const long k = ((i % kTexels) + kTexels) % kTexels;
      return k < kTexels / 2 ? 1.0 : -1.0;
    };
    return (1 - w) * sign(long(f)) + w * sign(long(f) + 1);
  };
  return m + h * s(u * kTexels) * s((1.0 - v) * kTexels);
}

// map_Kd is read with the faces' vt: at every point of the ground the scene's albedo is Kd times
// the checker there (its definition above), and a subdivided ground has the same albedo
// everywhere (its corners' coordinates interpolated like its positions).
TEST(Textures, ObjMapKdGivesKdTimesTheTextureAtEveryPoint) {
  const fs::path dir = textures_dir("obj");
  write_grey_png(dir / "checker.png", kTexels, kTexels, checker_code);
  Scene scene = load_obj_scene(write_ground(dir, "checker.png", "0.5 0.8 1"));
  ASSERT_EQ(scene.textures.size(), 1u);
  ASSERT_TRUE(scene.has_textures());
  EXPECT_TRUE(scene.warnings.empty()) << scene.warnings.front();
  auto check = [&](const Scene& s, const char* what) {
    double worst = 0;
    for (size_t t = 0; t < s.triangles.size(); ++t)
      if (s.material_of(t).textured())
      for (double bu : {0.1, 0.3, 0.45})
        for (double bv : {0.05, 0.25, 0.5}) {
          const auto& tri = s.triangles[t];
          const Vec3 p = (1 - bu - bv) * s.positions[tri[0]] + bu * s.positions[tri[1]] + bv * s.positions[tri[2]];
          const double want = checker_albedo((p.x + 5) / 10, (p.z + 5) / 10);
          const Vec3 got = s.albedo_at(t, bu, bv);
          worst = std::max({worst, std::abs(got.x - 0.5 * want), std::abs(got.y - 0.8 * want), std::abs(got.z - want)});
        }
    EXPECT_LT(worst, 1e-6) << what;
  };
  check(scene, "as loaded");
  subdivide_scene(scene, 1.3);
  EXPECT_GT(scene.triangles.size(), 100u);
  ASSERT_EQ(scene.triangle_uv.size(), scene.triangles.size());
  check(scene, "subdivided");
  fs::remove_all(dir);
}

// A missing image is a warning and the material's Kd alone; an image that is there but is not an
// image is an error naming the MTL's line and the file; MTL's -s and -o scale and shift the
// coordinates, -clamp holds the edge.
TEST(Textures, MissingImagesWarnBrokenOnesAreErrorsAndOptionsApply) {
  const fs::path dir = textures_dir("bad");
  {
    const Scene s = load_obj_scene(write_ground(dir, "SP_LUK.JPG", "0.7 0.7 0.7"));
    EXPECT_TRUE(s.textures.empty());
    EXPECT_FALSE(s.has_textures());
    ASSERT_EQ(s.warnings.size(), 1u);
    EXPECT_NE(s.warnings[0].find("SP_LUK.JPG"), std::string::npos) << s.warnings[0];
    EXPECT_EQ(s.albedo_at(0, 0.2, 0.2), Vec3(double(0.7f)));  // (tinyobjloader reads floats)
  }
  {
    std::ofstream(dir / "broken.png") << "this is not a PNG";
    try {
      load_obj_scene(write_ground(dir, "broken.png"));
      ADD_FAILURE() << "a broken image was accepted";
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("ground.mtl:1"), std::string::npos) << m;
      EXPECT_NE(m.find("broken.png"), std::string::npos) << m;
    }
  }
  {
    write_grey_png(dir / "ramp.png", 4, 1, [](int i, int) { return 50 * (i + 1); });
    // Letter case differs from the file's (as in files exported on Windows); -s 2 1 1 -o 0.125 0 0.
    const Scene s = load_obj_scene(write_ground(dir, "-s 2 1 1 -o 0.125 0 0 RAMP.PNG"));
    ASSERT_EQ(s.textures.size(), 1u);
    // x = -5 is u = 0, read at 2 * 0 + 0.125: texel 0's centre.
    EXPECT_NEAR(s.albedo_at(0, 0.0, 0.0).x, srgb_decode(50), 1e-6);
    const Scene c = load_obj_scene(write_ground(dir, "-clamp on ramp.png"));
    // Corner 1 of triangle 0 is (5, 0, 5), u = 1: clamped, texel 3 (repeating would blend 3 and 0).
    EXPECT_NEAR(c.albedo_at(0, 1.0, 0.0).x, srgb_decode(200), 1e-6);
  }
  {
    // A face of a textured material without vt takes the untextured variant of its material: Kd
    // times the texture's mean, so that the bake, the file and the viewer agree on it.
    write_grey_png(dir / "ramp.png", 4, 1, [](int i, int) { return 50 * (i + 1); });
    std::ofstream(dir / "novt.mtl") << "newmtl ground\nKd 0.5 0.5 0.5\nmap_Kd ramp.png\n";
    std::ofstream(dir / "novt.obj") << "mtllib novt.mtl\nv -5 0 -5\nv 5 0 -5\nv 5 0 5\nv -5 0 5\nvt 0 0\nvt 1 0\nvt 1 1\n"
                                       "usemtl ground\nf 1/1 3/3 2/2\nf 1 4 3\n";
    const Scene s = load_obj_scene((dir / "novt.obj").string());
    ASSERT_EQ(s.triangles.size(), 2u);
    EXPECT_TRUE(s.material_of(0).textured());
    const Material& v = s.material_of(1);
    EXPECT_FALSE(v.textured());
    EXPECT_EQ(v.name, "ground (no texture coordinates)");
    const double mean = (srgb_decode(50) + srgb_decode(100) + srgb_decode(150) + srgb_decode(200)) / 4;
    EXPECT_NEAR(s.albedo_at(1, 0.3, 0.3).y, 0.5 * mean, 1e-6);
    bool warned = false;
    for (const auto& w : s.warnings) warned = warned || w.find("1 faces of textured materials have no texture coordinates") != std::string::npos;
    EXPECT_TRUE(warned);
  }
  {
    // An image that declares more texels than kMaxTexels is refused before it is allocated: a PNG
    // signature and an IHDR of 16000 x 17000, 2.7e8 texels (stb_image reads the size without the data; it refuses 2^30 bytes itself).
    std::vector<unsigned char> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 0, 0, 0, 13, 'I', 'H', 'D', 'R'};
    for (uint32_t d : {16000u, 17000u})
      for (int b = 3; b >= 0; --b) png.push_back((unsigned char)(d >> (8 * b)));
    for (unsigned char c : {8, 2, 0, 0, 0, 0, 0, 0, 0}) png.push_back(c);
    try {
      Texture::decode("huge.png", png.data(), png.size());
      ADD_FAILURE() << "a 16000 x 17000 image was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("16000 x 17000 texels"), std::string::npos) << "message: " << e.what();
    }
  }
  fs::remove_all(dir);
}

/// A minimal glTF: the ground as one indexed primitive with TEXCOORD_0 in glTF's convention (v
/// down), its baseColorTexture a PNG beside it, a sampler of `wrap`.
std::string write_gltf_ground(const fs::path& dir, const std::string& image_uri, int wrap = 10497) {
  // Positions (4 x vec3), uv (4 x vec2), indices (6 x ushort), as one little-endian buffer.
  std::vector<uint8_t> buf;
  auto put_f = [&](float f) {
    uint8_t b[4];
    std::memcpy(b, &f, 4);
    buf.insert(buf.end(), b, b + 4);
  };
  for (float p : {-5.f, 0.f, -5.f, 5.f, 0.f, -5.f, 5.f, 0.f, 5.f, -5.f, 0.f, 5.f}) put_f(p);
  // Our (u, v) = ((x + 5) / 10, (z + 5) / 10) is glTF's (u, 1 - v).
  for (float t : {0.f, 1.f, 1.f, 1.f, 1.f, 0.f, 0.f, 0.f}) put_f(t);
  for (uint16_t i : {0, 2, 1, 0, 3, 2}) buf.insert(buf.end(), {uint8_t(i & 0xff), uint8_t(i >> 8)});
  std::ofstream(dir / "ground.bin", std::ios::binary).write(reinterpret_cast<const char*>(buf.data()), std::streamsize(buf.size()));
  std::ofstream(dir / "ground.gltf") << R"({"asset": {"version": "2.0"},
 "buffers": [{"uri": "ground.bin", "byteLength": )" << buf.size() << R"(}],
 "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48}, {"buffer": 0, "byteOffset": 48, "byteLength": 32},
                 {"buffer": 0, "byteOffset": 80, "byteLength": 12}],
 "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-5, 0, -5], "max": [5, 0, 5]},
               {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"},
               {"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"}],
 "images": [{"uri": ")" << image_uri << R"("}],
 "samplers": [{"wrapS": )" << wrap << R"(, "wrapT": )" << wrap << R"(}],
 "textures": [{"source": 0, "sampler": 0}],
 "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1], "baseColorTexture": {"index": 0}, "metallicFactor": 0, "roughnessFactor": 1}}],
 "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2, "material": 0}]}],
 "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0})";
  return (dir / "ground.gltf").string();
}

// glTF's baseColorTexture with TEXCOORD_0 (v flipped into our convention) gives the same albedo
// field as the OBJ, times the material rule's diffuse factor (docs/GLTF.md: roughness 1 folds the
// lobe in, Kd = 0.96 b + 0.04); a missing image is a warning and the factor.
TEST(Textures, GltfBaseColorTextureGivesTheSameField) {
  const fs::path dir = textures_dir("gltf");
  write_grey_png(dir / "checker.png", kTexels, kTexels, checker_code);
  const Scene s = load_gltf_scene(write_gltf_ground(dir, "checker.png")).scene;
  ASSERT_EQ(s.textures.size(), 1u);
  double worst = 0;
  for (size_t t = 0; t < s.triangles.size(); ++t)
    for (double bu : {0.1, 0.3, 0.45})
      for (double bv : {0.05, 0.25, 0.5}) {
        const auto& tri = s.triangles[t];
        const Vec3 p = (1 - bu - bv) * s.positions[tri[0]] + bu * s.positions[tri[1]] + bv * s.positions[tri[2]];
        worst = std::max(worst, std::abs(s.albedo_at(t, bu, bv).y - 1.0 * checker_albedo((p.x + 5) / 10, (p.z + 5) / 10)));
      }
  EXPECT_LT(worst, 1e-6);
  EXPECT_EQ(s.textures[0].file, (dir / "checker.png").string());
  const Scene missing = load_gltf_scene(write_gltf_ground(dir, "nowhere.png")).scene;
  EXPECT_TRUE(missing.textures.empty());
  bool warned = false;
  for (const auto& w : missing.warnings) warned = warned || w.find("nowhere.png") != std::string::npos;
  EXPECT_TRUE(warned);
  fs::remove_all(dir);
}

// The checker seen in the result. A delta sun straight down (irradiance E) lights the checker
// ground (Kd 1 x texture); the light paths' only nodes are on the ground, where each reflects with
// the albedo the texture has there. A probe at p above it then receives exactly
//   L(w) = rho(q(w)) E / pi  from the ground point q(w) below the horizon,  plus E delta(w, up),
// so C_k = sum over the ground of rho(q) E / pi Y_k(w) dOmega + E Y_k(up): a 600 x 600 midpoint
// quadrature of the checker's definition (checker_albedo) over the square (its error, at the
// blend strips' kinks, is far below the Monte Carlo error). Both estimators, every probe in the
// middle of the ground, bands 0-2, within a Sidak bound at 1e-3 for the family; the uniform
// ground of the texture's mean albedo (what the bake gave before textures) must be rejected by many
// of the same probes (the test can tell a textured answer from an untextured one).
TEST(Textures, CheckerAlbedoAtTheNodesIsWhatProbesSee) {
  const fs::path dir = textures_dir("checker");
  write_grey_png(dir / "checker.png", kTexels, kTexels, checker_code);
  const std::string obj = write_ground(dir, "checker.png");
  constexpr double kE = 2.0;
  LightSpecs lights;
  lights.suns.push_back({Vec3(0, 1, 0), Vec3(kE), 0.0});
  const double mean_albedo = 0.5 * (srgb_decode(kBright) + srgb_decode(kDark));
  for (const EstimatorKind kind : {EstimatorKind::Local, EstimatorKind::Forward}) {
    BakeJob job;
    job.scene = obj;
    job.vertices = false;
    job.probes = true;
    job.probe.voxel = 1.0;
    job.lights = lights;
    job.params = test::bake_params(kind == EstimatorKind::Local ? 4000 : 1024, kind, 5);
    const test::BakedScene b = run_bake(job);
    const SamplePoints& pts = *b.points;
    const std::vector<uint32_t> use = test::probes_over_ground_middle(pts);
    ASSERT_GE(use.size(), 20u);
    const double dof = double(b.result.stats.batches - 1);
    const double z = test::student_bound(test::sidak_z(kFamilyAlpha, use.size() * 9), dof);
    double worst = 0;
    size_t uniform_rejected = 0;
    std::vector<double> y(9);
    for (const uint32_t i : use) {
      const Vec3 p = pts.sample_position[i];
      std::vector<double> exact(9, 0.0), uniform(9, 0.0);
      constexpr int kSteps = 600;
      const double da = (10.0 / kSteps) * (10.0 / kSteps);
      for (int a = 0; a < kSteps; ++a)
        for (int c = 0; c < kSteps; ++c) {
          const Vec3 q(-5 + 10.0 * (a + 0.5) / kSteps, 0.0, -5 + 10.0 * (c + 0.5) / kSteps);
          const Vec3 d = q - p;
          const double r = glm::length(d);
          sh_eval(2, d.x / r, d.y / r, d.z / r, y);
          const double domega = p.y * da / (r * r * r);
          const double rho = checker_albedo((q.x + 5) / 10, (q.z + 5) / 10);
          for (int k = 0; k < 9; ++k) {
            exact[size_t(k)] += rho * kE / kPi * y[size_t(k)] * domega;
            uniform[size_t(k)] += mean_albedo * kE / kPi * y[size_t(k)] * domega;
          }
        }
      sh_eval(2, 0.0, 1.0, 0.0, y);
      for (int k = 0; k < 9; ++k) {
        exact[size_t(k)] += kE * y[size_t(k)];
        uniform[size_t(k)] += kE * y[size_t(k)];
      }
      bool rejected = false;
      for (int k = 0; k < 9; ++k) {
        const size_t j = pts.slot(i, 0, k, 1);
        const double got = b.result.mean[j], se = b.result.std_error[j];
        worst = std::max(worst, std::abs(got - exact[size_t(k)]) / std::max(se, 1e-300));
        EXPECT_LE(std::abs(got - exact[size_t(k)]), z * se + 1e-5 * exact[0])
            << "probe at (" << p.x << ", " << p.y << ", " << p.z << ") coefficient " << k << ": got " << got << ", exact " << exact[size_t(k)]
            << ", standard error " << se;
        rejected = rejected || std::abs(got - uniform[size_t(k)]) > z * se + 1e-5 * exact[0];
      }
      uniform_rejected += rejected;
    }
    EXPECT_GE(uniform_rejected, use.size() / 2) << "the untextured answer is not told apart";
    std::printf("  %s: %zu probes, worst |z| %.2f (bound %.2f); the uniform ground rejected at %zu\n", kind == EstimatorKind::Local ? "local" : "forward",
                use.size(), worst, z, uniform_rejected);
  }
  fs::remove_all(dir);
}

// The vertex file of a textured bake (sh_ply.h): the SH hold the radiance with the texture white,
// so every lit ground vertex has C_0 = 2 sqrt(pi) Kd E / pi and D = Kd E / pi exactly (a delta
// sun's direct light is exact given its shadow ray; float storage, 1e-5); the faces carry their
// corners' texture coordinates (the OBJ's, u = (x + 5) / 10, v = (z + 5) / 10) and texnumber 0,
// and the header names the image beside the PLY; read back, it is the same.
TEST(Textures, VertexFileHoldsTheTextureFreeDiffuseAndTheFacesCoordinates) {
  const fs::path dir = textures_dir("ply");
  write_grey_png(dir / "checker.png", kTexels, kTexels, checker_code);
  BakeJob job;
  job.scene = write_ground(dir, "checker.png", "0.5 0.6 0.7");
  job.max_edge = 2.5;
  job.lights.suns.push_back({Vec3(0, 1, 0), Vec3(2.0), 0.0});
  job.params = test::bake_params(64, EstimatorKind::Local, 3);
  job.params.batch_paths = 8;  // two gathers per point and batch: the sun's clamped share is exact too (test_lights.cpp)
  job.params.kernel.auto_gathers = false;  // at the fixed 0.25, or the count would be rounded at random
  job.ply_path = (dir / "out.ply").string();
  run_bake(job);
  const ShMesh m = read_sh_ply(job.ply_path);
  EXPECT_EQ(m.meta("sh_function"), kShFunctionTextured);
  ASSERT_EQ(m.texture_files.size(), 1u);
  EXPECT_EQ(m.texture_files[0], "checker.png");
  ASSERT_TRUE(m.textured());
  ASSERT_EQ(m.face_uv.size(), m.faces.size());
  size_t lit = 0;
  const Vec3 kd(0.5, 0.6, 0.7);
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    if (m.normals[v][1] < 0.5 || m.positions[v][1] > 1) continue;  // the unlit underside copies, if any, and the black triangle
    ++lit;
    for (int c = 0; c < 3; ++c) {
      const double d = kd[c] * 2.0 / kPi;
      EXPECT_NEAR(m.diffuse[3 * v + size_t(c)], d, 1e-5 * d) << v;
      EXPECT_NEAR(m.coeff(v, 0, c), 2.0 * std::sqrt(kPi) * d, 1e-5 * d) << v;
    }
  }
  EXPECT_GT(lit, 20u);
  for (size_t f = 0; f < m.faces.size(); ++f) {
    if (m.positions[size_t(m.faces[f][0])][1] > 1) {
      EXPECT_EQ(m.face_texture[f], -1);  // the black triangle's
      continue;
    }
    EXPECT_EQ(m.face_texture[f], 0);
    for (int j = 0; j < 3; ++j) {
      const auto& p = m.positions[size_t(m.faces[f][size_t(j)])];
      EXPECT_NEAR(m.face_uv[f][size_t(2 * j)], (p[0] + 5) / 10, 1e-6);
      EXPECT_NEAR(m.face_uv[f][size_t(2 * j + 1)], (p[2] + 5) / 10, 1e-6);
    }
  }
  // Our standard-library reader for other tools (scripts/shply.py) reads the texture layer too.
  const std::string cmd = "/usr/bin/python3 " + std::string(SHBAKE_SOURCE_DIR) + "/scripts/shply.py " + job.ply_path + " 2>&1";
  std::string out;
  if (FILE* p = popen(cmd.c_str(), "r")) {
    char buf[512];
    while (fgets(buf, sizeof buf, p)) out += buf;
    EXPECT_EQ(pclose(p), 0) << out;
  }
  EXPECT_NE(out.find("1 albedo textures (checker.png), " + std::to_string(m.faces.size() - 1) + " textured faces"), std::string::npos) << out;
  // Deringing into another folder keeps the images found: their names are rebased.
  fs::create_directories(dir / "sub");
  const std::string deringed = (dir / "sub" / "d.ply").string();
  ASSERT_EQ(std::system((std::string(SHBAKE_BINARY) + " dering " + job.ply_path + " " + deringed + " --quiet > /dev/null 2>&1").c_str()), 0);
  EXPECT_EQ(read_sh_ply(deringed).texture_files, std::vector<std::string>{"../checker.png"});
  fs::remove_all(dir);
}

}  // namespace
}  // namespace shbake
