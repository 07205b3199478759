// The metric of docs/examples/own_metric.cc: the rotation vector of
// R_e = R_WD^T R_WB (metric C) with its body-z component scaled by a_yaw.
// A header so that tests/diagrams/custom_metric_test.cc checks this very
// block against hand-derived values.
#pragma once

#include <string>

#include <Eigen/Geometry>

#include "roterr/blocks/metric_block.h"
#include "roterr/framework/leaf_system.h"

namespace roterr_examples {

using roterr::InputPort;
using roterr::LeafContext;
using roterr::LeafSystem;
using roterr::MetricParams;
using roterr::PortDeps;
using roterr::VectorOut;

// A metric block: inputs R_WB and R_WD (rotations), output e_R_B
// (3-vector, body frame), which is what the cascade wires. It takes
// MetricParams, as every catalogue metric does, so the paper's files (whose
// metric block sets a_yaw and d_yaw) load with this type too; a_yaw is the
// weight of the yaw part here.
class SoftYawRotationVector final : public LeafSystem {
 public:
  explicit SoftYawRotationVector(const MetricParams& params) {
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
    e.z() *= context.params<MetricParams>().a_yaw;
    for (int i = 0; i < 3; ++i) e_R_B[i] = e[i];
  }

  const InputPort* R_WB_ = nullptr;
  const InputPort* R_WD_ = nullptr;
};

}  // namespace roterr_examples
