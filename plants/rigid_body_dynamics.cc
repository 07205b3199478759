#include "roterr/framework/errors.h"
#include "roterr/plants/rigid_body_dynamics.h"

#include "roterr/blocks/rotation_metrics.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include <Eigen/LU>

namespace roterr {

RigidBodyModel::RigidBodyModel(const QuadrotorParams& params)
    : mass_kg_(params.mass_kg),
      gravity_mps2_(params.gravity_mps2),
      drag_Ns_per_m_(params.linear_drag_coefficient_Ns_per_m),
      J_(params.inertia_kgm2),
      J_inv_(params.inertia_kgm2.inverse()) {
  for (int i = 0; i < 4; ++i) {
    // r_i x (0, 0, 1) = (r_y, -r_x, 0), plus the rotor's drag torque.
    torque_per_N_B_(0, i) = params.rotor_positions_m_B(1, i);
    torque_per_N_B_(1, i) = -params.rotor_positions_m_B(0, i);
    torque_per_N_B_(2, i) = -params.spin_directions(i) * params.rotor_drag_torque_ratio_m;
  }
}

void RigidBodyModel::Derivatives(const double* x, const Eigen::Vector4d& rotor_thrust_N,
                                 const Eigen::Vector3d& external_force_N_W,
                                 double* xdot) const {
  using S = RigidBodyState;
  const Eigen::Map<const Eigen::Vector3d> v_W(x + S::kVelocityW);
  const double* q = x + S::kQuaternionWB;
  const Eigen::Map<const Eigen::Vector3d> w_B(x + S::kAngularVelocityB);

  const double thrust_N = rotor_thrust_N.sum();
  const Eigen::Vector3d tau_B = torque_per_N_B_ * rotor_thrust_N;
  const Eigen::Vector3d force_W =
      RigidBodyZAxisW(x) * thrust_N + external_force_N_W - drag_Ns_per_m_ * v_W;

  Eigen::Map<Eigen::Vector3d>(xdot + S::kPositionW) = v_W;
  Eigen::Map<Eigen::Vector3d> v_dot(xdot + S::kVelocityW);
  v_dot = force_W / mass_kg_;
  v_dot.z() -= gravity_mps2_;

  // q (x) (0, w): scalar part -q_v . w, vector part q_w w + q_v x w.
  const Eigen::Vector3d q_v(q[1], q[2], q[3]);
  xdot[S::kQuaternionWB] = -0.5 * q_v.dot(w_B);
  Eigen::Map<Eigen::Vector3d>(xdot + S::kQuaternionWB + 1) = 0.5 * (q[0] * w_B + q_v.cross(w_B));

  Eigen::Map<Eigen::Vector3d>(xdot + S::kAngularVelocityB) =
      J_inv_ * (tau_B - w_B.cross(J_ * w_B));
}

void RigidBodyDerivatives(const QuadrotorParams& params, const double* x,
                          const Eigen::Vector4d& rotor_thrust_N,
                          const Eigen::Vector3d& external_force_N_W,
                          double* xdot) {
  RigidBodyModel(params).Derivatives(x, rotor_thrust_N, external_force_N_W, xdot);
}

Eigen::Quaterniond RigidBodyQuaternionWB(const double* x) {
  const double* q = x + RigidBodyState::kQuaternionWB;
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
}

Eigen::Matrix3d RigidBodyRotationWB(const double* x) {
  // The rotation of q / |q| written with s = 2 / |q|^2: no square root.
  const double* q = x + RigidBodyState::kQuaternionWB;
  const double w = q[0], a = q[1], b = q[2], c = q[3];
  const double s = 2.0 / (w * w + a * a + b * b + c * c);
  Eigen::Matrix3d R;
  R << 1 - s * (b * b + c * c), s * (a * b - w * c), s * (a * c + w * b),
       s * (a * b + w * c), 1 - s * (a * a + c * c), s * (b * c - w * a),
       s * (a * c - w * b), s * (b * c + w * a), 1 - s * (a * a + b * b);
  return R;
}

void CheckRotationMatrix(const char* who, const Eigen::Matrix3d& R) {
  const std::string problem = RotationProblem(R);
  if (problem.empty()) return;
  std::ostringstream out;
  Eigen::IOFormat inline_format(Eigen::StreamPrecision, Eigen::DontAlignCols, " ", "; ", "", "",
                                "(", ")");
  out << who << ": R_WB " << R.format(inline_format) << " must be a rotation matrix: " << problem;
  throw InputError(out.str());
}

void SetRigidBodyState(const Eigen::Vector3d& p_W, const Eigen::Vector3d& v_W,
                       const Eigen::Matrix3d& R_WB, const Eigen::Vector3d& w_B,
                       double* x) {
  using S = RigidBodyState;
  CheckRotationMatrix("SetRigidBodyState", R_WB);
  Eigen::Quaterniond q(R_WB);
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  Eigen::Map<Eigen::Vector3d>(x + S::kPositionW) = p_W;
  Eigen::Map<Eigen::Vector3d>(x + S::kVelocityW) = v_W;
  x[S::kQuaternionWB + 0] = q.w();
  x[S::kQuaternionWB + 1] = q.x();
  x[S::kQuaternionWB + 2] = q.y();
  x[S::kQuaternionWB + 3] = q.z();
  Eigen::Map<Eigen::Vector3d>(x + S::kAngularVelocityB) = w_B;
}

}  // namespace roterr
