#include "roterr/diagrams/paper_experiments.h"

#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>

#include <Eigen/Geometry>

#include "roterr/diagrams/paper_diagrams.h"

namespace roterr {
namespace {
constexpr double kDeg = M_PI / 180.0;
}

std::vector<ExperimentSpec> PaperExperiments() {
  // What is not in the files: numbers, names, titles and the metrics each
  // figure of the paper shows. Starts and goals come from the built-in
  // copies of diagrams/paper/*.json, the one definition of the runs.
  static const std::vector<ExperimentSpec> experiments = [] {
    using M = MetricId;
    std::vector<ExperimentSpec> out(3);
    out[0].number = 1;
    out[0].key = "exp1_direction_change";
    out[0].title = "Exp. 1: direction change";
    out[0].paper_metrics = {M::kA, M::kB, M::kC, M::kE};
    out[1].number = 2;
    out[1].key = "exp2_yaw_step";
    out[1].title = "Exp. 2: position and yaw step";
    out[1].paper_metrics = {M::kA, M::kB, M::kC, M::kE, M::kF, M::kG, M::kZYX};
    out[2].number = 3;
    out[2].key = "exp3_diagonal";
    out[2].title = "Exp. 3: diagonal step";
    out[2].paper_metrics = {M::kA, M::kB, M::kC, M::kE, M::kF, M::kG, M::kZYX};
    for (ExperimentSpec& e : out) {
      const CascadeConfig c = CascadeConfigOf(LoadBuiltInPaperDiagram(e.key));
      if (c.reference.kind != ReferenceConfig::Kind::kSetpoint)
        throw std::logic_error("the built-in " + e.key + ".json has no set-point reference");
      e.initial = c.initial;
      e.goal_W = c.reference.p_W;
      e.goal_yaw_rad = c.reference.yaw_rad;
    }
    return out;
  }();
  return experiments;
}

std::vector<MetricId> PaperMetrics() {
  return std::vector<MetricId>(kAllMetricIds.begin(), kAllMetricIds.end());
}

CascadeConfig PaperConfig(const ExperimentSpec& e, MetricId metric, PlantType plant) {
  // The experiment's built-in file with the metric and plant switched,
  // as `roterr reproduce` runs it; its metric parameters (F: a_yaw 0.5,
  // D: the sin yaw term) stay the file's.
  CascadeConfig c = CascadeConfigOf(LoadBuiltInPaperDiagram(e.key, metric, plant));
  // An ExperimentSpec of the caller's own keeps its start and goal (for
  // PaperExperiments()' own these are the file's values).
  c.initial = e.initial;
  c.reference.p_W = e.goal_W;
  c.reference.yaw_rad = e.goal_yaw_rad;
  return c;
}

RunSummary Summarize(const ExperimentSpec& e, const CascadeRun& run) {
  RunSummary s;
  s.experiment = e.number;
  s.metric_label = run.config.metric;
  if (!run.config.custom_metric) s.metric = MetricFromName(run.config.metric);
  s.wall_time_s = run.wall_time_s;
  const LogData& log = run.log;
  // The columns the summary reads, by name.
  const std::string who = "the summary of experiment " + std::to_string(e.number) +
                          ", metric '" + run.config.metric + "'";
  int ip[3], iq[4], iR[9];
  const char* p_names[] = {"state.px", "state.py", "state.pz"};
  const char* q_names[] = {"state.qw", "state.qx", "state.qy", "state.qz"};
  for (int k = 0; k < 3; ++k) ip[k] = LogColumn(run, p_names[k], who);
  for (int k = 0; k < 4; ++k) iq[k] = LogColumn(run, q_names[k], who);
  for (int k = 0; k < 9; ++k)  // column-major: entry k is row k % 3, column k / 3
    iR[k] = LogColumn(run, "R_WD.R" + std::to_string(k % 3) + std::to_string(k / 3), who);
  auto position = [&](const double* v) { return Eigen::Vector3d(v[ip[0]], v[ip[1]], v[ip[2]]); };
  auto attitude = [&](const double* v) {
    return Eigen::Quaterniond(v[iq[0]], v[iq[1]], v[iq[2]], v[iq[3]]).normalized()
        .toRotationMatrix();
  };
  const Eigen::Vector3d p0 = e.initial.p_W;
  const Eigen::Vector3d line = (e.goal_W - p0).normalized();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  double last_roll_out = -1, last_far = -1;
  for (int i = 0; i < log.num_samples(); ++i) {
    const double* v = &log.values[static_cast<size_t>(i) * log.row_size];
    const Eigen::Vector3d p = position(v);
    const Eigen::Matrix3d R_WB = attitude(v);
    Eigen::Matrix3d R_WD;
    for (int k = 0; k < 9; ++k) R_WD.data()[k] = v[iR[k]];
    const double roll = EulerZYXFromRotation(R_WB)[0];
    if (std::abs(roll) >= 5 * kDeg) last_roll_out = log.times[i];
    const Eigen::Vector3d z_B = R_WB.col(2), z_D = R_WD.col(2);
    const double tilt = std::atan2(z_B.cross(z_D).norm(), z_B.dot(z_D));
    s.max_tilt_error_deg = std::max(s.max_tilt_error_deg, tilt / kDeg);
    s.max_abs_x_m = std::max(s.max_abs_x_m, std::abs(p.x()));
    // Horizontal distance from the line (the paper's Fig. 4 is a top view;
    // altitude changes are not a departure from the diagonal).
    const Eigen::Vector2d d = (p - p0).head<2>();
    const Eigen::Vector2d l = line.head<2>().normalized();
    s.max_line_deviation_m = std::max(s.max_line_deviation_m, (d - d.dot(l) * l).norm());
    if ((p - e.goal_W).norm() >= 0.1) last_far = log.times[i];
  }
  const double t_end = log.times.empty() ? 0 : log.times.back();
  // The time after the last sample outside the band: the band is entered
  // for good at the next sample. Never entered by the end: NaN.
  const double dt = run.config.log_period_s;
  s.roll_settling_s = last_roll_out < 0 ? 0 : (last_roll_out >= t_end ? nan : last_roll_out + dt);
  s.time_to_0p1m_s = last_far < 0 ? 0 : (last_far >= t_end ? nan : last_far + dt);
  if (log.num_samples() > 0) {
    const double* v = &log.values[static_cast<size_t>(log.num_samples() - 1) * log.row_size];
    s.final_position_error_m = (position(v) - e.goal_W).norm();
    const double yaw = EulerZYXFromRotation(attitude(v))[2];
    s.final_yaw_error_deg = std::abs(WrapToPi(yaw - e.goal_yaw_rad)) / kDeg;
  }
  return s;
}

std::vector<CascadeRun> RunAll(const std::vector<CascadeConfig>& configs, int jobs) {
  std::vector<CascadeRun> runs(configs.size());
  ParallelFor(configs.size(), jobs, [&](size_t i) { runs[i] = RunCascade(configs[i]); });
  return runs;
}

}  // namespace roterr
