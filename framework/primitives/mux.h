#pragma once

#include <utility>
#include <vector>

#include "roterr/framework/leaf_system.h"

namespace roterr {

/// Stacks its inputs u0, u1, ... (of the given sizes) into one vector y.
///
///     u0 (vector(n0)), u1 (vector(n1)), ... -> [Mux] -> y (vector(n0 + n1 + ...))
class Mux final : public LeafSystem {
 public:
  /// Throws InputError unless there is at least one size and each is >= 1.
  explicit Mux(const std::vector<int>& sizes);
  std::string type_name() const override { return "Mux"; }
  const OutputPort& y() const { return get_output_port(0); }

 private:
  void CalcY(const LeafContext& context, VectorOut y) const;
  std::vector<int> sizes_;
};

/// Splits its input u into outputs y0, y1, ... of the given sizes.
///
///     u (vector(n0 + n1 + ...)) -> [Demux] -> y0 (vector(n0)), y1 (vector(n1)), ...
class Demux final : public LeafSystem {
 public:
  /// At most this many outputs.
  static constexpr int kMaxParts = 16;
  /// Throws InputError unless there are 1 to kMaxParts sizes, each >= 1.
  explicit Demux(const std::vector<int>& sizes);
  std::string type_name() const override { return "Demux"; }
  const InputPort& u() const { return *u_; }

 private:
  template <int I>
  void CalcPart(const LeafContext& context, VectorOut y) const;
  template <int... I>
  void DeclareParts(std::integer_sequence<int, I...>);
  std::vector<int> sizes_, starts_;
  const InputPort* u_ = nullptr;
};

}  // namespace roterr
