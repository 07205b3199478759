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
#include <vector>

#include "roterr/tools/sweep_mpi.h"
#include "roterr/diagrams/plugins.h"
#include "roterr/framework/errors.h"
#include "roterr/framework/parallel_for.h"
#include "roterr/framework/system.h"

namespace roterr::cli {
namespace {

// The protocol. A worker sends the rows of its last chunk (none at first)
// with kTagRows to ask for more, or with kTagStopped when a signal stopped
// it; rank 0 answers each such message with a chunk index, kDone, or
// kInterrupted. When the sweep stops (a signal to any rank), rank 0 first
// sends kTagHalt to every worker still at work, so that a long chunk ends
// after its current runs; a worker that is answered kInterrupted receives
// that halt before it returns, so no message is left unread.
constexpr int kTagRows = 1;     // worker -> 0: the rows of its last chunk; more, please
constexpr int kTagChunk = 2;    // 0 -> worker: the next chunk, kDone or kInterrupted
constexpr int kTagStopped = 3;  // worker -> 0: its last rows; a signal stopped it
constexpr int kTagHalt = 4;     // 0 -> worker: stop after the current runs
constexpr int64_t kDone = -1;
constexpr int64_t kInterrupted = -2;
bool g_started = false;

[[noreturn]] void Abort(int rank, const std::exception& e) {
  std::fprintf(stderr, "roterr sweep (rank %d): %s\n", rank,
               EscapeControlCharacters(e.what()).c_str());
  std::fflush(stderr);
  MPI_Abort(MPI_COMM_WORLD, dynamic_cast<const InputError*>(&e) ? 2 : 1);
  std::abort();
}

// The lines of chunk `c` of `indices`, run on `jobs` threads; a set `stop`
// ends it after the current runs, with the lines of the runs that finished.
std::string RunChunk(const SweepRunner& runner, const std::vector<int64_t>& indices, int64_t c,
                     int jobs, const std::atomic<bool>* stop) {
  const size_t begin = static_cast<size_t>(c * kSweepChunk);
  const size_t end = std::min(indices.size(), begin + static_cast<size_t>(kSweepChunk));
  const std::vector<int64_t> part(indices.begin() + begin, indices.begin() + end);
  std::map<int64_t, std::string> lines;
  RunParallel(runner, part, jobs, stop, [&](int64_t i, const RunMeasures& m) {
    lines[i] = runner.RowLine(i, m);
  });
  std::string text;
  for (const auto& [i, line] : lines) text += line;
  return text;
}

// The plugins this rank loaded, by name, version and content hash (not
// path: ranks on other machines may keep the file elsewhere).
std::string PluginIdentity() {
  std::string id;
  for (const PluginInfo& p : LoadedPlugins())
    id += (id.empty() ? "" : ", ") + p.name + " " + p.version + " " + p.content_hash;
  return id.empty() ? "no plugins" : id;
}

// Every rank must run the same code under the same type names: a rank whose
// plugins differ from rank 0's (another --plugin, another ROTERR_PLUGIN_PATH
// on its node, another build of one) stops the sweep, naming both.
void CheckSamePlugins(int rank) {
  std::string mine = PluginIdentity();
  int64_t n = static_cast<int64_t>(mine.size());
  std::string first = mine;
  MPI_Bcast(&n, 1, MPI_INT64_T, 0, MPI_COMM_WORLD);
  first.resize(static_cast<size_t>(n));
  MPI_Bcast(first.data(), static_cast<int>(n), MPI_CHAR, 0, MPI_COMM_WORLD);
  if (rank != 0 && first != mine)
    Abort(rank, InputError("this rank loaded other plugins (" + mine + ") than rank 0 (" + first +
                           "): give every rank the same --plugin files"));
}

// Rank 0 and the workers share the run list: rank 0's (after --resume, the
// runs still to do) is sent to all.
std::vector<int64_t> ShareIndices(std::vector<int64_t> indices) {
  int64_t n = static_cast<int64_t>(indices.size());
  MPI_Bcast(&n, 1, MPI_INT64_T, 0, MPI_COMM_WORLD);
  indices.resize(static_cast<size_t>(n));
  if (n > 0) MPI_Bcast(indices.data(), static_cast<int>(n), MPI_INT64_T, 0, MPI_COMM_WORLD);
  return indices;
}

// A worker: chunks from rank 0 until it says done or the sweep stops.
MpiSweepEnd Work(const SweepRunner& runner, const std::vector<int64_t>& indices, int jobs,
                 const std::atomic<bool>& signalled, int rank) {
  std::string rows;
  std::atomic<bool> stop_chunk{false};
  for (;;) {
    const bool stopped = signalled.load();
    MPI_Send(rows.data(), static_cast<int>(rows.size()), MPI_CHAR, 0,
             stopped ? kTagStopped : kTagRows, MPI_COMM_WORLD);
    int64_t c = kDone;
    MPI_Recv(&c, 1, MPI_INT64_T, 0, kTagChunk, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (c == kDone) return {};
    if (c == kInterrupted) {
      char halt = 0;
      MPI_Recv(&halt, 1, MPI_CHAR, 0, kTagHalt, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      return {true, stopped ? rank : -1};
    }
    // The chunk runs on its own threads while this one (the only one that
    // calls MPI) watches for a halt from rank 0 and for this rank's signal.
    stop_chunk = false;
    std::exception_ptr error;
    std::atomic<bool> finished{false};
    std::thread chunk([&]() {
      try {
        rows = RunChunk(runner, indices, c, jobs, &stop_chunk);
      } catch (...) {
        error = std::current_exception();
      }
      finished = true;
    });
    bool halted = false;
    while (!finished.load()) {
      if (!halted) {
        int flag = 0;
        MPI_Iprobe(0, kTagHalt, MPI_COMM_WORLD, &flag, MPI_STATUS_IGNORE);
        halted = flag != 0;  // received after the answer kInterrupted
      }
      if (halted || signalled.load()) stop_chunk = true;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    chunk.join();
    if (error) {
      try {
        std::rethrow_exception(error);
      } catch (const std::exception& e) {
        Abort(rank, e);
      }
    }
  }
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

MpiSweepEnd RunOverRanks(const SweepRunner& runner, const std::vector<int64_t>& rank0_indices,
                         int jobs, std::atomic<bool>* stop,
                         const std::function<void(int64_t, const std::string&)>& on_line) {
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  CheckSamePlugins(rank);
  const std::vector<int64_t> indices = ShareIndices(rank0_indices);
  const int64_t num_chunks =
      (static_cast<int64_t>(indices.size()) + kSweepChunk - 1) / kSweepChunk;
  if (rank != 0) return Work(runner, indices, jobs, *stop, rank);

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
        if (stop->load()) return;
        const int64_t c = next.fetch_add(1);
        if (c >= num_chunks) return;
        try {
          const std::string text = RunChunk(runner, indices, c, 1, stop);
          std::lock_guard<std::mutex> lock(mutex);
          deliver(text);
        } catch (const std::exception& e) {
          Abort(0, e);
        }
      }
    });
  });
  std::vector<bool> active(static_cast<size_t>(size), true);
  int num_active = size - 1;
  bool stopping = false;
  MpiSweepEnd end;
  // The halts are sent without blocking (a worker may be sending its rows
  // at the same time) and completed before returning.
  const char halt = 1;
  std::vector<MPI_Request> halts;
  auto start_stopping = [&]() {
    stopping = true;
    end.interrupted = true;
    *stop = true;  // rank 0's own threads too
    for (int r = 1; r < size; ++r)
      if (active[static_cast<size_t>(r)]) {
        halts.emplace_back();
        MPI_Isend(&halt, 1, MPI_CHAR, r, kTagHalt, MPI_COMM_WORLD, &halts.back());
      }
  };
  std::string buffer;
  while (num_active > 0) {
    if (!stopping && stop->load()) start_stopping();
    int flag = 0;
    MPI_Status status;
    MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &status);
    if (!flag) {
      // Not MPI_Recv: Open MPI's blocking receive spins a core.
      std::this_thread::sleep_for(std::chrono::microseconds(500));
      continue;
    }
    const int source = status.MPI_SOURCE;
    const bool stopped = status.MPI_TAG == kTagStopped;
    int count = 0;
    MPI_Get_count(&status, MPI_CHAR, &count);
    buffer.resize(static_cast<size_t>(count));
    MPI_Recv(buffer.data(), count, MPI_CHAR, source, status.MPI_TAG, MPI_COMM_WORLD,
             MPI_STATUS_IGNORE);
    {
      std::lock_guard<std::mutex> lock(mutex);
      deliver(buffer);
    }
    if (stopped && !stopping) {
      end.stopped_rank = source;
      start_stopping();
    }
    int64_t c = stopping ? kInterrupted : next.fetch_add(1);
    if (c >= num_chunks) c = kDone;
    if (c < 0) {
      active[static_cast<size_t>(source)] = false;
      --num_active;
    }
    MPI_Send(&c, 1, MPI_INT64_T, source, kTagChunk, MPI_COMM_WORLD);
  }
  local.join();
  if (!halts.empty())
    MPI_Waitall(static_cast<int>(halts.size()), halts.data(), MPI_STATUSES_IGNORE);
  // A signal that came while the last rows arrived still counts.
  if (stop->load()) end.interrupted = true;
  return end;
}

}  // namespace roterr::cli
