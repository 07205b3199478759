#include "roterr/framework/primitives/discrete_delay.h"

#include <cmath>

namespace roterr {

DiscreteDelay::DiscreteDelay(double period_s, int delay_steps,
                             const Eigen::VectorXd& initial_value, double offset_s)
    : size_(static_cast<int>(initial_value.size())), delay_steps_(delay_steps) {
  DeclareTimeIndependent();
  if (size_ < 1) throw InputError("DiscreteDelay: size must be at least 1");
  if (delay_steps < 0)
    throw ParamError("delay_steps", "DiscreteDelay: delay_steps is " + std::to_string(delay_steps) +
                     "; must be >= 0");
  if (static_cast<double>(delay_steps + 1) * size_ > 1e6)
    throw ParamError("delay_steps", "DiscreteDelay: (delay_steps + 1) * size = " +
                     std::to_string(static_cast<double>(delay_steps + 1) * size_) +
                     " numbers of state; at most 1e6");
  u_ = &DeclareVectorInputPort("u", size_);
  DeclareDiscreteStateOutputPort("y", 0, size_);  // the oldest sample
  DeclareDiscreteState(initial_value.replicate(delay_steps + 1, 1));
  DeclarePeriodicDiscreteUpdate(period_s, offset_s, &DiscreteDelay::Shift);
}

void DiscreteDelay::Shift(const LeafContext& context, VectorOut next) const {
  const auto x = context.discrete_state();
  const Eigen::Index n = size_, older = static_cast<Eigen::Index>(delay_steps_) * n;
  for (Eigen::Index i = 0; i < older; ++i) next[i] = x[i + n];
  const double* u = context.EvalInput(0);
  for (Eigen::Index i = 0; i < n; ++i) next[older + i] = u[i];
}

}  // namespace roterr
