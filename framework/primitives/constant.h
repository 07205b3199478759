#pragma once

#include "roterr/framework/leaf_system.h"

namespace roterr {

struct ConstantParams {
  Eigen::VectorXd value = Eigen::VectorXd::Zero(1);

  static const ParamSchema& Schema();
  void Validate() const { Schema().Validate(this); }
};

/// A constant vector.
///
///     (no inputs) -> [Constant] -> y (vector(n))
///
/// The value is a parameter: each context may change it (same size).
class Constant final : public LeafSystem {
 public:
  explicit Constant(const Eigen::VectorXd& value);
  explicit Constant(const ConstantParams& params);
  std::string type_name() const override { return "Constant"; }
  const OutputPort& y() const { return get_output_port(0); }

 private:
  void CalcY(const LeafContext& context, VectorOut y) const;
};

}  // namespace roterr
