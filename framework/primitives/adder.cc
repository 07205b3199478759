#include "framework/primitives/adder.h"

namespace roterr {

Adder::Adder(int num_inputs, int size)
    : Adder(std::vector<double>(num_inputs > 0 ? num_inputs : 0, 1.0), size) {
  if (num_inputs < 1)
    throw InputError("Adder: num_inputs (" + std::to_string(num_inputs) +
                     ") must be >= 1");
}

Adder::Adder(const std::vector<double>& signs, int size) : signs_(signs) {
  if (signs.empty())
    throw InputError("Adder: needs at least one input");
  for (double s : signs)
    if (s != 1.0 && s != -1.0)
      throw InputError("Adder: signs must be +1 or -1, got " +
                       FormatParamValue(s));
  for (size_t i = 0; i < signs.size(); ++i)
    DeclareVectorInputPort("u" + std::to_string(i), size);
  DeclareVectorOutputPort("y", size, &Adder::CalcY);
}

void Adder::CalcY(const LeafContext& context, VectorOut y) const {
  y.setZero();
  for (int i = 0; i < num_input_ports(); ++i) {
    const auto u = get_input_port(i).Eval(context);
    if (signs_[i] > 0) {
      y += u;
    } else {
      y -= u;
    }
  }
}

}  // namespace roterr
