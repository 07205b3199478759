#pragma once

#include "roterr/framework/leaf_system.h"

namespace roterr {

/// Samples its input at t = offset + k * period and holds it in between:
/// a flight controller running at a fixed rate.
///
///     u (vector(n)) -> [ZeroOrderHold] -> y (vector(n))
///
/// The held value is discrete state; y depends on it only.
class ZeroOrderHold final : public LeafSystem {
 public:
  ZeroOrderHold(int size, double period_s, double offset_s = 0.0);
  ZeroOrderHold(int size, double period_s, double offset_s,
                const Eigen::VectorXd& initial_value);
  std::string type_name() const override { return "ZeroOrderHold"; }
  const InputPort& u() const { return *u_; }
  const OutputPort& y() const { return get_output_port(0); }
  double period_s() const { return period_s_; }

 private:
  const InputPort* u_ = nullptr;
  void Sample(const LeafContext& context, VectorOut next) const;
  double period_s_;
};

}  // namespace roterr
