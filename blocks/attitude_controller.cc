#include "roterr/blocks/attitude_controller.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

namespace roterr {

const ParamSchema& AttitudeControllerParams::Schema() {
  static const ParamSchema s =
      ParamSchemaBuilder<AttitudeControllerParams>("AttitudeControllerParams")
          .Vector("kR_per_s2", &AttitudeControllerParams::kR_per_s2, "1/s^2",
                  "attitude gain K_R (diagonal)", NonNegative())
          .Vector("kw_per_s", &AttitudeControllerParams::kw_per_s, "1/s",
                  "angular velocity gain K_w (diagonal)", NonNegative())
          .Matrix("inertia_kgm2", &AttitudeControllerParams::inertia_kgm2,
                  "kg m^2", "vehicle inertia J (body frame)")
          .FromVehicle()
          .Real("max_torque_norm_Nm", &AttitudeControllerParams::max_torque_norm_Nm,
                "N m", "the torque norm is clipped to this", Positive())
          .Rule([](const AttitudeControllerParams& p) {
            const Eigen::Matrix3d& J = p.inertia_kgm2;
            if (!J.isApprox(J.transpose(), 1e-12) || J.llt().info() != Eigen::Success)
              throw ParamErrorOf(
                  "AttitudeControllerParams", "inertia_kgm2", Eigen::MatrixXd(J),
                  "must be symmetric positive definite");
          })
          .Build();
  return s;
}

AttitudeController::AttitudeController(const AttitudeControllerParams& params) {
  DeclareTimeIndependent();
  DeclareParameters(params);
  const std::vector<std::string> xyz = {"x", "y", "z"};
  e_R_ = &DeclareVectorInputPort("e_R_B", 3, xyz);
  w_ = &DeclareVectorInputPort("w_B", 3, xyz);
  w_des_ = &DeclareVectorInputPort("w_des_B", 3, xyz);
  alpha_des_ = &DeclareVectorInputPort("alpha_des_B", 3, xyz);
  SetInputDefault(*w_des_, Eigen::Vector3d::Zero());
  SetInputDefault(*alpha_des_, Eigen::Vector3d::Zero());
  // e_R_B stays unit-less: it takes any metric's error, and metrics differ
  // (a rotation vector in rad, the vee of a skew part dimensionless).
  SetUnit(*w_, units::kRadianPerSecond);
  SetUnit(*w_des_, units::kRadianPerSecond);
  SetUnit(*alpha_des_, units::kRadianPerSecond2);
  SetUnit(DeclareVectorOutputPort<&AttitudeController::CalcTorque>("torque_Nm_B", 3,
                                                                   PortDeps::All(), xyz),
          units::kNewtonMeter);
}

void AttitudeController::CalcTorque(const LeafContext& c, VectorOut tau) const {
  const auto& p = c.params<AttitudeControllerParams>();
  const Eigen::Vector3d w_B = w_->EvalFixed<3>(c);
  const Eigen::Vector3d w_des_B = w_des_->EvalFixed<3>(c);  // R_BD w_D
  // d/dt (R_BD w_D) seen in B is R_BD alpha_D - w_B x (R_BD w_D): with both
  // terms the rate error obeys e_w' = -K_R e_R - K_w e_w exactly.
  const Eigen::Vector3d alpha_B =
      -p.kR_per_s2.cwiseProduct(e_R_->EvalFixed<3>(c)) -
      p.kw_per_s.cwiseProduct(w_B - w_des_B) - w_B.cross(w_des_B) +
      alpha_des_->EvalFixed<3>(c);
  Eigen::Vector3d t = p.inertia_kgm2 * alpha_B + w_B.cross(p.inertia_kgm2 * w_B);
  const double n = t.norm();
  if (n > p.max_torque_norm_Nm) t *= p.max_torque_norm_Nm / n;
  Eigen::Map<Eigen::Vector3d>(tau.data()) = t;
}

}  // namespace roterr
