#pragma once

// Trajectories for tracking: a circle, the Lissajous family (figure-8),
// minimum-snap polynomials through waypoints, and a yaw spin. Each position
// source gives position and its derivatives up to snap, and yaw with its
// rate and acceleration, in closed form; the attitude command turns them
// into the desired attitude, body rate and angular acceleration (the
// flatness map). Every source has a time scale: the same path flown
// time_scale times as fast (time_scale 2 is twice the speed, four times the
// acceleration).

#include <vector>

#include <Eigen/Core>

#include "roterr/blocks/reference_sources.h"
#include "roterr/framework/parameters.h"

namespace roterr {

/// How a trajectory's yaw is given.
enum class HeadingMode {
  kFixed,    ///< yaw_rad throughout
  /// Along the horizontal velocity: atan2(vy, vx), its rate and
  /// acceleration. Where the horizontal velocity vanishes the heading is
  /// undefined and yaw_rad is used, so a path that stops or turns back
  /// (a line flown back and forth) jumps there; give such paths a fixed or
  /// turning heading.
  kTangent,
  kTurning,  ///< yaw_rad + 2 pi t / heading_period_s (a negative period turns clockwise)
};

/// A horizontal circle: p = centre + radius (cos th, sin th, 0) with
/// th = phase + 2 pi time_scale t / period (clockwise: minus).
struct CircleTrajectoryParams {
  Eigen::Vector3d centre_W = Eigen::Vector3d(0, 0, 1);
  double radius_m = 1.0;
  double period_s = 10.0;
  double phase_rad = 0.0;
  bool clockwise = false;
  HeadingMode heading = HeadingMode::kFixed;
  double yaw_rad = 0.0;
  double heading_period_s = 40.0;
  double time_scale = 1.0;

  static const ParamSchema& Schema();
  void Validate() const { Schema().Validate(this); }
};

/// p_i = centre_i + amplitude_i sin(2 pi frequency_i time_scale t + phase_i)
/// per axis. The default is a figure-8 in the x-y plane at 1 m height, 10 s
/// per loop.
struct LissajousTrajectoryParams {
  Eigen::Vector3d centre_W = Eigen::Vector3d(0, 0, 1);
  Eigen::Vector3d amplitudes_m = Eigen::Vector3d(1.0, 0.5, 0.0);
  Eigen::Vector3d frequencies_hz = Eigen::Vector3d(0.1, 0.2, 0.0);
  Eigen::Vector3d phases_rad = Eigen::Vector3d::Zero();
  HeadingMode heading = HeadingMode::kFixed;
  double yaw_rad = 0.0;
  double heading_period_s = 40.0;
  double time_scale = 1.0;

  static const ParamSchema& Schema();
  void Validate() const { Schema().Validate(this); }
};

/// What a minimum-snap trajectory asks of its interior waypoints.
enum class InteriorWaypoints {
  kFree,  ///< derivatives free: one spline continuous up to the 6th derivative
  kRest,  ///< at rest at each (velocity, acceleration and jerk zero)
};

/// Waypoint positions given flat (x0, y0, z0, x1, ...), as vectors; a
/// trailing partial triple is left out (the params' rules refuse it).
std::vector<Eigen::Vector3d> WaypointPositions(const Eigen::VectorXd& flat);

/// Minimum-snap piecewise polynomials (degree 7 per segment) through
/// waypoints at given times, at rest at the first and last waypoint; or,
/// `closed`, a loop flown again and again (the last waypoint is the first,
/// and the spline is continuous up to the 6th derivative across the join).
struct PolynomialTrajectoryParams {
  Eigen::VectorXd times_s = Eigen::Vector2d(0.0, 2.0);
  /// Flat: x0, y0, z0, x1, y1, z1, ...
  Eigen::VectorXd positions_W = (Eigen::VectorXd(6) << 0, 0, 1, 1, 0, 1).finished();
  Eigen::VectorXd yaws_rad = Eigen::VectorXd::Zero(2);
  InteriorWaypoints interior = InteriorWaypoints::kFree;
  bool closed = false;
  double time_scale = 1.0;

  std::vector<Eigen::Vector3d> positions() const;
  static const ParamSchema& Schema();
  void Validate() const { Schema().Validate(this); }
};

/// A yaw reference on its own: yaw_rad at t = 0, the rate ramping linearly
/// from zero to rate_radps over ramp_s (0: at once), then constant.
struct YawSpinParams {
  double yaw_rad = 0.0;
  double rate_radps = 2 * 3.14159265358979323846;  // 1 rev/s
  double ramp_s = 1.0;
  double time_scale = 1.0;

  static const ParamSchema& Schema();
  void Validate() const { Schema().Validate(this); }
};

/// One scalar as a piecewise polynomial of degree 7, each segment in its
/// normalized time s = (t - knot_i) / (knot_{i+1} - knot_i).
struct PiecewisePolynomial {
  std::vector<double> knots;
  std::vector<Eigen::Matrix<double, 8, 1>> coefficients;  ///< c_0 + c_1 s + ... + c_7 s^7
  /// A loop: t is taken modulo the last knot minus the first.
  bool periodic = false;
  /// Value and derivatives in t up to the 4th (snap) at t; before the first
  /// knot the first value, after the last the last, derivatives zero
  /// (unless periodic).
  Eigen::Matrix<double, 5, 1> Evaluate(double t) const;
  /// The m-th derivative in t (m <= 7) at the start (`at_end` false) or
  /// end of segment i: for continuity checks.
  double SegmentDerivative(size_t i, int m, bool at_end) const;
};

/// The minimum-snap spline through (times[i], values[i]) at rest (first,
/// second and third derivative zero) at both ends; interior waypoints as
/// `interior` says. Solved as one sparse linear system (Eigen's SparseLU).
/// `times` strictly increasing, at least two. `periodic`: instead of the
/// rest at the ends, derivatives 1 to 6 join the last segment's end to the
/// first's start (values.back() must equal values.front(); interior must
/// be kFree).
PiecewisePolynomial MinimumSnap(const std::vector<double>& times,
                                const std::vector<double>& values, InteriorWaypoints interior,
                                bool periodic = false);

/// Yaw and its rate and acceleration for a heading mode, from the
/// horizontal velocity, acceleration and jerk (for kTangent) at scaled time
/// `t`.
Eigen::Vector3d HeadingYaw(HeadingMode mode, double yaw_rad, double heading_period_s,
                           double time_scale, double t, const Eigen::Vector3d& v_W,
                           const Eigen::Vector3d& a_W, const Eigen::Vector3d& j_W);

class CircleTrajectory final : public ReferenceSource {
 public:
  explicit CircleTrajectory(const CircleTrajectoryParams& params = {});
  std::string type_name() const override { return "CircleTrajectory"; }
  FlatReference Evaluate(double t) const override;

 private:
  CircleTrajectoryParams p_;
};

class LissajousTrajectory final : public ReferenceSource {
 public:
  explicit LissajousTrajectory(const LissajousTrajectoryParams& params = {});
  std::string type_name() const override { return "LissajousTrajectory"; }
  FlatReference Evaluate(double t) const override;

 private:
  LissajousTrajectoryParams p_;
};

class PolynomialTrajectory final : public ReferenceSource {
 public:
  explicit PolynomialTrajectory(const PolynomialTrajectoryParams& params = {});
  std::string type_name() const override { return "PolynomialTrajectory"; }
  FlatReference Evaluate(double t) const override;

 private:
  double time_scale_;
  PiecewisePolynomial axes_[3], yaw_;
};

/// A yaw source to pair with any position source:
///
///     [YawSpin] -> yaw_des (yaw, rate, accel)
class YawSpin final : public LeafSystem {
 public:
  explicit YawSpin(const YawSpinParams& params = {});
  std::string type_name() const override { return "YawSpin"; }
  /// yaw, rate and acceleration at t.
  Eigen::Vector3d Evaluate(double t) const;
  const OutputPort& yaw_output() const { return get_output_port(0); }

 private:
  void CalcYaw(const LeafContext& c, VectorOut y) const;
  YawSpinParams p_;
};

}  // namespace roterr
