// How the processes of one bake agree: what bake() asks of MPI ranks, with a do-nothing single process as the default.
#pragma once

#include <cstdint>
#include <vector>

#include "bake_state.h"

namespace shbake {

/// The collectives bake() calls when one bake runs as several processes (baker/mpi_collective.h
/// implements them with MPI; the library itself does not link MPI). Every rank calls each of them
/// at the same point of the bake, in the same order. The default is one process: they return
/// their argument.
class Collective {
 public:
  virtual ~Collective() = default;
  virtual int rank() const { return 0; }
  virtual int size() const { return 1; }
  /// Element-wise sums over the ranks, given to every rank.
  virtual void sum(std::vector<uint64_t>& /*values*/) const {}
  virtual void sum(std::vector<double>& /*values*/) const {}
  /// The exact sums of every rank's statistics (and their counts), given to every rank.
  virtual void sum(ExactStatistics& /*stats*/) const {}
  /// Rank 0's value, given to every rank.
  virtual void broadcast(std::vector<uint64_t>& /*values*/) const {}
  /// Every rank's batch ranges, joined, given to every rank.
  virtual void join(BatchSet& /*batches*/) const {}
};

}  // namespace shbake
