#pragma once

#include "roterr/framework/leaf_system.h"

namespace roterr {

/// A first-order lag: tau xdot = u - x, y = x, component by component (a
/// unit-gain low-pass filter with time constant tau, cut-off 1 / (2 pi tau)).
///
///     u (vector(n)) -> [FirstOrderLag] -> y (vector(n))
///
/// y depends on the state only, so a loop through the lag is not algebraic.
class FirstOrderLag final : public LeafSystem {
 public:
  /// Throws InputError unless time_constant_s > 0 and finite.
  FirstOrderLag(double time_constant_s, const Eigen::VectorXd& initial_value);
  std::string type_name() const override { return "FirstOrderLag"; }
  const InputPort& u() const { return *u_; }
  const OutputPort& y() const { return get_output_port(0); }

 private:
  void DoCalcTimeDerivatives(const LeafContext& context, VectorOut xdot) const override;
  double inv_tau_;
  const InputPort* u_ = nullptr;
};

}  // namespace roterr
