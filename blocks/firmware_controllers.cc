#include "roterr/blocks/firmware_controllers.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "roterr/blocks/rotation_metrics.h"

namespace roterr {
namespace {

const std::vector<std::string> kXyz = {"x", "y", "z"};

// Each controller's inertia must be symmetric positive definite (as the
// paper controller's).
template <typename P>
void CheckInertia(const char* struct_name, const P& p) {
  const Eigen::Matrix3d& J = p.inertia_kgm2;
  if (!J.isApprox(J.transpose(), 1e-12) || J.llt().info() != Eigen::Success)
    throw ParamErrorOf(struct_name, "inertia_kgm2", Eigen::MatrixXd(J),
                       "must be symmetric positive definite");
}

Eigen::Vector3d ClipNorm(Eigen::Vector3d t, double max_norm) {
  const double n = t.norm();
  if (n > max_norm) t *= max_norm / n;
  return t;
}

Eigen::Quaterniond QuatOf(const Eigen::Matrix3d& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  return q;
}

}  // namespace

Eigen::Quaterniond Canonical(const Eigen::Quaterniond& q) {
  double sign = 1.0;
  if (q.w() < 0) {
    sign = -1.0;
  } else if (q.w() == 0) {
    for (double v : {q.x(), q.y(), q.z()})
      if (v != 0) {
        sign = v < 0 ? -1.0 : 1.0;
        break;
      }
  }
  return Eigen::Quaterniond(sign * q.w(), sign * q.x(), sign * q.y(), sign * q.z());
}

// ------------------------------------------------------------------ PX4

const ParamSchema& Px4AttitudeControllerParams::Schema() {
  using P = Px4AttitudeControllerParams;
  static const ParamSchema s =
      ParamSchemaBuilder<P>("Px4AttitudeControllerParams")
          .Vector("gain_per_s", &P::gain_per_s, "1/s",
                  "rate set point per unit of 2 sin(theta/2) error (MC_ROLL_P, MC_PITCH_P, "
                  "MC_YAW_P)",
                  NonNegative())
          .Real("yaw_weight", &P::yaw_weight, "-",
                "share of the yaw error corrected at once (MC_YAW_WEIGHT)", InRange(0, 1))
          .Vector("rate_limit_radps", &P::rate_limit_radps, "rad/s",
                  "per-axis limit of the rate set point (MC_ROLLRATE_MAX ...)", Positive())
          .Choice("feedforward", &P::feedforward,
                  {{"yaw", Px4YawFeedforward::kYaw},
                   {"body_rate", Px4YawFeedforward::kBodyRate},
                   {"none", Px4YawFeedforward::kNone}},
                  "desired motion added to the set point: the yaw rate about world z "
                  "(PX4), all of w_des_B, or none")
          .Real("period_s", &P::period_s, "s", "the stage's period (0: every evaluation)",
                NonNegative())
          .Structural()
          .Build();
  return s;
}

Px4AttitudeController::Px4AttitudeController(const Px4AttitudeControllerParams& params) {
  DeclareTimeIndependent();
  DeclareParameters(params);
  R_WB_ = &DeclareRotationInputPort("R_WB");
  R_WD_ = &DeclareRotationInputPort("R_WD");
  w_ = &DeclareVectorInputPort("w_B", 3, kXyz);
  w_des_ = &DeclareVectorInputPort("w_des_B", 3, kXyz);
  SetInputDefault(*w_, Eigen::Vector3d::Zero());
  SetInputDefault(*w_des_, Eigen::Vector3d::Zero());
  SetUnit(*w_, units::kRadianPerSecond);
  SetUnit(*w_des_, units::kRadianPerSecond);
  if (params.period_s > 0) {
    // The set point and error held between samples, read in place.
    SetUnit(DeclareDiscreteStateOutputPort("w_sp_B", 0, 3, kXyz), units::kRadianPerSecond);
    DeclareDiscreteStateOutputPort("e_R_B", 3, 3, kXyz);
    DeclareDiscreteState(Eigen::VectorXd::Zero(6));
    DeclarePeriodicDiscreteUpdate(params.period_s, 0.0, &Px4AttitudeController::Sample);
  } else {
    SetUnit(DeclareVectorOutputPort("w_sp_B", 3, &Px4AttitudeController::CalcSetpoint,
                                    PortDeps::All(), kXyz),
            units::kRadianPerSecond);
    DeclareVectorOutputPort("e_R_B", 3, &Px4AttitudeController::CalcError, PortDeps::All(), kXyz);
  }
}

void Px4AttitudeController::Compute(const Px4AttitudeControllerParams& p,
                                    const Eigen::Matrix3d& R_WB, const Eigen::Matrix3d& R_WD,
                                    const Eigen::Vector3d& w_des_B, Eigen::Vector3d* w_sp_B,
                                    Eigen::Vector3d* e_B) {
  const Eigen::Quaterniond q = QuatOf(R_WB);
  const Eigen::Quaterniond qd = QuatOf(R_WD);
  // The reduced desired attitude: the current one tilted (in W) so that
  // its z axis is the desired one, without yaw.
  const Eigen::Vector3d e_z_W = R_WB.col(2);
  const Eigen::Vector3d e_zd_W = R_WD.col(2);
  const Eigen::Quaterniond tilt_W = Eigen::Quaterniond::FromTwoVectors(e_z_W, e_zd_W);
  // Within 0.5 deg of a half turn the tilt's axis is not defined: the full
  // desired attitude then (PX4 does the same in that corner).
  const double kHalfTurnW = std::sin(0.25 * M_PI / 180.0);
  const Eigen::Quaterniond qd_red = std::abs(tilt_W.w()) < kHalfTurnW ? qd : tilt_W * q;
  // What is left is a yaw about z of the reduced frame: keep yaw_weight of
  // its angle.
  Eigen::Quaterniond q_mix = Canonical(qd_red.conjugate() * qd);
  const double w_mix = std::clamp(q_mix.w(), -1.0, 1.0);
  const double z_mix = std::clamp(q_mix.z(), -1.0, 1.0);
  const double yw = p.yaw_weight;
  const Eigen::Quaterniond yaw_part(std::cos(yw * std::acos(w_mix)), 0, 0,
                                    std::sin(yw * std::asin(z_mix)));
  const Eigen::Quaterniond qd_mixed = qd_red * yaw_part;
  const Eigen::Quaterniond qe = Canonical(q.conjugate() * qd_mixed);
  const Eigen::Vector3d e = 2.0 * qe.vec();
  Eigen::Vector3d gain = p.gain_per_s;
  if (yw > 1e-4) gain.z() /= yw;
  Eigen::Vector3d w_sp = gain.cwiseProduct(e);
  switch (p.feedforward) {
    case Px4YawFeedforward::kYaw: {
      // The desired rate about world z (w_D in W is R_WB w_des_B), applied
      // about world z seen in B (R_BW e_z).
      const double yaw_rate = (R_WB * w_des_B).z();
      w_sp += R_WB.transpose().col(2) * yaw_rate;
      break;
    }
    case Px4YawFeedforward::kBodyRate:
      w_sp += w_des_B;
      break;
    case Px4YawFeedforward::kNone:
      break;
  }
  *w_sp_B = w_sp.cwiseMax(-p.rate_limit_radps).cwiseMin(p.rate_limit_radps);
  *e_B = e;
}

void Px4AttitudeController::CalcSetpoint(const LeafContext& c, VectorOut w_sp_B) const {
  Eigen::Vector3d w_sp, e;
  Compute(c.params<Px4AttitudeControllerParams>(), R_WB_->EvalRotation(c), R_WD_->EvalRotation(c),
          w_des_->EvalFixed<3>(c), &w_sp, &e);
  Eigen::Map<Eigen::Vector3d>(w_sp_B.data()) = w_sp;
}

void Px4AttitudeController::CalcError(const LeafContext& c, VectorOut e_B) const {
  Eigen::Vector3d w_sp, e;
  Compute(c.params<Px4AttitudeControllerParams>(), R_WB_->EvalRotation(c), R_WD_->EvalRotation(c),
          w_des_->EvalFixed<3>(c), &w_sp, &e);
  // In the paper's sign (current against desired), as every block's e_R_B.
  Eigen::Map<Eigen::Vector3d>(e_B.data()) = -e;
}

void Px4AttitudeController::Sample(const LeafContext& c, VectorOut next) const {
  Eigen::Vector3d w_sp, e;
  Compute(c.params<Px4AttitudeControllerParams>(), R_WB_->EvalRotation(c), R_WD_->EvalRotation(c),
          w_des_->EvalFixed<3>(c), &w_sp, &e);
  Eigen::Map<Eigen::Vector3d>(next.data()) = w_sp;
  Eigen::Map<Eigen::Vector3d>(next.data() + 3) = -e;  // the paper's sign
}

const ParamSchema& RateControllerParams::Schema() {
  using P = RateControllerParams;
  static const ParamSchema s =
      ParamSchemaBuilder<P>("RateControllerParams")
          .Vector("kp_per_s", &P::kp_per_s, "1/s", "angular acceleration per rad/s of rate error",
                  Positive())
          .Vector("ki_per_s2", &P::ki_per_s2, "1/s^2", "integral gain", NonNegative())
          .Vector("kd", &P::kd, "-", "gain on the measured rate's derivative", NonNegative())
          .Vector("kff_per_s", &P::kff_per_s, "1/s", "feedforward of the rate set point",
                  NonNegative())
          .Vector("integrator_limit_radps2", &P::integrator_limit_radps2, "rad/s^2",
                  "the integral's limit per axis", NonNegative())
          .Real("d_cutoff_hz", &P::d_cutoff_hz, "Hz",
                "first-order low-pass of the rate's derivative (0: none)", NonNegative())
          .Real("period_s", &P::period_s, "s", "the loop's period", Positive())
          .Structural()
          .Matrix("inertia_kgm2", &P::inertia_kgm2, "kg m^2", "vehicle inertia J (body frame)")
          .FromVehicle()
          .Real("max_torque_norm_Nm", &P::max_torque_norm_Nm, "N m",
                "the torque norm is clipped to this", Positive())
          .Rule([](const P& p) { CheckInertia("RateControllerParams", p); })
          .Build();
  return s;
}

RateController::RateController(const RateControllerParams& params) {
  DeclareTimeIndependent();
  DeclareParameters(params);
  w_sp_ = &DeclareVectorInputPort("w_sp_B", 3, kXyz);
  w_ = &DeclareVectorInputPort("w_B", 3, kXyz);
  SetUnit(*w_sp_, units::kRadianPerSecond);
  SetUnit(*w_, units::kRadianPerSecond);
  DeclareDiscreteState(Eigen::VectorXd::Zero(kStateSize),
                       {"I_x", "I_y", "I_z", "d_x", "d_y", "d_z", "w_prev_x", "w_prev_y",
                        "w_prev_z", "torque_x", "torque_y", "torque_z", "started"});
  SetUnit(DeclareDiscreteStateOutputPort("torque_Nm_B", 9, 3, kXyz), units::kNewtonMeter);
  DeclarePeriodicDiscreteUpdate(params.period_s, 0.0, &RateController::Sample);
}

void RateController::Sample(const LeafContext& c, VectorOut next) const {
  const auto& p = c.params<RateControllerParams>();
  const auto x = c.discrete_state();
  const Eigen::Vector3d I = x.segment<3>(0);
  const Eigen::Vector3d d_prev = x.segment<3>(3);
  const Eigen::Vector3d w_prev = x.segment<3>(6);
  const bool started = x[12] != 0;
  const Eigen::Vector3d w_sp = w_sp_->EvalFixed<3>(c);
  const Eigen::Vector3d w = w_->EvalFixed<3>(c);
  const double T = p.period_s;
  // The measured rate's derivative, low-passed (first order, exact for a
  // constant input over the period).
  Eigen::Vector3d d = Eigen::Vector3d::Zero();
  if (started) {
    const Eigen::Vector3d raw = (w - w_prev) / T;
    const double k = p.d_cutoff_hz > 0 ? 1.0 - std::exp(-2.0 * M_PI * p.d_cutoff_hz * T) : 1.0;
    d = d_prev + k * (raw - d_prev);
  }
  Eigen::Vector3d e = w_sp - w;
  const Eigen::Vector3d alpha =
      p.kp_per_s.cwiseProduct(e) + I - p.kd.cwiseProduct(d) + p.kff_per_s.cwiseProduct(w_sp);
  const Eigen::Vector3d t_raw = p.inertia_kgm2 * alpha;
  const Eigen::Vector3d t = ClipNorm(t_raw, p.max_torque_norm_Nm);
  // Anti-windup: while the torque is clipped, no axis integrates further
  // in the direction of its own torque.
  if (t_raw.norm() > p.max_torque_norm_Nm)
    for (int i = 0; i < 3; ++i)
      if (e[i] * t_raw[i] > 0) e[i] = 0;
  Eigen::Vector3d I_next;
  for (int i = 0; i < 3; ++i) {
    const double r = e[i] / (400.0 * M_PI / 180.0);
    const double factor = std::max(0.0, 1.0 - r * r);
    const double v = I[i] + factor * p.ki_per_s2[i] * e[i] * T;
    I_next[i] = std::clamp(v, -p.integrator_limit_radps2[i], p.integrator_limit_radps2[i]);
  }
  next.segment(0, 3) = I_next;
  next.segment(3, 3) = d;
  next.segment(6, 3) = w;
  next.segment(9, 3) = t;
  next[12] = 1.0;
}

// ------------------------------------------------------------ Mellinger

const ParamSchema& MellingerAttitudeControllerParams::Schema() {
  using P = MellingerAttitudeControllerParams;
  static const ParamSchema s =
      ParamSchemaBuilder<P>("MellingerAttitudeControllerParams")
          .Vector("kR_per_s2", &P::kR_per_s2, "1/s^2", "gain on e_R = vee(R_d^T R - R^T R_d)",
                  NonNegative())
          .Vector("kw_per_s", &P::kw_per_s, "1/s", "gain on w - w_des", NonNegative())
          .Vector("ki_per_s3", &P::ki_per_s3, "1/s^3", "gain on the integral of e_R", NonNegative())
          .Vector("integral_limit_s", &P::integral_limit_s, "s", "the integral's limit per axis",
                  NonNegative())
          .Matrix("inertia_kgm2", &P::inertia_kgm2, "kg m^2", "vehicle inertia J (body frame)")
          .FromVehicle()
          .Real("max_torque_norm_Nm", &P::max_torque_norm_Nm, "N m",
                "the torque norm is clipped to this", Positive())
          .Rule([](const P& p) { CheckInertia("MellingerAttitudeControllerParams", p); })
          .Build();
  return s;
}

MellingerAttitudeController::MellingerAttitudeController(
    const MellingerAttitudeControllerParams& params) {
  DeclareTimeIndependent();
  DeclareParameters(params);
  R_WB_ = &DeclareRotationInputPort("R_WB");
  R_WD_ = &DeclareRotationInputPort("R_WD");
  w_ = &DeclareVectorInputPort("w_B", 3, kXyz);
  w_des_ = &DeclareVectorInputPort("w_des_B", 3, kXyz);
  alpha_des_ = &DeclareVectorInputPort("alpha_des_B", 3, kXyz);
  SetInputDefault(*w_des_, Eigen::Vector3d::Zero());
  SetInputDefault(*alpha_des_, Eigen::Vector3d::Zero());
  SetUnit(*w_, units::kRadianPerSecond);
  SetUnit(*w_des_, units::kRadianPerSecond);
  SetUnit(*alpha_des_, units::kRadianPerSecond2);
  DeclareContinuousState(Eigen::VectorXd::Zero(3),
                         {"integral_e_R_x", "integral_e_R_y", "integral_e_R_z"});
  SetUnit(DeclareVectorOutputPort("torque_Nm_B", 3, &MellingerAttitudeController::CalcTorque,
                                  PortDeps::All(), kXyz),
          units::kNewtonMeter);
  DeclareVectorOutputPort("e_R_B", 3, &MellingerAttitudeController::CalcError, PortDeps::All(),
                          kXyz);
}

Eigen::Vector3d MellingerAttitudeController::Error(const Eigen::Matrix3d& R_WB,
                                                   const Eigen::Matrix3d& R_WD) {
  const Eigen::Matrix3d R_DB = R_WD.transpose() * R_WB;
  return Vee(R_DB - R_DB.transpose());
}

void MellingerAttitudeController::CalcError(const LeafContext& c, VectorOut e) const {
  Eigen::Map<Eigen::Vector3d>(e.data()) = Error(R_WB_->EvalRotation(c), R_WD_->EvalRotation(c));
}

void MellingerAttitudeController::CalcTorque(const LeafContext& c, VectorOut tau) const {
  const auto& p = c.params<MellingerAttitudeControllerParams>();
  const Eigen::Vector3d e_R = Error(R_WB_->EvalRotation(c), R_WD_->EvalRotation(c));
  const Eigen::Vector3d I = Eigen::Vector3d(c.continuous_state().head<3>())
                                .cwiseMax(-p.integral_limit_s)
                                .cwiseMin(p.integral_limit_s);
  const Eigen::Vector3d alpha =
      -p.kR_per_s2.cwiseProduct(e_R) -
      p.kw_per_s.cwiseProduct(w_->EvalFixed<3>(c) - w_des_->EvalFixed<3>(c)) -
      p.ki_per_s3.cwiseProduct(I);
  (void)alpha_des_;  // the firmware has no acceleration feedforward
  Eigen::Map<Eigen::Vector3d>(tau.data()) = ClipNorm(p.inertia_kgm2 * alpha, p.max_torque_norm_Nm);
}

void MellingerAttitudeController::DoCalcTimeDerivatives(const LeafContext& c,
                                                        VectorOut xdot) const {
  const auto& p = c.params<MellingerAttitudeControllerParams>();
  const Eigen::Vector3d e_R = Error(R_WB_->EvalRotation(c), R_WD_->EvalRotation(c));
  const auto x = c.continuous_state();
  for (int i = 0; i < 3; ++i) {
    // At the limit it stops, and unwinds as soon as the error turns.
    const bool held = std::abs(x[i]) >= p.integral_limit_s[i] && e_R[i] * x[i] > 0;
    xdot[i] = held ? 0.0 : e_R[i];
  }
}

// ---------------------------------------------------------- Brescianini

const ParamSchema& BrescianiniAttitudeControllerParams::Schema() {
  using P = BrescianiniAttitudeControllerParams;
  static const ParamSchema s =
      ParamSchemaBuilder<P>("BrescianiniAttitudeControllerParams")
          .Real("tau_tilt_s", &P::tau_tilt_s, "s", "time constant of the tilt error", Positive())
          .Real("tau_yaw_s", &P::tau_yaw_s, "s", "time constant of the yaw error", Positive())
          .Real("tau_rate_tilt_s", &P::tau_rate_tilt_s, "s",
                "time constant of the roll and pitch rate loop", Positive())
          .Real("tau_rate_yaw_s", &P::tau_rate_yaw_s, "s", "time constant of the yaw rate loop",
                Positive())
          .Vector("rate_max_radps", &P::rate_max_radps, "rad/s",
                  "the commanded rate is scaled to stay within these", Positive())
          .Bool("large_rotation_heuristic", &P::large_rotation_heuristic,
                "keep turning the way an axis already turns fast instead of braking "
                "(the firmware's heuristic)")
          .Vector("heuristic_rate_radps", &P::heuristic_rate_radps, "rad/s",
                  "the heuristic's rate per axis", Positive())
          .Bool("feedforward", &P::feedforward, "add the desired body rate and acceleration")
          .Matrix("inertia_kgm2", &P::inertia_kgm2, "kg m^2", "vehicle inertia J (body frame)")
          .FromVehicle()
          .Real("max_torque_norm_Nm", &P::max_torque_norm_Nm, "N m",
                "the torque norm is clipped to this", Positive())
          .Rule([](const P& p) { CheckInertia("BrescianiniAttitudeControllerParams", p); })
          .Build();
  return s;
}

BrescianiniAttitudeController::BrescianiniAttitudeController(
    const BrescianiniAttitudeControllerParams& params) {
  DeclareTimeIndependent();
  DeclareParameters(params);
  R_WB_ = &DeclareRotationInputPort("R_WB");
  R_WD_ = &DeclareRotationInputPort("R_WD");
  w_ = &DeclareVectorInputPort("w_B", 3, kXyz);
  w_des_ = &DeclareVectorInputPort("w_des_B", 3, kXyz);
  alpha_des_ = &DeclareVectorInputPort("alpha_des_B", 3, kXyz);
  SetInputDefault(*w_des_, Eigen::Vector3d::Zero());
  SetInputDefault(*alpha_des_, Eigen::Vector3d::Zero());
  SetUnit(*w_, units::kRadianPerSecond);
  SetUnit(*w_des_, units::kRadianPerSecond);
  SetUnit(*alpha_des_, units::kRadianPerSecond2);
  SetUnit(DeclareVectorOutputPort("torque_Nm_B", 3, &BrescianiniAttitudeController::CalcTorque,
                                  PortDeps::All(), kXyz),
          units::kNewtonMeter);
  DeclareVectorOutputPort("e_R_B", 3, &BrescianiniAttitudeController::CalcError, PortDeps::All(),
                          kXyz);
}

Eigen::Vector3d BrescianiniAttitudeController::RateCommand(
    const BrescianiniAttitudeControllerParams& p, const Eigen::Matrix3d& R_WB,
    const Eigen::Matrix3d& R_WD) {
  const Eigen::Quaterniond qe = Canonical(QuatOf(R_WB).conjugate() * QuatOf(R_WD));
  const double w = qe.w(), x = qe.x(), y = qe.y(), z = qe.z();
  const double c = std::sqrt(w * w + z * z);
  Eigen::Vector3d cmd;
  if (c < 1e-9) {
    // A half-turn tilt: all of the error is tilt, the yaw undefined.
    cmd << x, y, 0.0;
  } else {
    cmd << (w * x - y * z) / c, (w * y + x * z) / c, z / c;
  }
  cmd.x() *= 2.0 / p.tau_tilt_s;
  cmd.y() *= 2.0 / p.tau_tilt_s;
  cmd.z() *= 2.0 / p.tau_yaw_s;
  return cmd;
}

void BrescianiniAttitudeController::CalcError(const LeafContext& c, VectorOut e) const {
  // The error the law acts on in the paper's sign: minus the rate command
  // times the time constants, -(2 q_tilt.x, 2 q_tilt.y, 2 q_yaw.z), which
  // is metric E's e_R.
  const auto& p = c.params<BrescianiniAttitudeControllerParams>();
  Eigen::Vector3d cmd = RateCommand(p, R_WB_->EvalRotation(c), R_WD_->EvalRotation(c));
  cmd.x() *= p.tau_tilt_s;
  cmd.y() *= p.tau_tilt_s;
  cmd.z() *= p.tau_yaw_s;
  Eigen::Map<Eigen::Vector3d>(e.data()) = -cmd;
}

void BrescianiniAttitudeController::CalcTorque(const LeafContext& c, VectorOut tau) const {
  const auto& p = c.params<BrescianiniAttitudeControllerParams>();
  const Eigen::Vector3d w = w_->EvalFixed<3>(c);
  Eigen::Vector3d w_cmd = RateCommand(p, R_WB_->EvalRotation(c), R_WD_->EvalRotation(c));
  if (p.feedforward) w_cmd += w_des_->EvalFixed<3>(c);
  if (p.large_rotation_heuristic)
    for (int i = 0; i < 3; ++i)
      if (w_cmd[i] * w[i] < 0 && std::abs(w[i]) > p.heuristic_rate_radps[i])
        w_cmd[i] = std::copysign(p.rate_max_radps[i], w[i]);
  const double scale = std::max(1.0, w_cmd.cwiseAbs().cwiseQuotient(p.rate_max_radps).maxCoeff());
  w_cmd /= scale;
  Eigen::Vector3d alpha;
  alpha.x() = (w_cmd.x() - w.x()) / p.tau_rate_tilt_s;
  alpha.y() = (w_cmd.y() - w.y()) / p.tau_rate_tilt_s;
  alpha.z() = (w_cmd.z() - w.z()) / p.tau_rate_yaw_s;
  if (p.feedforward) alpha += alpha_des_->EvalFixed<3>(c);
  Eigen::Map<Eigen::Vector3d>(tau.data()) = ClipNorm(p.inertia_kgm2 * alpha, p.max_torque_norm_Nm);
}

// ------------------------------------------------------------------ Lee

const ParamSchema& LeeAttitudeControllerParams::Schema() {
  using P = LeeAttitudeControllerParams;
  static const ParamSchema s =
      ParamSchemaBuilder<P>("LeeAttitudeControllerParams")
          .Vector("kR_per_s2", &P::kR_per_s2, "1/s^2", "k_R per unit inertia", NonNegative())
          .Vector("kw_per_s", &P::kw_per_s, "1/s", "k_Omega per unit inertia", NonNegative())
          .Matrix("inertia_kgm2", &P::inertia_kgm2, "kg m^2", "vehicle inertia J (body frame)")
          .FromVehicle()
          .Real("max_torque_norm_Nm", &P::max_torque_norm_Nm, "N m",
                "the torque norm is clipped to this", Positive())
          .Rule([](const P& p) { CheckInertia("LeeAttitudeControllerParams", p); })
          .Build();
  return s;
}

LeeAttitudeController::LeeAttitudeController(const LeeAttitudeControllerParams& params) {
  DeclareTimeIndependent();
  DeclareParameters(params);
  R_WB_ = &DeclareRotationInputPort("R_WB");
  R_WD_ = &DeclareRotationInputPort("R_WD");
  w_ = &DeclareVectorInputPort("w_B", 3, kXyz);
  w_des_ = &DeclareVectorInputPort("w_des_B", 3, kXyz);
  alpha_des_ = &DeclareVectorInputPort("alpha_des_B", 3, kXyz);
  SetInputDefault(*w_des_, Eigen::Vector3d::Zero());
  SetInputDefault(*alpha_des_, Eigen::Vector3d::Zero());
  SetUnit(*w_, units::kRadianPerSecond);
  SetUnit(*w_des_, units::kRadianPerSecond);
  SetUnit(*alpha_des_, units::kRadianPerSecond2);
  SetUnit(DeclareVectorOutputPort("torque_Nm_B", 3, &LeeAttitudeController::CalcTorque,
                                  PortDeps::All(), kXyz),
          units::kNewtonMeter);
  DeclareVectorOutputPort("e_R_B", 3, &LeeAttitudeController::CalcError, PortDeps::All(), kXyz);
}

void LeeAttitudeController::CalcError(const LeafContext& c, VectorOut e) const {
  Eigen::Map<Eigen::Vector3d>(e.data()) = MetricA(R_WB_->EvalRotation(c), R_WD_->EvalRotation(c));
}

void LeeAttitudeController::CalcTorque(const LeafContext& c, VectorOut tau) const {
  const auto& p = c.params<LeeAttitudeControllerParams>();
  const Eigen::Vector3d e_R = MetricA(R_WB_->EvalRotation(c), R_WD_->EvalRotation(c));
  const Eigen::Vector3d w = w_->EvalFixed<3>(c);
  const Eigen::Vector3d w_des = w_des_->EvalFixed<3>(c);
  const Eigen::Vector3d alpha = -p.kR_per_s2.cwiseProduct(e_R) -
                                p.kw_per_s.cwiseProduct(w - w_des) - w.cross(w_des) +
                                alpha_des_->EvalFixed<3>(c);
  const Eigen::Matrix3d& J = p.inertia_kgm2;
  Eigen::Map<Eigen::Vector3d>(tau.data()) =
      ClipNorm(J * alpha + w.cross(J * w), p.max_torque_norm_Nm);
}

// ---------------------------------------------------------- the rule

const std::vector<std::string>& ControllerNames() {
  static const std::vector<std::string> names = {"paper", "px4", "mellinger", "brescianini", "lee"};
  return names;
}

Px4AttitudeControllerParams TunedPx4(const PaperAttitudeGains& g) {
  Px4AttitudeControllerParams p;
  p.gain_per_s = g.kR_per_s2.cwiseQuotient(g.kw_per_s);
  return p;
}

RateControllerParams TunedRate(const PaperAttitudeGains& g) {
  RateControllerParams p;
  p.kp_per_s = g.kw_per_s;
  return p;
}

MellingerAttitudeControllerParams TunedMellinger(const PaperAttitudeGains& g) {
  MellingerAttitudeControllerParams p;
  p.kR_per_s2 = 0.5 * g.kR_per_s2;
  p.kw_per_s = g.kw_per_s;
  return p;
}

BrescianiniAttitudeControllerParams TunedBrescianini(const PaperAttitudeGains& g) {
  BrescianiniAttitudeControllerParams p;
  p.tau_tilt_s = g.kw_per_s.x() / g.kR_per_s2.x();
  p.tau_yaw_s = g.kw_per_s.z() / g.kR_per_s2.z();
  p.tau_rate_tilt_s = 1.0 / g.kw_per_s.x();
  p.tau_rate_yaw_s = 1.0 / g.kw_per_s.z();
  return p;
}

LeeAttitudeControllerParams TunedLee(const PaperAttitudeGains& g) {
  LeeAttitudeControllerParams p;
  p.kR_per_s2 = g.kR_per_s2;
  p.kw_per_s = g.kw_per_s;
  return p;
}

}  // namespace roterr
