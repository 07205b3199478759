#include "roterr/framework/primitives/gain.h"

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
  DeclareTimeIndependent();
  // Checked when built and whenever a context is given a new k.
  DeclareParameters(params, std::function<void(const GainParams&)>([size](const GainParams& p) {
                      if (p.k.size() != 1 && p.k.size() != size)
                        throw ParamErrorOf(
                            "GainParams", "k", p.k,
                            "must have size 1 or " + std::to_string(size) +
                                " (the input's size, fixed when the block is built)");
                    }));
  u_ = &DeclareVectorInputPort("u", size);
  DeclareVectorOutputPort<&Gain::CalcY>("y", size);
}

void Gain::CalcY(const LeafContext& context, VectorOut y) const {
  // Plain loops: for the short vectors blocks carry, Eigen's dynamic-size
  // machinery costs more than the arithmetic (see docs/performance.md).
  const double* u = context.EvalInput(0);
  const Eigen::VectorXd& k = context.params<GainParams>().k;
  const Eigen::Index n = y.size();
  if (k.size() == 1) {
    const double k0 = k[0];
    for (Eigen::Index i = 0; i < n; ++i) y[i] = k0 * u[i];
  } else if (k.size() == n) {
    for (Eigen::Index i = 0; i < n; ++i) y[i] = k[i] * u[i];
  } else {
    throw ParamErrorOf("block '" + PathName() + "': GainParams",
                                       "k", k,
                                       "must have size 1 or " +
                                           std::to_string(y.size()));
  }
}

}  // namespace roterr
