#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "roterr/blocks/rotation_metrics.h"
#include "roterr/framework/leaf_system.h"

namespace roterr {

/// Parameters of the rotation-error metric blocks. Every metric block has
/// both fields so that all metric blocks are set up alike; each field is
/// read only by the metric named in its comment and ignored by the others.
struct MetricParams {
  /// Weight of the full rotation in metric F (eq. 19), in [0, 1]; 1 gives
  /// metric C, 0 tilt only. Dimensionless. Used by F only.
  double a_yaw = 0.5;
  /// Yaw term of metric D: "none" (exactly eq. 17) or "sin"
  /// (+ sin(rho_yaw) n_yaw). Used by D only.
  DYawTerm d_yaw = DYawTerm::kSin;

  /// The fields' names, documentation, defaults and checks.
  static const ParamSchema& Schema();
  /// Throws InputError naming the field and the value, e.g.
  /// "MetricParams: a_yaw (1.5) must be in [0, 1]".
  void Validate() const { Schema().Validate(this); }
  /// The same values as the plain functions' options.
  MetricOptions options() const { return MetricOptions{a_yaw, d_yaw}; }
};

/// One metric of Table I as a block: the attitude error e_R of the current
/// attitude R_WB against the desired attitude R_WD, in the body frame.
///
///     R_WB (rotation) --+
///                       +--> [metric_<name>] --> e_R_B (vector(3): x, y, z)
///     R_WD (rotation) --+
///
/// The output depends directly on both inputs (no state). It equals
/// EvalMetric(metric_id(), R_WB, R_WD, params.options()) for the parameters
/// in the context. The inputs are taken to be rotations and are not checked
/// (see rotation_metrics.h for the singular cases).
class RotationErrorMetric final : public LeafSystem {
 public:
  /// Throws InputError for invalid `params` or an out-of-range `id`.
  explicit RotationErrorMetric(MetricId id,
                               const MetricParams& params = MetricParams{});

  /// The registered name, MetricBlockTypeName(metric_id()), e.g.
  /// "metric_so3_sin".
  std::string type_name() const override;
  MetricId metric_id() const { return id_; }

  /// Current attitude, body to world.
  const InputPort& R_WB_input() const { return *R_WB_; }
  /// Desired attitude, desired body frame to world.
  const InputPort& R_WD_input() const { return *R_WD_; }
  /// Attitude error in the body frame.
  const OutputPort& e_R_B_output() const { return get_output_port(0); }

 private:
  void CalcErrorB(const LeafContext& context, VectorOut e_R_B) const;

  MetricId id_;
  const InputPort* R_WB_ = nullptr;
  const InputPort* R_WD_ = nullptr;
};

/// The registered block type of metric `id`: "metric_" + MetricName(id),
/// e.g. "metric_so3_sin" for A. Throws InputError for an out-of-range id.
std::string MetricBlockTypeName(MetricId id);

/// The registered block types of all metrics, in Table I order.
std::vector<std::string> MetricBlockTypeNames();

/// Makes the block of the metric called `name_or_letter`, compared
/// case-insensitively with the Table I letter ("A", "ZYX"), the descriptive
/// name ("so3_sin") and the block type name ("metric_so3_sin"). Throws
/// InputError listing the valid names for an unknown name, or for invalid
/// `params`.
std::unique_ptr<RotationErrorMetric> MakeMetricBlock(
    std::string_view name_or_letter,
    const MetricParams& params = MetricParams{});

}  // namespace roterr
