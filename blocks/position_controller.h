#pragma once

#include "roterr/framework/leaf_system.h"

namespace roterr {

struct PositionControllerParams {
  /// Diagonal of K_p (1/s^2) and K_v (1/s); defaults are the authors'.
  Eigen::Vector3d kp_per_s2 = Eigen::Vector3d(7, 7, 6);
  Eigen::Vector3d kv_per_s = Eigen::Vector3d(4, 4, 4);

  static const ParamSchema& Schema();
  void Validate() const { Schema().Validate(this); }
};

/// PD position control with feedforward (docs/conventions.md, cascade step 1):
///   a_des = -K_p (p - p_des) - K_v (v - v_des) + a_ff.
///
///     position_W, velocity_W, p_des_W, v_des_W, a_ff_W
///         -> [PositionController] -> a_des_W
class PositionController final : public LeafSystem {
 public:
  explicit PositionController(const PositionControllerParams& params = {});
  std::string type_name() const override { return "PositionController"; }

  const InputPort& position_input() const { return *p_; }
  const InputPort& velocity_input() const { return *v_; }
  const InputPort& p_des_input() const { return *p_des_; }
  const InputPort& v_des_input() const { return *v_des_; }
  const InputPort& a_ff_input() const { return *a_ff_; }
  const OutputPort& a_des_output() const { return get_output_port(0); }

 private:
  void CalcAccel(const LeafContext& context, VectorOut a_des) const;
  const InputPort *p_, *v_, *p_des_, *v_des_, *a_ff_;
};

}  // namespace roterr
