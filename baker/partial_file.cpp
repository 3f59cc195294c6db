// Partial and checkpoint files. See partial_file.h.
#include "partial_file.h"

#include <bit>
#include <cstring>
#include <fstream>

#include <nlohmann/json.hpp>

#include "atomic_file.h"
#include "error.h"
#include "fnv_hash.h"

namespace shbake {

namespace {

constexpr char kMagic[] = "shbake-partial 1\n";
constexpr size_t kMagicSize = sizeof(kMagic) - 1;
/// A header larger than this is not one of ours (it holds settings and ranges, not data).
constexpr uint64_t kMaxHeaderBytes = uint64_t(1) << 30;

// The files are little-endian: the machines shbake runs on are (x86-64, arm64 Linux).
static_assert(std::endian::native == std::endian::little, "partial files are written little-endian");

nlohmann::json counts_json(const BatchCounts& c) {
  return {{"paths", c.paths},          {"nodes", c.nodes},
          {"path_rays", c.path_rays},  {"shadow_rays", c.shadow_rays},
          {"gather_rays", c.gather_rays}, {"roulette_skipped", c.roulette_skipped},
          {"unlit_skipped", c.unlit_skipped},
          {"connected_c0", c.connected_c0}, {"compensated_c0", c.compensated_c0}};
}

BatchCounts counts_from(const nlohmann::json& j) {
  BatchCounts c;
  c.paths = j.at("paths");
  c.nodes = j.at("nodes");
  c.path_rays = j.at("path_rays");
  c.shadow_rays = j.at("shadow_rays");
  c.gather_rays = j.at("gather_rays");
  c.roulette_skipped = j.at("roulette_skipped");
  c.unlit_skipped = j.value("unlit_skipped", uint64_t(0));  // absent from the files of before 2026-12-24
  c.connected_c0 = j.at("connected_c0");
  c.compensated_c0 = j.at("compensated_c0");
  return c;
}

nlohmann::json header_json(const PartialFile& p) {
  nlohmann::json settings = nlohmann::json::array();
  for (const auto& [name, value] : p.fingerprint.settings) settings.push_back({name, value});
  nlohmann::json ranges = nlohmann::json::array();
  for (const auto& [first, end] : p.state.done.ranges()) ranges.push_back({first, end});
  return {{"kind", p.kind},
          {"fingerprint", p.fingerprint.digest()},
          {"settings", settings},
          {"scene_hash", p.fingerprint.scene_hash},
          {"points_hash", p.fingerprint.points_hash},
          {"args", p.args},
          {"cwd", p.cwd},
          {"plan_batches", p.plan_batches},
          {"batch_paths", p.state.batch_paths},
          {"seconds", p.state.seconds},
          {"batches", ranges},
          {"count", p.state.stats.count()},
          {"slots", p.state.stats.slots()},
          {"scale_exponent", p.state.stats.scale_exponent()},
          {"counts", counts_json(p.state.counts)}};
}

/// The header's contents; the sums are allocated (zero) only with `sums`.
PartialFile from_header(const nlohmann::json& h, const std::string& path, bool sums) {
  PartialFile p;
  p.kind = h.at("kind");
  for (const auto& s : h.at("settings")) p.fingerprint.settings.emplace_back(s.at(0), s.at(1));
  p.fingerprint.scene_hash = h.at("scene_hash");
  p.fingerprint.points_hash = h.at("points_hash");
  if (p.fingerprint.digest() != h.at("fingerprint").get<std::string>())
    throw InputError(path, "its fingerprint does not match its settings (the header was edited or damaged)");
  p.args = h.at("args").get<std::vector<std::string>>();
  p.cwd = h.at("cwd");
  p.plan_batches = h.at("plan_batches");
  p.state.batch_paths = h.at("batch_paths");
  p.state.seconds = h.at("seconds");
  for (const auto& r : h.at("batches")) p.state.done.add(r.at(0).get<uint64_t>(), r.at(1).get<uint64_t>());
  p.state.counts = counts_from(h.at("counts"));
  const uint64_t count = h.at("count");
  if (count != p.state.done.size())
    throw InputError(path, "it counts " + std::to_string(count) + " batches but lists " + std::to_string(p.state.done.size()));
  p.state.stats = ExactStatistics(sums ? h.at("slots").get<size_t>() : 0, h.at("scale_exponent").get<int>());
  p.state.stats.set_count(count);
  return p;
}

}  // namespace

void write_partial(const std::string& path, const PartialFile& partial) {
  AtomicFile file(path);
  std::ostream& out = file.stream();
  FnvHash hash;  // over the file's bytes as they are written or read, for its last eight bytes
  auto put = [&](const void* data, size_t n) {
    out.write(static_cast<const char*>(data), static_cast<std::streamsize>(n));
    hash.bytes(data, n);
  };
  put(kMagic, kMagicSize);
  const std::string header = header_json(partial).dump();
  const uint64_t n = header.size();
  put(&n, sizeof n);
  put(header.data(), header.size());
  const auto& limbs = partial.state.stats.limbs();
  put(limbs.data(), limbs.size() * sizeof(uint64_t));
  const uint64_t h = hash.value();
  out.write(reinterpret_cast<const char*>(&h), sizeof h);
  file.commit();
}

PartialFile read_partial(const std::string& path, bool header_only) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw InputError(path, "cannot open the partial file");
  const uint64_t size = static_cast<uint64_t>(in.tellg());
  in.seekg(0);
  FnvHash hash;  // over the file's bytes as they are written or read, for its last eight bytes
  auto get = [&](void* data, size_t n, const char* what) {
    if (!in.read(static_cast<char*>(data), static_cast<std::streamsize>(n)))
      throw InputError(path, std::string("truncated: the file ends inside its ") + what + " (" + std::to_string(size) + " bytes)");
    hash.bytes(data, n);
  };
  char magic[kMagicSize];
  get(magic, kMagicSize, "first line");
  if (std::memcmp(magic, kMagic, kMagicSize) != 0)
    throw InputError(path, "not a shbake partial or checkpoint (expected the first line 'shbake-partial 1')");
  uint64_t n = 0;
  get(&n, sizeof n, "header length");
  if (n > kMaxHeaderBytes || n > size) throw InputError(path, "damaged: a header of " + std::to_string(n) + " bytes in a file of " + std::to_string(size));
  std::string header(n, '\0');
  get(header.data(), n, "header");
  PartialFile p;
  uint64_t slots = 0;
  try {
    const nlohmann::json h = nlohmann::json::parse(header);
    p = from_header(h, path, !header_only);
    slots = h.at("slots");
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, std::string("damaged header: ") + e.what());
  }
  const uint64_t expected = kMagicSize + sizeof n + n + slots * ExactStatistics::kLimbs * sizeof(uint64_t) + sizeof(uint64_t);
  if (size != expected)
    throw InputError(path, (size < expected ? "truncated: " : "damaged: ") + std::to_string(size) + " bytes where its header implies " +
                               std::to_string(expected));
  if (header_only) return p;
  auto& limbs = p.state.stats.mutable_limbs();
  get(limbs.data(), limbs.size() * sizeof(uint64_t), "sums");
  uint64_t stored = 0;
  if (!in.read(reinterpret_cast<char*>(&stored), sizeof stored)) throw InputError(path, "truncated: no closing hash");
  if (stored != hash.value()) throw InputError(path, "damaged: its contents do not match its closing hash");
  return p;
}

}  // namespace shbake
