// The per-vertex SH PLY: round trip, atomic writes, refusal of NaN, and clear errors on bad files.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "error.h"
#include "sh.h"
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
  for (int order : {0, 2, 5, 18, 64})
  for (PlyLayout layout : {PlyLayout::Sparse, PlyLayout::Dense}) {
    const ShMesh m = sample_mesh(order);
    const std::string path = temp_path("roundtrip.ply");
    write_sh_ply(path, m, layout);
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
  // Wrong order for its properties (the dense layout names every coefficient in the vertex element).
  write_sh_ply(path, sample_mesh(2), PlyLayout::Dense);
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

namespace {

/// Four vertices whose highest nonzero bands are 0, 1, the order and 0 (with C_0 = 0 too).
ShMesh mixed_band_mesh(int order) {
  ShMesh m = sample_mesh(order);
  const int nk = m.coeff_count();
  const int top[4] = {0, 1, order, 0};
  for (int v = 0; v < 4; ++v)
    for (int k = 0; k < nk; ++k)
      for (int c = 0; c < 3; ++c) {
        float& x = m.coeffs[(size_t(v) * nk + k) * 3 + c];
        if (sh_band(k) > top[v] || v == 3) x = 0.0f;
        else if (sh_band(k) == top[v] && c != 1) x = 0.0f;  // one channel alone makes a band nonzero
      }
  return m;
}

std::string file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

}  // namespace

// The sparse layout (format 2) holds each vertex up to its highest nonzero band: band 0 in the
// vertex element, the rest in one element per band, and reads back as the dense mesh, zeros and all.
TEST(Ply, SparseLayoutStoresEachVertexToItsHighestNonzeroBand) {
  const int order = 4, nk = sh_count(order);
  const ShMesh m = mixed_band_mesh(order);
  EXPECT_EQ(vertex_max_band(m, 0), 0);
  EXPECT_EQ(vertex_max_band(m, 1), 1);
  EXPECT_EQ(vertex_max_band(m, 2), order);
  EXPECT_EQ(vertex_max_band(m, 3), 0);
  const std::string sparse = temp_path("sparse.ply"), dense = temp_path("dense.ply");
  write_sh_ply(sparse, m);
  write_sh_ply(dense, m, PlyLayout::Dense);
  const std::string text = file_text(sparse);
  const std::string header = text.substr(0, text.find("end_header"));
  EXPECT_NE(header.find("comment shbake_format 2\n"), std::string::npos);
  EXPECT_NE(header.find("property uchar sh_max_band\n"), std::string::npos);
  EXPECT_NE(header.find("element sh_order_1 1\nproperty uint vertex\n"), std::string::npos);
  EXPECT_NE(header.find("element sh_order_4 1\nproperty uint vertex\n"), std::string::npos);
  EXPECT_EQ(header.find("element sh_order_2"), std::string::npos);
  EXPECT_EQ(header.find("sh_r_1\n"), header.find("element sh_order_1") + std::string("element sh_order_1 1\nproperty uint vertex\nproperty float ").size());
  EXPECT_NE(file_text(dense).find("comment shbake_format 1\n"), std::string::npos);
  // Bytes: the dense vertex element holds nk x 3 floats per vertex; the sparse one 3 floats and a
  // byte, plus a row of 4 + (sh_count(l) - 1) x 12 bytes for each vertex above band 0.
  const auto sparse_bytes = std::filesystem::file_size(sparse), dense_bytes = std::filesystem::file_size(dense);
  const long body_difference = 4L * ((nk - 1) * 12 - 1) - (4 + 3 * 12) - (4 + (nk - 1) * 12);
  const long header_difference = long(header.size()) - long(file_text(dense).find("end_header"));
  EXPECT_EQ(long(dense_bytes) - long(sparse_bytes), body_difference - header_difference);
  EXPECT_EQ(sh_ply_bytes(m, PlyLayout::Sparse), sparse_bytes);
  EXPECT_EQ(sh_ply_bytes(m, PlyLayout::Dense), dense_bytes);
  {
    // With the texture layer: per-vertex diffuse, per-face coordinates and texture.
    ShMesh t = m;
    t.diffuse.assign(3 * t.vertex_count(), 0.5f);
    t.face_uv.assign(t.faces.size(), {0.f, 0.f, 1.f, 0.f, 0.f, 1.f});
    t.face_texture.assign(t.faces.size(), 0);
    t.texture_files = {"checker.png"};
    for (PlyLayout layout : {PlyLayout::Sparse, PlyLayout::Dense}) {
      write_sh_ply(sparse, t, layout);
      EXPECT_EQ(sh_ply_bytes(t, layout), std::filesystem::file_size(sparse));
    }
    write_sh_ply(sparse, m);
  }
  for (const std::string& path : {sparse, dense}) {
    const ShMesh r = read_sh_ply(path);
    EXPECT_EQ(r.coeffs, m.coeffs) << path;
    EXPECT_EQ(r.positions, m.positions);
    EXPECT_EQ(r.rel_errors, m.rel_errors);
    EXPECT_EQ(r.faces, m.faces);
  }
  std::filesystem::remove(sparse);
  std::filesystem::remove(dense);
}

// Each way a sparse file can be inconsistent gets its own message.
TEST(Ply, BadSparseFilesGiveClearMessages) {
  const std::string path = temp_path("bad-sparse.ply");
  write_sh_ply(path, mixed_band_mesh(4));
  const std::string good = file_text(path);
  auto with = [&](const std::string& from, const std::string& to) {
    std::string t = good;
    const auto at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) t.replace(at, from.size(), to);
    write_text(path, t);
    return error_of(path);
  };
  EXPECT_NE(with("element sh_order_4 1", "element sh_order_5 1").find("expected sh_order_<l> with l from 1"), std::string::npos);
  EXPECT_NE(with("element sh_order_4 1", "element sh_order_x 1").find("expected sh_order_<l>"), std::string::npos);
  EXPECT_NE(with("element sh_order_4 1", "element sh_order_4 2").find("declares 2 rows"), std::string::npos);
  EXPECT_NE(with("element sh_order_1 1\nproperty uint vertex\nproperty float sh_r_1", "element sh_order_1 1\nproperty uint vertex\nproperty float sh_r_9")
                .find("is not a coefficient of bands 1 to 1"), std::string::npos);
  EXPECT_NE(with("element sh_order_1 1\nproperty uint vertex\n", "element sh_order_1 1\nproperty uint vertez\n").find("has no property 'vertex'"),
            std::string::npos);
  EXPECT_NE(with("property uchar sh_max_band\n", "property uchar sh_max_bond\n").find("whose vertices have no sh_max_band"), std::string::npos);
  EXPECT_NE(with("element sh_order_1 1\n", "element vertex 1\n").find("a second element vertex"), std::string::npos);
  {
    // The row of element sh_order_1 names vertex 1; point it at vertex 0 (band 0), then at 9.
    std::string t = good;
    const size_t body = t.find("end_header\n") + 11;
    const size_t vertex_row = 6 * 4 + 3 * 4 + 1 + 4 + 1;
    size_t face_bytes = 2 * (1 + 3 * 4);
    const size_t row1 = body + 4 * vertex_row + face_bytes;
    uint32_t idx = 0;
    std::memcpy(&idx, &t[row1], 4);
    EXPECT_EQ(idx, 1u);
    for (uint32_t bad : {0u, 9u}) {
      std::string u = t;
      std::memcpy(&u[row1], &bad, 4);
      write_text(path, u);
      EXPECT_NE(error_of(path).find(bad == 0 ? "vertex 0 has sh_max_band 0" : "vertex index out of range"), std::string::npos) << bad;
    }
    // A vertex's sh_max_band past the file's order, and one whose row is missing (band 2, no sh_order_2).
    for (uint8_t band : {uint8_t(7), uint8_t(2)}) {
      std::string u = t;
      u[body + vertex_row - 1] = char(band);  // vertex 0's sh_max_band, the last byte of its row
      write_text(path, u);
      EXPECT_NE(error_of(path).find(band == 7 ? "sh_max_band 7" : "vertex 0 has sh_max_band 2 but no row"), std::string::npos) << int(band);
    }
  }
  std::filesystem::remove(path);
}

}  // namespace shbake
