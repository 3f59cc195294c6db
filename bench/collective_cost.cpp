// Times the bake's MPI collectives (baker/mpi_collective.h) on this machine: the latency of the small ones, the bandwidth of the full sums.
//
//   mpirun -np N build/bench/shbake_collective_bench [SLOTS ...]
//
// Prints, from rank 0: the mean time of a sum of four counters and of a broadcast of four values
// (what the ranks exchange at each meeting), and, for each SLOTS (default 100000, 1000000,
// 4000000), the mean time of an exact sum of that many slots of ExactStatistics (48 bytes per slot
// and rank), as `docs/DISTRIBUTED.md`'s cost model takes them.
#include <mpi.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "mpi_collective.h"

using namespace shbake;

namespace {

double seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  {
    const MpiCollective c;
    constexpr int kSmall = 2000, kFull = 5;
    std::vector<uint64_t> v(4, 1);
    MPI_Barrier(MPI_COMM_WORLD);
    auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < kSmall; ++i) c.sum(v);
    const double sum_s = seconds(t0) / kSmall;
    MPI_Barrier(MPI_COMM_WORLD);
    t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < kSmall; ++i) c.broadcast(v);
    const double bcast_s = seconds(t0) / kSmall;
    if (c.rank() == 0)
      std::printf("ranks %d\nsmall_sum_us %.2f\nbroadcast_us %.2f\n", c.size(), 1e6 * sum_s, 1e6 * bcast_s);
    std::vector<size_t> sizes;
    for (int i = 1; i < argc; ++i) sizes.push_back(std::strtoull(argv[i], nullptr, 10));
    if (sizes.empty()) sizes = {100000, 1000000, 4000000};
    for (size_t slots : sizes) {
      ExactStatistics s(slots, 0);
      for (auto& l : s.mutable_limbs()) l = 1;
      MPI_Barrier(MPI_COMM_WORLD);
      t0 = std::chrono::steady_clock::now();
      for (int i = 0; i < kFull; ++i) c.sum(s);
      const double full_s = seconds(t0) / kFull;
      const double bytes = double(slots) * ExactStatistics::kLimbs * sizeof(uint64_t);
      if (c.rank() == 0)
        std::printf("full_sum slots %zu bytes_per_rank %.0f ms %.2f GB_per_s %.2f\n", slots, bytes, 1e3 * full_s, bytes / full_s * 1e-9);
    }
  }
  MPI_Finalize();
  return 0;
}
