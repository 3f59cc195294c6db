// Farm partials and checkpoints on disk: a bake's exact sums, counts and batches, with the fingerprint and command line they came from.
#pragma once

#include <string>
#include <vector>

#include "bake_state.h"
#include "fingerprint.h"

namespace shbake {

/// One file for both uses (docs/DISTRIBUTED.md): `--partial` writes the batches of `--batches A-B`
/// for `shbake merge`; `--checkpoint` writes a running bake's state for `--resume`.
///
/// Layout: the line "shbake-partial 1\n"; a little-endian uint64 n and n bytes of JSON (the header
/// below, the counts, the batch ranges, the slots and the scale); slots x 6 little-endian uint64
/// limbs (ExactStatistics); a uint64 FNV-1a hash of all that precedes it. A short file, a file
/// whose hash does not match, or one of another version is refused, naming the file.
struct PartialFile {
  std::string kind;  // "partial" or "checkpoint"
  BakeFingerprint fingerprint;
  /// The bake's command line after `shbake bake` (what `shbake merge` bakes the files' points
  /// from), and the directory it ran in (relative paths in it are relative to that).
  std::vector<std::string> args;
  std::string cwd;
  /// Batches in the bake's plan (--paths over the batch size); 0 when open-ended (--time).
  uint64_t plan_batches = 0;
  BakeState state;
};

/// Writes atomically (a temporary file renamed into place). Throws InputError naming the file.
void write_partial(const std::string& path, const PartialFile& partial);

/// Reads and checks one. Throws InputError naming the file and what is wrong with it. With
/// `header_only`, stops after the header and the file's length (the sums are not read, nor the
/// closing hash checked: what `shbake merge` needs to rebuild the job before it reads them all).
PartialFile read_partial(const std::string& path, bool header_only = false);

}  // namespace shbake
