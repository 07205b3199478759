#include "roterr/framework/primitives/constant.h"

namespace roterr {

const ParamSchema& ConstantParams::Schema() {
  static const ParamSchema schema =
      ParamSchemaBuilder<ConstantParams>("ConstantParams")
          .Vector("value", &ConstantParams::value, "-",
                  "the constant output (any size > 0)")
          .Rule([](const ConstantParams& p) {
            if (p.value.size() == 0)
              throw InputError(ParamErrorMessage(
                  "ConstantParams", "value", Eigen::VectorXd(p.value),
                  "must have at least one element"));
          })
          .Build();
  return schema;
}

Constant::Constant(const Eigen::VectorXd& value)
    : Constant(ConstantParams{value}) {}

Constant::Constant(const ConstantParams& params) {
  DeclareTimeIndependent();
  DeclareParameters(params);
  DeclareVectorOutputPort<&Constant::CalcY>(
      "y", static_cast<int>(params.value.size()), PortDeps::None());
}

void Constant::CalcY(const LeafContext& context, VectorOut y) const {
  const auto& value = context.params<ConstantParams>().value;
  if (value.size() != y.size())
    throw InputError("block '" + PathName() + "': value has size " +
                     std::to_string(value.size()) + ", the output " +
                     std::to_string(y.size()));
  y = value;
}

}  // namespace roterr
