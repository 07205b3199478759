#pragma once

/// @file
/// Attitude controllers of flight firmwares and of the literature, as blocks
/// beside the paper's metric + attitude_controller pair (docs/controllers.md
/// has each one's equations, sources and the tuning rule):
///
/// - Px4AttitudeController + RateController: PX4's cascade (the attitude
///   stage of mc_att_control's AttitudeControl, the body-rate PID of
///   lib/rate_control), the attitude stage putting out a body-rate set point.
/// - MellingerAttitudeController: the Crazyflie's controller_mellinger
///   (Mellinger & Kumar 2011 with the firmware's integral and without the 1/2).
/// - BrescianiniAttitudeController: Brescianini, Hehn & D'Andrea 2013's
///   split of the quaternion error into tilt and yaw, each with its time
///   constant, then a first-order rate loop, with the rate limits and the
///   large-rotation heuristic of the Crazyflie's controller_brescianini
///   (which mixes the two errors with one time constant instead).
/// - LeeAttitudeController: Lee, Leok & McClamroch 2010's geometric control.
///
/// Every torque-level block takes the paper attitude controller's inputs
/// (current and desired attitude, body rate, desired body rate and
/// acceleration) and puts out torque_Nm_B, so it replaces the metric and the
/// attitude controller in the paper's diagrams (`--set controller.type=...`).
/// Frames: R_WB body to world, R_WD desired to world, w_B the body rate in B,
/// w_des_B = R_BD w_D and alpha_des_B = R_BD alpha_D as the attitude command
/// gives them. Gains are per unit inertia (the torque is J times an angular
/// acceleration), so the same numbers fit any vehicle.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "roterr/framework/leaf_system.h"

namespace roterr {

/// The paper's attitude gains (AttitudeControllerParams' defaults):
/// K_R = (120, 120, 30) 1/s^2 and K_w = (16, 16, 10) 1/s. The tuning rule
/// (TunedFirmwareGains) maps them to each controller.
struct PaperAttitudeGains {
  Eigen::Vector3d kR_per_s2 = Eigen::Vector3d(120, 120, 30);
  Eigen::Vector3d kw_per_s = Eigen::Vector3d(16, 16, 10);
};

// ------------------------------------------------------------------ PX4

enum class Px4YawFeedforward { kYaw, kBodyRate, kNone };

struct Px4AttitudeControllerParams {
  /// Rate set point per unit of the error 2 sin(theta/2) n, per body axis
  /// (MC_ROLL_P, MC_PITCH_P, MC_YAW_P; 1/s). Default: the tuning rule,
  /// K_R / K_w of the paper's gains (7.5, 7.5, 3); PX4's are (6.5 or 4, 6.5
  /// or 4, 2.8) depending on the release.
  Eigen::Vector3d gain_per_s = Eigen::Vector3d(7.5, 7.5, 3.0);
  /// MC_YAW_WEIGHT in [0, 1]: how much of the yaw error is corrected at
  /// once; the yaw gain is divided by it (PX4's compensation), so the small
  /// yaw response does not depend on it. PX4's default 0.4.
  double yaw_weight = 0.4;
  /// Per-axis limits of the rate set point (MC_ROLLRATE_MAX,
  /// MC_PITCHRATE_MAX, MC_YAWRATE_MAX: PX4's 220, 220, 200 deg/s), rad/s.
  Eigen::Vector3d rate_limit_radps = Eigen::Vector3d(220, 220, 200) * (M_PI / 180.0);
  /// The desired motion added to the set point: "yaw" (PX4: the desired
  /// rate about world z, expressed in B), "body_rate" (all of w_des_B) or
  /// "none".
  Px4YawFeedforward feedforward = Px4YawFeedforward::kYaw;
  /// The stage's period (s): PX4 runs it on each attitude estimate,
  /// IMU_INTEG_RATE = 200 Hz by default. 0: every evaluation (continuous).
  double period_s = 0.005;

  static const ParamSchema& Schema();
  void Validate() const { Schema().Validate(this); }
};

/// PX4's attitude stage. With q = q_WB, q_d = q_WD (Hamilton, body to world):
///   q_red = q(e_z -> e_z,d) q       (tilt only; q_d itself when e_z,d is
///                                     within 0.5 deg of -e_z)
///   q_mix = canonical(q_red^-1 q_d)  (a yaw about z of angle psi)
///   q_d'  = q_red (cos(w psi/2), 0, 0, sin(w psi/2)),  w = yaw_weight
///   e     = 2 vec(canonical(q^-1 q_d'))                (= 2 sin(theta/2) n)
///   w_sp  = clip(gain' o e + feedforward, -limit, limit),
/// gain' = gain with its z divided by w (w > 1e-4).
///
///     R_WB, R_WD, w_B, w_des_B -> [Px4AttitudeController] -> w_sp_B, e_R_B
///
/// e_R_B is -e, the error in the paper's sign (current against desired;
/// every block's e_R_B has it), for logs. w_B is not used (it is there so
/// that the block takes the paper controller's inputs); there is no
/// alpha_des_B input (PX4 feeds no acceleration forward).
class Px4AttitudeController final : public LeafSystem {
 public:
  explicit Px4AttitudeController(const Px4AttitudeControllerParams& params = {});
  std::string type_name() const override { return "Px4AttitudeController"; }

  /// The stage as a function: body-rate set point and error e.
  static void Compute(const Px4AttitudeControllerParams& p, const Eigen::Matrix3d& R_WB,
                      const Eigen::Matrix3d& R_WD, const Eigen::Vector3d& w_des_B,
                      Eigen::Vector3d* w_sp_B, Eigen::Vector3d* e_B);

 private:
  void CalcSetpoint(const LeafContext& c, VectorOut w_sp_B) const;
  void CalcError(const LeafContext& c, VectorOut e_B) const;
  void Sample(const LeafContext& c, VectorOut next) const;
  const InputPort *R_WB_, *R_WD_, *w_, *w_des_;
};

struct RateControllerParams {
  /// Angular acceleration per rad/s of rate error (1/s). Default: the
  /// tuning rule, the paper's K_w. PX4's MC_ROLLRATE_P = 0.15 (normalized
  /// torque per rad/s) is 0.15 K tau_max,x / J_xx here (docs/controllers.md).
  Eigen::Vector3d kp_per_s = Eigen::Vector3d(16, 16, 10);
  /// Integral gain (1/s^2); 0 in the comparison (the rule matches the PD
  /// part). PX4's MC_ROLLRATE_I = 0.2 converts like kp.
  Eigen::Vector3d ki_per_s2 = Eigen::Vector3d::Zero();
  /// Derivative gain on the measured rate's derivative (dimensionless,
  /// s * 1/s); 0 in the comparison. PX4's MC_ROLLRATE_D = 0.003 converts
  /// like kp.
  Eigen::Vector3d kd = Eigen::Vector3d::Zero();
  /// Feedforward of the rate set point (1/s), MC_ROLLRATE_FF; PX4's 0.
  Eigen::Vector3d kff_per_s = Eigen::Vector3d::Zero();
  /// The integral's limit per axis (rad/s^2): PX4's MC_RR_INT_LIM = 0.3 of
  /// full torque, about 0.3 * 0.94 N m / 0.005 kg m^2 = 56 rad/s^2 in roll on
  /// the paper's vehicle; 50 for all axes here.
  Eigen::Vector3d integrator_limit_radps2 = Eigen::Vector3d::Constant(50.0);
  /// Low-pass of the measured rate's derivative (first order), Hz: PX4's
  /// IMU_DGYRO_CUTOFF = 20 Hz. 0: no filter.
  double d_cutoff_hz = 20.0;
  /// The loop's period (s): the paper's control rate, 1 kHz (PX4 runs it
  /// on each gyro sample, IMU_GYRO_RATEMAX = 400 Hz by default).
  double period_s = 0.001;
  /// Vehicle inertia (from the vehicle section in a file).
  Eigen::Matrix3d inertia_kgm2 = Eigen::Vector3d(0.005, 0.007, 0.006).asDiagonal();
  /// The torque norm is clipped to this (as the paper's controller's).
  double max_torque_norm_Nm = 50.0;

  static const ParamSchema& Schema();
  void Validate() const { Schema().Validate(this); }
};

/// A body-rate PID at its own period, PX4's lib/rate_control in our units.
/// At every sample t_k, with e = w_sp - w:
///   d   = low-pass of (w_k - w_(k-1)) / T          (0 at the first sample)
///   a   = kp o e + I - kd o d + kff o w_sp,   tau = clip_norm(J a)
///   I  <- clip(I + f o ki o e' T, -limit, limit),
///         f = max(0, 1 - (e / 400 deg/s)^2) per axis (PX4's i_factor),
/// e' = e but 0 on an axis where the torque was clipped and e would push it
/// further (the anti-windup PX4 takes from its allocator). The torque is held
/// until the next sample.
///
///     w_sp_B, w_B -> [RateController] -> torque_Nm_B
class RateController final : public LeafSystem {
 public:
  explicit RateController(const RateControllerParams& params = {});
  std::string type_name() const override { return "RateController"; }

  /// Discrete state layout: integral (3), filtered derivative (3), previous
  /// rate (3), held torque (3), started flag (1).
  static constexpr int kStateSize = 13;

 private:
  void Sample(const LeafContext& c, VectorOut next) const;
  const InputPort *w_sp_, *w_;
};

// ------------------------------------------------------------ Mellinger

struct MellingerAttitudeControllerParams {
  /// On e_R = vee(R_d^T R - R^T R_d) (twice metric A's), 1/s^2. Default:
  /// the rule, half the paper's K_R (60, 60, 15), as e_R ~ 2 theta.
  Eigen::Vector3d kR_per_s2 = Eigen::Vector3d(60, 60, 15);
  /// On w - w_des (1/s). Default: the paper's K_w.
  Eigen::Vector3d kw_per_s = Eigen::Vector3d(16, 16, 10);
  /// On the integral of e_R (1/s^3); 0 in the comparison (the Crazyflie's
  /// ki_m_xy is 0 too, its ki_m_z 500 in its command units).
  Eigen::Vector3d ki_per_s3 = Eigen::Vector3d::Zero();
  /// The integral's limit per axis (s): the Crazyflie's i_range_m_xy = 1.
  Eigen::Vector3d integral_limit_s = Eigen::Vector3d::Constant(1.0);
  Eigen::Matrix3d inertia_kgm2 = Eigen::Vector3d(0.005, 0.007, 0.006).asDiagonal();
  double max_torque_norm_Nm = 50.0;

  static const ParamSchema& Schema();
  void Validate() const { Schema().Validate(this); }
};

/// tau = clip_norm(J (-kR o e_R - kw o (w - w_des) - ki o I)), I' = e_R
/// (each component of I clipped to the limit): no gyroscopic or
/// acceleration feedforward, as in the firmware.
///
///     R_WB, R_WD, w_B, w_des_B, alpha_des_B -> [Mellinger...] -> torque_Nm_B, e_R_B
class MellingerAttitudeController final : public LeafSystem {
 public:
  explicit MellingerAttitudeController(const MellingerAttitudeControllerParams& params = {});
  std::string type_name() const override { return "MellingerAttitudeController"; }
  /// e_R = vee(R_WD^T R_WB - R_WB^T R_WD).
  static Eigen::Vector3d Error(const Eigen::Matrix3d& R_WB, const Eigen::Matrix3d& R_WD);

 private:
  void CalcTorque(const LeafContext& c, VectorOut tau) const;
  void CalcError(const LeafContext& c, VectorOut e) const;
  void DoCalcTimeDerivatives(const LeafContext& c, VectorOut xdot) const override;
  const InputPort *R_WB_, *R_WD_, *w_, *w_des_, *alpha_des_;
};

// ---------------------------------------------------------- Brescianini

struct BrescianiniAttitudeControllerParams {
  /// Time constants of the tilt (roll, pitch) and yaw errors (s). Default:
  /// the rule, K_w / K_R of the paper's gains (0.1333, 0.3333).
  double tau_tilt_s = 16.0 / 120.0;
  double tau_yaw_s = 10.0 / 30.0;
  /// Time constants of the rate loop (s). Default: 1 / K_w (0.0625, 0.1).
  double tau_rate_tilt_s = 1.0 / 16.0;
  double tau_rate_yaw_s = 1.0 / 10.0;
  /// The commanded rate is scaled down (all axes by one factor) so that no
  /// axis exceeds these (rad/s; the Crazyflie's 30, 30, 10).
  Eigen::Vector3d rate_max_radps = Eigen::Vector3d(30, 30, 10);
  /// The Crazyflie's large-rotation heuristic: on an axis already turning
  /// faster than heuristic_rate_radps against the command, keep turning
  /// that way at rate_max (go round the long way instead of braking). The
  /// firmware uses the roll-pitch limit on the yaw axis too; this block
  /// uses each axis' own rate_max.
  bool large_rotation_heuristic = false;
  Eigen::Vector3d heuristic_rate_radps = Eigen::Vector3d(12, 12, 5);
  /// Add w_des_B to the commanded rate and alpha_des_B to the acceleration.
  bool feedforward = true;
  Eigen::Matrix3d inertia_kgm2 = Eigen::Vector3d(0.005, 0.007, 0.006).asDiagonal();
  double max_torque_norm_Nm = 50.0;

  static const ParamSchema& Schema();
  void Validate() const { Schema().Validate(this); }
};

/// q_e = canonical(q_WB^-1 q_WD) = (w, x, y, z), c = sqrt(w^2 + z^2), split as
/// q_e = q_tilt q_yaw: q_tilt = (c, (w x - y z)/c, (w y + x z)/c, 0),
/// q_yaw = (w, 0, 0, z)/c. Commanded rate
///   w_c = (2/tau_tilt (q_tilt.x, q_tilt.y), 2/tau_yaw q_yaw.z) [+ w_des],
/// scaled to rate_max (and the heuristic), then
///   alpha = (w_c - w) / tau_rate [+ alpha_des],  tau = clip_norm(J alpha).
/// At c = 0 (a half-turn tilt) the yaw part is taken as zero. e_R_B is the
/// error in the paper's sign, -(2 q_tilt.x, 2 q_tilt.y, 2 q_yaw.z): metric
/// E's e_R.
class BrescianiniAttitudeController final : public LeafSystem {
 public:
  explicit BrescianiniAttitudeController(const BrescianiniAttitudeControllerParams& params = {});
  std::string type_name() const override { return "BrescianiniAttitudeController"; }
  /// The commanded rate before feedforward, scaling and heuristic.
  static Eigen::Vector3d RateCommand(const BrescianiniAttitudeControllerParams& p,
                                     const Eigen::Matrix3d& R_WB, const Eigen::Matrix3d& R_WD);

 private:
  void CalcTorque(const LeafContext& c, VectorOut tau) const;
  void CalcError(const LeafContext& c, VectorOut e) const;
  const InputPort *R_WB_, *R_WD_, *w_, *w_des_, *alpha_des_;
};

// ------------------------------------------------------------------ Lee

struct LeeAttitudeControllerParams {
  /// k_R and k_Omega per unit inertia (Lee's k_R = J k_R here). Default:
  /// the paper's K_R and K_w (the rule is the identity: the law is the
  /// paper's with metric A).
  Eigen::Vector3d kR_per_s2 = Eigen::Vector3d(120, 120, 30);
  Eigen::Vector3d kw_per_s = Eigen::Vector3d(16, 16, 10);
  Eigen::Matrix3d inertia_kgm2 = Eigen::Vector3d(0.005, 0.007, 0.006).asDiagonal();
  double max_torque_norm_Nm = 50.0;

  static const ParamSchema& Schema();
  void Validate() const { Schema().Validate(this); }
};

/// e_R = 1/2 vee(R_d^T R - R^T R_d), e_w = w - R^T R_d w_d,
/// tau = J (-kR o e_R - kw o e_w - w x w_des + alpha_des) + w x J w
/// (Lee et al.'s eq. with -J(w^ R^T R_d w_d - R^T R_d w_d') written out).
class LeeAttitudeController final : public LeafSystem {
 public:
  explicit LeeAttitudeController(const LeeAttitudeControllerParams& params = {});
  std::string type_name() const override { return "LeeAttitudeController"; }

 private:
  void CalcTorque(const LeafContext& c, VectorOut tau) const;
  void CalcError(const LeafContext& c, VectorOut e) const;
  const InputPort *R_WB_, *R_WD_, *w_, *w_des_, *alpha_des_;
};

// ---------------------------------------------------------- the rule

/// The controllers `--set controller.type=` takes: "paper" (the diagram as
/// it is), "px4", "mellinger", "brescianini", "lee".
const std::vector<std::string>& ControllerNames();

/// The tuning rule: each controller's gains for the same small-angle
/// closed loop as the paper's law with `paper` (natural frequency
/// sqrt(K_R) and damping K_w / (2 sqrt(K_R)) per axis, for a rigid body
/// whose torque is J alpha).
///   px4:         gain = K_R / K_w, kp = K_w
///   mellinger:   kR = K_R / 2, kw = K_w
///   brescianini: tau = K_w / K_R, tau_rate = 1 / K_w (x and z axes)
///   lee:         kR = K_R, kw = K_w
Px4AttitudeControllerParams TunedPx4(const PaperAttitudeGains& paper);
RateControllerParams TunedRate(const PaperAttitudeGains& paper);
MellingerAttitudeControllerParams TunedMellinger(const PaperAttitudeGains& paper);
BrescianiniAttitudeControllerParams TunedBrescianini(const PaperAttitudeGains& paper);
LeeAttitudeControllerParams TunedLee(const PaperAttitudeGains& paper);

/// q, canonical: w >= 0, and at w = 0 the first non-zero of x, y, z positive.
Eigen::Quaterniond Canonical(const Eigen::Quaterniond& q);

}  // namespace roterr
