#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "roterr/framework/errors.h"
#include "roterr/blocks/quadrotor_params.h"

namespace roterr {

/// Layout of the 13-element rigid-body state vector x used by
/// RigidBodyDerivatives():
///   x[kPositionW .. +3)     p_W, centre of mass in W (m)
///   x[kVelocityW .. +3)     v_W, its velocity in W (m/s)
///   x[kQuaternionWB .. +4)  q_WB as (w, x, y, z), body-to-world rotation
///   x[kAngularVelocityB .. +3)  w_B, body rate in B (rad/s)
struct RigidBodyState {
  static constexpr int kPositionW = 0;
  static constexpr int kVelocityW = 3;
  static constexpr int kQuaternionWB = 6;
  static constexpr int kAngularVelocityB = 10;
  static constexpr int kSize = 13;
};

/// What the rigid-body equations below need from QuadrotorParams, worked
/// out once (the inverse inertia, each rotor's torque per newton), so that
/// a plant evaluating them thousands of times per simulated second does
/// not redo it per call.
class RigidBodyModel {
 public:
  /// Does not validate params.
  explicit RigidBodyModel(const QuadrotorParams& params);
  /// The same as RigidBodyDerivatives(params, ...) below.
  void Derivatives(const double* x, const Eigen::Vector4d& rotor_thrust_N,
                   const Eigen::Vector3d& external_force_N_W, double* xdot) const;

 private:
  double mass_kg_, gravity_mps2_, drag_Ns_per_m_;
  Eigen::Matrix3d J_, J_inv_;
  // Column i: the body torque of rotor i per newton of its thrust,
  // r_i x e3 - spin_i * drag_ratio * e3.
  Eigen::Matrix<double, 3, 4> torque_per_N_B_;
};

/// Newton-Euler equations of the quadrotor as one rigid body (rotors locked
/// to the frame, no gyroscopic rotor effects):
///   p_dot = v
///   m v_dot = R_WB (0, 0, sum T_i) + f_ext_W - c v - m g e3
///   q_dot = 1/2 q (x) (0, w_B)
///   J w_dot = tau_B - w_B x (J w_B),  tau_B from AllocationMatrix().
/// x and xdot hold RigidBodyState::kSize doubles and may not alias. The
/// quaternion is normalised for the rotation only; q_dot uses q as stored,
/// which keeps |q| constant along exact solutions. Allocation-free; does not
/// validate params. Builds a RigidBodyModel per call: code that evaluates
/// often keeps one.
void RigidBodyDerivatives(const QuadrotorParams& params, const double* x,
                          const Eigen::Vector4d& rotor_thrust_N,
                          const Eigen::Vector3d& external_force_N_W,
                          double* xdot);

/// The normalised quaternion q_WB stored in x.
Eigen::Quaterniond RigidBodyQuaternionWB(const double* x);

/// R_WB (body to world) from the normalised quaternion in x.
Eigen::Matrix3d RigidBodyRotationWB(const double* x);

/// The body z axis in W, R_WB e3, from the quaternion in x (normalised):
/// the only column of R_WB the thrust needs. Inline: the derivatives call
/// it at every stage.
inline Eigen::Vector3d RigidBodyZAxisW(const double* x) {
  const double* q = x + RigidBodyState::kQuaternionWB;
  const double w = q[0], a = q[1], b = q[2], c = q[3];
  const double s = 2.0 / (w * w + a * a + b * b + c * c);
  return Eigen::Vector3d(s * (a * c + w * b), s * (b * c - w * a), 1 - s * (a * a + b * b));
}

/// Writes a rigid-body state. R_WB must be a rotation matrix (orthonormal
/// to 1e-6, det +1); throws InputError otherwise. The stored
/// quaternion has w >= 0.
void SetRigidBodyState(const Eigen::Vector3d& p_W, const Eigen::Vector3d& v_W,
                       const Eigen::Matrix3d& R_WB, const Eigen::Vector3d& w_B,
                       double* x);

/// Throws InputError naming `who` unless R is a rotation matrix
/// (orthonormal to 1e-6 and det > 0). Shared by the plant engines.
void CheckRotationMatrix(const char* who, const Eigen::Matrix3d& R);

}  // namespace roterr
