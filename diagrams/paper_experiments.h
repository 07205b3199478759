#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "roterr/blocks/rotation_metrics.h"
#include "roterr/diagrams/cascade.h"
#include "roterr/framework/parallel_for.h"  // ParallelFor, which RunAll uses

namespace roterr {

/// One of the paper's three experiments (Section III, docs/conventions.md).
struct ExperimentSpec {
  int number = 0;
  std::string key;    ///< "exp1_direction_change", used in file names
  std::string title;  ///< for tables and figures
  PlantInitialState initial;
  Eigen::Vector3d goal_W = Eigen::Vector3d::Zero();
  double goal_yaw_rad = 0.0;
  /// The metrics the paper plots for this experiment.
  std::vector<MetricId> paper_metrics;
};

/// Experiment 1 (direction change): v0 = (0, -5, 0), roll 80 deg, goal
/// (0, 3, 0), yaw 0. Experiment 2 (position and yaw step): yaw 90 deg at
/// rest, goal (0, 3, 0) with yaw 0. Experiment 3 (diagonal step): goal
/// (3, 3, 0), yaw 0 throughout. All start at the origin. The starts and
/// goals are read from the built-in experiment files.
std::vector<ExperimentSpec> PaperExperiments();

/// The metrics run by `roterr reproduce`: A, B, C, D (yaw sin), E,
/// F (a_yaw 0.5), G, ZYX.
std::vector<MetricId> PaperMetrics();

/// The cascade of one run, as in the authors' simulator: their gains and
/// vehicle, 5 s, 1 kHz control, ideal mixer, ideal motors (time constant
/// 0), RK4 at 1 ms, total thrust clipped to [0, 200] N and torque norm to
/// 50 N m. Read from the library's built-in copy of the experiment's file
/// (diagrams/paper/<key>.json, LoadBuiltInPaperDiagram), with the metric
/// and plant switched and e's start and goal; so the C++ runs and the
/// files cannot differ. Throws InputError if e.key is not a paper
/// experiment.
CascadeConfig PaperConfig(const ExperimentSpec& experiment, MetricId metric,
                          PlantType plant);

/// The numbers the paper's findings are judged by. Times are NaN when the
/// event never happens within the run (reported as empty cells).
struct RunSummary {
  int experiment = 0;
  /// The run's CascadeConfig::metric: a catalogue name or letter, or a
  /// custom metric's label.
  std::string metric_label;
  /// The catalogue metric; empty for a custom metric.
  std::optional<MetricId> metric;
  /// Time after which |roll| stays below 5 deg.
  double roll_settling_s = 0;
  /// Largest angle between the body z axis and the desired one.
  double max_tilt_error_deg = 0;
  double max_abs_x_m = 0;
  /// Largest horizontal (x-y) distance from the straight line from start
  /// to goal, as in the paper's top view.
  double max_line_deviation_m = 0;
  /// Time after which the position stays within 0.1 m of the goal.
  double time_to_0p1m_s = 0;
  double final_position_error_m = 0;
  double final_yaw_error_deg = 0;
  double wall_time_s = 0;
};

RunSummary Summarize(const ExperimentSpec& experiment, const CascadeRun& run);

/// Runs every config, `jobs` at a time, each with its own diagram and
/// plant; the results are in the order of `configs`. The first error of
/// any run is rethrown after all threads have stopped.
std::vector<CascadeRun> RunAll(const std::vector<CascadeConfig>& configs, int jobs);

}  // namespace roterr
