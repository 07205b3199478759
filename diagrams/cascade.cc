#include "roterr/diagrams/cascade.h"

#include <chrono>
#include <cmath>

#include <Eigen/Geometry>

#include "roterr/blocks/rotation_metrics.h"
#include "roterr/framework/diagram_builder.h"
#include "roterr/framework/errors.h"
#include "roterr/framework/primitives/zero_order_hold.h"

namespace roterr {

void CascadeConfig::Validate() const {
  if (custom_metric) {
    if (metric.empty())
      throw InputError("CascadeConfig: metric (the custom metric's label) must not be empty");
  } else {
    MetricFromName(metric);  // throws listing the valid names
    metric_params.Validate();
  }
  position.Validate();
  attitude.Validate();
  command.Validate();
  vehicle.Validate();
  simulator.Validate();
  auto positive = [](const char* field, double v) {
    if (!(std::isfinite(v) && v > 0))
      throw ParamErrorOf("CascadeConfig", field, v,
                                         "must be finite and > 0");
  };
  positive("control_rate_hz", control_rate_hz);
  positive("duration_s", duration_s);
  if (!(std::isfinite(log_period_s) && log_period_s >= 0))
    throw ParamErrorOf("CascadeConfig", "log_period_s", log_period_s,
                                       "must be finite and >= 0 (0: no logger)");
}

Cascade BuildCascade(const CascadeConfig& cfg) {
  if (cfg.controller != "paper")
    throw InputError("BuildCascade builds the paper's controller (a metric and "
                     "attitude_controller), not '" + cfg.controller +
                     "': load a paper diagram with the override {\"controller\", \"type\", \"" +
                     cfg.controller + "\"} (--set controller.type=" + cfg.controller +
                     "; docs/controllers.md)");
  cfg.Validate();
  DiagramBuilder b;
  const ReferenceConfig& r = cfg.reference;
  ReferenceSource* ref = nullptr;
  switch (r.kind) {
    case ReferenceConfig::Kind::kSetpoint:
      ref = b.AddSystem("reference", std::make_unique<SetpointReference>(r.p_W, r.yaw_rad));
      break;
    case ReferenceConfig::Kind::kStep:
      ref = b.AddSystem("reference", std::make_unique<StepReference>(
                                         r.p_before_W, r.yaw_before_rad, r.p_W,
                                         r.yaw_rad, r.t_step_s));
      break;
    case ReferenceConfig::Kind::kMinimumJerk:
      ref = b.AddSystem("reference", std::make_unique<MinimumJerkTrajectory>(
                                         r.times_s, r.positions_W, r.yaws_rad));
      break;
  }
  auto* pos = b.AddSystem("position_controller",
                          std::make_unique<PositionController>(cfg.position));
  AttitudeCommandParams cmd_params = cfg.command;
  cmd_params.mass_kg = cfg.vehicle.mass_kg;
  cmd_params.gravity_mps2 = cfg.vehicle.gravity_mps2;
  auto* cmd = b.AddSystem("attitude_command",
                          std::make_unique<AttitudeCommand>(cmd_params));
  RotationErrorMetric* metric = nullptr;
  System* metric_block = nullptr;
  if (cfg.custom_metric) {
    std::unique_ptr<System> custom = cfg.custom_metric();
    if (custom == nullptr)
      throw InputError("CascadeConfig: custom_metric for '" + cfg.metric +
                       "' returned no block");
    metric_block = b.AddSystem("metric", std::move(custom));
  } else {
    metric = b.AddSystem("metric", MakeMetricBlock(cfg.metric, cfg.metric_params));
    metric_block = metric;
  }
  AttitudeControllerParams att_params = cfg.attitude;
  att_params.inertia_kgm2 = cfg.vehicle.inertia_kgm2;
  auto* att = b.AddSystem("attitude_controller",
                          std::make_unique<AttitudeController>(att_params));
  const double period = 1.0 / cfg.control_rate_hz;
  auto* thrust_hold = b.AddSystem("thrust_hold",
                                  std::make_unique<ZeroOrderHold>(1, period));
  auto* torque_hold = b.AddSystem("torque_hold",
                                  std::make_unique<ZeroOrderHold>(3, period));
  auto* mixer = b.AddSystem("mixer", std::make_unique<Mixer>(cfg.vehicle, cfg.mixer_mode));
  QuadrotorPlant* plant = nullptr;
  if (cfg.plant == PlantType::kSimbody) {
    plant = b.AddSystem("plant", std::make_unique<SimbodyQuadrotorPlant>(
                                     cfg.vehicle, cfg.rotor_model, cfg.initial,
                                     cfg.simbody_derivatives));
  } else {
    plant = b.AddSystem("plant", std::make_unique<RigidBodyQuadrotorPlant>(
                                     cfg.vehicle, cfg.initial));
  }

  b.Connect(ref->p_des_output(), pos->p_des_input());
  b.Connect(ref->v_des_output(), pos->v_des_input());
  b.Connect(ref->a_ref_output(), pos->a_ff_input());
  b.Connect(plant->position_output(), pos->position_input());
  b.Connect(plant->velocity_output(), pos->velocity_input());
  b.Connect(pos->a_des_output(), cmd->a_des_input());
  b.Connect(plant->attitude_output(), cmd->attitude_input());
  b.Connect(ref->yaw_output(), cmd->yaw_input());
  b.Connect(ref->j_ref_output(), cmd->jerk_input());
  b.Connect(ref->s_ref_output(), cmd->snap_input());
  b.Connect(ref->a_ref_output(), cmd->a_ref_input());
  // By name, so that a custom metric gets the builder's messages (a
  // misspelt port lists the block's ports; type and size are checked).
  b.Connect("plant.R_WB", "metric.R_WB");
  b.Connect("attitude_command.R_WD", "metric.R_WD");
  const OutputPort& e_R = metric_block->GetOutputPort("e_R_B");
  b.Connect(e_R, att->e_R_input());
  b.Connect(plant->angular_velocity_output(), att->w_input());
  b.Connect(cmd->w_des_output(), att->w_des_input());
  b.Connect(cmd->alpha_des_output(), att->alpha_des_input());
  // The scalar thrust becomes the 1-vector the hold carries.
  b.Connect("attitude_command.thrust_N", "thrust_hold.u");
  b.Connect(att->torque_output(), torque_hold->u());
  b.Connect("thrust_hold.y", "mixer.thrust_N");
  b.Connect(torque_hold->y(), mixer->torque_input());
  b.Connect(mixer->rotor_thrust_output(), plant->rotor_thrust_cmd_input());

  Cascade out;
  out.plant = plant;
  out.metric = metric;
  out.metric_block = metric_block;
  if (cfg.log_period_s == 0) {
    out.diagram = b.Build("cascade");
    return out;
  }
  std::vector<LogChannel> channels = {
      LogChannel::Like(plant->state_output(), "state"),
      LogChannel::Like(e_R, "e_R"),
      LogChannel::Like(cmd->R_WD_output(), "R_WD"),
      LogChannel{"thrust_N", PortType::kVector, 1, {}},
      LogChannel::Like(torque_hold->y(), "torque_Nm_B"),
      LogChannel::Like(plant->rotor_thrust_output(), "rotor_thrust_N")};
  // Named components whatever the blocks call theirs: summaries and the
  // run CSV find the columns by these names (LogColumn).
  channels[1].components = {"x", "y", "z"};
  channels[4].components = {"x", "y", "z"};
  auto* logger = b.AddSystem("logger", std::make_unique<Logger>(channels, cfg.log_period_s));
  b.Connect(plant->state_output(), logger->GetInputPort("state"));
  b.Connect(e_R, logger->GetInputPort("e_R"));
  b.Connect(cmd->R_WD_output(), logger->GetInputPort("R_WD"));
  b.Connect(thrust_hold->y(), logger->GetInputPort("thrust_N"));
  b.Connect(torque_hold->y(), logger->GetInputPort("torque_Nm_B"));
  b.Connect(plant->rotor_thrust_output(), logger->GetInputPort("rotor_thrust_N"));

  out.logger = logger;
  out.diagram = b.Build("cascade");
  return out;
}

CascadeRun RunCascade(const CascadeConfig& config) {
  Cascade c = BuildCascade(config);
  CascadeRun run;
  run.config = config;
  if (c.logger != nullptr) run.columns = c.logger->column_names();
  const auto t0 = std::chrono::steady_clock::now();
  Simulator sim(*c.diagram, nullptr, config.simulator);
  sim.AdvanceTo(config.duration_s);
  run.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  run.steps = sim.num_steps();
  if (c.logger != nullptr) run.log = c.logger->log(sim.context());
  return run;
}

std::vector<std::string> RunCsvHeader() {
  return {"time_s",   "x_m",      "y_m",      "z_m",       "vx_mps",    "vy_mps",
          "vz_mps",   "qw",       "qx",       "qy",        "qz",        "roll_deg",
          "pitch_deg", "yaw_deg", "wx_radps", "wy_radps",  "wz_radps",  "eR_x",
          "eR_y",     "eR_z",     "qdes_w",   "qdes_x",    "qdes_y",    "qdes_z",
          "thrust_N", "tau_x_Nm", "tau_y_Nm", "tau_z_Nm",  "rotor0_N",  "rotor1_N",
          "rotor2_N", "rotor3_N"};
}

int LogColumn(const CascadeRun& run, const std::string& name, const std::string& needed_by) {
  if (static_cast<int>(run.columns.size()) != run.log.row_size)
    throw InputError(needed_by + ": the run has " + std::to_string(run.columns.size()) +
                     " column names for rows of " + std::to_string(run.log.row_size) +
                     " values");
  for (size_t i = 0; i < run.columns.size(); ++i)
    if (run.columns[i] == name) return static_cast<int>(i);
  throw InputError(needed_by + " needs the logged column '" + name +
                   "', which this run's log does not have; its columns are: " +
                   JoinNames(run.columns));
}

std::vector<std::vector<double>> RunCsvRows(const CascadeRun& run) {
  // Every column the CSV needs, found by name once.
  const std::string who = "the run CSV of metric '" + run.config.metric + "'";
  auto columns = [&](const std::string& prefix, std::initializer_list<const char*> parts) {
    std::vector<int> idx;
    for (const char* part : parts)
      idx.push_back(LogColumn(run, part[0] ? prefix + "." + part : prefix, who));
    return idx;
  };
  const std::vector<int> pvq = columns("state", {"px", "py", "pz", "vx", "vy", "vz",
                                                 "qw", "qx", "qy", "qz"});
  const std::vector<int> w_B = columns("state", {"wx", "wy", "wz"});
  const std::vector<int> e_R = columns("e_R", {"x", "y", "z"});
  const std::vector<int> R_WD = columns("R_WD", {"R00", "R10", "R20", "R01", "R11", "R21",
                                                 "R02", "R12", "R22"});
  std::vector<int> wrench = columns("thrust_N", {""});
  for (int k : columns("torque_Nm_B", {"x", "y", "z"})) wrench.push_back(k);
  for (int k : columns("rotor_thrust_N", {"0", "1", "2", "3"})) wrench.push_back(k);

  std::vector<std::vector<double>> rows;
  rows.reserve(run.log.num_samples());
  constexpr double kDeg = 180.0 / M_PI;
  for (int i = 0; i < run.log.num_samples(); ++i) {
    const double* v = &run.log.values[static_cast<size_t>(i) * run.log.row_size];
    std::vector<double> r;
    r.reserve(32);
    r.push_back(run.log.times[i]);
    for (int k : pvq) r.push_back(v[k]);
    const Eigen::Quaterniond q(v[pvq[6]], v[pvq[7]], v[pvq[8]], v[pvq[9]]);
    const Eigen::Vector3d rpy = EulerZYXFromRotation(q.normalized().toRotationMatrix());
    for (int k = 0; k < 3; ++k) r.push_back(rpy[k] * kDeg);
    for (int k : w_B) r.push_back(v[k]);
    for (int k : e_R) r.push_back(v[k]);
    Eigen::Matrix3d R;
    for (int k = 0; k < 9; ++k) R.data()[k] = v[R_WD[k]];  // column-major
    Eigen::Quaterniond qd(R);
    if (qd.w() < 0) qd.coeffs() *= -1;
    r.push_back(qd.w());
    r.push_back(qd.x());
    r.push_back(qd.y());
    r.push_back(qd.z());
    for (int k : wrench) r.push_back(v[k]);
    rows.push_back(std::move(r));
  }
  return rows;
}

}  // namespace roterr
