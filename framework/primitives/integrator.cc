#include "roterr/framework/primitives/integrator.h"

namespace roterr {

Integrator::Integrator(int size)
    : Integrator(size, Eigen::VectorXd::Zero(size > 0 ? size : 0)) {}

Integrator::Integrator(int size, const Eigen::VectorXd& initial_value) {
  if (initial_value.size() != size)
    throw InputError("Integrator: initial value has size " +
                     std::to_string(initial_value.size()) + ", expected " +
                     std::to_string(size));
  u_ = &DeclareVectorInputPort("u", size);
  // y is the state itself, read in place.
  DeclareStateOutputPort("y", 0, size);
  DeclareContinuousState(initial_value);
}

void Integrator::DoCalcTimeDerivatives(const LeafContext& context,
                                       VectorOut xdot) const {
  const double* u = context.EvalInput(0);
  for (Eigen::Index i = 0; i < xdot.size(); ++i) xdot[i] = u[i];
}

}  // namespace roterr
