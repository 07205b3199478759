#pragma once

#include <memory>

#include <Eigen/Core>

#include "roterr/framework/errors.h"
#include "roterr/blocks/quadrotor_params.h"

namespace roterr {

/// The quadrotor as a Simbody multibody system, behind a raw state vector
/// so that callers never see Simbody headers.
///
/// State x = [q; u], Simbody's own layout (nq = num_q(), nu = num_u()):
///   x[0..4)    q_WB of the frame as (w, x, y, z)
///   x[4..7)    p_W, centre of mass in W (m)
///   x[7..11)   kBodies only: rotor angles relative to the frame (rad)
///   x[nq+0..3) w_W, frame angular velocity in W (not B!) (rad/s)
///   x[nq+3..6) v_W, centre-of-mass velocity in W (m/s)
///   x[nq+6..10) kBodies only: rotor rates relative to the frame (rad/s),
///              signed along z_B (rotor i spins with sign spin_directions(i))
/// kForces: nq = 7, nu = 6 (13 states); kBodies: nq = 11, nu = 10 (21).
/// Note qdot != u: the quaternion and its rate have different sizes.
///
/// Forces: gravity -gravity_mps2 along z_W; each rotor thrust along z_B at
/// rotor_positions_m_B; each rotor's drag reaction
/// -spin_i * rotor_drag_torque_ratio_m * T_i about z_B on the frame; linear
/// drag -c v_W and the external force, both at the centre of mass.
///
/// kBodies adds four rotor bodies on Pin joints (axis z_B at the rotor
/// positions), each a disc with spin inertia rotor_spin_inertia_kgm2
/// (transverse half that) and 2% of mass_kg (Simbody needs a mass; where
/// the mass sits does not change the dynamics, as each rotor's centre of
/// mass is fixed in B). The rotors' mass and inertia are subtracted from
/// the frame's, so the total mass is mass_kg, the centre of mass stays at
/// the body origin and the locked total inertia equals params.inertia_kgm2.
/// A motor in each joint drives the rotor's rate relative to the frame
/// towards
/// omega_cmd_i = spin_i * sign(T_i) * sqrt(|T_i| / rotor_thrust_coefficient)
/// with the torque J_r * rotor_speed_tracking_rate_per_s * (omega_cmd_i -
/// omega_i); the joint applies the opposite torque to the frame, so rotor
/// accelerations react on the frame, and the spinning rotors add the
/// gyroscopic torque -w_B x h_rotors. The drag reaction is applied to the
/// frame directly (as in kForces) rather than through the motor, so the
/// rotor rate has no steady-state error. The rate lags the command by
/// 1 / rotor_speed_tracking_rate_per_s (1 ms by default: fast against the
/// 33 ms motor time constant, and stable for RK4 at steps up to ~2.7 ms).
///
/// Each instance owns its own Simbody System and one scratch State (Simbody
/// Systems must not be shared between threads). Not copyable; movable.
class SimbodyQuadrotorModel {
 public:
  enum class RotorModel {
    /// Rotors as forces on the frame only (matches RigidBodyDerivatives()).
    kForces,
    /// Rotors as spinning bodies on Pin joints.
    kBodies,
  };
  /// How CalcDerivatives asks Simbody for the accelerations.
  enum class DerivativePath {
    /// The model computes the applied forces itself (in the body forces
    /// and mobility forces Simbody's operators take), realizes only
    /// Stage::Velocity of a system that has no force elements, and solves
    /// M udot = f_applied - f_inertial with two operators that need no
    /// more: calcResidualForceIgnoringConstraints at udot = 0 (there are no
    /// constraints), then a Cholesky solve with the body's spatial inertia
    /// matrix in Ground (rotors as forces: one body, M is that matrix) or
    /// multiplyByMInv (rotor bodies). The default: it skips Simbody's
    /// Dynamics and Acceleration stages, its force subsystem and the input
    /// measures' bookkeeping.
    kOperators,
    /// Gravity, the rotors and the external force as Simbody force
    /// elements reading the inputs from the State; realize
    /// Stage::Acceleration and read udot. The reference for kOperators.
    kRealizeAcceleration,
  };

  static constexpr double kDefaultRotorSpeedTrackingRatePerS = 1000.0;

  /// Builds the system. Throws InputError if params.Validate()
  /// fails, if rotor_speed_tracking_rate_per_s is not finite and > 0, or in
  /// kBodies mode if the frame inertia left after removing the rotors is
  /// not a valid inertia.
  SimbodyQuadrotorModel(const QuadrotorParams& params, RotorModel rotor_model,
                        double rotor_speed_tracking_rate_per_s =
                            kDefaultRotorSpeedTrackingRatePerS,
                        DerivativePath path = DerivativePath::kOperators);
  ~SimbodyQuadrotorModel();

  SimbodyQuadrotorModel(const SimbodyQuadrotorModel&) = delete;
  SimbodyQuadrotorModel& operator=(const SimbodyQuadrotorModel&) = delete;
  /// A moved-from model may only be destroyed or assigned to.
  SimbodyQuadrotorModel(SimbodyQuadrotorModel&&) noexcept;
  SimbodyQuadrotorModel& operator=(SimbodyQuadrotorModel&&) noexcept;

  int num_states() const { return num_q_ + num_u_; }
  int num_q() const { return num_q_; }
  int num_u() const { return num_u_; }
  RotorModel rotor_model() const { return rotor_model_; }
  const QuadrotorParams& params() const { return params_; }

  /// Writes a state of num_states() doubles. Rotor angles are set to 0 and
  /// rotor rates to the rates that produce rotor_thrust_N (ignored in
  /// kForces). Throws InputError if R_WB is not a rotation.
  void SetInitialState(const Eigen::Vector3d& p_W, const Eigen::Vector3d& v_W,
                       const Eigen::Matrix3d& R_WB, const Eigen::Vector3d& w_B,
                       const Eigen::Vector4d& rotor_thrust_N,
                       double* x) const;

  /// xdot = f(x, inputs); x and xdot hold num_states() doubles. Copies x
  /// into the scratch State and, along the DerivativePath, computes udot;
  /// copies [qdot; udot] out. This code allocates nothing; Simbody 3.7's
  /// forward dynamics itself makes two small heap allocations per call
  /// (temporary Vectors). Not thread-safe: it writes the scratch State.
  void CalcDerivatives(const double* x, const Eigen::Vector4d& rotor_thrust_N,
                       const Eigen::Vector3d& external_force_N_W,
                       double* xdot);

  /// Frame outputs computed from x alone (no Simbody call): p_W, v_W,
  /// R_WB from the normalised quaternion, and w_B = R_WB^T w_W. Any output
  /// pointer may be null.
  void ReadOutputs(const double* x, Eigen::Vector3d* p_W, Eigen::Vector3d* v_W,
                   Eigen::Matrix3d* R_WB, Eigen::Vector3d* w_B) const;

  /// Rotor rates relative to the frame along z_B (rad/s); zero in kForces.
  Eigen::Vector4d ReadRotorRates(const double* x) const;

  /// The rotor rate command for the given thrusts (rad/s, along z_B):
  /// spin_i * sign(T_i) * sqrt(|T_i| / k).
  Eigen::Vector4d RotorRatesForThrust(
      const Eigen::Vector4d& rotor_thrust_N) const;

 private:
  struct Impl;
  void CalcDerivativesByOperators(const Eigen::Vector4d& rotor_thrust_N,
                                  const Eigen::Vector3d& external_force_N_W, double* xdot);

  QuadrotorParams params_;
  RotorModel rotor_model_;
  DerivativePath path_;
  int num_q_ = 0;
  int num_u_ = 0;
  std::unique_ptr<Impl> impl_;
};

}  // namespace roterr
