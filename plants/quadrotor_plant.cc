#include "roterr/plants/quadrotor_plant.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "roterr/blocks/rotation_metrics.h"
#include "roterr/plants/rigid_body_dynamics.h"
#include "roterr/plants/simbody_quadrotor.h"

namespace roterr {

Eigen::Matrix3d PlantInitialState::FromRollPitchYaw(double roll, double pitch,
                                                    double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Matrix3d PlantInitialState::FromQuaternion(double w, double x, double y,
                                                  double z) {
  Eigen::Quaterniond q(w, x, y, z);
  const double n = q.norm();
  if (!(std::isfinite(n) && n > 1e-12))
    throw InputError("PlantInitialState: quaternion (" + FormatParamValue(w) + ", " +
                     FormatParamValue(x) + ", " + FormatParamValue(y) + ", " +
                     FormatParamValue(z) + ") must be finite and non-zero");
  return q.normalized().toRotationMatrix();
}

QuadrotorPlant::QuadrotorPlant(const QuadrotorParams& params, int engine_states,
                               std::vector<std::string> engine_state_names,
                               StoredOutputs stored)
    : params_(params),
      engine_states_(engine_states),
      quaternion_offset_(stored.q_WB),
      velocity_offset_(stored.v_W),
      engine_state_names_(std::move(engine_state_names)) {
  params_.Validate();
  ideal_thrust_motors_ = !has_motor_state() && params_.motor_model != MotorModel::kRotorSpeed;
  const std::vector<std::string> xyz = {"x", "y", "z"};
  // The command's name and unit follow the motor model (the mixer's output
  // does the same), so a thrust command cannot drive speed motors.
  const bool speed_command = params_.motor_model == MotorModel::kRotorSpeed;
  cmd_ = &DeclareVectorInputPort(speed_command ? "rotor_speed_cmd_radps" : "rotor_thrust_cmd_N",
                                 4, {"0", "1", "2", "3"});
  SetUnit(*cmd_, speed_command ? units::kRadianPerSecond : units::kNewton);
  f_ext_ = &DeclareVectorInputPort("external_force_N_W", 3, xyz);
  SetInputDefault(*f_ext_, Eigen::Vector3d::Zero());
  SetUnit(*f_ext_, units::kNewton);
  // Outputs the engine stores as they are read its state in place.
  if (stored.p_W >= 0) {
    SetUnit(DeclareStateOutputPort("position_W", stored.p_W, 3, xyz), units::kMeter);
  } else {
    SetUnit(DeclareVectorOutputPort("position_W", 3, &QuadrotorPlant::CalcPosition,
                                    PortDeps::None(), xyz),
            units::kMeter);
  }
  if (stored.v_W >= 0) {
    SetUnit(DeclareStateOutputPort("velocity_W", stored.v_W, 3, xyz), units::kMeterPerSecond);
  } else {
    SetUnit(DeclareVectorOutputPort("velocity_W", 3, &QuadrotorPlant::CalcVelocity,
                                    PortDeps::None(), xyz),
            units::kMeterPerSecond);
  }
  DeclareRotationOutputPort("R_WB", &QuadrotorPlant::CalcAttitude, PortDeps::None());
  if (stored.w_B >= 0) {
    SetUnit(DeclareStateOutputPort("w_B", stored.w_B, 3, xyz), units::kRadianPerSecond);
  } else {
    SetUnit(DeclareVectorOutputPort("w_B", 3, &QuadrotorPlant::CalcRate, PortDeps::None(), xyz),
            units::kRadianPerSecond);
  }
  SetUnit(DeclareVectorOutputPort("rotor_thrust_N", 4, &QuadrotorPlant::CalcRotors,
                                  has_motor_state() ? PortDeps::None() : PortDeps::On({0}),
                                  {"0", "1", "2", "3"}),
          units::kNewton);
  SetUnit(DeclareVectorOutputPort(
              "state", 13, &QuadrotorPlant::CalcState, PortDeps::None(),
              {"px", "py", "pz", "vx", "vy", "vz", "qw", "qx", "qy", "qz", "wx", "wy", "wz"}),
          "p m, v m/s, q 1, w rad/s");
}

Eigen::VectorXd QuadrotorPlant::InitialVector(const PlantInitialState& s) const {
  if (!s.p_W.allFinite() || !s.v_W.allFinite() || !s.w_B.allFinite() ||
      !s.R_WB.allFinite() || !s.rotor_thrust_N.allFinite())
    throw InputError("block '" + PathName() + "': initial state must be finite");
  if (const std::string problem = RotationProblem(s.R_WB); !problem.empty())
    throw InputError("block '" + PathName() + "': initial R_WB is not a rotation: " + problem);
  Eigen::Vector4d thrust = s.rotor_thrust_N;
  if ((thrust.array() < 0).any())
    thrust.setConstant(params_.mass_kg * params_.gravity_mps2 / 4.0);
  const int n = engine_states_ + (has_motor_state() ? 4 : 0);
  Eigen::VectorXd x(n);
  EngineInitialState(s, thrust, x.data());
  if (has_motor_state())
    x.tail<4>() = rotor_speed_motors()
                      ? Eigen::Vector4d((thrust / params_.rotor_thrust_coefficient).cwiseSqrt())
                      : thrust;
  return x;
}

void QuadrotorPlant::Init(const PlantInitialState& initial) {
  std::vector<std::string> names = engine_state_names_;
  if (has_motor_state())
    for (int i = 0; i < 4; ++i)
      names.push_back((rotor_speed_motors() ? "rotor_speed_" : "rotor_thrust_") +
                      std::to_string(i));
  DeclareContinuousState(InitialVector(initial), names);
  DeclareQuaternionState(quaternion_offset_);
}

double QuadrotorPlant::ReverseVerticalVelocity(LeafContext& context,
                                               double restitution) const {
  if (velocity_offset_ < 0)
    throw std::logic_error("block '" + PathName() + "': its engine does not store v_W");
  auto x = context.mutable_continuous_state();
  double& v_z = x[velocity_offset_ + 2];
  if (v_z < 0) v_z = -restitution * v_z;
  return v_z;
}

void QuadrotorPlant::SetInitialState(LeafContext& context,
                                     const PlantInitialState& s) const {
  context.mutable_continuous_state() = InitialVector(s);
}

Eigen::Vector4d QuadrotorPlant::ActualThrust(const LeafContext& c) const {
  const double k = params_.rotor_thrust_coefficient;
  if (params_.motor_model == MotorModel::kRotorSpeed) {
    const Eigen::Vector4d omega =
        has_motor_state() ? Eigen::Vector4d(c.continuous_state().tail<4>()) : SpeedCommand(c);
    return k * omega.cwiseProduct(omega);
  }
  if (!has_motor_state()) return cmd_->EvalFixed<4>(c);
  return c.continuous_state().tail<4>();
}

Eigen::Vector4d QuadrotorPlant::SpeedCommand(const LeafContext& c) const {
  // The commanded speeds within the rotor's limits.
  const double k = params_.rotor_thrust_coefficient;
  const double w_min = std::sqrt(std::max(0.0, params_.rotor_thrust_min_N) / k);
  const double w_max = std::sqrt(params_.RotorThrustMaxN() / k);
  return Eigen::Vector4d(cmd_->EvalFixed<4>(c)).cwiseMax(w_min).cwiseMin(w_max);
}

void QuadrotorPlant::DoCalcTimeDerivatives(const LeafContext& c, VectorOut xdot) const {
  const auto x = c.continuous_state();
  if (ideal_thrust_motors_) {
    // The commanded thrusts act at once: no motor state, no conversion.
    EngineDerivatives(c, x.data(), Eigen::Vector4d(cmd_->EvalFixed<4>(c)),
                      f_ext_->EvalFixed<3>(c), xdot.data());
    return;
  }
  const Eigen::Vector4d thrust = ActualThrust(c);
  EngineDerivatives(c, x.data(), thrust, f_ext_->EvalFixed<3>(c), xdot.data());
  if (!has_motor_state()) return;
  if (!rotor_speed_motors()) {
    xdot.tail<4>() = (Eigen::Vector4d(cmd_->EvalFixed<4>(c)) - thrust) /
                     params_.motor_time_constant_s;
    return;
  }
  const Eigen::Vector4d omega_cmd = SpeedCommand(c);
  for (int i = 0; i < 4; ++i)
    xdot[xdot.size() - 4 + i] =
        (omega_cmd[i] - c.continuous_state()[xdot.size() - 4 + i]) / params_.motor_time_constant_s;
}

void QuadrotorPlant::CalcPosition(const LeafContext& c, VectorOut y) const {
  Eigen::Vector3d p;
  EngineOutputs(c.continuous_state().data(), &p, nullptr, nullptr, nullptr);
  y = p;
}
void QuadrotorPlant::CalcVelocity(const LeafContext& c, VectorOut y) const {
  Eigen::Vector3d v;
  EngineOutputs(c.continuous_state().data(), nullptr, &v, nullptr, nullptr);
  y = v;
}
void QuadrotorPlant::CalcAttitude(const LeafContext& c,
                                  Eigen::Map<Eigen::Matrix3d> R) const {
  Eigen::Matrix3d R_WB;
  EngineOutputs(c.continuous_state().data(), nullptr, nullptr, &R_WB, nullptr);
  R = R_WB;
}
void QuadrotorPlant::CalcRate(const LeafContext& c, VectorOut y) const {
  Eigen::Vector3d w;
  EngineOutputs(c.continuous_state().data(), nullptr, nullptr, nullptr, &w);
  y = w;
}
void QuadrotorPlant::CalcRotors(const LeafContext& c, VectorOut y) const {
  y = ActualThrust(c);
}
void QuadrotorPlant::CalcState(const LeafContext& c, VectorOut y) const {
  Eigen::Vector3d p, v, w;
  const double* x = c.continuous_state().data();
  EngineOutputs(x, &p, &v, nullptr, &w);
  Eigen::Quaterniond q = EngineQuaternionWB(x);
  if (q.w() < 0) q.coeffs() *= -1;  // one of q, -q: the one with w >= 0
  y << p, v, q.w(), q.x(), q.y(), q.z(), w;
}

// ------------------------------------------------------------- rigid body

namespace {
std::vector<std::string> RigidBodyStateNames() {
  return {"p_W.x", "p_W.y", "p_W.z", "v_W.x", "v_W.y", "v_W.z", "q_WB.w",
          "q_WB.x", "q_WB.y", "q_WB.z", "w_B.x", "w_B.y", "w_B.z"};
}
}  // namespace

RigidBodyQuadrotorPlant::RigidBodyQuadrotorPlant(const QuadrotorParams& params,
                                                 const PlantInitialState& initial)
    : QuadrotorPlant(params, RigidBodyState::kSize, RigidBodyStateNames(),
                     {RigidBodyState::kPositionW, RigidBodyState::kVelocityW,
                      RigidBodyState::kAngularVelocityB, RigidBodyState::kQuaternionWB}),
      model_(this->params()) {
  Init(initial);
}

void RigidBodyQuadrotorPlant::EngineInitialState(const PlantInitialState& s,
                                                 const Eigen::Vector4d&,
                                                 double* x) const {
  SetRigidBodyState(s.p_W, s.v_W, s.R_WB, s.w_B, x);
}

void RigidBodyQuadrotorPlant::DoCalcTimeDerivatives(const LeafContext& c,
                                                    VectorOut xdot) const {
  if (!ideal_thrust_motors()) {
    QuadrotorPlant::DoCalcTimeDerivatives(c, xdot);
    return;
  }
  model_.Derivatives(c.continuous_state().data(),
                     Eigen::Vector4d(rotor_thrust_cmd_input().EvalFixed<4>(c)),
                     external_force_input().EvalFixed<3>(c), xdot.data());
}

void RigidBodyQuadrotorPlant::EngineDerivatives(const LeafContext&, const double* x,
                                                const Eigen::Vector4d& thrust_N,
                                                const Eigen::Vector3d& f_ext_N_W,
                                                double* xdot) const {
  model_.Derivatives(x, thrust_N, f_ext_N_W, xdot);
}

void RigidBodyQuadrotorPlant::EngineOutputs(const double* x, Eigen::Vector3d* p_W,
                                            Eigen::Vector3d* v_W,
                                            Eigen::Matrix3d* R_WB,
                                            Eigen::Vector3d* w_B) const {
  if (p_W) *p_W = Eigen::Map<const Eigen::Vector3d>(x + RigidBodyState::kPositionW);
  if (v_W) *v_W = Eigen::Map<const Eigen::Vector3d>(x + RigidBodyState::kVelocityW);
  if (R_WB) *R_WB = RigidBodyRotationWB(x);
  if (w_B) *w_B = Eigen::Map<const Eigen::Vector3d>(x + RigidBodyState::kAngularVelocityB);
}

Eigen::Quaterniond RigidBodyQuadrotorPlant::EngineQuaternionWB(const double* x) const {
  return RigidBodyQuaternionWB(x);
}

// ---------------------------------------------------------------- Simbody

namespace {
SimbodyQuadrotorModel::RotorModel ToModel(RotorModel m) {
  return m == RotorModel::kBodies ? SimbodyQuadrotorModel::RotorModel::kBodies
                                  : SimbodyQuadrotorModel::RotorModel::kForces;
}
std::vector<std::string> SimbodyStateNames(RotorModel m) {
  std::vector<std::string> n = {"q_WB.w", "q_WB.x", "q_WB.y", "q_WB.z",
                                "p_W.x",  "p_W.y",  "p_W.z"};
  if (m == RotorModel::kBodies)
    for (int i = 0; i < 4; ++i) n.push_back("rotor_angle_" + std::to_string(i));
  for (const char* s : {"w_W.x", "w_W.y", "w_W.z", "v_W.x", "v_W.y", "v_W.z"})
    n.push_back(s);
  if (m == RotorModel::kBodies)
    for (int i = 0; i < 4; ++i) n.push_back("rotor_rate_" + std::to_string(i));
  return n;
}
}  // namespace

SimbodyQuadrotorPlant::SimbodyQuadrotorPlant(const QuadrotorParams& params,
                                             RotorModel rotor_model,
                                             const PlantInitialState& initial,
                                             SimbodyDerivatives derivatives)
    : QuadrotorPlant(params, rotor_model == RotorModel::kBodies ? 21 : 13,
                     SimbodyStateNames(rotor_model),
                     // q = (quaternion, p_W[, rotor angles]), u = (w_W, v_W, ...)
                     {4, rotor_model == RotorModel::kBodies ? 14 : 10, -1, 0}),
      rotor_model_(rotor_model),
      layout_(std::make_unique<SimbodyQuadrotorModel>(params, ToModel(rotor_model))) {
  if (layout_->num_states() != engine_states())
    throw std::logic_error("SimbodyQuadrotorPlant: the Simbody model has " +
                           std::to_string(layout_->num_states()) + " states, expected " +
                           std::to_string(engine_states()));
  const QuadrotorParams p = this->params();
  const auto path = derivatives == SimbodyDerivatives::kOperators
                        ? SimbodyQuadrotorModel::DerivativePath::kOperators
                        : SimbodyQuadrotorModel::DerivativePath::kRealizeAcceleration;
  DeclareScratch<SimbodyQuadrotorModel>([p, rotor_model, path] {
    return std::make_unique<SimbodyQuadrotorModel>(
        p, ToModel(rotor_model), SimbodyQuadrotorModel::kDefaultRotorSpeedTrackingRatePerS,
        path);
  });
  Init(initial);
}

SimbodyQuadrotorPlant::~SimbodyQuadrotorPlant() = default;

void SimbodyQuadrotorPlant::EngineInitialState(const PlantInitialState& s,
                                               const Eigen::Vector4d& thrust,
                                               double* x) const {
  layout_->SetInitialState(s.p_W, s.v_W, s.R_WB, s.w_B, thrust, x);
}

void SimbodyQuadrotorPlant::EngineDerivatives(const LeafContext& context, const double* x,
                                              const Eigen::Vector4d& thrust_N,
                                              const Eigen::Vector3d& f_ext_N_W,
                                              double* xdot) const {
  context.scratch<SimbodyQuadrotorModel>().CalcDerivatives(x, thrust_N, f_ext_N_W, xdot);
}

void SimbodyQuadrotorPlant::EngineOutputs(const double* x, Eigen::Vector3d* p_W,
                                          Eigen::Vector3d* v_W, Eigen::Matrix3d* R_WB,
                                          Eigen::Vector3d* w_B) const {
  layout_->ReadOutputs(x, p_W, v_W, R_WB, w_B);
}

Eigen::Quaterniond SimbodyQuadrotorPlant::EngineQuaternionWB(const double* x) const {
  // The free mobilizer's q starts with its quaternion (w, x, y, z).
  return Eigen::Quaterniond(x[0], x[1], x[2], x[3]).normalized();
}

}  // namespace roterr
