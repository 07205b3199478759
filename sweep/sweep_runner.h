#pragma once

// Running a sweep's runs: one at a time (SweepRunner::Run, thread-safe), on
// threads (RunParallel), and the rows of sweep.csv.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "roterr/framework/context.h"
#include "roterr/framework/diagram.h"
#include "roterr/framework/simulator.h"
#include "roterr/sweep/cascade_probe.h"
#include "roterr/sweep/measures.h"
#include "roterr/sweep/sweep_spec.h"

namespace roterr {

/// Runs a sweep's runs, each with a step monitor that feeds a
/// MeasureAccumulator from the cascade's ports: the plant's position_W and
/// R_WB, the attitude command's R_WD and thrust_N, the attitude
/// controller's torque_Nm_B, the mixer's rotor_thrust_cmd_N and the
/// position reference (CascadeProbe).
///
/// Each thread builds a diagram once per combination of the values that
/// need a build (the base diagram with the fixed overrides and those axes'
/// values, loaded with every check of the diagram files, without its "log"
/// section), and starts each run from a clone of that build's context with
/// the run's other values set on it: tunable parameters through
/// LeafContext::SetParam, a plant's initial state through
/// QuadrotorPlant::SetInitialState, each value read and checked as the
/// loader would (ApplyParamOverrides). A block's type, a structural
/// parameter, a parameter of a block whose type an axis varies, and the
/// vehicle, simulation and log settings need a build (rebuild_paths()).
/// The runs are the same, bit for bit, as runs of a fresh build (a test
/// checks it).
class SweepRunner {
 public:
  /// Throws InputError when the base diagram lacks a block the measures
  /// read (the error names it). `fresh_builds`: every run loads and builds
  /// its diagram afresh instead (slower; the same rows, as a check).
  explicit SweepRunner(const SweepSpec& spec, bool fresh_builds = false);
  ~SweepRunner();
  SweepRunner(const SweepRunner&) = delete;
  SweepRunner& operator=(const SweepRunner&) = delete;

  /// Runs `index`. A run that fails numerically (a value not finite, the
  /// vehicle beyond the bound, a plant error) is a result with `diverged`
  /// set and the reason; an InputError (a value the diagram refuses) is
  /// thrown, naming the run.
  RunMeasures Run(int64_t index) const;
  /// The same run, loaded and built afresh with all its overrides and the
  /// base diagram's "log" section: writes log.csv and measures.json into
  /// `dir` (created).
  RunMeasures RunLogged(int64_t index, const std::string& dir) const;
  /// The axis paths whose values need a build of their own (in the order of
  /// the axes); the others are set on a clone of a build's context.
  const std::vector<std::string>& rebuild_paths() const { return rebuild_paths_; }

  const SweepSpec& spec() const { return spec_; }
  /// Integration steps of one run that ends normally.
  int64_t steps_per_run() const { return steps_per_run_; }

  /// sweep.csv's header line and run `index`'s line (each ends with '\n').
  std::string HeaderLine() const;
  std::string RowLine(int64_t index, const RunMeasures& m) const;

 private:
  struct Prototype;
  struct Workspace;
  RunMeasures RunOnClone(Workspace& ws, int64_t index) const;
  RunMeasures RunFresh(int64_t index, const std::string& log_dir) const;
  RunMeasures Measure(Simulator* sim, const CascadeProbe& probe, double duration_s) const;
  // Sets on_context_ for one base's built run.
  void AnalyzePaths(const DiagramSpec& d, const BuiltDiagram& built);

  const SweepSpec& spec_;
  bool fresh_builds_ = false;
  int64_t steps_per_run_ = 0;
  // Per axis path (the axes' paths in order): set on a context clone.
  std::vector<bool> on_context_;
  std::vector<std::string> rebuild_paths_;
  // Builds, one workspace per thread at a time (taken and given back
  // under the lock around each run).
  mutable std::mutex pool_mutex_;
  mutable std::vector<std::unique_ptr<Workspace>> pool_;
};

/// A CSV line of `cells`, quoting those that hold a comma, a quote or a
/// line break; ends with '\n'.
std::string CsvLine(const std::vector<std::string>& cells);

/// Runs `indices` on `jobs` threads, handed out dynamically in small
/// chunks; `on_row(index, measures)` is called under a lock as each run
/// ends. When `*stop` becomes true the threads finish their current run
/// and take no more. The first exception a run throws stops the others and
/// is rethrown.
void RunParallel(const SweepRunner& runner, const std::vector<int64_t>& indices, int jobs,
                 const std::atomic<bool>* stop,
                 const std::function<void(int64_t, const RunMeasures&)>& on_row);

/// The runs of a sweep in chunks of this many consecutive indices: the unit
/// that --shard and MPI ranks hand out.
inline constexpr int64_t kSweepChunk = 64;
/// The indices of shard `k` of `n` (0 <= k < n): every n-th chunk from k.
std::vector<int64_t> ShardIndices(int64_t num_runs, int k, int n);

}  // namespace roterr
