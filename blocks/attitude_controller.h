#pragma once

#include "roterr/framework/leaf_system.h"

namespace roterr {

struct AttitudeControllerParams {
  /// Diagonal of K_R (1/s^2) and K_w (1/s); defaults are the authors'.
  Eigen::Vector3d kR_per_s2 = Eigen::Vector3d(120, 120, 30);
  Eigen::Vector3d kw_per_s = Eigen::Vector3d(16, 16, 10);
  /// Vehicle inertia about the centre of mass, body frame.
  Eigen::Matrix3d inertia_kgm2 = Eigen::Vector3d(0.005, 0.007, 0.006).asDiagonal();
  /// The torque's norm is clipped to this; the authors' simulator uses 50.
  double max_torque_norm_Nm = 50.0;

  static const ParamSchema& Schema();
  void Validate() const { Schema().Validate(this); }
};

/// Rotation-error PD attitude control (eq. 1) in the geometric tracking
/// form, with w_des = R_BD w_D and alpha_des = R_BD alpha_D (body frame):
///   alpha = -K_R e_R - K_w (w - w_des) - w x w_des + alpha_des,
///   tau = J alpha + w x (J w),
/// with e_R from whichever metric block is wired in front of it. The
/// w x w_des term is the part of d/dt(R_BD w_D) that comes from the body's
/// own rotation; for set-points (w_des = 0) the law is eq. 1 as printed.
///
///     e_R_B, w_B, w_des_B, alpha_des_B -> [AttitudeController] -> torque_Nm_B
///
/// w_des_B and alpha_des_B are optional (zero when unconnected).
class AttitudeController final : public LeafSystem {
 public:
  explicit AttitudeController(const AttitudeControllerParams& params = {});
  std::string type_name() const override { return "AttitudeController"; }

  const InputPort& e_R_input() const { return *e_R_; }
  const InputPort& w_input() const { return *w_; }
  const InputPort& w_des_input() const { return *w_des_; }
  const InputPort& alpha_des_input() const { return *alpha_des_; }
  const OutputPort& torque_output() const { return get_output_port(0); }

 private:
  void CalcTorque(const LeafContext& c, VectorOut tau) const;
  const InputPort *e_R_, *w_, *w_des_, *alpha_des_;
};

}  // namespace roterr
