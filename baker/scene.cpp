// OBJ/MTL loading (through tinyobjloader), validation and subdivision of the scene. See scene.h.
#include "scene.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <unordered_map>

#include <tiny_obj_loader.h>

#include "error.h"

namespace shbake {

namespace {

std::string directory_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string("./") : path.substr(0, slash + 1);
}

/// tinyobjloader reads "nan" or "1e999" as some number without complaint, drops a face of fewer
/// than 3 vertices silently, and reports a bad face index without its line, so every vertex and
/// face line is checked here first, with its line number. OBJ indices start at 1; a negative one
/// counts back from the last vertex defined so far.
/// Returns the vertex positions as written, in double: tinyobjloader (as Debian builds it) reads
/// them as float, which at 1e5 from the origin rounds to 1/128 of a unit.
std::vector<Vec3> check_obj_lines(const std::string& path) {
  std::vector<Vec3> positions;
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open scene file");
  std::string line;
  long line_no = 0, vertices = 0;
  long max_index = 0, max_index_line = 0;  // the largest positive face index, checked at the end
  while (std::getline(in, line)) {
    ++line_no;
    const size_t i = line.find_first_not_of(" \t");
    if (i == std::string::npos || i + 1 >= line.size() || (line[i + 1] != ' ' && line[i + 1] != '\t')) continue;
    std::istringstream ls(line.substr(i + 1));
    if (line[i] == 'v') {
      ++vertices;
      Vec3 p(0.0);
      for (int c = 0; c < 3; ++c) {
        std::string token;
        if (!(ls >> token)) throw InputError(path, line_no, "vertex needs 3 coordinates");
        char* end = nullptr;
        const double v = std::strtod(token.c_str(), &end);
        if (end == token.c_str() || *end != '\0') throw InputError(path, line_no, "vertex coordinate '" + token + "' is not a number");
        if (!std::isfinite(v)) throw InputError(path, line_no, "vertex coordinate '" + token + "' is not finite");
        p[c] = v;
      }
      positions.push_back(p);
    } else if (line[i] == 'f') {
      int corners = 0;
      for (std::string token; ls >> token; ++corners) {
        const std::string index = token.substr(0, token.find('/'));
        char* end = nullptr;
        errno = 0;
        const long v = std::strtol(index.c_str(), &end, 10);
        if (end == index.c_str() || *end != '\0' || errno == ERANGE)
          throw InputError(path, line_no, "face vertex '" + token + "' does not start with a vertex index");
        if (v == 0) throw InputError(path, line_no, "face vertex index 0 (OBJ indices start at 1)");
        if (v < 0 && -v > vertices)
          throw InputError(path, line_no, "face vertex index " + std::to_string(v) + " reaches before the first vertex (" +
                                              std::to_string(vertices) + " defined so far)");
        if (v > max_index) max_index = v, max_index_line = line_no;
      }
      if (corners < 3) throw InputError(path, line_no, "face needs at least 3 vertices, got " + std::to_string(corners));
    }
  }
  if (max_index > vertices)
    throw InputError(path, max_index_line, "face refers to vertex " + std::to_string(max_index) + ", but the file has " +
                                               std::to_string(vertices) + " vertices");
  return positions;
}

/// The MTL files an OBJ names in its mtllib lines (beside the OBJ), in order.
std::vector<std::string> material_libraries(const std::string& obj_path) {
  std::ifstream in(obj_path);
  std::string line;
  std::vector<std::string> libs;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string w;
    ls >> w;
    if (w == "mtllib") {
      std::string lib;
      while (ls >> lib) libs.push_back(directory_of(obj_path) + lib);
    }
  }
  return libs;
}

/// tinyobjloader reads a word where a number belongs ("Kd 0.5 abc 0.5", "Ns shiny") as 0, "nan" as
/// 0, and a missing number as 0, all without a word. The statements whose values shbake uses are
/// checked here first, with the MTL's line: Kd, Ks, Ke need 3 finite numbers, Ns and illum one.
/// (A missing file is left to the loader, which reports it.)
void check_material_lines(const std::string& mtl_path) {
  std::ifstream in(mtl_path);
  if (!in) return;
  std::string line;
  long line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();  // CRLF files
    std::istringstream ls(line);
    std::string key;
    if (!(ls >> key)) continue;
    const int wanted = (key == "Kd" || key == "Ks" || key == "Ke") ? 3 : (key == "Ns" || key == "illum") ? 1 : 0;
    if (wanted == 0) continue;
    std::vector<std::string> tokens;
    for (std::string t; ls >> t;) tokens.push_back(t);
    const std::string needs = key + " needs " + (wanted == 3 ? "3 numbers (r g b)" : "1 number");
    if (static_cast<int>(tokens.size()) != wanted) throw InputError(mtl_path, line_no, needs + ", got " + std::to_string(tokens.size()));
    for (const std::string& t : tokens) {
      char* end = nullptr;
      const double v = std::strtod(t.c_str(), &end);
      if (end == t.c_str() || *end != '\0') throw InputError(mtl_path, line_no, needs + "; '" + t + "' is not a number");
      if (!std::isfinite(v)) throw InputError(mtl_path, line_no, needs + "; '" + t + "' is not finite");
    }
  }
}

/// Line of "newmtl name" in the MTL files of the OBJ, for messages about that material.
std::string material_location(const std::string& obj_path, const std::string& name) {
  std::string line;
  for (const std::string& lib : material_libraries(obj_path)) {
    std::ifstream m(lib);
    long n = 0;
    while (std::getline(m, line)) {
      ++n;
      std::istringstream ls(line);
      std::string w, v;
      ls >> w >> v;
      if (w == "newmtl" && v == name) return lib + ":" + std::to_string(n);
    }
  }
  return obj_path;
}

Vec3 to_vec(const tinyobj::real_t* v) { return Vec3(v[0], v[1], v[2]); }

/// Runs tinyobjloader on the OBJ (triangulating) and turns its errors, and the warnings that
/// mean a missing MTL file or an undefined material, into InputErrors.
void parse_obj(const std::string& path, tinyobj::ObjReader& reader) {
  tinyobj::ObjReaderConfig config;
  config.triangulate = true;
  config.vertex_color = false;
  config.mtl_search_path = directory_of(path);
  const bool ok = reader.ParseFromFile(path, config);
  const std::string& warn = reader.Warning();
  if (!ok) {
    std::string err = reader.Error();
    while (!err.empty() && (err.back() == '\n')) err.pop_back();
    throw InputError(path, "cannot parse OBJ: " + (err.empty() ? std::string("unknown error") : err));
  }
  if (warn.find("Material file") != std::string::npos || warn.find("Failed to load material") != std::string::npos) {
    std::string w = warn.substr(0, warn.find('\n'));
    throw InputError(path, "missing material library: " + w);
  }
  if (warn.find("not found in .mtl") != std::string::npos) {
    std::string w = warn.substr(warn.find("material"));
    throw InputError(path, "usemtl names an undefined material: " + w.substr(0, w.find('\n')));
  }
}

/// One MTL material as shbake uses it, checked: finite non-negative Kd, Ks, Ke that create no
/// energy, and Ns in range where it matters. Messages name the material's line in the MTL.
Material make_material(const std::string& path, const tinyobj::material_t& m) {
  Material mat;
  mat.name = m.name;
  mat.kd = to_vec(m.diffuse);
  mat.ks = to_vec(m.specular);
  mat.ke = to_vec(m.emission);
  mat.ns = m.shininess;
  mat.mirror = (m.illum == 3 || m.illum == 5);
  // The MTL line is looked up only when there is something to report: it re-reads the files.
  auto where = [&] { return material_location(path, m.name); };
  for (int c = 0; c < 3; ++c) {
    if (mat.kd[c] < 0 || mat.ks[c] < 0 || mat.ke[c] < 0 || !std::isfinite(mat.kd[c]) || !std::isfinite(mat.ks[c]) ||
        !std::isfinite(mat.ke[c]))
      throw InputError(where(), "material '" + m.name + "': Kd, Ks and Ke must be finite and non-negative");
    const double sum = mat.mirror ? mat.ks[c] : mat.kd[c] + mat.ks[c];
    if (sum > 1.0 + 1e-6) {
      std::ostringstream s;
      s << "material '" << m.name << "': " << (mat.mirror ? "Ks" : "Kd + Ks") << " = " << sum << " > 1 in channel "
        << "RGB"[c] << " (it would create energy; lower Kd or Ks)";
      throw InputError(where(), s.str());
    }
  }
  if (mat.has_phong() && !(mat.ns >= 0 && mat.ns <= 1e6))
    throw InputError(where(), "material '" + m.name + "': Ns must be in [0, 1e6]");
  if (mat.mirror) mat.kd = Vec3(0.0);  // a perfect mirror has no diffuse part (DESIGN.md)
  return mat;
}

/// The file an MTL's map statement names, resolved against the MTL's folder: as written (with
/// Windows backslashes read as slashes), else the same name in another letter case (files exported
/// on Windows often differ in case from their map lines). Empty when there is no such file.
std::string find_texture_file(const std::string& folder, std::string name) {
  std::replace(name.begin(), name.end(), '\\', '/');
  const std::filesystem::path p = std::filesystem::path(folder) / name;
  std::error_code ec;
  if (std::filesystem::is_regular_file(p, ec)) return p.string();
  auto lower = [](std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return s;
  };
  const std::string want = lower(p.filename().string());
  for (std::filesystem::directory_iterator it(p.parent_path().empty() ? "." : p.parent_path(), ec), end; !ec && it != end; it.increment(ec))
    if (it->is_regular_file(ec) && lower(it->path().filename().string()) == want) return it->path().string();
  return {};
}

/// Decodes every material's map_Kd into scene.textures (one texture per file, shared) and points
/// the material at it. A file that does not exist is a warning (the material keeps its Kd factor,
/// as for Sponza in ../shared, which comes without its images); one that exists but does not
/// decode is an error naming the material's MTL line.
void load_diffuse_textures(const std::string& path, const tinyobj::ObjReader& reader, Scene& scene) {
  std::map<std::string, int> loaded;
  std::vector<std::string> missing;  // each name once, in the MTL's order
  size_t missing_materials = 0;
  const auto& mats = reader.GetMaterials();
  for (size_t i = 0; i < mats.size(); ++i) {
    const std::string& name = mats[i].diffuse_texname;
    if (name.empty() || scene.materials[i].mirror) continue;
    const std::string file = find_texture_file(directory_of(path), name);
    if (file.empty()) {
      if (std::find(missing.begin(), missing.end(), name) == missing.end()) missing.push_back(name);
      ++missing_materials;
      continue;
    }
    const bool clamp = mats[i].diffuse_texopt.clamp;  // map_Kd -clamp on: no repeat
    auto it = loaded.find(file + (clamp ? "\n-clamp" : ""));
    if (it == loaded.end()) {
      try {
        scene.textures.push_back(Texture::load(file));
      } catch (const InputError& e) {
        throw InputError(material_location(path, mats[i].name), "material '" + mats[i].name + "': map_Kd: " + e.what());
      }
      if (clamp) scene.textures.back().wrap_u = scene.textures.back().wrap_v = TextureWrap::Clamp;
      it = loaded.emplace(file + (clamp ? "\n-clamp" : ""), int(scene.textures.size()) - 1).first;
    }
    scene.materials[i].kd_texture = it->second;
  }
  if (!missing.empty()) {
    std::string list;
    for (size_t i = 0; i < missing.size() && i < 4; ++i) list += (i ? ", " : "") + missing[i];
    if (missing.size() > 4) list += ", ...";
    scene.warnings.push_back(std::to_string(missing.size()) + " map_Kd image" + (missing.size() == 1 ? "" : "s") + " not found beside the MTL (" +
                             list + "): " + std::to_string(missing_materials) + " material" + (missing_materials == 1 ? " uses its" : "s use their") +
                             " Kd alone");
  }
}

/// Adds the triangles of every shape to the scene with their materials (faces without one get a
/// default material, added once) and the bounds; degenerate (zero-area) triangles are skipped
/// and counted in a warning.
void add_triangles(const std::string& path, const tinyobj::ObjReader& reader, Scene& scene) {
  const size_t nverts = scene.positions.size();
  const auto& attrib = reader.GetAttrib();
  const size_t nuv = attrib.texcoords.size() / 2;
  int default_index = -1;
  size_t degenerate = 0, missing_uv = 0;
  for (const auto& shape : reader.GetShapes()) {
    const auto& mesh = shape.mesh;
    for (size_t f = 0; f < mesh.num_face_vertices.size(); ++f) {
      if (mesh.num_face_vertices[f] != 3) throw InputError(path, "face in '" + shape.name + "' is not a triangle after triangulation");
      std::array<uint32_t, 3> tri{};
      for (int j = 0; j < 3; ++j) {
        const int idx = mesh.indices[3 * f + j].vertex_index;
        if (idx < 0 || static_cast<size_t>(idx) >= nverts)
          throw InputError(path, "face in '" + shape.name + "' refers to vertex " + std::to_string(idx + 1) + ", which does not exist");
        tri[j] = static_cast<uint32_t>(idx);
      }
      int mat = mesh.material_ids.empty() ? -1 : mesh.material_ids[f];
      // Texture coordinates, where the material has a texture (MTL's -o and -s options shift and
      // scale them); a face that lacks them takes the untextured variant of its material.
      std::array<Vec2, 3> uv;
      uv.fill(Vec2(0.0));
      if (mat >= 0 && scene.materials[size_t(mat)].textured()) {
        const auto& opt = reader.GetMaterials()[size_t(mat)].diffuse_texopt;
        bool complete = true;
        for (int j = 0; j < 3; ++j) complete = complete && mesh.indices[3 * f + j].texcoord_index >= 0;
        for (int j = 0; j < 3 && complete; ++j) {
          const int ti = mesh.indices[3 * f + j].texcoord_index;
          if (size_t(ti) >= nuv)
            throw InputError(path, "face in '" + shape.name + "' refers to texture coordinate " + std::to_string(ti + 1) + ", but the file has " +
                                       std::to_string(nuv));
          const Vec2 t(attrib.texcoords[2 * size_t(ti)], attrib.texcoords[2 * size_t(ti) + 1]);
          uv[size_t(j)] = t * Vec2(opt.scale[0], opt.scale[1]) + Vec2(opt.origin_offset[0], opt.origin_offset[1]);
          if (!std::isfinite(uv[size_t(j)].x) || !std::isfinite(uv[size_t(j)].y))
            throw InputError(path, "face in '" + shape.name + "' has a texture coordinate that is not finite");
        }
        if (!complete) {
          ++missing_uv;
          mat = int(material_without_coordinates(scene, uint32_t(mat)));
        }
      }
      if (mat < 0) {
        if (default_index < 0) {
          default_index = static_cast<int>(scene.materials.size());
          scene.materials.push_back(default_material());
          scene.warnings.push_back("faces without a material get the default: diffuse, Kd = 0.5");
        }
        mat = default_index;
      }
      if (is_degenerate_triangle(scene.positions[tri[0]], scene.positions[tri[1]], scene.positions[tri[2]])) {
        ++degenerate;
        continue;
      }
      scene.triangles.push_back(tri);
      scene.triangle_material.push_back(static_cast<uint32_t>(mat));
      if (!scene.textures.empty()) scene.triangle_uv.push_back(uv);
      for (uint32_t v : tri) scene.bounds.extend(scene.positions[v]);
    }
  }
  if (missing_uv > 0)
    scene.warnings.push_back(std::to_string(missing_uv) + " faces of textured materials have no texture coordinates: they take the texture's mean albedo");
  if (degenerate > 0) scene.warnings.push_back("skipped " + std::to_string(degenerate) + " degenerate (zero-area) triangles");
}

}  // namespace

Scene load_obj_scene(const std::string& path) {
  const std::vector<Vec3> exact_positions = check_obj_lines(path);
  for (const std::string& lib : material_libraries(path)) check_material_lines(lib);
  tinyobj::ObjReader reader;
  parse_obj(path, reader);

  Scene scene;
  scene.path = path;
  const auto& attrib = reader.GetAttrib();
  const size_t nverts = attrib.vertices.size() / 3;
  // The positions as written (double), where the loader saw the same vertices; else its float ones.
  if (exact_positions.size() == nverts)
    scene.positions = exact_positions;
  else
    for (size_t i = 0; i < nverts; ++i) scene.positions.push_back(to_vec(&attrib.vertices[3 * i]));
  for (const auto& m : reader.GetMaterials()) scene.materials.push_back(make_material(path, m));
  load_diffuse_textures(path, reader, scene);

  add_triangles(path, reader, scene);
  if (scene.triangles.empty()) throw InputError(path, "the scene has no (non-degenerate) triangles");
  return scene;
}

uint32_t material_without_coordinates(Scene& scene, uint32_t m) {
  const std::string name = scene.materials[m].name + " (no texture coordinates)";
  for (size_t i = 0; i < scene.materials.size(); ++i)
    if (scene.materials[i].name == name) return uint32_t(i);
  Material v = scene.materials[m];
  v.name = name;
  if (v.textured()) v.kd = v.kd * scene.textures[size_t(v.kd_texture)].mean();
  v.kd_texture = -1;
  scene.materials.push_back(v);
  return uint32_t(scene.materials.size() - 1);
}

EdgeSplit split_edges(Scene& scene, const std::function<bool(uint32_t, uint32_t)>& split) {
  EdgeSplit out;
  std::unordered_map<uint64_t, uint32_t> midpoint;
  for (const auto& tri : scene.triangles)
    for (int j = 0; j < 3; ++j) {
      const uint32_t a = tri[j], b = tri[(j + 1) % 3];
      if (!midpoint.count(edge_key(a, b)) && split(a, b)) {
        midpoint[edge_key(a, b)] = static_cast<uint32_t>(scene.positions.size());
        scene.positions.push_back(0.5 * (scene.positions[a] + scene.positions[b]));
      }
    }
  out.edges = midpoint.size();
  if (midpoint.empty()) {
    out.parent.resize(scene.triangles.size());
    for (size_t t = 0; t < out.parent.size(); ++t) out.parent[t] = uint32_t(t);
    out.kept.assign(scene.triangles.size(), 1);
    return out;
  }
  std::vector<std::array<uint32_t, 3>> tris;
  std::vector<uint32_t> mats;
  std::vector<std::array<Vec2, 3>> uvs;  // the children's corners, interpolated like positions
  const bool textured = scene.has_textures();
  tris.reserve(scene.triangles.size() * 3);
  for (size_t t = 0; t < scene.triangles.size(); ++t) {
    const auto tri = scene.triangles[t];
    const uint32_t mat = scene.triangle_material[t];
    int mid[3];  // midpoint of edge j (tri[j], tri[j+1]) or -1
    int n_split = 0;
    for (int j = 0; j < 3; ++j) {
      auto it = midpoint.find(edge_key(tri[j], tri[(j + 1) % 3]));
      mid[j] = it == midpoint.end() ? -1 : static_cast<int>(it->second);
      n_split += mid[j] >= 0;
    }
    // The texture coordinate of a child's corner: a parent corner's, or the mean of the two
    // corners of the edge it halves (within this triangle, so seams stay seams).
    auto uv_of = [&](uint32_t v) {
      const auto& puv = scene.triangle_uv[t];
      for (int j = 0; j < 3; ++j) {
        if (v == tri[j]) return puv[j];
        if (mid[j] >= 0 && v == uint32_t(mid[j])) return 0.5 * (puv[j] + puv[(j + 1) % 3]);
      }
      return Vec2(0.0);  // (every child corner is one of the six)
    };
    auto emit = [&](uint32_t a, uint32_t b, uint32_t c) {
      tris.push_back({a, b, c});
      mats.push_back(mat);
      if (textured) uvs.push_back({uv_of(a), uv_of(b), uv_of(c)});
      out.parent.push_back(uint32_t(t));
      out.kept.push_back(n_split == 0);
    };
    if (n_split == 0) {
      emit(tri[0], tri[1], tri[2]);
    } else if (n_split == 3) {
      const uint32_t m0 = mid[0], m1 = mid[1], m2 = mid[2];
      emit(tri[0], m0, m2);
      emit(m0, tri[1], m1);
      emit(m2, m1, tri[2]);
      emit(m0, m1, m2);
    } else if (n_split == 1) {
      int j = mid[0] >= 0 ? 0 : mid[1] >= 0 ? 1 : 2;
      const uint32_t a = tri[j], b = tri[(j + 1) % 3], c = tri[(j + 2) % 3], m = mid[j];
      emit(a, m, c);
      emit(m, b, c);
    } else {
      // Two split edges: the unsplit one is edge j (a, b); c is opposite. Midpoints mb on (b, c)
      // and mc on (c, a). Cut off the corner triangle at c, split the remaining quad
      // (a, b, mb, mc) along its shorter diagonal.
      int j = mid[0] < 0 ? 0 : mid[1] < 0 ? 1 : 2;
      const uint32_t a = tri[j], b = tri[(j + 1) % 3], c = tri[(j + 2) % 3];
      const uint32_t mb = mid[(j + 1) % 3], mc = mid[(j + 2) % 3];
      emit(mc, mb, c);
      const double d1 = glm::length(scene.positions[a] - scene.positions[mb]);
      const double d2 = glm::length(scene.positions[b] - scene.positions[mc]);
      if (d1 <= d2) {
        emit(a, b, mb);
        emit(a, mb, mc);
      } else {
        emit(a, b, mc);
        emit(b, mb, mc);
      }
    }
  }
  scene.triangles = std::move(tris);
  scene.triangle_material = std::move(mats);
  if (textured) scene.triangle_uv = std::move(uvs);
  return out;
}

void subdivide_scene(Scene& scene, double max_edge) {
  if (!(max_edge > 0)) return;
  // An edge of exactly max_edge (a quarter of a wall at max-edge = wall / 4) is not split for the
  // last bit of its length: halving in binary leaves it 1 ulp longer or shorter at random scales.
  const double limit2 = max_edge * max_edge * (1.0 + kEdgeTolerance);
  auto long_edge = [&](uint32_t a, uint32_t b) { return edge_length2(scene, a, b) > limit2; };
  // Each round splits every edge longer than max_edge once, at its midpoint.
  for (int round = 0; round < 64; ++round)
    if (split_edges(scene, long_edge).edges == 0) return;
}

}  // namespace shbake
