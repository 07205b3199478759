#include "hand_written.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "roterr/blocks/attitude_command_math.h"
#include "roterr/blocks/mixer_math.h"
#include "roterr/blocks/rotation_metrics.h"
#include "roterr/plants/rigid_body_dynamics.h"

namespace roterr::bench {
namespace {

using State = Eigen::Matrix<double, 13, 1>;

// One RK4 step of the rigid body with the rotor thrusts held, written the
// way the simulator writes it.
void Rk4Step(const RigidBodyModel& vehicle, const Eigen::Vector4d& rotors_N, double h,
             State* x) {
  const Eigen::Vector3d f_ext_W = Eigen::Vector3d::Zero();
  State x0 = *x, xt, k1, k2, k3, k4;
  vehicle.Derivatives(x0.data(), rotors_N, f_ext_W, k1.data());
  xt = x0 + 0.5 * h * k1;
  vehicle.Derivatives(xt.data(), rotors_N, f_ext_W, k2.data());
  xt = x0 + 0.5 * h * k2;
  vehicle.Derivatives(xt.data(), rotors_N, f_ext_W, k3.data());
  xt = x0 + h * k3;
  vehicle.Derivatives(xt.data(), rotors_N, f_ext_W, k4.data());
  *x = x0 + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

void Require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("HandWrittenCascade: ") + what);
}

}  // namespace

HandWrittenRun HandWrittenCascade(const CascadeConfig& c, bool record_positions) {
  Require(c.plant == PlantType::kRigidBody, "needs the rigid-body plant");
  Require(c.reference.kind == ReferenceConfig::Kind::kSetpoint, "needs a set-point reference");
  Require(c.mixer_mode == MixerParams::Mode::kIdeal, "needs the ideal mixer");
  Require(c.vehicle.motor_time_constant_s == 0, "needs motor_time_constant_s = 0");
  Require(!c.custom_metric, "needs a catalogue metric");
  Require(c.simulator.integrator == IntegratorType::kRk4, "needs RK4");
  Require(std::abs(c.control_rate_hz * c.simulator.step_s - 1.0) < 1e-12,
          "needs control_rate_hz = 1 / step_s");

  const QuadrotorParams& veh = c.vehicle;
  const RigidBodyModel model(veh);
  const MetricId metric = MetricFromName(c.metric);
  const MetricOptions metric_options = c.metric_params.options();
  metric_options.Validate();  // once, as a block's parameters are
  const Eigen::Matrix4d A_inv = AllocationMatrix(veh).inverse();
  MixerParams mixer;
  mixer.mode = MixerParams::Mode::kIdeal;
  const Eigen::Matrix3d& J = veh.inertia_kgm2;
  const Eigen::Vector3d g_e3(0, 0, veh.gravity_mps2);
  const Eigen::Vector3d p_goal_W = c.reference.p_W;
  const double yaw_goal = c.reference.yaw_rad;

  State x;
  SetRigidBodyState(c.initial.p_W, c.initial.v_W, c.initial.R_WB, c.initial.w_B, x.data());

  HandWrittenRun run;
  const double h = c.simulator.step_s;
  const int64_t n_steps = std::llround(c.duration_s / h);
  if (record_positions) run.p_W.reserve(static_cast<size_t>(n_steps));
  for (int64_t k = 0; k < n_steps; ++k) {
    // Controller, once per step, from the state at the start of the step.
    const Eigen::Vector3d p_W = x.segment<3>(RigidBodyState::kPositionW);
    const Eigen::Vector3d v_W = x.segment<3>(RigidBodyState::kVelocityW);
    const Eigen::Vector3d w_B = x.segment<3>(RigidBodyState::kAngularVelocityB);
    const Eigen::Matrix3d R_WB = RigidBodyRotationWB(x.data());

    const Eigen::Vector3d a_des_W = -c.position.kp_per_s2.cwiseProduct(p_W - p_goal_W) -
                                    c.position.kv_per_s.cwiseProduct(v_W);
    const Eigen::Vector3d f_W = a_des_W + g_e3;
    const Eigen::Matrix3d R_WD =
        DesiredAttitudeFromThrustAndYaw(ThrustDirection(f_W, R_WB.col(2)), yaw_goal);
    const double u = c.command.thrust_mode == ThrustMode::kProjectZ ? f_W.dot(R_WB.col(2))
                                                                    : f_W.norm();
    const double thrust_N =
        std::clamp(veh.mass_kg * u, c.command.thrust_min_N, c.command.thrust_max_N);
    Eigen::Vector3d w_des_B = Eigen::Vector3d::Zero();
    Eigen::Vector3d alpha_des_B = Eigen::Vector3d::Zero();
    if (c.command.tracking_feedforward) {
      const DesiredRates r = DesiredRatesFromFlatOutputs(g_e3, Eigen::Vector3d::Zero(),
                                                         Eigen::Vector3d::Zero(), yaw_goal,
                                                         0.0, 0.0);
      const Eigen::Matrix3d R_BD = R_WB.transpose() * R_WD;
      w_des_B = R_BD * r.w_D;
      alpha_des_B = R_BD * r.alpha_D;
    }
    const Eigen::Vector3d e_R_B = EvalMetricPrevalidated(metric, R_WB, R_WD, metric_options);
    const Eigen::Vector3d alpha_B = -c.attitude.kR_per_s2.cwiseProduct(e_R_B) -
                                    c.attitude.kw_per_s.cwiseProduct(w_B - w_des_B) -
                                    w_B.cross(w_des_B) + alpha_des_B;
    Eigen::Vector3d tau_B = J * alpha_B + w_B.cross(J * w_B);
    const double n = tau_B.norm();
    if (n > c.attitude.max_torque_norm_Nm) tau_B *= c.attitude.max_torque_norm_Nm / n;
    const Eigen::Vector4d rotors_N = Mix(mixer, A_inv, thrust_N, tau_B);

    Rk4Step(model, rotors_N, h, &x);
    ++run.steps;
    if (record_positions) run.p_W.push_back(x.segment<3>(RigidBodyState::kPositionW));
  }
  run.x_final = x;
  return run;
}

HandWrittenRun HoverLoop(const QuadrotorParams& veh, double duration_s, double step_s) {
  const Eigen::Matrix4d A_inv = AllocationMatrix(veh).inverse();
  const RigidBodyModel model(veh);
  const Eigen::Vector3d kR(0.8, 0.8, 0.2), kw(0.12, 0.12, 0.06);  // N m, N m s
  const double kp_z = 6.0, kv_z = 4.0;
  State x;
  SetRigidBodyState(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                    PlantInitialState::FromRollPitchYaw(0.3, -0.2, 0.5),
                    Eigen::Vector3d::Zero(), x.data());
  HandWrittenRun run;
  const int64_t n_steps = std::llround(duration_s / step_s);
  for (int64_t k = 0; k < n_steps; ++k) {
    const double* q = x.data() + RigidBodyState::kQuaternionWB;
    const Eigen::Vector3d q_v(q[1], q[2], q[3]);
    const double sign = q[0] >= 0 ? 1.0 : -1.0;
    const Eigen::Vector3d w_B = x.segment<3>(RigidBodyState::kAngularVelocityB);
    const double z = x[RigidBodyState::kPositionW + 2];
    const double vz = x[RigidBodyState::kVelocityW + 2];
    const double thrust_N = veh.mass_kg * (veh.gravity_mps2 - kp_z * z - kv_z * vz);
    const Eigen::Vector3d tau_B = -2.0 * sign * kR.cwiseProduct(q_v) - kw.cwiseProduct(w_B);
    const Eigen::Vector4d rotors_N =
        A_inv * Eigen::Vector4d(thrust_N, tau_B.x(), tau_B.y(), tau_B.z());
    Rk4Step(model, rotors_N, step_s, &x);
    ++run.steps;
  }
  run.x_final = x;
  return run;
}

}  // namespace roterr::bench
