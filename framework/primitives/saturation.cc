#include "roterr/framework/primitives/saturation.h"

#include <algorithm>
#include <cmath>

namespace roterr {

Saturation::Saturation(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper)
    : lower_(lower), upper_(upper) {
  DeclareTimeIndependent();
  if (lower.size() != upper.size() || lower.size() < 1)
    throw ParamError("lower", "Saturation: lower has size " + std::to_string(lower.size()) +
                     " and upper " + std::to_string(upper.size()) +
                     "; they need one size of at least 1");
  for (Eigen::Index i = 0; i < lower.size(); ++i)
    if (std::isnan(lower[i]) || std::isnan(upper[i]) || lower[i] > upper[i])
      throw ParamError("lower", "Saturation: component " + std::to_string(i) + " has lower " +
                       std::to_string(lower[i]) + " and upper " + std::to_string(upper[i]) +
                       "; needs lower <= upper");
  u_ = &DeclareVectorInputPort("u", static_cast<int>(lower.size()));
  DeclareVectorOutputPort<&Saturation::CalcY>("y", static_cast<int>(lower.size()));
}

void Saturation::CalcY(const LeafContext& context, VectorOut y) const {
  const double* u = context.EvalInput(0);
  for (Eigen::Index i = 0; i < y.size(); ++i) y[i] = std::clamp(u[i], lower_[i], upper_[i]);
}

}  // namespace roterr
