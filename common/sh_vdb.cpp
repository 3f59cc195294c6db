// OpenVDB reading and writing of SH probe volumes. See sh_vdb.h.
#include "sh_vdb.h"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>

#include <openvdb/io/Stream.h>
#include <openvdb/openvdb.h>

#include "atomic_file.h"
#include "error.h"
#include "number_format.h"
#include "probe_visibility.h"
#include "sh.h"
#include "sh_ply.h"

namespace shbake {

namespace {

void initialize_openvdb() {
  static std::once_flag once;
  std::call_once(once, [] { openvdb::initialize(); });
}

/// "(i, j, k)": a voxel's index coordinates, for messages.
std::string voxel_text(const std::array<int32_t, 3>& c) {
  return "(" + std::to_string(c[0]) + ", " + std::to_string(c[1]) + ", " + std::to_string(c[2]) + ")";
}

/// The atlas voxel of texel (tx, ty) of the probe at index c, visibility resolution n (format 2);
/// the writer and the reader check atlas_fits first.
openvdb::Coord visibility_texel(const std::array<int32_t, 3>& c, int n, int tx, int ty) {
  return openvdb::Coord(c[0] * n + tx, c[1] * n + ty, c[2]);
}

/// Whether every texel of the probe at index c has an atlas voxel within int32.
bool atlas_fits(const std::array<int32_t, 3>& c, int n) {
  constexpr int64_t lo = std::numeric_limits<int32_t>::min(), hi = std::numeric_limits<int32_t>::max();
  for (int a = 0; a < 2; ++a)
    if (int64_t(c[a]) * n < lo || int64_t(c[a]) * n + (n - 1) > hi) return false;
  return true;
}

void put_metadata(openvdb::MetaMap& m, const ShVolume& v) {
  m.insertMeta("shbake_format", openvdb::Int32Metadata(kShVdbVersion));
  m.insertMeta("sh_order", openvdb::Int32Metadata(v.order));
  if (v.visibility_resolution > 0) m.insertMeta("visibility_resolution", openvdb::Int32Metadata(v.visibility_resolution));
  for (const auto& [key, value] : v.metadata) m.insertMeta(key, openvdb::StringMetadata(value));
}

}  // namespace

std::string ShVolume::meta(const std::string& key, const std::string& fallback) const {
  for (const auto& [k, v] : metadata)
    if (k == key) return v;
  return fallback;
}

int probe_max_band(const ShVolume& v, size_t p) {
  return highest_nonzero_band(&v.coeffs[p * size_t(v.coeff_count()) * 3], v.coeff_count());
}

VdbWriteStats write_sh_vdb(const std::string& path, const ShVolume& v, bool compress) {
  initialize_openvdb();
  const auto t0 = std::chrono::steady_clock::now();
  const size_t np = v.probe_count(), nk = v.coeff_count();
  if (v.coeffs.size() != np * nk * 3 || v.rel_errors.size() != np || v.offsets.size() != np || v.moved.size() != np ||
      v.visibility.size() != np * size_t(v.visibility_texels()) * 2 || (!v.interpolated.empty() && v.interpolated.size() != np))
    throw std::logic_error("write_sh_vdb: inconsistent array sizes");
  for (float d : v.visibility)
    if (!std::isfinite(d) || d < 0) throw InputError(path, "refusing to write a negative or non-finite visibility moment");
  for (size_t j = 0; j < v.coeffs.size(); ++j)
    if (!std::isfinite(v.coeffs[j]))
      throw InputError(path, "refusing to write a non-finite SH coefficient at probe " + std::to_string(j / (nk * 3)));
  for (size_t p = 0; p < np; ++p)
    if (!std::isfinite(v.rel_errors[p]) || !std::isfinite(v.offsets[p][0]) || !std::isfinite(v.offsets[p][1]) ||
        !std::isfinite(v.offsets[p][2]))
      throw InputError(path, "refusing to write a non-finite value at probe " + std::to_string(p));

  // OpenVDB refuses a scale whose cube is under 3e-15 (a voxel under about 1.45e-5) with an
  // ArithmeticError that names no file; refuse it here with the number and what to do.
  openvdb::math::Transform::Ptr transform;
  try {
    if (!(std::isfinite(v.voxel) && v.voxel > 0)) throw openvdb::ArithmeticError("not a positive number");
    transform = openvdb::math::Transform::createLinearTransform(v.voxel);
  } catch (const openvdb::ArithmeticError&) {
    throw InputError(path, "voxel size " + format_double(v.voxel) +
                               " cannot be stored: OpenVDB's transform needs a positive voxel whose cube is at least 3e-15 "
                               "(a voxel of about 1.45e-5 or more; scale the scene up)");
  }
  openvdb::GridPtrVec grids;
  // Sparse in the bands: grid sh_k is active only at the probes that store band l(k), those whose
  // highest nonzero band is at least l(k); a reader's getValue elsewhere gives the background, 0.
  std::vector<int> max_band(np);
  for (size_t p = 0; p < np; ++p) max_band[p] = probe_max_band(v, p);
  for (size_t k = 0; k < nk; ++k) {
    auto grid = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
    grid->setName("sh_" + std::to_string(k));
    grid->setTransform(transform->copy());
    auto acc = grid->getAccessor();
    for (size_t p = 0; p < np; ++p) {
      if (k > 0 && sh_band(int(k)) > max_band[p]) continue;
      const auto& c = v.coords[p];
      acc.setValue(openvdb::Coord(c[0], c[1], c[2]),
                   openvdb::Vec3s(v.coeffs[(p * nk + k) * 3], v.coeffs[(p * nk + k) * 3 + 1], v.coeffs[(p * nk + k) * 3 + 2]));
    }
    put_metadata(*grid, v);
    grid->insertMeta("sh_index", openvdb::Int32Metadata(int(k)));
    grids.push_back(grid);
  }
  {
    auto grid = openvdb::FloatGrid::create(0.0f);
    grid->setName("rel_error");
    grid->setTransform(transform->copy());
    auto acc = grid->getAccessor();
    for (size_t p = 0; p < np; ++p) acc.setValue(openvdb::Coord(v.coords[p][0], v.coords[p][1], v.coords[p][2]), v.rel_errors[p]);
    put_metadata(*grid, v);
    grids.push_back(grid);
  }
  {
    auto grid = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
    grid->setName("probe_offset");
    grid->setTransform(transform->copy());
    auto acc = grid->getAccessor();
    for (size_t p = 0; p < np; ++p)
      if (v.moved[p])
        acc.setValue(openvdb::Coord(v.coords[p][0], v.coords[p][1], v.coords[p][2]),
                     openvdb::Vec3s(v.offsets[p][0], v.offsets[p][1], v.offsets[p][2]));
    put_metadata(*grid, v);
    grids.push_back(grid);
  }
  if (std::any_of(v.interpolated.begin(), v.interpolated.end(), [](uint8_t s) { return s != 0; })) {
    auto grid = openvdb::FloatGrid::create(0.0f);
    grid->setName("probe_interpolated");
    grid->setTransform(transform->copy());
    auto acc = grid->getAccessor();
    for (size_t p = 0; p < np; ++p)
      if (v.interpolated[p]) acc.setValue(openvdb::Coord(v.coords[p][0], v.coords[p][1], v.coords[p][2]), float(v.interpolated[p]));
    put_metadata(*grid, v);
    grids.push_back(grid);
  }
  // Depth moments, as two atlases: texel (tx, ty) of the probe at index (i, j, k) is voxel
  // (N i + tx, N j + ty, k) of visibility_mean (and of visibility_mean2), so a leaf of 8^3 voxels
  // holds whole octahedral maps. Format 1 had a grid per texel and moment (128 at N = 8), and
  // every OpenVDB grid costs about 10 kB of tree masks, however few its voxels: 1.3 MB of the
  // built-in box's 2 MB file at --voxel 50 (docs/LEAVE-OUT.md). The atlases' scale, voxel / N
  // across and voxel along z, lays each map over its probe's voxel.
  //
  // Most texels of most probes see no surface within the cap (80% of them on the built-in box at
  // --voxel 25, 78% on McGuire's at 0.1), and such a texel holds exactly the cap and its square,
  // as bake_probe_depth computes them. That value is each atlas's background, and only the texels
  // that differ from it bit for bit are stored: lossless.
  if (const int n = v.visibility_resolution; n > 0) {
    openvdb::math::Transform::Ptr atlas_transform;
    try {
      openvdb::math::Mat4d scale = openvdb::math::Mat4d::identity();
      scale.setToScale(openvdb::Vec3d(v.voxel / n, v.voxel / n, v.voxel));
      atlas_transform = openvdb::math::Transform::createLinearTransform(scale);
    } catch (const openvdb::ArithmeticError&) {
      throw InputError(path, "voxel size " + format_double(v.voxel) + " with visibility resolution " + std::to_string(n) +
                                 " cannot be stored: OpenVDB's transform needs the atlas's texel (voxel / resolution) "
                                 "squared times the voxel to be at least 3e-15 (scale the scene up, or lower "
                                 "--visibility-resolution)");
    }
    for (size_t p = 0; p < np; ++p)
      if (!atlas_fits(v.coords[p], n))
        throw InputError(path, "probe " + voxel_text(v.coords[p]) + " lies too far from the origin, in voxels, for the depth moments' atlas (index times " +
                                   std::to_string(n) + " beyond 32 bits): lower --visibility-resolution or use a larger voxel");
    const double cap = kVisibilityMaxDistanceVoxels * v.voxel;
    const float capped[2] = {static_cast<float>(cap), static_cast<float>(cap * cap)};
    for (int i = 0; i < 2; ++i) {
      auto grid = openvdb::FloatGrid::create(capped[i]);
      grid->setName(i == 0 ? "visibility_mean" : "visibility_mean2");
      grid->setTransform(atlas_transform->copy());
      auto acc = grid->getAccessor();
      for (size_t p = 0; p < np; ++p)
        for (int t = 0; t < v.visibility_texels(); ++t) {
          const float d = v.visibility[(p * v.visibility_texels() + t) * 2 + i];
          if (std::bit_cast<uint32_t>(d) != std::bit_cast<uint32_t>(capped[i]))
            acc.setValue(visibility_texel(v.coords[p], n, t % n, t / n), d);
        }
      put_metadata(*grid, v);
      grids.push_back(grid);
    }
  }
  openvdb::MetaMap file_meta;
  put_metadata(file_meta, v);

  AtomicFile out(path);  // OpenVDB's io::File writes by name: to the temporary file
  try {
    openvdb::io::File file(out.path_for_writer());
    uint32_t flags = openvdb::io::COMPRESS_ACTIVE_MASK;
    if (compress && openvdb::io::Archive::hasBloscCompression()) flags |= openvdb::io::COMPRESS_BLOSC;
    file.setCompression(flags);
    file.write(grids, file_meta);
    file.close();
  } catch (const std::exception& e) {
    throw InputError(path, std::string("cannot write the volume: ") + e.what());
  }
  out.commit();
  VdbWriteStats stats;
  stats.bytes = std::filesystem::file_size(path);
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return stats;
}

namespace {

/// The grids and file metadata of an OpenVDB file, as io::Stream reads them.
struct VdbContents {
  openvdb::GridPtrVecPtr grids;
  openvdb::MetaMap::Ptr file_meta;
};

/// Reads the whole file; a missing, empty, truncated or unreadable file is an InputError.
VdbContents read_vdb_contents(const std::string& path) {
  if (!std::filesystem::exists(path)) throw InputError(path, "cannot open file");
  if (std::filesystem::is_regular_file(path) && std::filesystem::file_size(path) == 0) throw InputError(path, "empty file (expected OpenVDB)");
  VdbContents contents;
  try {
    // Read through a stream that throws at the end of the file: OpenVDB does not check its reads,
    // so on a truncated file it took garbage past the end for string lengths (a 35 s, 450 MB
    // allocation for a file of 400 bytes). io::Stream reads what io::File writes, in order.
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path, "cannot open file");
    in.exceptions(std::ios::failbit | std::ios::badbit);
    try {
      openvdb::io::Stream stream(in, /*delayLoad=*/false);
      contents.grids = stream.getGrids();
      contents.file_meta = stream.getMetadata();
    } catch (const std::ios_base::failure&) {
      throw InputError(path, "not a readable OpenVDB file: truncated (it ends inside the data)");
    }
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    // OpenVDB's message can hold whatever bytes a corrupt file had where a name belongs (a
    // truncated file gave a 450 MB "KeyError: Map    ..."): keep its start only.
    std::string what = e.what();
    if (what.size() > 160) what = what.substr(0, what.find_last_not_of(' ', 160) + 1) + " ... (corrupt or truncated file)";
    throw InputError(path, "not a readable OpenVDB file: " + what);
  }
  return contents;
}

/// Sets v.order from the file's sh_order (an integer in range) and v.metadata from its string metadata.
void read_order_and_metadata(const std::string& path, openvdb::MetaMap& file_meta, ShVolume& v) {
  const openvdb::Metadata::Ptr order_any = file_meta["sh_order"];
  if (!order_any) throw InputError(path, "no sh_order metadata");
  if (const auto i32 = file_meta.getMetadata<openvdb::Int32Metadata>("sh_order")) v.order = i32->value();
  else if (const auto i64 = file_meta.getMetadata<openvdb::Int64Metadata>("sh_order"))
    v.order = static_cast<int>(std::clamp<int64_t>(i64->value(), -1, 1000));
  else throw InputError(path, "sh_order metadata is a " + order_any->typeName() + " ('" + order_any->str() + "'), expected an integer");
  if (v.order < 0 || v.order > kMaxShOrder) throw InputError(path, "sh_order out of range 0.." + std::to_string(kMaxShOrder));
  for (auto m = file_meta.beginMeta(); m != file_meta.endMeta(); ++m)
    if (m->second->typeName() == openvdb::StringMetadata::staticTypeName()) v.metadata.emplace_back(m->first, m->second->str());
}

using GridsByName = std::map<std::string, openvdb::GridBase::Ptr>;

/// The grids sh_0 .. sh_<count - 1>, each a Vec3SGrid.
std::vector<openvdb::Vec3SGrid::Ptr> sh_grids(const std::string& path, const GridsByName& by_name, const ShVolume& v) {
  const int nk = v.coeff_count();
  std::vector<openvdb::Vec3SGrid::Ptr> sh(nk);
  for (int k = 0; k < nk; ++k) {
    auto it = by_name.find("sh_" + std::to_string(k));
    if (it == by_name.end()) throw InputError(path, "grid sh_" + std::to_string(k) + " is missing for sh_order " + std::to_string(v.order));
    sh[k] = openvdb::gridPtrCast<openvdb::Vec3SGrid>(it->second);
    if (!sh[k]) throw InputError(path, "grid sh_" + std::to_string(k) + " is not a Vec3SGrid");
  }
  return sh;
}

/// Takes the probes (the active voxels of sh_0) and their coefficients; sizes the other per-probe arrays.
void read_coefficients(const std::string& path, const std::vector<openvdb::Vec3SGrid::Ptr>& sh, ShVolume& v) {
  const int nk = v.coeff_count();
  v.voxel = sh[0]->voxelSize()[0];
  for (auto iter = sh[0]->cbeginValueOn(); iter; ++iter) {
    const openvdb::Coord c = iter.getCoord();
    v.coords.push_back({c.x(), c.y(), c.z()});
  }
  v.coeffs.assign(v.coords.size() * nk * 3, 0.0f);
  v.rel_errors.assign(v.coords.size(), 0.0f);
  v.offsets.assign(v.coords.size(), {0.f, 0.f, 0.f});
  v.moved.assign(v.coords.size(), 0);
  for (int k = 0; k < nk; ++k) {
    auto acc = sh[k]->getConstAccessor();
    for (size_t p = 0; p < v.coords.size(); ++p) {
      // An inactive voxel is a band the probe does not store: exactly zero, whatever value it holds.
      openvdb::Vec3s val(0.0f);
      if (!acc.probeValue(openvdb::Coord(v.coords[p][0], v.coords[p][1], v.coords[p][2]), val)) continue;
      for (int c = 0; c < 3; ++c) {
        if (!std::isfinite(val[c]))
          throw InputError(path, "grid sh_" + std::to_string(k) + ": non-finite coefficient at voxel " + voxel_text(v.coords[p]));
        v.coeffs[(p * nk + k) * 3 + c] = val[c];
      }
    }
  }
}

// rel_error and probe_offset are checked like the coefficients: a NaN here went on into the
// viewer's probe texture and, in a --reference, into the noise reported beside the true error.

/// Each probe's relative error from the rel_error grid, where there is one (a FloatGrid).
void read_rel_errors(const std::string& path, const GridsByName& by_name, ShVolume& v) {
  if (auto it = by_name.find("rel_error"); it != by_name.end())
    if (auto g = openvdb::gridPtrCast<openvdb::FloatGrid>(it->second)) {
      auto acc = g->getConstAccessor();
      for (size_t p = 0; p < v.coords.size(); ++p) {
        const float e = acc.getValue(openvdb::Coord(v.coords[p][0], v.coords[p][1], v.coords[p][2]));
        if (!std::isfinite(e))
          throw InputError(path, "grid rel_error: non-finite relative error " + format_double(e) + " at voxel " + voxel_text(v.coords[p]));
        v.rel_errors[p] = e;
      }
    }
}

/// The moved probes' offsets from the probe_offset grid, where there is one (a Vec3SGrid).
void read_offsets(const std::string& path, const GridsByName& by_name, ShVolume& v) {
  if (auto it = by_name.find("probe_offset"); it != by_name.end())
    if (auto g = openvdb::gridPtrCast<openvdb::Vec3SGrid>(it->second)) {
      auto acc = g->getConstAccessor();
      for (size_t p = 0; p < v.coords.size(); ++p) {
        const openvdb::Coord c(v.coords[p][0], v.coords[p][1], v.coords[p][2]);
        if (acc.isValueOn(c)) {
          const auto o = acc.getValue(c);
          if (!std::isfinite(o[0]) || !std::isfinite(o[1]) || !std::isfinite(o[2]))
            throw InputError(path, "grid probe_offset: non-finite offset (" + format_double(o[0]) + ", " + format_double(o[1]) + ", " +
                                       format_double(o[2]) + ") at voxel " + voxel_text(v.coords[p]));
          v.offsets[p] = {o[0], o[1], o[2]};
          v.moved[p] = 1;
        }
      }
    }
}

/// The interpolated probes' strides from the probe_interpolated grid, where there is one.
void read_interpolated(const std::string& path, const GridsByName& by_name, ShVolume& v) {
  if (auto it = by_name.find("probe_interpolated"); it != by_name.end())
    if (auto g = openvdb::gridPtrCast<openvdb::FloatGrid>(it->second)) {
      auto acc = g->getConstAccessor();
      v.interpolated.assign(v.coords.size(), 0);
      for (size_t p = 0; p < v.coords.size(); ++p) {
        const openvdb::Coord c(v.coords[p][0], v.coords[p][1], v.coords[p][2]);
        if (!acc.isValueOn(c)) continue;
        const float s = acc.getValue(c);
        if (!(s >= 2 && s <= 255) || s != std::floor(s))
          throw InputError(path, "grid probe_interpolated: stride " + format_double(s) + " at voxel " + voxel_text(v.coords[p]) +
                                     " (expected a whole number from 2 to 255)");
        v.interpolated[p] = static_cast<uint8_t>(s);
      }
    }
}

/// The depth moments, where the file's visibility_resolution says there are: the two atlases of
/// format 2, or format 1's grid per texel and moment (every grid then needed).
void read_visibility(const std::string& path, const openvdb::MetaMap& file_meta, const GridsByName& by_name, ShVolume& v) {
  const auto res = file_meta.getMetadata<openvdb::Int32Metadata>("visibility_resolution");
  if (!res || res->value() == 0) return;
  if (res->value() < 0 || res->value() > 64) throw InputError(path, "visibility_resolution " + std::to_string(res->value()) + " out of range 0..64");
  v.visibility_resolution = res->value();
  const int n = v.visibility_resolution, nt = v.visibility_texels();
  v.visibility.assign(v.coords.size() * size_t(nt) * 2, 0.0f);
  // Format 2: one atlas per moment, texel (tx, ty) at visibility_texel; format 1: a grid per texel
  // and moment, at the probe's own voxel.
  const bool atlas = by_name.count("visibility_mean") || by_name.count("visibility_mean2");
  if (atlas)
    for (const auto& c : v.coords)
      if (!atlas_fits(c, n)) throw InputError(path, "probe " + voxel_text(c) + ": its depth-moment texels lie beyond the index range of grid visibility_mean");
  for (int i = 0; i < 2; ++i)
    for (int t = 0; t < nt; ++t) {
      const std::string name = std::string(i == 0 ? "visibility_mean" : "visibility_mean2") + (atlas ? "" : "_" + std::to_string(t));
      const auto it = by_name.find(name);
      const auto g = it == by_name.end() ? nullptr : openvdb::gridPtrCast<openvdb::FloatGrid>(it->second);
      if (!g) throw InputError(path, "grid " + name + " is missing or not a FloatGrid (visibility_resolution " + std::to_string(n) + ")");
      auto acc = g->getConstAccessor();
      for (size_t p = 0; p < v.coords.size(); ++p) {
        const auto& c = v.coords[p];
        const float d = acc.getValue(atlas ? visibility_texel(c, n, t % n, t / n) : openvdb::Coord(c[0], c[1], c[2]));
        if (!std::isfinite(d) || d < 0)
          throw InputError(path, "grid " + name + ": negative or non-finite moment " + format_double(d) + " at probe " + voxel_text(c));
        v.visibility[(p * nt + t) * 2 + i] = d;
      }
    }
}

}  // namespace

ShVolume read_sh_vdb(const std::string& path) {
  initialize_openvdb();
  const VdbContents contents = read_vdb_contents(path);
  GridsByName by_name;
  for (const auto& g : *contents.grids) by_name[g->getName()] = g;
  auto it0 = by_name.find("sh_0");
  if (it0 == by_name.end()) throw InputError(path, "no sh_0 grid: not an SH probe volume (expected grids sh_0 .. sh_N)");
  ShVolume v;
  read_order_and_metadata(path, *contents.file_meta, v);
  const std::vector<openvdb::Vec3SGrid::Ptr> sh = sh_grids(path, by_name, v);
  read_coefficients(path, sh, v);
  read_rel_errors(path, by_name, v);
  read_offsets(path, by_name, v);
  read_interpolated(path, by_name, v);
  read_visibility(path, *contents.file_meta, by_name, v);
  return v;
}

}  // namespace shbake
