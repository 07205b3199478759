#include "roterr/framework/errors.h"
#include "roterr/plants/rigid_body_dynamics.h"

#include "roterr/blocks/rotation_metrics.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include <Eigen/LU>

namespace roterr {

void RigidBodyDerivatives(const QuadrotorParams& params, const double* x,
                          const Eigen::Vector4d& rotor_thrust_N,
                          const Eigen::Vector3d& external_force_N_W,
                          double* xdot) {
  using S = RigidBodyState;
  const Eigen::Map<const Eigen::Vector3d> v_W(x + S::kVelocityW);
  const Eigen::Map<const Eigen::Vector4d> q(x + S::kQuaternionWB);
  const Eigen::Map<const Eigen::Vector3d> w_B(x + S::kAngularVelocityB);

  const Eigen::Matrix3d R_WB = RigidBodyRotationWB(x);

  // Summing r_i x (0, 0, T_i) here instead of multiplying by a stored
  // allocation matrix keeps this a free function of params alone.
  double thrust_N = 0.0;
  Eigen::Vector3d tau_B = Eigen::Vector3d::Zero();
  for (int i = 0; i < 4; ++i) {
    const double T = rotor_thrust_N(i);
    thrust_N += T;
    tau_B.x() += params.rotor_positions_m_B(1, i) * T;
    tau_B.y() -= params.rotor_positions_m_B(0, i) * T;
    tau_B.z() -=
        params.spin_directions(i) * params.rotor_drag_torque_ratio_m * T;
  }

  const Eigen::Vector3d force_W = R_WB.col(2) * thrust_N + external_force_N_W -
                                  params.linear_drag_coefficient_Ns_per_m * v_W;

  Eigen::Map<Eigen::Vector3d> p_dot(xdot + S::kPositionW);
  Eigen::Map<Eigen::Vector3d> v_dot(xdot + S::kVelocityW);
  Eigen::Map<Eigen::Vector4d> q_dot(xdot + S::kQuaternionWB);
  Eigen::Map<Eigen::Vector3d> w_dot(xdot + S::kAngularVelocityB);

  p_dot = v_W;
  v_dot = force_W / params.mass_kg;
  v_dot.z() -= params.gravity_mps2;

  // q (x) (0, w): scalar part -q_v . w, vector part q_w w + q_v x w.
  const Eigen::Vector3d q_v(q(1), q(2), q(3));
  const Eigen::Vector3d qv_dot = 0.5 * (q(0) * w_B + q_v.cross(w_B));
  q_dot(0) = -0.5 * q_v.dot(w_B);
  q_dot.tail<3>() = qv_dot;

  const Eigen::Matrix3d& J = params.inertia_kgm2;
  w_dot = J.inverse() * (tau_B - w_B.cross(J * w_B));
}

Eigen::Quaterniond RigidBodyQuaternionWB(const double* x) {
  const double* q = x + RigidBodyState::kQuaternionWB;
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
}

Eigen::Matrix3d RigidBodyRotationWB(const double* x) {
  return RigidBodyQuaternionWB(x).toRotationMatrix();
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
