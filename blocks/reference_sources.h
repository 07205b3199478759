#pragma once

#include <vector>

#include "roterr/framework/leaf_system.h"

namespace roterr {

/// The unit of a yaw reference port (yaw_des: yaw, its rate and its
/// acceleration), as the reference sources give it and AttitudeCommand
/// takes it.
inline constexpr const char* kYawDesUnit = "yaw rad, rate rad/s, accel rad/s^2";

}  // namespace roterr

namespace roterr {

/// A reference for the cascade at one instant: position and its first four
/// derivatives, yaw and its first two.
struct FlatReference {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d j_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d s_W = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  double yaw_rate_radps = 0.0;
  double yaw_accel_radps2 = 0.0;
};

/// The ports every reference source has (all depend on time only):
///
///     [ReferenceSource] -> p_des_W, v_des_W, a_ref_W, j_ref_W, s_ref_W,
///                          yaw_des (yaw, rate, accel)
class ReferenceSource : public LeafSystem {
 public:
  /// The reference at time t.
  virtual FlatReference Evaluate(double t) const = 0;

  const OutputPort& p_des_output() const { return get_output_port(0); }
  const OutputPort& v_des_output() const { return get_output_port(1); }
  const OutputPort& a_ref_output() const { return get_output_port(2); }
  const OutputPort& j_ref_output() const { return get_output_port(3); }
  const OutputPort& s_ref_output() const { return get_output_port(4); }
  const OutputPort& yaw_output() const { return get_output_port(5); }

 protected:
  ReferenceSource();

 private:
  // Evaluate(t) once per time, shared by the six outputs: p, v, a, j, s,
  // then yaw, rate, accel (18 numbers).
  void CalcFlat(const LeafContext& c, VectorOut flat) const;
  void CalcP(const LeafContext& c, VectorOut y) const;
  void CalcV(const LeafContext& c, VectorOut y) const;
  void CalcA(const LeafContext& c, VectorOut y) const;
  void CalcJ(const LeafContext& c, VectorOut y) const;
  void CalcS(const LeafContext& c, VectorOut y) const;
  void CalcYaw(const LeafContext& c, VectorOut y) const;
  int flat_ = -1;
};

/// A constant position and yaw.
class SetpointReference final : public ReferenceSource {
 public:
  SetpointReference(const Eigen::Vector3d& p_W, double yaw_rad);
  std::string type_name() const override { return "SetpointReference"; }
  FlatReference Evaluate(double t) const override;

 private:
  FlatReference ref_;
};

/// One position and yaw before t_step, another from t_step on.
class StepReference final : public ReferenceSource {
 public:
  StepReference(const Eigen::Vector3d& p_before_W, double yaw_before_rad,
                const Eigen::Vector3d& p_after_W, double yaw_after_rad,
                double t_step_s);
  std::string type_name() const override { return "StepReference"; }
  FlatReference Evaluate(double t) const override;

 private:
  FlatReference before_, after_;
  double t_step_s_;
};

/// A smooth trajectory through waypoints: on each segment a minimum-jerk
/// (quintic) polynomial in each axis and in yaw, starting and ending with
/// zero velocity and acceleration. Before the first time it holds the first
/// waypoint; after the last, the last.
class MinimumJerkTrajectory final : public ReferenceSource {
 public:
  /// `times_s` strictly increasing, one per waypoint (at least two).
  MinimumJerkTrajectory(std::vector<double> times_s,
                        std::vector<Eigen::Vector3d> positions_W,
                        std::vector<double> yaws_rad);
  std::string type_name() const override { return "MinimumJerkTrajectory"; }
  FlatReference Evaluate(double t) const override;

 private:
  std::vector<double> times_;
  std::vector<Eigen::Vector3d> positions_;
  std::vector<double> yaws_;
};

}  // namespace roterr
