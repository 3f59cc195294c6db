// The per-vertex SH PLY: round trip, atomic writes, refusal of NaN, and clear errors on bad files.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "error.h"
#include "sh_ply.h"

#include <unistd.h>  // getpid: files per test process, so that ctest -j runs do not collide

namespace shbake {

namespace {

std::string temp_path(const std::string& name) { return (std::filesystem::temp_directory_path() / ("shbake-test-" + std::to_string(::getpid()) + "-" + name)).string(); }

ShMesh sample_mesh(int order) {
  ShMesh m;
  m.order = order;
  const int nk = m.coeff_count();
  for (int v = 0; v < 4; ++v) {
    m.positions.push_back({float(v), float(v * v), -1.5f * v});
    m.normals.push_back({0.f, 0.f, 1.f});
    m.kinds.push_back(v == 3 ? 1 : 0);
    m.rel_errors.push_back(0.01f * v);
    for (int k = 0; k < nk; ++k)
      for (int c = 0; c < 3; ++c) m.coeffs.push_back(0.25f * v - 0.01f * k + 0.5f * c);
  }
  m.faces = {{0, 1, 2}, {0, 2, 3}};
  m.metadata = {{"sh_basis", kShBasisSentence}, {"sh_function", "outgoing radiance"}, {"paths", "1234"}, {"scene", "a b c.obj"}};
  return m;
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::string error_of(const std::string& path) {
  try {
    read_sh_ply(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

// Orders 18 and up once collided with the reader's markers for sample_kind and rel_error; 64 is
// the largest order the library evaluates.
TEST(Ply, RoundTripIsExact) {
  for (int order : {0, 2, 5, 18, 64}) {
    const ShMesh m = sample_mesh(order);
    const std::string path = temp_path("roundtrip.ply");
    write_sh_ply(path, m);
    const ShMesh r = read_sh_ply(path);
    EXPECT_EQ(r.order, order);
    EXPECT_EQ(r.positions, m.positions);
    EXPECT_EQ(r.normals, m.normals);
    EXPECT_EQ(r.coeffs, m.coeffs);
    EXPECT_EQ(r.kinds, m.kinds);
    EXPECT_EQ(r.rel_errors, m.rel_errors);
    EXPECT_EQ(r.faces, m.faces);
    EXPECT_EQ(r.meta("paths"), "1234");
    EXPECT_EQ(r.meta("scene"), "a b c.obj");
    EXPECT_EQ(r.meta("sh_basis"), kShBasisSentence);
    std::filesystem::remove(path);
  }
}

TEST(Ply, RefusesNonFiniteValuesAndLeavesNoFile) {
  ShMesh m = sample_mesh(1);
  m.coeffs[5] = std::nanf("");
  const std::string path = temp_path("nan.ply");
  std::filesystem::remove(path);
  EXPECT_THROW(write_sh_ply(path, m), InputError);
  EXPECT_FALSE(std::filesystem::exists(path));
  m.coeffs[5] = 0;
  m.positions[1][0] = INFINITY;
  EXPECT_THROW(write_sh_ply(path, m), InputError);
  EXPECT_FALSE(std::filesystem::exists(path));
  // No temporary file is left behind either.
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::temp_directory_path()))
    EXPECT_EQ(e.path().filename().string().find("shbake-test-" + std::to_string(::getpid()) + "-nan.ply.tmp"), std::string::npos);
}

TEST(Ply, FailedWriteKeepsTheOldFile) {
  const std::string path = temp_path("keep.ply");
  write_sh_ply(path, sample_mesh(1));
  ShMesh bad = sample_mesh(1);
  bad.normals[0][2] = std::nanf("");
  EXPECT_THROW(write_sh_ply(path, bad), InputError);
  EXPECT_EQ(read_sh_ply(path).coeffs, sample_mesh(1).coeffs);
  std::filesystem::remove(path);
}

// Faces index the vertices: a file without the vertex element, or with the faces first, is refused
// by name (once, the first was read as an empty mesh and the second said "vertex index out of range").
TEST(Ply, FacesNeedTheVertexElementBeforeThem) {
  const std::string path = temp_path("faces-only.ply");
  const std::string head = "ply\nformat binary_little_endian 1.0\ncomment sh_order 0\n";
  const std::string face_element = "element face 0\nproperty list uchar int vertex_indices\n";
  write_text(path, head + face_element + "end_header\n");
  EXPECT_NE(error_of(path).find("faces-only.ply: no 'element vertex' in the header"), std::string::npos) << error_of(path);

  // Faces first, then three vertices; a reader that reads in header order has no vertices yet.
  std::string vertex_props;
  for (const char* p : {"x", "y", "z", "nx", "ny", "nz", "sh_r_0", "sh_g_0", "sh_b_0"}) vertex_props += std::string("property float ") + p + "\n";
  const std::string vertex_element = "element vertex 3\n" + vertex_props;
  std::string body(1, char(3));
  for (int32_t i : {0, 1, 2}) body.append(reinterpret_cast<const char*>(&i), 4);
  for (int v = 0; v < 3; ++v)
    for (float x : {float(v), 0.f, 0.f, 0.f, 0.f, 1.f, 1.f, 1.f, 1.f}) body.append(reinterpret_cast<const char*>(&x), 4);
  write_text(path, head + "element face 1\nproperty list uchar int vertex_indices\n" + vertex_element + "end_header\n" + body);
  EXPECT_NE(error_of(path).find("faces-only.ply:4: element face comes before element vertex"), std::string::npos) << error_of(path);

  // The same elements in the usual order read, and so does a file of no faces and no vertices.
  std::string ordered_body = body.substr(13) + body.substr(0, 13);
  write_text(path, head + vertex_element + "element face 1\nproperty list uchar int vertex_indices\nend_header\n" + ordered_body);
  EXPECT_EQ(read_sh_ply(path).faces.size(), 1u);
  write_text(path, head + "element vertex 0\n" + vertex_props + face_element + "end_header\n");
  EXPECT_EQ(read_sh_ply(path).vertex_count(), 0u);
  std::filesystem::remove(path);
}

TEST(Ply, BadFilesGiveClearMessages) {
  const std::string path = temp_path("bad.ply");
  EXPECT_NE(error_of(temp_path("does-not-exist.ply")).find("cannot open"), std::string::npos);
  write_text(path, "solid cube\n");
  EXPECT_NE(error_of(path).find("not a PLY file"), std::string::npos);
  write_text(path, "ply\nformat ascii 1.0\nelement vertex 0\nend_header\n");
  EXPECT_NE(error_of(path).find("binary_little_endian"), std::string::npos);
  // A plain mesh (no SH): the message says so.
  write_text(path, "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n");
  EXPECT_NE(error_of(path).find("sh_order"), std::string::npos);
  // Truncated data.
  write_sh_ply(path, sample_mesh(2));
  const auto size = std::filesystem::file_size(path);
  std::filesystem::resize_file(path, size - 40);
  EXPECT_NE(error_of(path).find("truncated"), std::string::npos);
  // Wrong order for its properties.
  {
    std::ifstream in(path, std::ios::binary);
    std::string all((std::istreambuf_iterator<char>(in)), {});
    const auto at = all.find("sh_order 2");
    all.replace(at, 10, "sh_order 1");
    write_text(path, all);
  }
  EXPECT_NE(error_of(path).find("does not fit sh_order"), std::string::npos);
  std::filesystem::remove(path);
}

}  // namespace shbake
