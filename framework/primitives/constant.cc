#include "roterr/framework/primitives/constant.h"

namespace roterr {

const ParamSchema& ConstantParams::Schema() {
  static const ParamSchema schema =
      ParamSchemaBuilder<ConstantParams>("ConstantParams")
          .Vector("value", &ConstantParams::value, "-",
                  "the constant output (any size > 0)")
          .Rule([](const ConstantParams& p) {
            if (p.value.size() == 0)
              throw ParamErrorOf(
                  "ConstantParams", "value", Eigen::VectorXd(p.value),
                  "must have at least one element");
          })
          .Build();
  return schema;
}

Constant::Constant(const Eigen::VectorXd& value)
    : Constant(ConstantParams{value}) {}

Constant::Constant(const ConstantParams& params) {
  DeclareTimeIndependent();
  const Eigen::Index size = params.value.size();
  DeclareParameters(params, std::function<void(const ConstantParams&)>(
                                [size](const ConstantParams& p) {
                                  if (p.value.size() != size)
                                    throw ParamErrorOf(
                                        "ConstantParams", "value", Eigen::VectorXd(p.value),
                                        "must keep the size " + std::to_string(size) +
                                            " of the output, fixed when the block is built");
                                }));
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
