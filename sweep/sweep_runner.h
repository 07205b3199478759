#pragma once

// Running a sweep's runs: one at a time (SweepRunner::Run, thread-safe), on
// threads (RunParallel), and the rows of sweep.csv.

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "roterr/sweep/measures.h"
#include "roterr/sweep/sweep_spec.h"

namespace roterr {

/// Runs a sweep's runs. Each run loads the base diagram with its overrides
/// (so every check of the diagram files applies), drops the "log" section,
/// and runs with a step monitor that feeds a MeasureAccumulator from the
/// cascade's ports: the plant's position_W and R_WB, the attitude command's
/// R_WD and thrust_N, the attitude controller's torque_Nm_B and the mixer's
/// rotor_thrust_cmd_N. The goal is the setpoint reference's p_W and yaw.
class SweepRunner {
 public:
  /// Throws InputError when the base diagram lacks a block the measures
  /// read (the error names it).
  explicit SweepRunner(const SweepSpec& spec);

  /// Runs `index`. A run that fails numerically (a value not finite, the
  /// vehicle beyond the bound, a plant error) is a result with `diverged`
  /// set and the reason; an InputError (a value the diagram refuses) is
  /// thrown, naming the run.
  RunMeasures Run(int64_t index) const;
  /// The same run with the base diagram's "log" section: writes log.csv
  /// and measures.json into `dir` (created).
  RunMeasures RunLogged(int64_t index, const std::string& dir) const;

  const SweepSpec& spec() const { return spec_; }
  /// Integration steps of one run that ends normally.
  int64_t steps_per_run() const { return steps_per_run_; }

  /// sweep.csv's header line and run `index`'s line (each ends with '\n').
  std::string HeaderLine() const;
  std::string RowLine(int64_t index, const RunMeasures& m) const;

 private:
  RunMeasures RunImpl(int64_t index, const std::string& log_dir) const;
  const SweepSpec& spec_;
  std::string plant_, attitude_command_, attitude_controller_, mixer_;
  double thrust_min_N_ = 0, thrust_max_N_ = 0, max_torque_Nm_ = 0;
  bool mixer_saturates_ = false;
  double rotor_min_N_ = 0, rotor_max_N_ = 0, rotor_k_ = 1;
  int64_t steps_per_run_ = 0;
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
