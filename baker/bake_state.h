// What a bake has accumulated so far: the exact sums, the counts and which batches they hold.
#pragma once

#include <cstdint>

#include "batch_set.h"
#include "estimator.h"
#include "exact_statistics.h"

namespace shbake {

/// Everything a farm partial, a checkpoint or an MPI rank carries of a bake. Its statistics add
/// exactly (exact_statistics.h), so states of disjoint batch sets merge into the same bits in any
/// order, and a bake resumed from one continues as if it had never stopped.
struct BakeState {
  ExactStatistics stats{0, 0};
  BatchCounts counts;
  /// The batch ids whose estimates `stats` holds.
  BatchSet done;
  /// Light paths per batch (the same for every batch of a bake).
  uint32_t batch_paths = 0;
  /// Seconds the bake had run when the state was taken (a resumed --time bake counts on from it).
  double seconds = 0;
};

}  // namespace shbake
