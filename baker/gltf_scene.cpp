// glTF 2.0 scenes. See gltf_scene.h and docs/GLTF.md.
//
// tinygltf (Debian's libtinygltf, a shared library built with its implementation) parses the JSON,
// the buffers (files, data: URIs, the GLB chunk) and the extensions; this file walks the node
// hierarchy and turns it into our Scene. Node transforms compose parent * child, each the node's
// matrix (column-major) or T * R * S. Positions go to world space by the full matrix; a node
// whose matrix has a negative determinant mirrors its meshes, so their triangles' winding is
// flipped to keep glTF's counter-clockwise front faces (the emitting side) in front.
#include "gltf_scene.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <numbers>

#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <tiny_gltf.h>

#include "error.h"
#include "number_format.h"

namespace shbake {

namespace {

using Mat4 = glm::dmat4;

/// The images tinygltf found, by index, decoded by us (texture.h) as it reads them: an external
/// file, a data: URI or a buffer view. An image whose external file is missing never reaches the
/// callback (tinygltf only warns), so it is absent here, and the materials that use it keep their
/// factors.
using DecodedImages = std::map<int, Texture>;

bool decode_image(tinygltf::Image* image, const int index, std::string* err, std::string*, int, int, const unsigned char* bytes, int size,
                  void* user) {
  auto* d = static_cast<DecodedImages*>(user);
  const std::string name = "image " + std::to_string(index) + (image->uri.empty() || image->uri.rfind("data:", 0) == 0 ? "" : " ('" + image->uri + "')");
  try {
    d->emplace(index, Texture::decode(name, bytes, size_t(std::max(size, 0))));
  } catch (const InputError& e) {
    if (err) *err += e.what();
    return false;
  }
  return true;
}

/// glTF's sampler wrap mode (a GL enum) as ours.
TextureWrap wrap_mode(int gl) {
  return gl == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE ? TextureWrap::Clamp : gl == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT ? TextureWrap::Mirror : TextureWrap::Repeat;
}

/// The scene texture of glTF texture `index` (its image with its sampler's wrap modes), added on
/// first use; -1 when its image could not be read (the warning says which).
int scene_texture(const std::string& path, const tinygltf::Model& model, int index, DecodedImages& decoded, std::map<std::array<int, 3>, int>& made,
                  Scene& scene, const std::string& what) {
  if (index < 0 || size_t(index) >= model.textures.size()) throw InputError(path, what + ": texture " + std::to_string(index) + " does not exist");
  const tinygltf::Texture& t = model.textures[size_t(index)];
  if (t.source < 0 || size_t(t.source) >= model.images.size())
    throw InputError(path, what + ": texture " + std::to_string(index) + " has no image (source " + std::to_string(t.source) + ")");
  int ws = TINYGLTF_TEXTURE_WRAP_REPEAT, wt = TINYGLTF_TEXTURE_WRAP_REPEAT;
  if (t.sampler >= 0) {
    if (size_t(t.sampler) >= model.samplers.size()) throw InputError(path, what + ": sampler " + std::to_string(t.sampler) + " does not exist");
    ws = model.samplers[size_t(t.sampler)].wrapS;
    wt = model.samplers[size_t(t.sampler)].wrapT;
  }
  const std::array<int, 3> key{t.source, ws, wt};
  if (auto it = made.find(key); it != made.end()) return it->second;
  const std::string& uri = model.images[size_t(t.source)].uri;
  auto img = decoded.find(t.source);
  if (img == decoded.end()) {
    scene.warnings.push_back(what + ": image " + std::to_string(t.source) + (uri.empty() ? "" : " ('" + uri + "')") +
                             " could not be read; the material's base colour factor is used");
    made[key] = -1;
    return -1;
  }
  Texture tex = img->second;
  if (!uri.empty() && uri.rfind("data:", 0) != 0) tex.file = (std::filesystem::path(path).parent_path() / uri).string();
  tex.wrap_u = wrap_mode(ws);
  tex.wrap_v = wrap_mode(wt);
  scene.textures.push_back(std::move(tex));
  return made[key] = int(scene.textures.size()) - 1;
}

/// The file name's extension in lower case (".glb" for "S.GLB").
std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}

Mat4 node_matrix(const std::string& path, const tinygltf::Node& node, size_t index) {
  if (node.matrix.size() == 16) return glm::make_mat4(node.matrix.data());
  if (!node.matrix.empty()) throw InputError(path, "node " + std::to_string(index) + ": a matrix needs 16 numbers");
  Mat4 m(1.0);
  if (node.translation.size() == 3) m = glm::translate(m, Vec3(node.translation[0], node.translation[1], node.translation[2]));
  if (node.rotation.size() == 4) {
    const glm::dquat q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);  // glTF: x, y, z, w
    if (!(glm::length(q) > 0)) throw InputError(path, "node " + std::to_string(index) + ": the rotation quaternion is zero");
    m = m * glm::mat4_cast(glm::normalize(q));
  }
  if (node.scale.size() == 3) m = glm::scale(m, Vec3(node.scale[0], node.scale[1], node.scale[2]));
  return m;
}

/// Reads accessor `index` as `count` tuples of `components` numbers (double), whatever its
/// component type, with bounds checked against its buffer.
std::vector<double> read_accessor(const std::string& path, const tinygltf::Model& model, int index, int want_type, const std::string& what) {
  if (index < 0 || size_t(index) >= model.accessors.size()) throw InputError(path, what + ": accessor " + std::to_string(index) + " does not exist");
  const tinygltf::Accessor& a = model.accessors[size_t(index)];
  if (a.sparse.isSparse) throw InputError(path, what + ": sparse accessors are not supported");
  if (want_type >= 0 && a.type != want_type) throw InputError(path, what + ": accessor " + std::to_string(index) + " has the wrong type");
  const int components = tinygltf::GetNumComponentsInType(static_cast<uint32_t>(a.type));
  const int size = tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(a.componentType));
  if (components <= 0 || size <= 0) throw InputError(path, what + ": accessor " + std::to_string(index) + " has an unknown type");
  std::vector<double> out(a.count * size_t(components), 0.0);
  if (a.bufferView < 0) return out;  // all zeros, per the specification
  if (size_t(a.bufferView) >= model.bufferViews.size()) throw InputError(path, what + ": buffer view " + std::to_string(a.bufferView) + " does not exist");
  const tinygltf::BufferView& view = model.bufferViews[size_t(a.bufferView)];
  if (view.buffer < 0 || size_t(view.buffer) >= model.buffers.size()) throw InputError(path, what + ": buffer " + std::to_string(view.buffer) + " does not exist");
  const std::vector<unsigned char>& data = model.buffers[size_t(view.buffer)].data;
  const int stride = a.ByteStride(view);
  if (stride <= 0) throw InputError(path, what + ": accessor " + std::to_string(index) + " has an invalid byte stride");
  const size_t start = view.byteOffset + a.byteOffset;
  const size_t element = size_t(components) * size_t(size);
  if (a.count > 0 && (start + (a.count - 1) * size_t(stride) + element > view.byteOffset + view.byteLength ||
                      view.byteOffset + view.byteLength > data.size()))
    throw InputError(path, what + ": accessor " + std::to_string(index) + " reads past the end of its buffer (" + std::to_string(data.size()) +
                               " bytes)");
  for (size_t i = 0; i < a.count; ++i) {
    const unsigned char* p = data.data() + start + i * size_t(stride);
    for (int c = 0; c < components; ++c) {
      const unsigned char* q = p + size_t(c) * size_t(size);
      double v = 0;
      switch (a.componentType) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT: { float f; std::memcpy(&f, q, 4); v = f; break; }
        case TINYGLTF_COMPONENT_TYPE_DOUBLE: { std::memcpy(&v, q, 8); break; }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: v = *q; break;
        case TINYGLTF_COMPONENT_TYPE_BYTE: v = static_cast<signed char>(*q); break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { uint16_t s; std::memcpy(&s, q, 2); v = s; break; }
        case TINYGLTF_COMPONENT_TYPE_SHORT: { int16_t s; std::memcpy(&s, q, 2); v = s; break; }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: { uint32_t s; std::memcpy(&s, q, 4); v = s; break; }
        case TINYGLTF_COMPONENT_TYPE_INT: { int32_t s; std::memcpy(&s, q, 4); v = s; break; }
        default: throw InputError(path, what + ": accessor " + std::to_string(index) + " has an unknown component type");
      }
      out[i * size_t(components) + size_t(c)] = v;
    }
  }
  return out;
}

double number_or(const tinygltf::Value& v, const char* key, double fallback) {
  if (!v.IsObject() || !v.Has(key)) return fallback;
  const tinygltf::Value& x = v.Get(key);
  return x.IsNumber() || x.IsInt() || x.IsReal() ? x.GetNumberAsDouble() : fallback;
}

Vec3 clamp_colour(const std::string& path, const std::string& name, std::vector<double> c, std::vector<std::string>& warnings) {
  c.resize(3, 1.0);
  Vec3 v(c[0], c[1], c[2]);
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(v[i])) throw InputError(path, "material '" + name + "': baseColorFactor is not finite");
  const Vec3 clamped = glm::clamp(v, Vec3(0.0), Vec3(1.0));
  if (clamped != v) warnings.push_back("material '" + name + "': baseColorFactor clamped to [0, 1]");
  return clamped;
}

/// glTF's metallic-roughness material as ours (gltf_scene.h gives the rule, docs/GLTF.md the why).
Material map_material(const std::string& path, const tinygltf::Material& g, size_t index, std::vector<std::string>& warnings) {
  Material m;
  m.name = g.name.empty() ? "material " + std::to_string(index) : g.name;
  const auto& pbr = g.pbrMetallicRoughness;
  const Vec3 base = clamp_colour(path, m.name, pbr.baseColorFactor, warnings);
  const double metallic = std::clamp(pbr.metallicFactor, 0.0, 1.0), roughness = std::clamp(pbr.roughnessFactor, 0.0, 1.0);
  if (!std::isfinite(pbr.metallicFactor) || !std::isfinite(pbr.roughnessFactor))
    throw InputError(path, "material '" + m.name + "': metallicFactor and roughnessFactor must be finite");
  if (pbr.metallicRoughnessTexture.index >= 0 || g.emissiveTexture.index >= 0)
    warnings.push_back("material '" + m.name + "': metallicRoughnessTexture and emissiveTexture are not used; their factors are");
  if (metallic >= 0.5 && roughness <= 0.05) {
    m.mirror = true;
    m.ks = base;
  } else {
    // Fresnel at normal incidence: 4% for a dielectric, the base colour for a metal.
    const Vec3 spec = Vec3(0.04 * (1.0 - metallic)) + base * metallic;
    const Vec3 diffuse = base * ((1.0 - metallic) * 0.96);
    // Blinn-Phong exponent of a Beckmann/GGX roughness alpha = roughness^2 is 2 / alpha^2 - 2
    // (Walter et al. 2007); a lobe about the mirror direction is about 4 times as wide as one about
    // the half vector, so our Phong exponent is a quarter of it.
    const double alpha = std::max(roughness * roughness, 1e-3);
    const double ns = std::min((2.0 / (alpha * alpha) - 2.0) / 4.0, 1e4);
    if (ns < 1.0) {
      m.kd = diffuse + spec;  // a lobe that wide is nearly Lambertian
    } else {
      m.kd = diffuse;
      m.ks = spec;
      m.ns = ns;
    }
  }
  std::vector<double> e = g.emissiveFactor;
  e.resize(3, 0.0);
  double strength = 1.0;
  if (const auto it = g.extensions.find("KHR_materials_emissive_strength"); it != g.extensions.end())
    strength = number_or(it->second, "emissiveStrength", 1.0);
  m.ke = Vec3(e[0], e[1], e[2]) * strength;
  for (int i = 0; i < 3; ++i)
    if (!(m.ke[i] >= 0) || !std::isfinite(m.ke[i])) throw InputError(path, "material '" + m.name + "': the emission must be finite and non-negative");
  return m;
}

/// The triangles of one primitive, as index triples into its own vertices.
std::vector<std::array<uint32_t, 3>> primitive_triangles(const std::string& path, const tinygltf::Model& model, const tinygltf::Primitive& p,
                                                         size_t vertex_count, const std::string& what) {
  std::vector<uint32_t> idx;
  if (p.indices >= 0) {
    for (double v : read_accessor(path, model, p.indices, TINYGLTF_TYPE_SCALAR, what + " indices")) {
      if (!(v >= 0) || v >= double(vertex_count))
        throw InputError(path, what + ": index " + format_double(v) + " is out of range (" + std::to_string(vertex_count) + " vertices)");
      idx.push_back(static_cast<uint32_t>(v));
    }
  } else {
    for (size_t i = 0; i < vertex_count; ++i) idx.push_back(uint32_t(i));
  }
  std::vector<std::array<uint32_t, 3>> tris;
  const int mode = p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode;
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    if (idx.size() % 3 != 0) throw InputError(path, what + ": " + std::to_string(idx.size()) + " indices is not a whole number of triangles");
    for (size_t i = 0; i + 2 < idx.size(); i += 3) tris.push_back({idx[i], idx[i + 1], idx[i + 2]});
  } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
    for (size_t i = 0; i + 2 < idx.size(); ++i)
      tris.push_back(i % 2 == 0 ? std::array<uint32_t, 3>{idx[i], idx[i + 1], idx[i + 2]} : std::array<uint32_t, 3>{idx[i + 1], idx[i], idx[i + 2]});
  } else if (mode == TINYGLTF_MODE_TRIANGLE_FAN) {
    for (size_t i = 1; i + 1 < idx.size(); ++i) tris.push_back({idx[0], idx[i], idx[i + 1]});
  }
  return tris;
}

}  // namespace

SceneFile load_gltf_scene(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw InputError(path, "cannot open the scene file");
  tinygltf::TinyGLTF loader;
  DecodedImages decoded;
  loader.SetImageLoader(decode_image, &decoded);
  tinygltf::Model model;
  std::string err, warn;
  const bool binary = lower_extension(path) == ".glb";
  const bool ok = binary ? loader.LoadBinaryFromFile(&model, &err, &warn, path) : loader.LoadASCIIFromFile(&model, &err, &warn, path);
  auto one_line = [](std::string s) {
    std::replace(s.begin(), s.end(), '\n', ' ');
    while (!s.empty() && s.back() == ' ') s.pop_back();
    return s;
  };
  if (!ok) throw InputError(path, "not a readable glTF 2.0 file: " + (err.empty() ? std::string("(no reason given)") : one_line(err)));
  SceneFile out;
  Scene& scene = out.scene;
  scene.path = path;
  if (!warn.empty()) scene.warnings.push_back(one_line(warn));
  for (const std::string& ext : model.extensionsRequired)
    if (ext != "KHR_lights_punctual" && ext != "KHR_materials_emissive_strength")
      throw InputError(path, "the file requires the extension " + ext + ", which shbake does not support");
  for (size_t i = 0; i < model.materials.size(); ++i) scene.materials.push_back(map_material(path, model.materials[i], i, scene.warnings));
  // baseColorTexture multiplies the diffuse albedo Kd (docs/GLTF.md); texCoord[i] is the
  // TEXCOORD_n set it reads.
  std::vector<int> texcoord_set(model.materials.size(), 0);
  std::map<std::array<int, 3>, int> made;
  for (size_t i = 0; i < model.materials.size(); ++i) {
    const auto& info = model.materials[i].pbrMetallicRoughness.baseColorTexture;
    if (info.index < 0) continue;
    Material& m = scene.materials[i];
    if (m.mirror) {
      scene.warnings.push_back("material '" + m.name + "': a mirror's baseColorTexture is not used; its base colour factor is");
      continue;
    }
    m.kd_texture = scene_texture(path, model, info.index, decoded, made, scene, "material '" + m.name + "'");
    texcoord_set[i] = std::max(info.texCoord, 0);
    if (info.extensions.count("KHR_texture_transform"))
      scene.warnings.push_back("material '" + m.name + "': KHR_texture_transform is not applied (its texture is read at the untransformed coordinates)");
  }
  int default_index = -1;

  // The scene's root nodes: the default scene's, or every node that is nobody's child.
  std::vector<int> roots;
  if (!model.scenes.empty()) {
    const int s = model.defaultScene >= 0 ? model.defaultScene : 0;
    if (size_t(s) >= model.scenes.size()) throw InputError(path, "the default scene " + std::to_string(s) + " does not exist");
    roots = model.scenes[size_t(s)].nodes;
  } else {
    std::vector<char> child(model.nodes.size(), 0);
    for (const auto& n : model.nodes)
      for (int c : n.children)
        if (c >= 0 && size_t(c) < child.size()) child[size_t(c)] = 1;
    for (size_t i = 0; i < model.nodes.size(); ++i)
      if (!child[i]) roots.push_back(int(i));
  }
  size_t degenerate = 0, skipped_primitives = 0;
  std::vector<int> depth_guard(model.nodes.size(), 0);
  std::function<void(int, const Mat4&)> visit = [&](int ni, const Mat4& parent) {
    if (ni < 0 || size_t(ni) >= model.nodes.size()) throw InputError(path, "node " + std::to_string(ni) + " does not exist");
    if (depth_guard[size_t(ni)]) throw InputError(path, "node " + std::to_string(ni) + " is its own ancestor (the hierarchy has a cycle)");
    depth_guard[size_t(ni)] = 1;
    const tinygltf::Node& node = model.nodes[size_t(ni)];
    const Mat4 m = parent * node_matrix(path, node, size_t(ni));
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r)
        if (!std::isfinite(m[c][r])) throw InputError(path, "node " + std::to_string(ni) + ": its transform is not finite");
    const bool flips = glm::determinant(glm::dmat3(m)) < 0;
    if (node.mesh >= 0) {
      if (size_t(node.mesh) >= model.meshes.size()) throw InputError(path, "node " + std::to_string(ni) + ": mesh " + std::to_string(node.mesh) + " does not exist");
      const tinygltf::Mesh& mesh = model.meshes[size_t(node.mesh)];
      for (size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
        const tinygltf::Primitive& p = mesh.primitives[pi];
        const std::string what = "mesh " + std::to_string(node.mesh) + " primitive " + std::to_string(pi);
        const int mode = p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode;
        if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN) {
          ++skipped_primitives;
          continue;
        }
        const auto pos_it = p.attributes.find("POSITION");
        if (pos_it == p.attributes.end()) throw InputError(path, what + ": no POSITION attribute");
        const std::vector<double> pos = read_accessor(path, model, pos_it->second, TINYGLTF_TYPE_VEC3, what + " POSITION");
        const size_t nv = pos.size() / 3;
        const uint32_t first = static_cast<uint32_t>(scene.positions.size());
        for (size_t v = 0; v < nv; ++v) {
          const glm::dvec4 w = m * glm::dvec4(pos[3 * v], pos[3 * v + 1], pos[3 * v + 2], 1.0);
          const Vec3 p3 = Vec3(w) / w.w;
          if (!std::isfinite(p3.x) || !std::isfinite(p3.y) || !std::isfinite(p3.z))
            throw InputError(path, what + ": vertex " + std::to_string(v) + " is not finite");
          scene.positions.push_back(p3);
        }
        int mat = p.material;
        if (mat >= int(scene.materials.size())) throw InputError(path, what + ": material " + std::to_string(mat) + " does not exist");
        if (mat < 0) {
          if (default_index < 0) {
            default_index = int(scene.materials.size());
            scene.materials.push_back(default_material());
            scene.warnings.push_back("primitives without a material get the default: diffuse, Kd = 0.5");
          }
          mat = default_index;
        }
        // Texture coordinates (v flipped: glTF's points down, texture.h's up); a primitive without
        // them takes the untextured variant of its material.
        std::vector<Vec2> uv(nv, Vec2(0.0));
        if (scene.materials[size_t(mat)].textured()) {
          const std::string set = "TEXCOORD_" + std::to_string(texcoord_set[size_t(mat)]);
          const auto uv_it = p.attributes.find(set);
          if (uv_it == p.attributes.end()) {
            scene.warnings.push_back(what + ": no " + set + " for its material's texture; it takes the texture's mean albedo");
            mat = int(material_without_coordinates(scene, uint32_t(mat)));
          } else {
            const std::vector<double> t = read_accessor(path, model, uv_it->second, TINYGLTF_TYPE_VEC2, what + " " + set);
            if (t.size() / 2 != nv) throw InputError(path, what + ": " + set + " has " + std::to_string(t.size() / 2) + " entries for " + std::to_string(nv) + " vertices");
            const int type = model.accessors[size_t(uv_it->second)].componentType;
            const double scale = type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ? 1.0 / 255 : type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ? 1.0 / 65535 : 1.0;
            for (size_t v = 0; v < nv; ++v) {
              uv[v] = Vec2(t[2 * v] * scale, 1.0 - t[2 * v + 1] * scale);
              if (!std::isfinite(uv[v].x) || !std::isfinite(uv[v].y)) throw InputError(path, what + ": " + set + " of vertex " + std::to_string(v) + " is not finite");
            }
          }
        }
        for (auto tri : primitive_triangles(path, model, p, nv, what)) {
          if (flips) std::swap(tri[1], tri[2]);
          const std::array<Vec2, 3> tri_uv{uv[tri[0]], uv[tri[1]], uv[tri[2]]};
          for (uint32_t& v : tri) v += first;
          if (is_degenerate_triangle(scene.positions[tri[0]], scene.positions[tri[1]], scene.positions[tri[2]])) {
            ++degenerate;
            continue;
          }
          scene.triangles.push_back(tri);
          scene.triangle_material.push_back(uint32_t(mat));
          scene.triangle_uv.push_back(tri_uv);
          for (uint32_t v : tri) scene.bounds.extend(scene.positions[v]);
        }
      }
    }
    // KHR_lights_punctual: lights shine along the node's local -Z from its origin.
    if (const auto it = node.extensions.find("KHR_lights_punctual"); it != node.extensions.end()) {
      const int li = int(number_or(it->second, "light", -1));
      if (li < 0 || size_t(li) >= model.lights.size()) throw InputError(path, "node " + std::to_string(ni) + ": light " + std::to_string(li) + " does not exist");
      const tinygltf::Light& l = model.lights[size_t(li)];
      std::vector<double> colour = l.color;
      colour.resize(3, 1.0);
      const Vec3 c = Vec3(colour[0], colour[1], colour[2]) * l.intensity;
      const Vec3 origin = Vec3(m * glm::dvec4(0, 0, 0, 1));
      const Vec3 axis = glm::normalize(Vec3(m * glm::dvec4(0, 0, -1, 0)));
      const std::string name = "light " + std::to_string(li) + (l.name.empty() ? "" : " ('" + l.name + "')");
      if (l.range > 0) scene.warnings.push_back(name + ": range is ignored (light falls off as 1/d^2)");
      if (l.type == "point") {
        out.lights.points.push_back({origin, c});
      } else if (l.type == "spot") {
        SpotLight s;
        s.position = origin;
        s.axis = axis;
        s.intensity = c;
        s.inner_deg = l.spot.innerConeAngle * 180.0 / std::numbers::pi;
        s.outer_deg = l.spot.outerConeAngle * 180.0 / std::numbers::pi;
        out.lights.spots.push_back(s);
      } else if (l.type == "directional") {
        out.lights.suns.push_back({-axis, c, 0.0});  // a delta light: glTF's directional has no size
      } else {
        throw InputError(path, name + ": unknown type '" + l.type + "' (expected point, spot or directional)");
      }
    }
    for (int c : node.children) visit(c, m);
    depth_guard[size_t(ni)] = 0;
  };
  for (int r : roots) visit(r, Mat4(1.0));
  if (skipped_primitives > 0) scene.warnings.push_back("skipped " + std::to_string(skipped_primitives) + " primitives of points or lines");
  if (degenerate > 0) scene.warnings.push_back("skipped " + std::to_string(degenerate) + " degenerate (zero-area) triangles");
  if (scene.triangles.empty()) throw InputError(path, "the scene has no (non-degenerate) triangles");
  if (scene.textures.empty()) scene.triangle_uv.clear();  // no texture: no coordinates to keep
  return out;
}

bool is_gltf_path(const std::string& path) {
  const std::string ext = lower_extension(path);
  return ext == ".gltf" || ext == ".glb";
}

SceneFile load_scene_file(const std::string& path) {
  if (is_gltf_path(path)) return load_gltf_scene(path);
  return SceneFile{load_obj_scene(path), {}};  // .obj, and (as always) any other name
}

}  // namespace shbake
