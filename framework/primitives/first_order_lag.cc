#include "roterr/framework/primitives/first_order_lag.h"

#include <cmath>

namespace roterr {

FirstOrderLag::FirstOrderLag(double time_constant_s, const Eigen::VectorXd& initial_value) {
  if (!(time_constant_s > 0) || !std::isfinite(time_constant_s))
    throw ParamError("time_constant_s", "FirstOrderLag: time_constant_s is " + std::to_string(time_constant_s) +
                     "; must be positive and finite");
  if (initial_value.size() < 1) throw InputError("FirstOrderLag: size must be at least 1");
  inv_tau_ = 1.0 / time_constant_s;
  const int n = static_cast<int>(initial_value.size());
  u_ = &DeclareVectorInputPort("u", n);
  DeclareStateOutputPort("y", 0, n);
  DeclareContinuousState(initial_value);
}

void FirstOrderLag::DoCalcTimeDerivatives(const LeafContext& context, VectorOut xdot) const {
  const double* u = context.EvalInput(0);
  const auto x = context.continuous_state();
  for (Eigen::Index i = 0; i < xdot.size(); ++i) xdot[i] = inv_tau_ * (u[i] - x[i]);
}

}  // namespace roterr
