// MPI collectives of a bake. See mpi_collective.h.
#include "mpi_collective.h"

#include <climits>
#include <cstdlib>
#include <stdexcept>

namespace shbake {

namespace {

/// The MPI_Op: adds `len` slots of raw limbs of `in` into `inout`.
void add_slots(void* in, void* inout, int* len, MPI_Datatype*) {
  const auto* from = static_cast<const uint64_t*>(in);
  auto* to = static_cast<uint64_t*>(inout);
  for (int i = 0; i < *len; ++i) ExactStatistics::add_slot(from + size_t(i) * ExactStatistics::kLimbs, to + size_t(i) * ExactStatistics::kLimbs);
}

int count_of(size_t n) {
  if (n > size_t(INT_MAX)) throw std::length_error("an MPI message of more than INT_MAX elements");
  return static_cast<int>(n);
}

}  // namespace

MpiCollective::MpiCollective() {
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  MPI_Type_contiguous(int(ExactStatistics::kLimbs), MPI_UINT64_T, &slot_type_);
  MPI_Type_commit(&slot_type_);
  MPI_Op_create(&add_slots, 1, &slot_sum_);
}

MpiCollective::~MpiCollective() {
  MPI_Op_free(&slot_sum_);
  MPI_Type_free(&slot_type_);
}

void MpiCollective::sum(std::vector<uint64_t>& values) const {
  MPI_Allreduce(MPI_IN_PLACE, values.data(), count_of(values.size()), MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD);
}

void MpiCollective::sum(std::vector<double>& values) const {
  MPI_Allreduce(MPI_IN_PLACE, values.data(), count_of(values.size()), MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
}

void MpiCollective::sum(ExactStatistics& stats) const {
  std::vector<uint64_t>& limbs = stats.mutable_limbs();
  MPI_Allreduce(MPI_IN_PLACE, limbs.data(), count_of(stats.slots()), slot_type_, slot_sum_, MPI_COMM_WORLD);
  uint64_t n = stats.count();
  MPI_Allreduce(MPI_IN_PLACE, &n, 1, MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD);
  stats.set_count(n);
}

void MpiCollective::broadcast(std::vector<uint64_t>& values) const {
  MPI_Bcast(values.data(), count_of(values.size()), MPI_UINT64_T, 0, MPI_COMM_WORLD);
}

void MpiCollective::join(BatchSet& batches) const {
  std::vector<uint64_t> mine;
  for (const auto& [first, end] : batches.ranges()) {
    mine.push_back(first);
    mine.push_back(end);
  }
  const int n = count_of(mine.size());
  std::vector<int> counts(size_), offsets(size_);
  MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
  size_t total = 0;
  for (int r = 0; r < size_; ++r) {
    offsets[r] = count_of(total);
    total += size_t(counts[r]);
  }
  std::vector<uint64_t> all(total);
  MPI_Allgatherv(mine.data(), n, MPI_UINT64_T, all.data(), counts.data(), offsets.data(), MPI_UINT64_T, MPI_COMM_WORLD);
  for (size_t i = 0; i + 1 < all.size(); i += 2) batches.add(all[i], all[i + 1]);
}

bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE", "PMI_RANK"})
    if (std::getenv(v)) return true;
  return false;
}

}  // namespace shbake
