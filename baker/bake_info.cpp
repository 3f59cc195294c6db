// shbake info: reads a baked .ply or .vdb through common/'s readers and describes it. See bake_info.h.
#include "bake_info.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <filesystem>
#include <set>
#include <system_error>

#include <nlohmann/json.hpp>

#include "error.h"
#include "number_format.h"
#include "sh_ply.h"
#include "sh_vdb.h"

namespace shbake {

namespace {

using Metadata = std::vector<std::pair<std::string, std::string>>;

/// The keys describe_bake_file gives fields of their own; every other key is a setting.
bool is_named_key(const std::string& key) {
  static const std::set<std::string> named = {"sh_function", "sh_basis", "units", "scene", "paths", "estimated_relative_error"};
  return named.count(key) > 0;
}

std::optional<std::string> first_value(const Metadata& meta, const std::string& key) {
  for (const auto& [k, v] : meta)
    if (k == key) return v;
  return std::nullopt;
}

std::optional<uint64_t> parse_count(const std::string& path, const std::string& key, const std::optional<std::string>& text) {
  if (!text) return std::nullopt;
  uint64_t n = 0;
  const char *begin = text->data(), *end = begin + text->size();
  const std::from_chars_result r = std::from_chars(begin, end, n);
  if (text->empty() || r.ec != std::errc() || r.ptr != end)
    throw InputError(path, "metadata " + key + " is '" + *text + "', expected a whole number");
  return n;
}

std::optional<double> parse_number(const std::string& path, const std::string& key, const std::optional<std::string>& text) {
  if (!text) return std::nullopt;
  const std::optional<double> x = parse_double(*text);
  if (!x) throw InputError(path, "metadata " + key + " is '" + *text + "', expected a number");
  return x;
}

/// The fields every file has: order and metadata.
void describe_metadata(const std::string& path, int order, const Metadata& meta, BakeFileInfo& info) {
  info.sh_order = order;
  info.coefficients = (order + 1) * (order + 1);
  info.sh_function = first_value(meta, "sh_function");
  info.sh_basis = first_value(meta, "sh_basis");
  info.units = first_value(meta, "units");
  info.scene = first_value(meta, "scene");
  info.paths = parse_count(path, "paths", first_value(meta, "paths"));
  info.estimated_relative_error = parse_number(path, "estimated_relative_error", first_value(meta, "estimated_relative_error"));
  for (const auto& entry : meta)
    if (!is_named_key(entry.first)) info.settings.push_back(entry);
}

/// Vertices that repeat an earlier vertex's position with the exactly opposite normal: the back
/// copies make_sh_mesh appends (compared by value, so that a zero component matches its negation).
size_t count_back_copies(const ShMesh& mesh) {
  std::set<std::array<float, 6>> seen;
  size_t copies = 0;
  for (size_t v = 0; v < mesh.vertex_count(); ++v) {
    const auto& p = mesh.positions[v];
    const auto& n = mesh.normals[v];
    if (seen.count({p[0], p[1], p[2], -n[0], -n[1], -n[2]})) ++copies;
    seen.insert({p[0], p[1], p[2], n[0], n[1], n[2]});
  }
  return copies;
}

void describe_ply(const std::string& path, BakeFileInfo& info) {
  const ShMesh mesh = read_sh_ply(path);
  info.kind = BakeFileKind::Vertices;
  describe_metadata(path, mesh.order, mesh.metadata, info);
  info.vertices = mesh.vertex_count();
  info.mirror_vertices = size_t(std::count(mesh.kinds.begin(), mesh.kinds.end(), static_cast<uint8_t>(SampleKind::Mirror)));
  info.back_copies = count_back_copies(mesh);
  info.faces = mesh.faces.size();
  info.points_by_max_band.assign(size_t(mesh.order) + 1, 0);
  for (size_t v = 0; v < mesh.vertex_count(); ++v) ++info.points_by_max_band[size_t(vertex_max_band(mesh, v))];
}

void describe_vdb(const std::string& path, BakeFileInfo& info) {
  const ShVolume volume = read_sh_vdb(path);
  info.kind = BakeFileKind::Probes;
  describe_metadata(path, volume.order, volume.metadata, info);
  info.probes = volume.probe_count();
  info.moved_probes = size_t(std::count(volume.moved.begin(), volume.moved.end(), uint8_t(1)));
  for (size_t p = 0; p < volume.probe_count(); ++p) info.interpolated_probes += volume.is_interpolated(p);
  info.voxel_size = volume.voxel;
  info.points_by_max_band.assign(size_t(volume.order) + 1, 0);
  for (size_t p = 0; p < volume.probe_count(); ++p) ++info.points_by_max_band[size_t(probe_max_band(volume, p))];
}

std::string or_absent(const std::optional<std::string>& s) { return s ? *s : "(absent)"; }

/// Lines of "name  value" with the values in one column after the longest name (a name without
/// a value, a heading, stands alone).
std::string aligned(const std::vector<std::pair<std::string, std::string>>& rows) {
  size_t width = 0;
  for (const auto& row : rows) width = std::max(width, row.first.size());
  std::string out;
  for (const auto& [name, value] : rows)
    out += value.empty() ? name + "\n" : name + std::string(width - name.size() + 2, ' ') + value + "\n";
  return out;
}

}  // namespace

const char* bake_file_kind_name(BakeFileKind kind) { return kind == BakeFileKind::Vertices ? "vertices" : "probes"; }

BakeFileInfo describe_bake_file(const std::string& path) {
  namespace fs = std::filesystem;
  const bool ply = path.ends_with(".ply"), vdb = path.ends_with(".vdb");
  if (!ply && !vdb) throw InputError(path, "expected a .ply (vertices) or .vdb (probes) file");
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(path, "is a directory, not a baked file");
  BakeFileInfo info;
  info.path = path;
  if (ply) describe_ply(path, info);
  else describe_vdb(path, info);
  info.file_bytes = fs::file_size(path, ec);
  if (ec) throw InputError(path, "cannot read the file's size: " + ec.message());
  return info;
}

std::string format_bake_info_text(const BakeFileInfo& info) {
  const bool vertices = info.kind == BakeFileKind::Vertices;
  std::vector<std::pair<std::string, std::string>> rows = {
      {"file", info.path},
      {"file size", std::to_string(info.file_bytes) + " bytes"},
      {"kind", vertices ? "vertices (PLY)" : "probes (VDB)"},
      {"sh_order", std::to_string(info.sh_order) + " (" + std::to_string(info.coefficients) + " coefficients per channel)"},
      {"sh_function", or_absent(info.sh_function)},
      {"sh_basis", or_absent(info.sh_basis)},
      {"units", or_absent(info.units)},
      {"scene", or_absent(info.scene)},
      {"paths", info.paths ? std::to_string(*info.paths) : "(absent)"},
      {"estimated_relative_error", info.estimated_relative_error ? format_double(*info.estimated_relative_error) : "(absent)"}};
  if (vertices) {
    rows.push_back({"vertices", std::to_string(info.vertices) + " (" + std::to_string(info.back_copies) + " back copies, " +
                                    std::to_string(info.mirror_vertices) + " mirror)"});
    rows.push_back({"faces", std::to_string(info.faces)});
  } else {
    rows.push_back({"probes", std::to_string(info.probes) + " active voxels (" + std::to_string(info.moved_probes) + " moved off a surface, " +
                                  std::to_string(info.interpolated_probes) + " interpolated from a coarser lattice)"});
    rows.push_back({"voxel size", format_double(info.voxel_size)});
  }
  std::string bands;
  for (size_t l = 0; l < info.points_by_max_band.size(); ++l)
    if (info.points_by_max_band[l] > 0) bands += (bands.empty() ? "" : ", ") + std::to_string(info.points_by_max_band[l]) + " to band " + std::to_string(l);
  if (!bands.empty()) rows.push_back({"stored bands", bands});
  if (!info.settings.empty()) rows.push_back({"settings", ""});
  for (const auto& [key, value] : info.settings) rows.push_back({"  " + key, value});
  return aligned(rows);
}

nlohmann::json bake_info_json(const BakeFileInfo& info) {
  auto optional_json = [](const auto& x) { return x ? nlohmann::json(*x) : nlohmann::json(nullptr); };
  nlohmann::json j = {{"file", info.path},
                      {"file_bytes", info.file_bytes},
                      {"kind", bake_file_kind_name(info.kind)},
                      {"sh_order", info.sh_order},
                      {"coefficients", info.coefficients},
                      {"sh_function", optional_json(info.sh_function)},
                      {"sh_basis", optional_json(info.sh_basis)},
                      {"units", optional_json(info.units)},
                      {"scene", optional_json(info.scene)},
                      {"paths", optional_json(info.paths)},
                      {"estimated_relative_error", optional_json(info.estimated_relative_error)}};
  if (info.kind == BakeFileKind::Vertices) {
    j["vertices"] = info.vertices;
    j["back_copies"] = info.back_copies;
    j["mirror_vertices"] = info.mirror_vertices;
    j["faces"] = info.faces;
  } else {
    j["probes"] = info.probes;
    j["moved_probes"] = info.moved_probes;
    j["interpolated_probes"] = info.interpolated_probes;
    j["voxel_size"] = info.voxel_size;
  }
  j["points_by_max_band"] = info.points_by_max_band;
  nlohmann::json settings = nlohmann::json::object();
  for (const auto& [key, value] : info.settings)
    if (!settings.contains(key)) settings[key] = value;
  j["settings"] = settings;
  return j;
}

}  // namespace shbake
