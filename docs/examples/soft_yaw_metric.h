// The metric of docs/examples/own_metric.cc and of the plugin
// docs/examples/soft_yaw_plugin.cc: the rotation vector of
// R_e = R_WD^T R_WB (metric C) with its body-z component scaled by
// yaw_weight. A header so that tests/diagrams/custom_metric_test.cc checks
// this very block against hand-derived values.
#pragma once

#include <string>

#include <Eigen/Geometry>

#include "roterr/framework/leaf_system.h"
#include "roterr/framework/parameters.h"

namespace roterr_examples {

using roterr::InputPort;
using roterr::LeafContext;
using roterr::LeafSystem;
using roterr::ParamSchema;
using roterr::ParamSchemaBuilder;
using roterr::PortDeps;
using roterr::VectorOut;

// The block's own parameters: a struct with a static Schema() that names,
// documents and checks each field, so that diagram files, --set, sweeps
// and `roterr blocks` know them.
struct SoftYawParams {
  double yaw_weight = 0.2;  ///< weight of the body-z part, in [0, 1]
  static const ParamSchema& Schema() {
    static const ParamSchema schema =
        ParamSchemaBuilder<SoftYawParams>("SoftYawParams")
            .Real("yaw_weight", &SoftYawParams::yaw_weight, "",
                  "weight of the rotation vector's body-z component: 1 gives metric C",
                  roterr::InRange(0.0, 1.0))
            .Build();
    return schema;
  }
};

// A metric block: inputs R_WB and R_WD (rotations), output e_R_B
// (3-vector, body frame), which is what the cascade wires.
class SoftYawRotationVector final : public LeafSystem {
 public:
  explicit SoftYawRotationVector(const SoftYawParams& params) {
    DeclareParameters(params);
    R_WB_ = &DeclareRotationInputPort("R_WB");
    R_WD_ = &DeclareRotationInputPort("R_WD");
    DeclareVectorOutputPort("e_R_B", 3, &SoftYawRotationVector::CalcError,
                            PortDeps::All(), {"x", "y", "z"});
  }
  std::string type_name() const override { return "SoftYawRotationVector"; }

 private:
  void CalcError(const LeafContext& context, VectorOut e_R_B) const {
    const Eigen::Matrix3d R_WB = R_WB_->EvalRotation(context);
    const Eigen::Matrix3d R_WD = R_WD_->EvalRotation(context);
    const Eigen::Matrix3d R_e = R_WD.transpose() * R_WB;
    // Eigen's AngleAxis picks an axis at rho = pi as well; the angle is in
    // [0, pi], so the output is finite for every pair of rotations.
    const Eigen::AngleAxisd rotation(R_e);
    Eigen::Vector3d e = rotation.angle() * rotation.axis();
    e.z() *= context.params<SoftYawParams>().yaw_weight;
    for (int i = 0; i < 3; ++i) e_R_B[i] = e[i];
  }

  const InputPort* R_WB_ = nullptr;
  const InputPort* R_WD_ = nullptr;
};

}  // namespace roterr_examples
