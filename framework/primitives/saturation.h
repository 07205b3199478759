#pragma once

#include "roterr/framework/leaf_system.h"

namespace roterr {

/// y = min(max(u, lower), upper), component by component.
///
///     u (vector(n)) -> [Saturation] -> y (vector(n))
class Saturation final : public LeafSystem {
 public:
  /// `lower` and `upper` have size n; throws InputError naming the first
  /// component with lower > upper or a NaN limit.
  Saturation(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper);
  std::string type_name() const override { return "Saturation"; }
  const InputPort& u() const { return *u_; }
  const OutputPort& y() const { return get_output_port(0); }

 private:
  void CalcY(const LeafContext& context, VectorOut y) const;
  Eigen::VectorXd lower_, upper_;
  const InputPort* u_ = nullptr;
};

}  // namespace roterr
