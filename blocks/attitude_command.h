#pragma once

#include "roterr/framework/leaf_system.h"

namespace roterr {

enum class ThrustMode {
  kProjectZ,  ///< u = f . z_B, projected on the current body z (default)
  kNorm,      ///< u = |f|
};

struct AttitudeCommandParams {
  double mass_kg = 0.665;
  double gravity_mps2 = 9.81;
  ThrustMode thrust_mode = ThrustMode::kProjectZ;
  /// Total thrust limits; the authors' simulator clips to [0, 200] N.
  double thrust_min_N = 0.0;
  double thrust_max_N = 200.0;
  /// Compute w_des and alpha_des from the reference's jerk, snap and yaw
  /// derivatives (tracking). Off: both are zero (the paper's regulation).
  bool tracking_feedforward = true;

  static const ParamSchema& Schema();
  void Validate() const { Schema().Validate(this); }
};

/// Reference conversion (docs/conventions.md, cascade step 2): thrust vector
/// f = a_des + g e3, thrust u = f . z_B (or |f|), z_D = f / |f|, R_WD from
/// z_D and the desired yaw (ZYX); desired body rate and angular
/// acceleration from the reference's jerk and snap (tracking).
///
///     a_des_W, R_WB, yaw_des (yaw, rate, accel), j_ref_W, s_ref_W, a_ref_W
///         -> [AttitudeCommand] -> R_WD, thrust_N, w_des_B, alpha_des_B
///
/// When |f| vanishes z_D is the current body z (no tilt is commanded); when
/// z_D is parallel to the yaw direction the heading axis is used (see
/// DesiredAttitudeFromThrustAndYaw). No NaN for any finite input.
/// w_des_B and alpha_des_B are expressed in the current body frame:
/// R_WB^T R_WD times the desired-frame values.
class AttitudeCommand final : public LeafSystem {
 public:
  explicit AttitudeCommand(const AttitudeCommandParams& params = {});
  std::string type_name() const override { return "AttitudeCommand"; }

  const InputPort& a_des_input() const { return *a_des_; }
  const InputPort& attitude_input() const { return *R_WB_; }
  const InputPort& yaw_input() const { return *yaw_; }
  const InputPort& jerk_input() const { return *j_; }
  const InputPort& snap_input() const { return *s_; }
  const InputPort& a_ref_input() const { return *a_ref_; }
  const OutputPort& R_WD_output() const { return get_output_port(0); }
  const OutputPort& thrust_output() const { return get_output_port(1); }
  const OutputPort& w_des_output() const { return get_output_port(2); }
  const OutputPort& alpha_des_output() const { return get_output_port(3); }

 private:
  // The cache entry all four outputs view in place: R_WD (9, column-
  // major), w_des_B and alpha_des_B (3 each), then the thrust (1),
  // computed once per context change.
  void CalcCommand(const LeafContext& c, VectorOut command) const;
  const InputPort *a_des_, *R_WB_, *yaw_, *j_, *s_, *a_ref_;
};

}  // namespace roterr
