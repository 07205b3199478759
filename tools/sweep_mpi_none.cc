#include <stdexcept>

#include "roterr/tools/sweep_mpi.h"

namespace roterr::cli {

bool MpiBuilt() { return false; }

int MpiStart(int* rank) {
  *rank = 0;
  return 1;
}

void MpiStop() {}

void MpiAbortOnError(const std::exception&) {}

MpiSweepEnd RunOverRanks(const SweepRunner&, const std::vector<int64_t>&, int, std::atomic<bool>*,
                         const std::function<void(int64_t, const std::string&)>&) {
  throw std::logic_error("RunOverRanks: this roterr was built without MPI");
}

}  // namespace roterr::cli
