#pragma once

#include "roterr/framework/leaf_system.h"

namespace roterr {

/// u sampled every period_s and put out delay_steps samples later: on
/// [t_k, t_k+1) with t_k = offset_s + k period_s, y = u(t_{k - delay_steps}),
/// and initial_value until the first sample has gone through. delay_steps
/// = 0 is a zero-order hold.
///
///     u (vector(n)) -> [DiscreteDelay] -> y (vector(n))
///
/// The state holds the delay_steps + 1 latest samples, oldest first; y is
/// its oldest, so y depends on the state only.
class DiscreteDelay final : public LeafSystem {
 public:
  /// Throws InputError unless period_s > 0, offset_s >= 0 and
  /// delay_steps >= 0 (and the state stays below 10^6 numbers).
  DiscreteDelay(double period_s, int delay_steps, const Eigen::VectorXd& initial_value,
                double offset_s = 0.0);
  std::string type_name() const override { return "DiscreteDelay"; }
  const InputPort& u() const { return *u_; }
  const OutputPort& y() const { return get_output_port(0); }
  int delay_steps() const { return delay_steps_; }

 private:
  void Shift(const LeafContext& context, VectorOut next) const;
  int size_, delay_steps_;
  const InputPort* u_ = nullptr;
};

}  // namespace roterr
