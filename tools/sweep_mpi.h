#pragma once

// Sweeps across MPI ranks (tools/sweep_mpi.cc, built when CMake finds MPI;
// tools/sweep_mpi_none.cc otherwise).

#include <atomic>
#include <cstdint>
#include <exception>
#include <functional>
#include <string>
#include <vector>

#include "roterr/sweep/sweep_runner.h"

namespace roterr::cli {

/// True when this roterr was built with MPI.
bool MpiBuilt();
/// Initializes MPI when the process was started by mpirun (its environment
/// says so); otherwise does nothing. Returns the world size (1 without
/// MPI) and sets *rank.
int MpiStart(int* rank);
void MpiStop();

/// Under mpirun with more than one rank: prints `e` (naming this rank) and
/// ends every rank with exit 2 for an InputError, else 1, so that no rank
/// waits forever for one that failed. Returns without MPI.
void MpiAbortOnError(const std::exception& e);

/// How a sweep over ranks ended.
struct MpiSweepEnd {
  /// A signal (SIGINT or SIGTERM) to some rank stopped the sweep; every
  /// rank stopped after its current runs, and rank 0 has every row that
  /// finished.
  bool interrupted = false;
  /// On rank 0: the worker rank whose own signal stopped the sweep, or -1
  /// (rank 0's own, or none).
  int stopped_rank = -1;
};

/// Runs rank 0's `indices` over every rank (the others' are ignored: rank 0
/// sends its list, which after --resume holds only the runs to do). Rank 0
/// hands out chunks of kSweepChunk runs on request and runs chunks itself
/// on `jobs - 1` threads (at least one); each other rank runs its chunks on
/// `jobs` threads and sends the CSV lines back. On rank 0,
/// `on_line(index, line)` is called for every run, from rank 0's main thread
/// or under a lock; on the others never. `*stop` is this rank's signal
/// flag: set on any rank, every rank stops after its current runs; on
/// rank 0 it is also set when another rank stopped.
MpiSweepEnd RunOverRanks(const SweepRunner& runner, const std::vector<int64_t>& indices, int jobs,
                         std::atomic<bool>* stop,
                         const std::function<void(int64_t, const std::string&)>& on_line);

}  // namespace roterr::cli
