#pragma once

#include "roterr/framework/leaf_system.h"

namespace roterr {

/// xdot = u, y = x.
///
///     u (vector(n)) -> [Integrator] -> y (vector(n))
///
/// The output depends on the state only, so loops through it are not
/// algebraic.
class Integrator final : public LeafSystem {
 public:
  explicit Integrator(int size);
  Integrator(int size, const Eigen::VectorXd& initial_value);
  std::string type_name() const override { return "Integrator"; }
  const InputPort& u() const { return *u_; }
  const OutputPort& y() const { return get_output_port(0); }

 private:
  const InputPort* u_ = nullptr;
  void DoCalcTimeDerivatives(const LeafContext& context,
                             VectorOut xdot) const override;
};

}  // namespace roterr
