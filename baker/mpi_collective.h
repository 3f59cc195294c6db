// The bake's collectives over MPI ranks (Open MPI): built only where CMake finds MPI.
#pragma once

#include <mpi.h>

#include "collective.h"

namespace shbake {

/// Collective over MPI_COMM_WORLD. The exact statistics are summed with MPI_Allreduce on a
/// datatype of ExactStatistics::kLimbs uint64 and a commutative op that adds them as integers
/// (ExactStatistics::add_slot), so the sums are the same bits for any number of ranks.
class MpiCollective : public Collective {
 public:
  MpiCollective();
  ~MpiCollective() override;
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void sum(std::vector<uint64_t>& values) const override;
  void sum(std::vector<double>& values) const override;
  void sum(ExactStatistics& stats) const override;
  void broadcast(std::vector<uint64_t>& values) const override;
  void join(BatchSet& batches) const override;

 private:
  int rank_ = 0, size_ = 1;
  MPI_Datatype slot_type_ = MPI_DATATYPE_NULL;
  MPI_Op slot_sum_ = MPI_OP_NULL;
};

/// True when this process was started by mpirun, mpiexec or srun (their environment variables),
/// so that a plain `shbake bake` never initialises MPI.
bool launched_by_mpi();

}  // namespace shbake
