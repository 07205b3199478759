#include "roterr/framework/primitives/adder.h"

namespace roterr {

Adder::Adder(int num_inputs, int size)
    : Adder(std::vector<double>(num_inputs > 0 ? num_inputs : 0, 1.0), size) {
  if (num_inputs < 1)
    throw InputError("Adder: num_inputs (" + std::to_string(num_inputs) +
                     ") must be >= 1");
}

Adder::Adder(const std::vector<double>& signs, int size) : signs_(signs) {
  DeclareTimeIndependent();
  if (signs.empty())
    throw InputError("Adder: needs at least one input");
  for (double s : signs)
    if (s != 1.0 && s != -1.0)
      throw ParamError("signs", "Adder: signs must be +1 or -1, got " +
                       FormatParamValue(s));
  for (size_t i = 0; i < signs.size(); ++i)
    DeclareVectorInputPort("u" + std::to_string(i), size);
  DeclareVectorOutputPort<&Adder::CalcY>("y", size);
}

void Adder::CalcY(const LeafContext& context, VectorOut y) const {
  const Eigen::Index n = y.size();
  for (Eigen::Index k = 0; k < n; ++k) y[k] = 0.0;
  for (size_t i = 0; i < signs_.size(); ++i) {
    const double* u = context.EvalInput(static_cast<int>(i));
    const double s = signs_[i];
    for (Eigen::Index k = 0; k < n; ++k) y[k] += s * u[k];
  }
}

}  // namespace roterr
