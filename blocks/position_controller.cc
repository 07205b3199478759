#include "roterr/blocks/position_controller.h"

namespace roterr {

const ParamSchema& PositionControllerParams::Schema() {
  static const ParamSchema s =
      ParamSchemaBuilder<PositionControllerParams>("PositionControllerParams")
          .Vector("kp_per_s2", &PositionControllerParams::kp_per_s2, "1/s^2",
                  "position gain K_p (diagonal)", NonNegative())
          .Vector("kv_per_s", &PositionControllerParams::kv_per_s, "1/s",
                  "velocity gain K_v (diagonal)", NonNegative())
          .Build();
  return s;
}

PositionController::PositionController(const PositionControllerParams& params) {
  DeclareTimeIndependent();
  DeclareParameters(params);
  const std::vector<std::string> xyz = {"x", "y", "z"};
  p_ = &DeclareVectorInputPort("position_W", 3, xyz);
  v_ = &DeclareVectorInputPort("velocity_W", 3, xyz);
  p_des_ = &DeclareVectorInputPort("p_des_W", 3, xyz);
  v_des_ = &DeclareVectorInputPort("v_des_W", 3, xyz);
  a_ff_ = &DeclareVectorInputPort("a_ff_W", 3, xyz);
  SetInputDefault(*v_des_, Eigen::Vector3d::Zero());
  SetInputDefault(*a_ff_, Eigen::Vector3d::Zero());
  SetUnit(*p_, units::kMeter);
  SetUnit(*v_, units::kMeterPerSecond);
  SetUnit(*p_des_, units::kMeter);
  SetUnit(*v_des_, units::kMeterPerSecond);
  SetUnit(*a_ff_, units::kMeterPerSecond2);
  SetUnit(DeclareVectorOutputPort<&PositionController::CalcAccel>("a_des_W", 3, PortDeps::All(),
                                                                  xyz),
          units::kMeterPerSecond2);
}

void PositionController::CalcAccel(const LeafContext& context,
                                   VectorOut a_des) const {
  const auto& k = context.params<PositionControllerParams>();
  const Eigen::Vector3d e_p = p_->EvalFixed<3>(context) - p_des_->EvalFixed<3>(context);
  const Eigen::Vector3d e_v = v_->EvalFixed<3>(context) - v_des_->EvalFixed<3>(context);
  Eigen::Map<Eigen::Vector3d>(a_des.data()) = -k.kp_per_s2.cwiseProduct(e_p) -
                                              k.kv_per_s.cwiseProduct(e_v) +
                                              a_ff_->EvalFixed<3>(context);
}

}  // namespace roterr
