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

void write_sh_ply(const std::string& path, const ShMesh& mesh) {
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

  AtomicFile file(path);
  std::ostream& out = file.stream();
  out << "ply\nformat binary_little_endian 1.0\n";
  out << "comment shbake_format " << kShPlyVersion << "\n";
  out << "comment sh_order " << mesh.order << "\n";
  for (const auto& [k, v] : mesh.metadata) {
    std::string value = v;
    for (char& ch : value)
      if (ch == '\n' || ch == '\r') ch = ' ';
    out << "comment " << k << " " << value << "\n";
  }
  out << "element vertex " << nv << "\n";
  for (const char* p : {"x", "y", "z", "nx", "ny", "nz"}) out << "property float " << p << "\n";
  for (size_t k = 0; k < nk; ++k)
    for (const char* c : {"r", "g", "b"}) out << "property float sh_" << c << "_" << k << "\n";
  out << "property uchar sample_kind\nproperty float rel_error\n";
  out << "element face " << mesh.faces.size() << "\n";
  out << "property list uchar int vertex_indices\nend_header\n";
  for (size_t v = 0; v < nv; ++v) {
    for (int i = 0; i < 3; ++i) put(out, mesh.positions[v][i]);
    for (int i = 0; i < 3; ++i) put(out, mesh.normals[v][i]);
    out.write(reinterpret_cast<const char*>(&mesh.coeffs[v * nk * 3]), static_cast<std::streamsize>(nk * 3 * sizeof(float)));
    put(out, static_cast<uint8_t>(mesh.kinds[v]));
    put(out, mesh.rel_errors[v]);
  }
  for (const auto& f : mesh.faces) {
    put(out, uint8_t(3));
    for (int32_t i : f) put(out, i);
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

}  // namespace

ShMesh read_sh_ply(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open file");
  std::string line;
  long line_no = 0;
  auto next_line = [&]() -> bool {
    if (!std::getline(in, line)) return false;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return true;
  };
  if (!next_line() || line != "ply") throw InputError(path, 1, "not a PLY file (expected 'ply' on the first line)");
  ShMesh mesh;
  mesh.order = -1;
  std::vector<Element> elements;
  bool format_ok = false;
  while (true) {
    if (!next_line()) throw InputError(path, line_no, "header ends before 'end_header'");
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (word == "end_header") break;
    if (word == "format") {
      std::string fmt;
      ls >> fmt;
      if (fmt != "binary_little_endian")
        throw InputError(path, line_no, "format '" + fmt + "' is not supported (expected binary_little_endian)");
      format_ok = true;
    } else if (word == "comment") {
      std::string key, value;
      ls >> key;
      std::getline(ls, value);
      if (!value.empty() && value.front() == ' ') value.erase(0, 1);
      if (key == "sh_order") {
        try {
          mesh.order = std::stoi(value);
        } catch (...) {
          throw InputError(path, line_no, "sh_order is not an integer");
        }
        if (mesh.order < 0 || mesh.order > kMaxShOrder)
          throw InputError(path, line_no, "sh_order out of range 0.." + std::to_string(kMaxShOrder));
      } else if (key != "shbake_format") {
        mesh.metadata.emplace_back(key, value);
      }
    } else if (word == "element") {
      Element e;
      long long count = -1;
      ls >> e.name >> count;
      if (!ls || count < 0) throw InputError(path, line_no, "malformed element line");
      e.count = static_cast<size_t>(count);
      e.line = line_no;
      elements.push_back(e);
    } else if (word == "property") {
      if (elements.empty()) throw InputError(path, line_no, "property before any element");
      Property p;
      std::string t;
      ls >> t;
      if (t == "list") {
        std::string ct, it;
        ls >> ct >> it >> p.name;
        p.is_list = true;
        p.count_type = parse_type(path, line_no, ct);
        p.type = parse_type(path, line_no, it);
      } else {
        p.type = parse_type(path, line_no, t);
        ls >> p.name;
      }
      if (p.name.empty()) throw InputError(path, line_no, "property without a name");
      elements.back().props.push_back(p);
    } else if (word != "obj_info") {
      throw InputError(path, line_no, "unexpected header line '" + line + "'");
    }
  }
  if (!format_ok) throw InputError(path, "PLY header has no format line");
  if (mesh.order < 0) throw InputError(path, "not an SH file: no 'comment sh_order' in the header (a plain mesh?)");
  // The body is read in header order and faces are checked against the vertices read so far: without
  // a vertex element a file of faces was read as an empty mesh (or its faces called out of range),
  // and faces declared first were all out of range. Say what is wrong instead.
  const auto vertex_element = std::find_if(elements.begin(), elements.end(), [](const Element& e) { return e.name == "vertex"; });
  if (vertex_element == elements.end())
    throw InputError(path, "no 'element vertex' in the header (expected element vertex, then element face)");
  for (auto e = elements.begin(); e != vertex_element; ++e)
    if (e->name == "face") throw InputError(path, e->line, "element face comes before element vertex (expected the vertices first)");
  const int nk = mesh.coeff_count();

  for (const Element& e : elements) {
    if (e.name == "vertex") {
      // Map property index to a destination slot.
      // Destination of each property: 0..5 position and normal, 6 + 3k + c the SH, and two negative
      // markers that no SH slot can reach (the highest order, kMaxShOrder, has 12,681 SH slots).
      constexpr int kKindSlot = -2, kRelErrorSlot = -3;
      std::vector<int> slot(e.props.size(), -1);
      size_t row = 0;
      for (size_t i = 0; i < e.props.size(); ++i) {
        const Property& p = e.props[i];
        if (p.is_list) throw InputError(path, "vertex property '" + p.name + "' is a list");
        row += type_size(p.type);
        static const char* base[] = {"x", "y", "z", "nx", "ny", "nz"};
        for (int j = 0; j < 6; ++j)
          if (p.name == base[j]) slot[i] = j;
        if (p.name == "sample_kind") slot[i] = kKindSlot;
        if (p.name == "rel_error") slot[i] = kRelErrorSlot;
        for (int c = 0; c < 3; ++c) {
          const std::string prefix = std::string("sh_") + "rgb"[c] + "_";
          if (p.name.rfind(prefix, 0) == 0) {
            int k = -1;
            try {
              k = std::stoi(p.name.substr(prefix.size()));
            } catch (...) {
            }
            if (k < 0 || k >= nk)
              throw InputError(path, "property '" + p.name + "' does not fit sh_order " + std::to_string(mesh.order));
            slot[i] = 6 + 3 * k + c;
          }
        }
      }
      std::vector<bool> seen(6 + 3 * nk, false);
      for (int s : slot)
        if (s >= 0) seen[s] = true;
      for (size_t s = 0; s < seen.size(); ++s)
        if (!seen[s])
          throw InputError(path, s < 6 ? "vertex lacks position or normal properties"
                                       : "vertex lacks SH property for coefficient " + std::to_string((s - 6) / 3) +
                                             " (a PLY of plain mesh, or the wrong sh_order?)");
      // Check the declared count against the bytes that are there before allocating for it: a
      // corrupt or hostile count (4e9 vertices) would otherwise ask for tens of gigabytes.
      const auto here = in.tellg();
      in.seekg(0, std::ios::end);
      const auto end = in.tellg();
      in.seekg(here);
      const double available = here >= 0 && end >= here ? double(end - here) : 0.0;
      if (double(e.count) * double(row) > available)
        throw InputError(path, "element vertex declares " + std::to_string(e.count) + " vertices of " + std::to_string(row) +
                                   " bytes, but only " + std::to_string(static_cast<long long>(available)) +
                                   " bytes follow the header (truncated file or wrong count)");
      mesh.positions.resize(e.count);
      mesh.normals.resize(e.count);
      mesh.coeffs.assign(e.count * nk * 3, 0.0f);
      mesh.kinds.assign(e.count, 0);
      mesh.rel_errors.assign(e.count, 0.0f);
      std::vector<char> buf(row);
      for (size_t v = 0; v < e.count; ++v) {
        if (!in.read(buf.data(), static_cast<std::streamsize>(row)))
          throw InputError(path, "file truncated in vertex " + std::to_string(v) + " of " + std::to_string(e.count));
        size_t off = 0;
        for (size_t i = 0; i < e.props.size(); ++i) {
          const double val = decode(e.props[i].type, buf.data() + off);
          off += type_size(e.props[i].type);
          const int s = slot[i];
          if (s == -1) continue;
          if (!std::isfinite(val))
            throw InputError(path, "vertex " + std::to_string(v) + ": property '" + e.props[i].name + "' is not finite");
          if (s == kKindSlot) {
            if (!(val == 0 || val == 1 || val == 2)) {
              std::ostringstream msg;
              msg << "vertex " << v << ": sample_kind " << val << " (expected 0 outgoing, 1 mirror or 2 probe)";
              throw InputError(path, msg.str());
            }
            mesh.kinds[v] = static_cast<uint8_t>(val);
          } else if (s == kRelErrorSlot) {
            mesh.rel_errors[v] = static_cast<float>(val);
          } else if (s < 3) {
            mesh.positions[v][s] = static_cast<float>(val);
          } else if (s < 6) {
            mesh.normals[v][s - 3] = static_cast<float>(val);
          } else {
            mesh.coeffs[v * nk * 3 + (s - 6)] = static_cast<float>(val);
          }
        }
      }
    } else if (e.name == "face") {
      for (size_t f = 0; f < e.count; ++f) {
        for (const Property& p : e.props) {
          if (!p.is_list) {
            char tmp[8];
            if (!in.read(tmp, static_cast<std::streamsize>(type_size(p.type)))) throw InputError(path, "file truncated in faces");
            continue;
          }
          char tmp[8];
          if (!in.read(tmp, static_cast<std::streamsize>(type_size(p.count_type)))) throw InputError(path, "file truncated in faces");
          const double count = decode(p.count_type, tmp);
          // A face of more than 1000 corners is not a mesh we wrote; a negative count is corrupt.
          if (!(count >= 0 && count <= 1000))
            throw InputError(path, "face " + std::to_string(f) + " has " + std::to_string(static_cast<long long>(count)) +
                                       " corners (expected 0 to 1000)");
          const long n = static_cast<long>(count);
          std::vector<int32_t> idx(n);
          for (long j = 0; j < n; ++j) {
            if (!in.read(tmp, static_cast<std::streamsize>(type_size(p.type)))) throw InputError(path, "file truncated in faces");
            idx[j] = static_cast<int32_t>(decode(p.type, tmp));
          }
          if (p.name != "vertex_indices" && p.name != "vertex_index") continue;
          for (long j = 0; j < n; ++j)
            if (idx[j] < 0 || static_cast<size_t>(idx[j]) >= mesh.positions.size())
              throw InputError(path, "face " + std::to_string(f) + " has a vertex index out of range");
          for (long j = 1; j + 1 < n; ++j) mesh.faces.push_back({idx[0], idx[j], idx[j + 1]});
        }
      }
    } else {
      // Skip an element we do not use.
      for (size_t r = 0; r < e.count; ++r)
        for (const Property& p : e.props) {
          char tmp[8];
          if (!p.is_list) {
            if (!in.read(tmp, static_cast<std::streamsize>(type_size(p.type)))) throw InputError(path, "file truncated in element '" + e.name + "'");
          } else {
            if (!in.read(tmp, static_cast<std::streamsize>(type_size(p.count_type)))) throw InputError(path, "file truncated");
            const double n = decode(p.count_type, tmp);
            if (!(n >= 0)) throw InputError(path, "negative list length in element '" + e.name + "'");
            in.ignore(static_cast<std::streamsize>(n * double(type_size(p.type))));
          }
        }
    }
  }
  return mesh;
}

}  // namespace shbake
