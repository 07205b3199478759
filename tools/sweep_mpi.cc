// Sweeps across MPI ranks: rank 0 hands out chunks of runs on request and
// gathers the rows; only rank 0 writes files.

#include <mpi.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <map>
#include <mutex>
#include <thread>

#include "roterr/tools/sweep_mpi.h"
#include "roterr/framework/parallel_for.h"
#include "roterr/framework/system.h"

namespace roterr::cli {
namespace {

constexpr int kTagRows = 1;   // worker -> 0: the rows of its last chunk
constexpr int kTagChunk = 2;  // 0 -> worker: the next chunk, or -1
bool g_started = false;

[[noreturn]] void Abort(int rank, const std::exception& e) {
  std::fprintf(stderr, "roterr sweep (rank %d): %s\n", rank,
               EscapeControlCharacters(e.what()).c_str());
  std::fflush(stderr);
  MPI_Abort(MPI_COMM_WORLD, dynamic_cast<const InputError*>(&e) ? 2 : 1);
  std::abort();
}

// The lines of chunk `c` of `indices`, run on `jobs` threads.
std::string RunChunk(const SweepRunner& runner, const std::vector<int64_t>& indices, int64_t c,
                     int jobs) {
  const size_t begin = static_cast<size_t>(c * kSweepChunk);
  const size_t end = std::min(indices.size(), begin + static_cast<size_t>(kSweepChunk));
  const std::vector<int64_t> part(indices.begin() + begin, indices.begin() + end);
  std::map<int64_t, std::string> lines;
  RunParallel(runner, part, jobs, nullptr, [&](int64_t i, const RunMeasures& m) {
    lines[i] = runner.RowLine(i, m);
  });
  std::string text;
  for (const auto& [i, line] : lines) text += line;
  return text;
}

}  // namespace

bool MpiBuilt() { return true; }

void MpiAbortOnError(const std::exception& e) {
  if (!g_started) return;
  int size = 1, rank = 0;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (size < 2) return;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  Abort(rank, e);
}

int MpiStart(int* rank) {
  *rank = 0;
  // Started by mpirun (Open MPI or a PMIx launcher): join the world.
  // Otherwise stay a plain process, without MPI's start-up cost.
  if (std::getenv("OMPI_COMM_WORLD_SIZE") == nullptr && std::getenv("PMIX_RANK") == nullptr &&
      std::getenv("PMI_RANK") == nullptr)
    return 1;
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  g_started = true;
  int size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  return size;
}

void MpiStop() {
  if (g_started) MPI_Finalize();
  g_started = false;
}

void RunOverRanks(const SweepRunner& runner, const std::vector<int64_t>& indices, int jobs,
                  const std::function<void(int64_t, const std::string&)>& on_line) {
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  const int64_t num_chunks =
      (static_cast<int64_t>(indices.size()) + kSweepChunk - 1) / kSweepChunk;

  if (rank != 0) {
    std::string rows;
    for (;;) {
      MPI_Send(rows.data(), static_cast<int>(rows.size()), MPI_CHAR, 0, kTagRows,
               MPI_COMM_WORLD);
      int64_t c = -1;
      MPI_Recv(&c, 1, MPI_INT64_T, 0, kTagChunk, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      if (c < 0) return;
      try {
        rows = RunChunk(runner, indices, c, jobs);
      } catch (const std::exception& e) {
        Abort(rank, e);
      }
    }
  }

  std::atomic<int64_t> next{0};
  std::mutex mutex;
  auto deliver = [&](const std::string& text) {
    size_t start = 0;
    while (start < text.size()) {
      const size_t end = text.find('\n', start);
      const std::string line = text.substr(start, end - start + 1);
      on_line(std::stoll(line.substr(0, line.find(','))), line);
      start = end + 1;
    }
  };
  // Rank 0 works too, on its own threads, while this thread serves.
  // The project's pool (ParallelFor), one task per thread, each taking
  // chunks from the counter the other ranks draw from too.
  const int local_jobs = std::max(1, jobs - 1);
  std::thread local([&]() {
    ParallelFor(static_cast<size_t>(local_jobs), local_jobs, [&](size_t) {
      for (;;) {
        const int64_t c = next.fetch_add(1);
        if (c >= num_chunks) return;
        try {
          const std::string text = RunChunk(runner, indices, c, 1);
          std::lock_guard<std::mutex> lock(mutex);
          deliver(text);
        } catch (const std::exception& e) {
          Abort(0, e);
        }
      }
    });
  });
  int active = size - 1;
  std::string buffer;
  while (active > 0) {
    int flag = 0;
    MPI_Status status;
    MPI_Iprobe(MPI_ANY_SOURCE, kTagRows, MPI_COMM_WORLD, &flag, &status);
    if (!flag) {
      // Not MPI_Recv: Open MPI's blocking receive spins a core.
      std::this_thread::sleep_for(std::chrono::microseconds(500));
      continue;
    }
    int count = 0;
    MPI_Get_count(&status, MPI_CHAR, &count);
    buffer.resize(static_cast<size_t>(count));
    MPI_Recv(buffer.data(), count, MPI_CHAR, status.MPI_SOURCE, kTagRows, MPI_COMM_WORLD,
             MPI_STATUS_IGNORE);
    {
      std::lock_guard<std::mutex> lock(mutex);
      deliver(buffer);
    }
    int64_t c = next.fetch_add(1);
    if (c >= num_chunks) {
      c = -1;
      --active;
    }
    MPI_Send(&c, 1, MPI_INT64_T, status.MPI_SOURCE, kTagChunk, MPI_COMM_WORLD);
  }
  local.join();
}

}  // namespace roterr::cli
