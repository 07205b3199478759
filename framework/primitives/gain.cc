#include "framework/primitives/gain.h"

namespace roterr {

const ParamSchema& GainParams::Schema() {
  static const ParamSchema schema =
      ParamSchemaBuilder<GainParams>("GainParams")
          .Vector("k", &GainParams::k, "-",
                  "gain per component, or one gain for all (size 1)")
          .Build();
  return schema;
}

Gain::Gain(int size, double k) : Gain(size, GainParams{Eigen::VectorXd::Constant(1, k)}) {}

Gain::Gain(int size, const GainParams& params) {
  if (params.k.size() != 1 && params.k.size() != size)
    throw InputError(ParamErrorMessage("GainParams", "k", params.k,
                                       "must have size 1 or " +
                                           std::to_string(size)));
  DeclareParameters(params);
  u_ = &DeclareVectorInputPort("u", size);
  DeclareVectorOutputPort("y", size, &Gain::CalcY);
}

void Gain::CalcY(const LeafContext& context, VectorOut y) const {
  const auto u = this->u().Eval(context);
  const Eigen::VectorXd& k = context.params<GainParams>().k;
  if (k.size() == 1) {
    y = k[0] * u;
  } else if (k.size() == y.size()) {
    y = k.cwiseProduct(u);
  } else {
    throw InputError(ParamErrorMessage("block '" + PathName() + "': GainParams",
                                       "k", k,
                                       "must have size 1 or " +
                                           std::to_string(y.size())));
  }
}

}  // namespace roterr
