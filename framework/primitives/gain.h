#pragma once

#include "roterr/framework/leaf_system.h"

namespace roterr {

struct GainParams {
  /// One gain per component (size 1 means the same gain for all).
  Eigen::VectorXd k = Eigen::VectorXd::Ones(1);

  static const ParamSchema& Schema();
  void Validate() const { Schema().Validate(this); }
};

/// y = k .* u, component by component.
///
///     u (vector(n)) -> [Gain] -> y (vector(n))
class Gain final : public LeafSystem {
 public:
  Gain(int size, double k);
  Gain(int size, const GainParams& params);
  std::string type_name() const override { return "Gain"; }
  const InputPort& u() const { return *u_; }
  const OutputPort& y() const { return get_output_port(0); }

 private:
  void CalcY(const LeafContext& context, VectorOut y) const;
  const InputPort* u_ = nullptr;
};

}  // namespace roterr
