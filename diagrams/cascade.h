#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "roterr/blocks/attitude_command.h"
#include "roterr/blocks/attitude_controller.h"
#include "roterr/blocks/metric_block.h"
#include "roterr/blocks/mixer.h"
#include "roterr/blocks/position_controller.h"
#include "roterr/blocks/quadrotor_params.h"
#include "roterr/blocks/reference_sources.h"
#include "roterr/framework/diagram.h"
#include "roterr/framework/primitives/logger.h"
#include "roterr/framework/simulator.h"
#include "roterr/plants/quadrotor_plant.h"

namespace roterr {

enum class PlantType { kSimbody, kRigidBody };

/// What the reference source of a cascade does.
struct ReferenceConfig {
  enum class Kind { kSetpoint, kStep, kMinimumJerk };
  Kind kind = Kind::kSetpoint;
  /// Setpoint: the goal. Step: the value from t_step_s on.
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  /// Step: the value before t_step_s.
  Eigen::Vector3d p_before_W = Eigen::Vector3d::Zero();
  double yaw_before_rad = 0.0;
  double t_step_s = 0.0;
  /// Minimum-jerk trajectory: waypoint times, positions, yaws.
  std::vector<double> times_s;
  std::vector<Eigen::Vector3d> positions_W;
  std::vector<double> yaws_rad;
};

/// Everything that defines one closed-loop run of the standard cascade:
///
///   reference -> position_controller -> attitude_command -> metric
///     -> attitude_controller -> (thrust_hold, torque_hold at control_rate)
///     -> mixer -> plant -> (state back to the controllers)
struct CascadeConfig {
  /// Makes a metric block of your own (docs/own_metric.md): inputs `R_WB`
  /// and `R_WD` (rotations), output `e_R_B` (3-vector, body frame).
  using MetricFactory = std::function<std::unique_ptr<System>()>;

  /// Metric name or paper letter; with `custom_metric`, any non-empty label
  /// (it names the run in logs and summaries).
  std::string metric = "E";
  MetricParams metric_params;  ///< ignored with `custom_metric`
  /// When set, the cascade's metric block is custom_metric() instead of the
  /// catalogue's `metric`. Called once per BuildCascade, so runs in
  /// several threads each get their own block.
  MetricFactory custom_metric;
  PositionControllerParams position;
  /// The attitude controller: "paper" (the metric and AttitudeController,
  /// the only one BuildCascade builds) or, in what CascadeConfigOf reads
  /// from a diagram, the controller.type it was set to (px4, mellinger,
  /// brescianini, lee; docs/controllers.md), or the block type of a
  /// controller of one's own in the attitude controller's place.
  std::string controller = "paper";
  /// Gains and limits; inertia is taken from `vehicle`.
  AttitudeControllerParams attitude;
  /// Thrust mode and limits; mass and gravity are taken from `vehicle`.
  AttitudeCommandParams command;
  QuadrotorParams vehicle;
  PlantType plant = PlantType::kSimbody;
  RotorModel rotor_model = RotorModel::kForces;
  /// Simbody plant only: how it asks Simbody for accelerations (the same
  /// dynamics; the default is the faster path).
  SimbodyDerivatives simbody_derivatives = SimbodyDerivatives::kOperators;
  MixerParams::Mode mixer_mode = MixerParams::Mode::kIdeal;
  double control_rate_hz = 1000.0;
  SimulatorOptions simulator;  ///< RK4, 1 ms by default
  PlantInitialState initial;
  ReferenceConfig reference;
  double duration_s = 5.0;
  /// Logger period; 0 builds the cascade without a logger (runs that only
  /// need a monitor, such as sweeps and benchmarks: CascadeRun::log is
  /// then empty).
  double log_period_s = 0.001;

  /// Throws InputError naming the field and value.
  void Validate() const;
};

/// A built cascade and handles to its parts.
struct Cascade {
  std::unique_ptr<Diagram> diagram;
  const QuadrotorPlant* plant = nullptr;
  /// The catalogue metric block; nullptr with a custom metric.
  const RotationErrorMetric* metric = nullptr;
  /// The metric block, catalogue or custom.
  const System* metric_block = nullptr;
  const Logger* logger = nullptr;  ///< nullptr when log_period_s is 0
};

/// Builds the cascade (docs/architecture.md) from one config. The logger records
/// `plant.state` (p, v, q_WB wxyz, w_B), `e_R` (the metric's output),
/// `R_WD`, `thrust_N`, `torque_Nm_B` (held, as applied) and
/// `rotor_thrust_N` (actual) every log_period_s.
Cascade BuildCascade(const CascadeConfig& config);

/// One finished run: the record and how long it took.
struct CascadeRun {
  CascadeConfig config;
  std::vector<std::string> columns;  ///< logger column names
  LogData log;
  double wall_time_s = 0;
  int64_t steps = 0;
};

/// Builds and simulates a cascade for config.duration_s.
CascadeRun RunCascade(const CascadeConfig& config);

/// Where a logged column is in a run's rows: the index of `name` in
/// run.columns (e.g. "state.qw", "R_WD.R01", "torque_Nm_B.x"). Throws
/// InputError naming the column, `needed_by` and the columns the log has
/// when it is missing, or when the columns do not match the rows.
int LogColumn(const CascadeRun& run, const std::string& name, const std::string& needed_by);

/// Column names and values of the per-run CSV: time, position, velocity,
/// quaternion, roll/pitch/yaw (deg), body rate, e_R, R_des quaternion,
/// thrust, torque, rotor thrusts.
std::vector<std::string> RunCsvHeader();
/// Reads the logger's columns by name (LogColumn): state.*, e_R.*,
/// R_WD.*, thrust_N, torque_Nm_B.*, rotor_thrust_N.*.
std::vector<std::vector<double>> RunCsvRows(const CascadeRun& run);

}  // namespace roterr
