#pragma once

#include <vector>

#include "roterr/framework/leaf_system.h"

namespace roterr {

/// y = sum_i sign_i * u_i.
///
///     u0, u1, ... (vector(n)) -> [Adder] -> y (vector(n))
class Adder final : public LeafSystem {
 public:
  /// `num_inputs` inputs named u0, u1, ..., all added.
  Adder(int num_inputs, int size);
  /// One input per sign (+1 adds, -1 subtracts).
  Adder(const std::vector<double>& signs, int size);
  std::string type_name() const override { return "Adder"; }
  const OutputPort& y() const { return get_output_port(0); }

 private:
  void CalcY(const LeafContext& context, VectorOut y) const;
  std::vector<double> signs_;
};

}  // namespace roterr
