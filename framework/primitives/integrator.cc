#include "framework/primitives/integrator.h"

namespace roterr {

Integrator::Integrator(int size)
    : Integrator(size, Eigen::VectorXd::Zero(size > 0 ? size : 0)) {}

Integrator::Integrator(int size, const Eigen::VectorXd& initial_value) {
  if (initial_value.size() != size)
    throw InputError("Integrator: initial value has size " +
                     std::to_string(initial_value.size()) + ", expected " +
                     std::to_string(size));
  u_ = &DeclareVectorInputPort("u", size);
  DeclareVectorOutputPort("y", size, &Integrator::CalcY, PortDeps::None());
  DeclareContinuousState(initial_value);
}

void Integrator::CalcY(const LeafContext& context, VectorOut y) const {
  y = context.continuous_state();
}

void Integrator::DoCalcTimeDerivatives(const LeafContext& context,
                                       VectorOut xdot) const {
  xdot = u().Eval(context);
}

}  // namespace roterr
