#include "roterr/blocks/metric_block.h"

#include <string>

namespace roterr {

const ParamSchema& MetricParams::Schema() {
  static const ParamSchema schema =
      ParamSchemaBuilder<MetricParams>("MetricParams")
          .Real("a_yaw", &MetricParams::a_yaw, "",
                "weight of the full rotation in metric F (eq. 19): 1 gives "
                "metric C, 0 tilt only; used by F only",
                InRange(0.0, 1.0))
          .Choice("d_yaw", &MetricParams::d_yaw,
                  {{"none", DYawTerm::kNone}, {"sin", DYawTerm::kSin}},
                  "yaw term of metric D: none (exactly eq. 17) or sin "
                  "(+ sin(rho_yaw) n_yaw); used by D only")
          // A choice field has no per-field check; this catches an enum
          // value cast from an integer in C++.
          .Rule([](const MetricParams& p) {
            if (p.d_yaw != DYawTerm::kNone && p.d_yaw != DYawTerm::kSin)
              throw ParamError("d_yaw", "MetricParams: d_yaw (" +
                               std::to_string(static_cast<int>(p.d_yaw)) +
                               ") must be one of: none, sin");
          })
          .Build();
  return schema;
}

RotationErrorMetric::RotationErrorMetric(MetricId id,
                                         const MetricParams& params)
    : id_(id) {
  DeclareTimeIndependent();
  MetricName(id);  // Throws for an out-of-range id.
  DeclareParameters(params);
  R_WB_ = &DeclareRotationInputPort("R_WB");
  R_WD_ = &DeclareRotationInputPort("R_WD");
  DeclareVectorOutputPort<&RotationErrorMetric::CalcErrorB>("e_R_B", 3, PortDeps::All(),
                                                            {"x", "y", "z"});
}

std::string RotationErrorMetric::type_name() const {
  return MetricBlockTypeName(id_);
}

void RotationErrorMetric::CalcErrorB(const LeafContext& context,
                                     VectorOut e_R_B) const {
  const Eigen::Matrix3d R_WB = R_WB_->EvalRotation(context);
  const Eigen::Matrix3d R_WD = R_WD_->EvalRotation(context);
  Eigen::Map<Eigen::Vector3d>(e_R_B.data()) =
      EvalMetricPrevalidated(id_, R_WB, R_WD, context.params<MetricParams>().options());
}

std::string MetricBlockTypeName(MetricId id) {
  return "metric_" + std::string(MetricName(id));
}

std::vector<std::string> MetricBlockTypeNames() {
  std::vector<std::string> names;
  for (MetricId id : kAllMetricIds) names.push_back(MetricBlockTypeName(id));
  return names;
}

std::unique_ptr<RotationErrorMetric> MakeMetricBlock(
    std::string_view name_or_letter, const MetricParams& params) {
  MetricId id;
  try {
    id = MetricFromName(name_or_letter);
  } catch (const InputError&) {
    std::vector<std::string> valid;
    for (MetricId m : kAllMetricIds)
      valid.push_back(std::string(MetricLetter(m)) + " (" + std::string(MetricName(m)) + ")");
    throw InputError("MakeMetricBlock: unknown metric '" + std::string(name_or_letter) +
                     "'; valid names (case-insensitive, also as block type "
                     "metric_<name>) are: " +
                     JoinNames(valid));
  }
  return std::make_unique<RotationErrorMetric>(id, params);
}

}  // namespace roterr
