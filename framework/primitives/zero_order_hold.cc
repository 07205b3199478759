#include "roterr/framework/primitives/zero_order_hold.h"

namespace roterr {

ZeroOrderHold::ZeroOrderHold(int size, double period_s, double offset_s)
    : ZeroOrderHold(size, period_s, offset_s,
                    Eigen::VectorXd::Zero(size > 0 ? size : 0)) {}

ZeroOrderHold::ZeroOrderHold(int size, double period_s, double offset_s,
                             const Eigen::VectorXd& initial_value)
    : period_s_(period_s) {
  DeclareTimeIndependent();
  if (initial_value.size() != size)
    throw InputError("ZeroOrderHold: initial value has size " +
                     std::to_string(initial_value.size()) + ", expected " +
                     std::to_string(size));
  u_ = &DeclareVectorInputPort("u", size);
  DeclareDiscreteStateOutputPort("y", 0, size);  // the held value, in place
  DeclareDiscreteState(initial_value);
  DeclarePeriodicDiscreteUpdate(period_s, offset_s, &ZeroOrderHold::Sample);
}

void ZeroOrderHold::Sample(const LeafContext& context, VectorOut next) const {
  // A plain copy (the sizes match by construction), value by value: see
  // detail::CopyScalars.
  detail::CopyScalars(context.EvalInput(u().index()), next.size(), next.data());
}

}  // namespace roterr
