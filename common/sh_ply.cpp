// Binary PLY reader and writer for per-vertex SH coefficients. See sh_ply.h for the layout.
#include "sh_ply.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "atomic_file.h"
#include "error.h"
#include "sh.h"

namespace shbake {

std::string ShMesh::meta(const std::string& key, const std::string& fallback) const {
  for (const auto& [k, v] : metadata)
    if (k == key) return v;
  return fallback;
}

namespace {

template <typename T>
void put(std::ostream& out, T value) {
  static_assert(std::endian::native == std::endian::little, "PLY writer assumes a little-endian host");
  out.write(reinterpret_cast<const char*>(&value), sizeof(T));
}

void check_finite(const std::string& path, const char* what, size_t index, float v) {
  if (!std::isfinite(v))
    throw InputError(path, "refusing to write a non-finite " + std::string(what) + " at vertex " + std::to_string(index));
}

}  // namespace


int vertex_max_band(const ShMesh& mesh, size_t v) {
  return highest_nonzero_band(&mesh.coeffs[v * size_t(mesh.coeff_count()) * 3], mesh.coeff_count());
}

namespace {

/// The vertices of each band l >= 1 (by their highest nonzero band): the sparse layout's rows.
std::vector<std::vector<uint32_t>> band_rows(const ShMesh& mesh) {
  std::vector<std::vector<uint32_t>> rows(size_t(mesh.order) + 1);
  for (size_t v = 0; v < mesh.vertex_count(); ++v)
    if (const int l = vertex_max_band(mesh, v); l > 0) rows[size_t(l)].push_back(uint32_t(v));
  return rows;
}

/// The header of either layout, end_header included.
std::string ply_header(const ShMesh& mesh, bool sparse, const std::vector<std::vector<uint32_t>>& rows) {
  std::ostringstream out;
  const size_t nv = mesh.vertex_count(), nk = mesh.coeff_count(), stored_k = sparse ? 1 : nk;
  const bool textured = mesh.textured();
  out << "ply\nformat binary_little_endian 1.0\n";
  out << "comment shbake_format " << (sparse ? kShPlyVersion : kShPlyDenseVersion) << "\n";
  out << "comment sh_order " << mesh.order << "\n";
  for (const auto& [k, v] : mesh.metadata) {
    std::string value = v;
    for (char& ch : value)
      if (ch == '\n' || ch == '\r') ch = ' ';
    out << "comment " << k << " " << value << "\n";
  }
  if (textured)
    for (std::string t : mesh.texture_files) {
      for (char& ch : t)
        if (ch == '\n' || ch == '\r') ch = ' ';
      out << "comment TextureFile " << t << "\n";
    }
  out << "element vertex " << nv << "\n";
  for (const char* p : {"x", "y", "z", "nx", "ny", "nz"}) out << "property float " << p << "\n";
  auto sh_properties = [&](size_t from, size_t to) {
    for (size_t k = from; k < to; ++k)
      for (const char* c : {"r", "g", "b"}) out << "property float sh_" << c << "_" << k << "\n";
  };
  sh_properties(0, stored_k);
  out << "property uchar sample_kind\nproperty float rel_error\n";
  if (sparse) out << "property uchar sh_max_band\n";
  if (textured) out << "property float diffuse_r\nproperty float diffuse_g\nproperty float diffuse_b\n";
  out << "element face " << mesh.faces.size() << "\n";
  out << "property list uchar int vertex_indices\n";
  if (textured) out << "property list uchar float texcoord\nproperty int texnumber\n";
  for (int l = 1; l <= mesh.order && sparse; ++l) {
    if (rows[size_t(l)].empty()) continue;
    out << "element sh_order_" << l << " " << rows[size_t(l)].size() << "\nproperty uint vertex\n";
    sh_properties(1, size_t(sh_count(l)));
  }
  out << "end_header\n";
  return out.str();
}

}  // namespace

uint64_t sh_ply_bytes(const ShMesh& mesh, PlyLayout layout) {
  const bool sparse = layout == PlyLayout::Sparse, textured = mesh.textured();
  const auto rows = sparse ? band_rows(mesh) : std::vector<std::vector<uint32_t>>(size_t(mesh.order) + 1);
  const uint64_t nk = uint64_t(mesh.coeff_count()), stored_k = sparse ? 1 : nk;
  uint64_t bytes = ply_header(mesh, sparse, rows).size();
  bytes += mesh.vertex_count() * (6 * 4 + stored_k * 12 + 1 + 4 + (sparse ? 1 : 0) + (textured ? 12 : 0));
  bytes += mesh.faces.size() * (1 + 3 * 4 + (textured ? 1 + 6 * 4 + 4 : 0));
  for (size_t l = 1; l < rows.size(); ++l) bytes += rows[l].size() * (4 + (uint64_t(sh_count(int(l))) - 1) * 12);
  return bytes;
}

void write_sh_ply(const std::string& path, const ShMesh& mesh, PlyLayout layout) {
  const size_t nv = mesh.vertex_count(), nk = mesh.coeff_count();
  if (mesh.normals.size() != nv || mesh.coeffs.size() != nv * nk * 3 || mesh.kinds.size() != nv || mesh.rel_errors.size() != nv)
    throw std::logic_error("write_sh_ply: inconsistent array sizes");
  for (size_t v = 0; v < nv; ++v) {
    for (int i = 0; i < 3; ++i) {
      check_finite(path, "position", v, mesh.positions[v][i]);
      check_finite(path, "normal", v, mesh.normals[v][i]);
    }
    for (size_t j = 0; j < nk * 3; ++j) check_finite(path, "SH coefficient", v, mesh.coeffs[v * nk * 3 + j]);
    check_finite(path, "error estimate", v, mesh.rel_errors[v]);
  }
  for (const auto& f : mesh.faces)
    for (int32_t i : f)
      if (i < 0 || static_cast<size_t>(i) >= nv) throw std::logic_error("write_sh_ply: face index out of range");
  const bool textured = mesh.textured();
  if (textured) {
    if (mesh.diffuse.size() != 3 * nv || mesh.face_uv.size() != mesh.faces.size() || mesh.face_texture.size() != mesh.faces.size())
      throw std::logic_error("write_sh_ply: inconsistent texture array sizes");
    for (size_t v = 0; v < nv; ++v)
      for (int c = 0; c < 3; ++c) check_finite(path, "diffuse radiance", v, mesh.diffuse[3 * v + size_t(c)]);
    for (int32_t t : mesh.face_texture)
      if (t < -1 || t >= int32_t(mesh.texture_files.size())) throw std::logic_error("write_sh_ply: texnumber out of range");
  }

  const bool sparse = layout == PlyLayout::Sparse;
  // The sparse layout: each vertex's highest nonzero band, and the vertices of each band l >= 1.
  const auto rows = sparse ? band_rows(mesh) : std::vector<std::vector<uint32_t>>(size_t(mesh.order) + 1);
  std::vector<uint8_t> max_band(sparse ? nv : 0);
  for (size_t l = 1; l < rows.size(); ++l)
    for (uint32_t v : rows[l]) max_band[v] = uint8_t(l);
  const size_t stored_k = sparse ? 1 : nk;  // coefficients in the vertex element

  AtomicFile file(path);
  std::ostream& out = file.stream();
  out << ply_header(mesh, sparse, rows);
  for (size_t v = 0; v < nv; ++v) {
    for (int i = 0; i < 3; ++i) put(out, mesh.positions[v][i]);
    for (int i = 0; i < 3; ++i) put(out, mesh.normals[v][i]);
    out.write(reinterpret_cast<const char*>(&mesh.coeffs[v * nk * 3]), static_cast<std::streamsize>(stored_k * 3 * sizeof(float)));
    put(out, static_cast<uint8_t>(mesh.kinds[v]));
    put(out, mesh.rel_errors[v]);
    if (sparse) put(out, max_band[v]);
    if (textured)
      for (int c = 0; c < 3; ++c) put(out, mesh.diffuse[3 * v + size_t(c)]);
  }
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    put(out, uint8_t(3));
    for (int32_t i : mesh.faces[f]) put(out, i);
    if (textured) {
      put(out, uint8_t(6));
      for (float x : mesh.face_uv[f]) put(out, std::isfinite(x) ? x : 0.0f);  // NaN corners (no coordinates) read texel (0, 0)
      put(out, mesh.face_texture[f]);
    }
  }
  for (int l = 1; l <= mesh.order && sparse; ++l)
    for (uint32_t v : rows[size_t(l)]) {
      put(out, v);
      out.write(reinterpret_cast<const char*>(&mesh.coeffs[(v * nk + 1) * 3]), static_cast<std::streamsize>((size_t(sh_count(l)) - 1) * 3 * sizeof(float)));
    }
  file.commit();
}

namespace {

enum class PlyType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

PlyType parse_type(const std::string& path, long line, const std::string& t) {
  if (t == "char" || t == "int8") return PlyType::Int8;
  if (t == "uchar" || t == "uint8") return PlyType::UInt8;
  if (t == "short" || t == "int16") return PlyType::Int16;
  if (t == "ushort" || t == "uint16") return PlyType::UInt16;
  if (t == "int" || t == "int32") return PlyType::Int32;
  if (t == "uint" || t == "uint32") return PlyType::UInt32;
  if (t == "float" || t == "float32") return PlyType::Float32;
  if (t == "double" || t == "float64") return PlyType::Float64;
  throw InputError(path, line, "unknown PLY property type '" + t + "'");
}

size_t type_size(PlyType t) {
  switch (t) {
    case PlyType::Int8: case PlyType::UInt8: return 1;
    case PlyType::Int16: case PlyType::UInt16: return 2;
    case PlyType::Int32: case PlyType::UInt32: case PlyType::Float32: return 4;
    case PlyType::Float64: return 8;
  }
  return 0;
}

double decode(PlyType t, const char* p) {
  switch (t) {
    case PlyType::Int8: { int8_t v; std::memcpy(&v, p, 1); return v; }
    case PlyType::UInt8: { uint8_t v; std::memcpy(&v, p, 1); return v; }
    case PlyType::Int16: { int16_t v; std::memcpy(&v, p, 2); return v; }
    case PlyType::UInt16: { uint16_t v; std::memcpy(&v, p, 2); return v; }
    case PlyType::Int32: { int32_t v; std::memcpy(&v, p, 4); return v; }
    case PlyType::UInt32: { uint32_t v; std::memcpy(&v, p, 4); return v; }
    case PlyType::Float32: { float v; std::memcpy(&v, p, 4); return v; }
    case PlyType::Float64: { double v; std::memcpy(&v, p, 8); return v; }
  }
  return 0;
}

struct Property {
  std::string name;
  PlyType type = PlyType::Float32;
  bool is_list = false;
  PlyType count_type = PlyType::UInt8;
};

struct Element {
  std::string name;
  size_t count = 0;
  std::vector<Property> props;
  long line = 0;  // of its header line, for messages
};

/// Reads one file: the header first (elements, properties, order, comments), then the body in
/// header order. Every check throws InputError naming the file.
class PlyReader {
 public:
  explicit PlyReader(const std::string& path) : path_(path), in_(path, std::ios::binary) {}

  ShMesh read() {
    if (!in_) throw InputError(path_, "cannot open file");
    if (!next_line() || line_ != "ply") throw InputError(path_, 1, "not a PLY file (expected 'ply' on the first line)");
    mesh_.order = -1;
    read_header();
    check_header();
    for (const Element& e : elements_) {
      if (e.name == "vertex")
        read_vertices(e);
      else if (e.name == "face")
        read_faces(e);
      else if (band_of_element(e) > 0)
        read_band_rows(e, band_of_element(e));
      else
        skip_element(e);
    }
    check_band_rows_complete();
    return std::move(mesh_);
  }

 private:
  // Destination of each vertex property: 0..5 position and normal, 6 + 3k + c the SH, and two
  // negative markers that no SH slot can reach (the highest order, kMaxShOrder, has 12,681 SH
  // slots); kUnusedSlot for a property we do not keep.
  static constexpr int kUnusedSlot = -1, kKindSlot = -2, kRelErrorSlot = -3, kMaxBandSlot = -7,
                       kDiffuseSlot = -4;  // -4, -5, -6: diffuse_r, _g, _b

  /// The next header line, without a trailing CR; false at the end of the file.
  bool next_line() {
    if (!std::getline(in_, line_)) return false;
    ++line_no_;
    if (!line_.empty() && line_.back() == '\r') line_.pop_back();
    return true;
  }

  /// Reads the header lines up to end_header.
  void read_header() {
    while (true) {
      if (!next_line()) throw InputError(path_, line_no_, "header ends before 'end_header'");
      std::istringstream ls(line_);
      std::string word;
      ls >> word;
      if (word == "end_header") break;
      if (word == "format") {
        std::string fmt;
        ls >> fmt;
        if (fmt != "binary_little_endian")
          throw InputError(path_, line_no_, "format '" + fmt + "' is not supported (expected binary_little_endian)");
        format_ok_ = true;
      } else if (word == "comment") {
        read_comment(ls);
      } else if (word == "element") {
        read_element(ls);
      } else if (word == "property") {
        read_property(ls);
      } else if (word != "obj_info") {
        throw InputError(path_, line_no_, "unexpected header line '" + line_ + "'");
      }
    }
  }

  /// A comment line: sh_order sets the order, shbake_format is dropped, any other is metadata.
  void read_comment(std::istringstream& ls) {
    std::string key, value;
    ls >> key;
    std::getline(ls, value);
    if (!value.empty() && value.front() == ' ') value.erase(0, 1);
    if (key == "sh_order") {
      try {
        mesh_.order = std::stoi(value);
      } catch (...) {
        throw InputError(path_, line_no_, "sh_order is not an integer");
      }
      if (mesh_.order < 0 || mesh_.order > kMaxShOrder)
        throw InputError(path_, line_no_, "sh_order out of range 0.." + std::to_string(kMaxShOrder));
    } else if (key == "TextureFile") {
      mesh_.texture_files.push_back(value);
    } else if (key != "shbake_format") {
      mesh_.metadata.emplace_back(key, value);
    }
  }

  /// An element line: its name and count.
  void read_element(std::istringstream& ls) {
    Element e;
    long long count = -1;
    ls >> e.name >> count;
    if (!ls || count < 0) throw InputError(path_, line_no_, "malformed element line");
    e.count = static_cast<size_t>(count);
    e.line = line_no_;
    elements_.push_back(e);
  }

  /// A property line, scalar or list, added to the last element.
  void read_property(std::istringstream& ls) {
    if (elements_.empty()) throw InputError(path_, line_no_, "property before any element");
    Property p;
    std::string t;
    ls >> t;
    if (t == "list") {
      std::string ct, it;
      ls >> ct >> it >> p.name;
      p.is_list = true;
      p.count_type = parse_type(path_, line_no_, ct);
      p.type = parse_type(path_, line_no_, it);
    } else {
      p.type = parse_type(path_, line_no_, t);
      ls >> p.name;
    }
    if (p.name.empty()) throw InputError(path_, line_no_, "property without a name");
    elements_.back().props.push_back(p);
  }

  /// What the whole header must have: a format, an sh_order, and the vertices before the faces.
  void check_header() const {
    if (!format_ok_) throw InputError(path_, "PLY header has no format line");
    if (mesh_.order < 0) throw InputError(path_, "not an SH file: no 'comment sh_order' in the header (a plain mesh?)");
    // The body is read in header order and faces are checked against the vertices read so far: without
    // a vertex element a file of faces was read as an empty mesh (or its faces called out of range),
    // and faces declared first were all out of range. Say what is wrong instead.
    const auto vertex_element =
        std::find_if(elements_.begin(), elements_.end(), [](const Element& e) { return e.name == "vertex"; });
    if (vertex_element == elements_.end())
      throw InputError(path_, "no 'element vertex' in the header (expected element vertex, then element face)");
    for (auto e = std::next(vertex_element); e != elements_.end(); ++e)
      if (e->name == "vertex") throw InputError(path_, e->line, "a second element vertex (expected one)");
    for (auto e = elements_.begin(); e != vertex_element; ++e) {
      if (e->name == "face") throw InputError(path_, e->line, "element face comes before element vertex (expected the vertices first)");
      if (band_of_element(*e) > 0) throw InputError(path_, e->line, "element " + e->name + " comes before element vertex (expected the vertices first)");
    }
  }

  /// l for an element named sh_order_<l> (the sparse layout's rows of band l), 0 for any other name.
  /// A name sh_order_<l> with l not in 1..sh_order is an error, not an element to skip.
  int band_of_element(const Element& e) const {
    const std::string prefix = "sh_order_";
    if (e.name.rfind(prefix, 0) != 0) return 0;
    const std::string digits = e.name.substr(prefix.size());
    const bool numeric = !digits.empty() && digits.size() <= 3 && std::all_of(digits.begin(), digits.end(), [](char ch) { return ch >= '0' && ch <= '9'; });
    const int l = numeric ? std::stoi(digits) : -1;
    if (l < 1 || l > mesh_.order)
      throw InputError(path_, e.line, "element " + e.name + ": expected sh_order_<l> with l from 1 to the file's sh_order " + std::to_string(mesh_.order));
    return l;
  }

  /// Maps each vertex property to its destination slot and adds up the bytes of a vertex in `row`.
  std::vector<int> vertex_slots(const Element& e, size_t& row) const {
    const int nk = mesh_.coeff_count();
    std::vector<int> slot(e.props.size(), kUnusedSlot);
    row = 0;
    for (size_t i = 0; i < e.props.size(); ++i) {
      const Property& p = e.props[i];
      if (p.is_list) throw InputError(path_, "vertex property '" + p.name + "' is a list");
      row += type_size(p.type);
      static const char* base[] = {"x", "y", "z", "nx", "ny", "nz"};
      for (int j = 0; j < 6; ++j)
        if (p.name == base[j]) slot[i] = j;
      if (p.name == "sample_kind") slot[i] = kKindSlot;
      if (p.name == "rel_error") slot[i] = kRelErrorSlot;
      if (p.name == "sh_max_band") slot[i] = kMaxBandSlot;
      if (p.name == "diffuse_r") slot[i] = kDiffuseSlot;
      if (p.name == "diffuse_g") slot[i] = kDiffuseSlot - 1;
      if (p.name == "diffuse_b") slot[i] = kDiffuseSlot - 2;
      for (int c = 0; c < 3; ++c) {
        const std::string prefix = std::string("sh_") + "rgb"[c] + "_";
        if (p.name.rfind(prefix, 0) == 0) {
          int k = -1;
          try {
            k = std::stoi(p.name.substr(prefix.size()));
          } catch (...) {
          }
          if (k < 0 || k >= nk)
            throw InputError(path_, "property '" + p.name + "' does not fit sh_order " + std::to_string(mesh_.order));
          slot[i] = 6 + 3 * k + c;
        }
      }
    }
    return slot;
  }

  /// Every position, normal and SH slot must have a property; in the sparse layout (a vertex
  /// property sh_max_band) the vertex element needs band 0 only, the rows of sh_order_<l> the rest.
  void check_slots_filled(const std::vector<int>& slot) const {
    const bool sparse = std::find(slot.begin(), slot.end(), kMaxBandSlot) != slot.end();
    std::vector<bool> seen(6 + 3 * (sparse ? 1 : mesh_.coeff_count()), false);
    for (int s : slot)
      if (s >= 0 && size_t(s) < seen.size()) seen[size_t(s)] = true;
    const bool rows = std::any_of(elements_.begin(), elements_.end(), [](const Element& e) { return e.name.rfind("sh_order_", 0) == 0; });
    for (size_t s = 0; s < seen.size(); ++s)
      if (!seen[s] && s >= 6 && rows && !sparse)
        throw InputError(path_, "element sh_order_<l> rows in a file whose vertices have no sh_max_band property (expected uchar sh_max_band)");
      else if (!seen[s])
        throw InputError(path_, s < 6 ? "vertex lacks position or normal properties"
                                      : "vertex lacks SH property for coefficient " + std::to_string((s - 6) / 3) +
                                            " (a PLY of plain mesh, or the wrong sh_order?)");
  }

  /// Checks the declared count against the bytes that are there before allocating for it: a
  /// corrupt or hostile count (4e9 vertices) would otherwise ask for tens of gigabytes.
  void check_element_bytes(const Element& e, size_t row) {
    const auto here = in_.tellg();
    in_.seekg(0, std::ios::end);
    const auto end = in_.tellg();
    in_.seekg(here);
    const double available = here >= 0 && end >= here ? double(end - here) : 0.0;
    if (double(e.count) * double(row) > available)
      throw InputError(path_, "element " + e.name + " declares " + std::to_string(e.count) + (e.name == "vertex" ? " vertices of " : " rows of ") + std::to_string(row) +
                                  " bytes, but only " + std::to_string(static_cast<long long>(available)) +
                                  " bytes follow the header (truncated file or wrong count)");
  }

  /// Reads the vertex element into the mesh's arrays.
  void read_vertices(const Element& e) {
    size_t row = 0;
    const std::vector<int> slot = vertex_slots(e, row);
    check_slots_filled(slot);
    check_element_bytes(e, row);
    const int nk = mesh_.coeff_count();
    mesh_.positions.resize(e.count);
    mesh_.normals.resize(e.count);
    mesh_.coeffs.assign(e.count * nk * 3, 0.0f);
    mesh_.kinds.assign(e.count, 0);
    mesh_.rel_errors.assign(e.count, 0.0f);
    if (std::find(slot.begin(), slot.end(), kDiffuseSlot) != slot.end()) mesh_.diffuse.assign(3 * e.count, 0.0f);
    max_band_.clear();
    row_seen_.clear();
    mesh_.layout = PlyLayout::Dense;
    if (std::find(slot.begin(), slot.end(), kMaxBandSlot) != slot.end()) {
      max_band_.assign(e.count, 0);
      row_seen_.assign(e.count, 0);
      mesh_.layout = PlyLayout::Sparse;
    }
    std::vector<char> buf(row);
    for (size_t v = 0; v < e.count; ++v) {
      if (!in_.read(buf.data(), static_cast<std::streamsize>(row)))
        throw InputError(path_, "file truncated in vertex " + std::to_string(v) + " of " + std::to_string(e.count));
      size_t off = 0;
      for (size_t i = 0; i < e.props.size(); ++i) {
        const double val = decode(e.props[i].type, buf.data() + off);
        off += type_size(e.props[i].type);
        if (slot[i] == kUnusedSlot) continue;
        if (!std::isfinite(val))
          throw InputError(path_, "vertex " + std::to_string(v) + ": property '" + e.props[i].name + "' is not finite");
        store_vertex_value(v, slot[i], val);
      }
    }
  }

  /// Puts one finite property value of vertex v into its slot.
  void store_vertex_value(size_t v, int s, double val) {
    if (s == kKindSlot) {
      if (!(val == 0 || val == 1 || val == 2)) {
        std::ostringstream msg;
        msg << "vertex " << v << ": sample_kind " << val << " (expected 0 outgoing, 1 mirror or 2 probe)";
        throw InputError(path_, msg.str());
      }
      mesh_.kinds[v] = static_cast<uint8_t>(val);
    } else if (s == kRelErrorSlot) {
      mesh_.rel_errors[v] = static_cast<float>(val);
    } else if (s == kMaxBandSlot) {
      if (!(val >= 0 && val <= mesh_.order && val == std::floor(val)))
        throw InputError(path_, "vertex " + std::to_string(v) + ": sh_max_band " + std::to_string(val) + " (expected an integer from 0 to sh_order " +
                                    std::to_string(mesh_.order) + ")");
      max_band_[v] = static_cast<uint8_t>(val);
    } else if (s <= kDiffuseSlot) {
      if (!mesh_.diffuse.empty()) mesh_.diffuse[3 * v + size_t(kDiffuseSlot - s)] = static_cast<float>(val);
    } else if (s < 3) {
      mesh_.positions[v][s] = static_cast<float>(val);
    } else if (s < 6) {
      mesh_.normals[v][s - 3] = static_cast<float>(val);
    } else {
      mesh_.coeffs[v * mesh_.coeff_count() * 3 + (s - 6)] = static_cast<float>(val);
    }
  }

  /// Reads the face element: polygons of vertex_indices (or vertex_index) become a fan of
  /// triangles, with their texcoord and texnumber where the file has them (MeshLab's names);
  /// other properties are read past.
  void read_faces(const Element& e) {
    const bool has_uv = std::any_of(e.props.begin(), e.props.end(), [](const Property& p) { return p.is_list && p.name == "texcoord"; });
    for (size_t f = 0; f < e.count; ++f) {
      std::vector<double> idx, uv;
      double texnumber = -1;
      for (const Property& p : e.props) {
        if (!p.is_list) {
          char tmp[8];
          if (!in_.read(tmp, static_cast<std::streamsize>(type_size(p.type)))) throw InputError(path_, "file truncated in faces");
          if (p.name == "texnumber") texnumber = decode(p.type, tmp);
          continue;
        }
        std::vector<double> values = read_face_list(f, p);
        if (p.name == "vertex_indices" || p.name == "vertex_index") idx = std::move(values);
        if (p.name == "texcoord") uv = std::move(values);
      }
      const long n = static_cast<long>(idx.size());
      for (long j = 0; j < n; ++j)
        if (!(idx[j] >= 0) || idx[j] >= double(mesh_.positions.size()))
          throw InputError(path_, "face " + std::to_string(f) + " has a vertex index out of range");
      if (has_uv && uv.size() != 2 * idx.size())
        throw InputError(path_, "face " + std::to_string(f) + ": texcoord holds " + std::to_string(uv.size()) + " numbers for " +
                                    std::to_string(n) + " corners (expected two per corner)");
      if (has_uv && !(texnumber >= -1 && texnumber < double(mesh_.texture_files.size())))
        throw InputError(path_, "face " + std::to_string(f) + ": texnumber " + std::to_string(static_cast<long long>(texnumber)) + " names no TextureFile (" +
                                    std::to_string(mesh_.texture_files.size()) + " in the header)");
      for (long j = 1; j + 1 < n; ++j) {
        mesh_.faces.push_back({int32_t(idx[0]), int32_t(idx[j]), int32_t(idx[j + 1])});
        if (!has_uv) continue;
        std::array<float, 6> t{};
        const long corner[3] = {0, j, j + 1};
        for (int c = 0; c < 3; ++c) {
          t[size_t(2 * c)] = float(uv[size_t(2 * corner[c])]);
          t[size_t(2 * c + 1)] = float(uv[size_t(2 * corner[c] + 1)]);
          if (!std::isfinite(t[size_t(2 * c)]) || !std::isfinite(t[size_t(2 * c + 1)])) throw InputError(path_, "face " + std::to_string(f) + ": texcoord is not finite");
        }
        mesh_.face_uv.push_back(t);
        mesh_.face_texture.push_back(int32_t(texnumber));
      }
    }
    if (!mesh_.face_uv.empty() && mesh_.diffuse.empty()) mesh_.diffuse.assign(3 * mesh_.positions.size(), 0.0f);
  }

  /// One list property of face f: its count, then that many values.
  std::vector<double> read_face_list(size_t f, const Property& p) {
    char tmp[8];
    if (!in_.read(tmp, static_cast<std::streamsize>(type_size(p.count_type)))) throw InputError(path_, "file truncated in faces");
    const double count = decode(p.count_type, tmp);
    // A face of more than 1000 corners (2000 texture coordinates) is not a mesh we wrote; a negative count is corrupt.
    const bool corners = p.name == "vertex_indices" || p.name == "vertex_index";
    if (!(count >= 0 && count <= (corners ? 1000 : 2000)))
      throw InputError(path_, "face " + std::to_string(f) + " has " + std::to_string(static_cast<long long>(count)) +
                                  (corners ? " corners (expected 0 to 1000)" : " entries in its list '" + p.name + "' (expected 0 to 2000)"));
    const long n = static_cast<long>(count);
    std::vector<double> values(static_cast<size_t>(n), 0.0);
    for (long j = 0; j < n; ++j) {
      if (!in_.read(tmp, static_cast<std::streamsize>(type_size(p.type)))) throw InputError(path_, "file truncated in faces");
      values[size_t(j)] = decode(p.type, tmp);
    }
    return values;
  }

  /// Reads the rows of element sh_order_<l>: each names a vertex whose sh_max_band is l and holds
  /// its coefficients 1 .. (l + 1)^2 - 1.
  void read_band_rows(const Element& e, int l) {
    if (max_band_.empty())
      throw InputError(path_, e.line, "element " + e.name + " in a file whose vertices have no sh_max_band property");
    const int nk = sh_count(l);
    std::vector<int> slot(e.props.size(), kUnusedSlot);
    std::vector<bool> seen(size_t(3 * nk), false);
    size_t row = 0;
    int vertex_prop = -1;
    for (size_t i = 0; i < e.props.size(); ++i) {
      const Property& p = e.props[i];
      if (p.is_list) throw InputError(path_, e.line, "element " + e.name + ": property '" + p.name + "' is a list");
      row += type_size(p.type);
      if (p.name == "vertex") vertex_prop = int(i);
      for (int c = 0; c < 3; ++c) {
        const std::string prefix = std::string("sh_") + "rgb"[c] + "_";
        if (p.name.rfind(prefix, 0) != 0) continue;
        int k = -1;
        try {
          k = std::stoi(p.name.substr(prefix.size()));
        } catch (...) {
        }
        if (k < 1 || k >= nk)
          throw InputError(path_, e.line, "element " + e.name + ": property '" + p.name + "' is not a coefficient of bands 1 to " + std::to_string(l));
        slot[i] = 3 * k + c;
        seen[size_t(3 * k + c)] = true;
      }
    }
    if (vertex_prop < 0) throw InputError(path_, e.line, "element " + e.name + " has no property 'vertex'");
    for (int j = 3; j < 3 * nk; ++j)
      if (!seen[size_t(j)])
        throw InputError(path_, e.line, "element " + e.name + " lacks coefficient " + std::to_string(j / 3) + " (expected sh_r_k sh_g_k sh_b_k for k = 1 to " +
                                            std::to_string(nk - 1) + ")");
    check_element_bytes(e, row);
    std::vector<char> buf(row);
    std::vector<double> values(e.props.size());
    for (size_t r = 0; r < e.count; ++r) {
      if (!in_.read(buf.data(), static_cast<std::streamsize>(row)))
        throw InputError(path_, "file truncated in row " + std::to_string(r) + " of element " + e.name);
      size_t off = 0;
      for (size_t i = 0; i < e.props.size(); ++i) {
        values[i] = decode(e.props[i].type, buf.data() + off);
        off += type_size(e.props[i].type);
      }
      const double vd = values[size_t(vertex_prop)];
      if (!(vd >= 0 && vd < double(max_band_.size()) && vd == std::floor(vd)))
        throw InputError(path_, "element " + e.name + " row " + std::to_string(r) + ": vertex index out of range or not an integer");
      const size_t v = size_t(vd);
      if (max_band_[v] != l)
        throw InputError(path_, "element " + e.name + " row " + std::to_string(r) + ": vertex " + std::to_string(v) + " has sh_max_band " +
                                    std::to_string(int(max_band_[v])));
      if (row_seen_[v]) throw InputError(path_, "element " + e.name + " row " + std::to_string(r) + ": vertex " + std::to_string(v) + " is listed twice");
      row_seen_[v] = 1;
      for (size_t i = 0; i < e.props.size(); ++i) {
        if (slot[i] == kUnusedSlot) continue;
        if (!std::isfinite(values[i]))
          throw InputError(path_, "element " + e.name + " row " + std::to_string(r) + ": property '" + e.props[i].name + "' is not finite");
        mesh_.coeffs[v * size_t(mesh_.coeff_count()) * 3 + size_t(slot[i])] = static_cast<float>(values[i]);
      }
    }
  }

  /// In the sparse layout, every vertex above band 0 must have had its row.
  void check_band_rows_complete() const {
    for (size_t v = 0; v < max_band_.size(); ++v)
      if (max_band_[v] > 0 && !row_seen_[v])
        throw InputError(path_, "vertex " + std::to_string(v) + " has sh_max_band " + std::to_string(int(max_band_[v])) + " but no row in element sh_order_" +
                                    std::to_string(int(max_band_[v])));
  }

  /// Skips an element we do not use.
  void skip_element(const Element& e) {
    for (size_t r = 0; r < e.count; ++r)
      for (const Property& p : e.props) {
        char tmp[8];
        if (!p.is_list) {
          if (!in_.read(tmp, static_cast<std::streamsize>(type_size(p.type)))) throw InputError(path_, "file truncated in element '" + e.name + "'");
        } else {
          if (!in_.read(tmp, static_cast<std::streamsize>(type_size(p.count_type)))) throw InputError(path_, "file truncated");
          const double n = decode(p.count_type, tmp);
          if (!(n >= 0)) throw InputError(path_, "negative list length in element '" + e.name + "'");
          in_.ignore(static_cast<std::streamsize>(n * double(type_size(p.type))));
        }
      }
  }

  const std::string& path_;
  std::ifstream in_;
  std::string line_;
  long line_no_ = 0;
  ShMesh mesh_;
  std::vector<uint8_t> max_band_, row_seen_;  // sparse layout only: per vertex
  std::vector<Element> elements_;
  bool format_ok_ = false;
};

}  // namespace

ShMesh read_sh_ply(const std::string& path) { return PlyReader(path).read(); }

}  // namespace shbake
