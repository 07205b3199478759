#pragma once

/// @file
/// Rotational error metrics of Spitzer & Michael, "Rotational Error Metrics
/// for Quadrotor Control" (arXiv 2011.11909), as plain functions.
///
/// Conventions (docs/conventions.md):
/// - R_WB is the current attitude: it maps body-frame (B) vectors to the
///   world frame (W). R_WD is the desired attitude (desired body frame D).
/// - The rotation error is R_e = R_des^T R = R_WD^T R_WB = R_DB (eq. 2), with
///   angle rho_e in [0, pi] and unit axis n_e, so R_e = Rot(n_e, rho_e).
/// - Every metric returns e_R, a vector in the body frame B. For small errors
///   R_DB ~ I + [theta]x every metric gives e_R ~ theta, to be used in the
///   attitude law alpha_B = -K_R e_R - K_w w_B (eq. 1).
///
/// All functions take proper rotation matrices (orthonormal, det +1, up to
/// rounding) and do not check that. For every such input they return finite,
/// deterministic values and never throw: the configurations where an axis is
/// undefined (rho = 0, rho_e = pi, rho_tv = pi, rho_yaw = pi, tr R_e = -1)
/// resolve to the choices documented on each function. Only bad options
/// (a_yaw outside [0, 1], an out-of-range enum value) and unknown names throw
/// InputError.

#include <array>
#include <string_view>

#include <Eigen/Core>

#include "roterr/framework/errors.h"

namespace roterr {

// ---------------------------------------------------------------------------
// SO(3) helpers
// ---------------------------------------------------------------------------

/// Returns the skew-symmetric matrix [v]x, so that Hat(v) * u = v x u.
Eigen::Matrix3d Hat(const Eigen::Vector3d& v);

/// Inverse of Hat: returns (S(2,1), S(0,2), S(1,0)). S is expected to be
/// skew-symmetric; its other entries are not read.
Eigen::Vector3d Vee(const Eigen::Matrix3d& S);

/// Angle and axis of a rotation, R = Rot(axis, angle_rad).
struct AxisAngle {
  /// Rotation angle in [0, pi], radians.
  double angle_rad{0.0};
  /// Unit rotation axis.
  Eigen::Vector3d axis{Eigen::Vector3d::UnitX()};
};

/// Returns Rot(axis, angle_rad) by Rodrigues' formula. `axis` must be a unit
/// vector (it is not normalized); any finite angle is accepted.
Eigen::Matrix3d RotationFromAxisAngle(const Eigen::Vector3d& axis,
                                      double angle_rad);

/// Exponential map: the rotation by |rotation_vector| radians about
/// rotation_vector / |rotation_vector|. Returns I for the zero vector.
Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& rotation_vector);

/// Angle in [0, pi] and unit axis of the rotation R, accurate to rounding
/// everywhere, including near 0 and near pi (where the axis is taken from the
/// symmetric part of R instead of the vanishing skew part).
/// Choices where the axis is not unique:
/// - angle 0 (R = I): axis +x.
/// - angle pi: the axis is defined only up to sign; the sign that makes its
///   largest-magnitude component positive is returned (ties: lowest index).
AxisAngle AxisAngleFromRotation(const Eigen::Matrix3d& R);

/// Logarithm map: the rotation vector angle * axis of R, with the angle in
/// [0, pi] and the choices of AxisAngleFromRotation at angle pi.
Eigen::Vector3d LogSO3(const Eigen::Matrix3d& R);

/// Wraps an angle to (-pi, pi], radians. pi and -pi both map to pi.
double WrapToPi(double angle_rad);

/// Rotation F(psi, theta, phi) = Rz(psi) Ry(theta) Rx(phi) of eq. (21), from
/// roll_pitch_yaw_rad = (phi, theta, psi) in radians.
Eigen::Matrix3d RotationFromEulerZYX(const Eigen::Vector3d& roll_pitch_yaw_rad);

/// Inverse of eq. (21): (roll phi, pitch theta, yaw psi) in radians, with
/// phi, psi in (-pi, pi] and theta in [-pi/2, pi/2].
/// At gimbal lock (cos theta < 1e-9) only phi - psi (theta = pi/2) or
/// phi + psi (theta = -pi/2) is defined; psi = 0 is returned and phi carries
/// the whole angle.
Eigen::Vector3d EulerZYXFromRotation(const Eigen::Matrix3d& R);

/// The rotation error R_e = R_WD^T R_WB = R_DB of eq. (2).
Eigen::Matrix3d ErrorRotation(const Eigen::Matrix3d& R_WB,
                              const Eigen::Matrix3d& R_WD);

// ---------------------------------------------------------------------------
// Thrust-vector / yaw decomposition, eqs. (4)-(7)
// ---------------------------------------------------------------------------

/// Split of the rotation error R_e = R_DB into a tilt (thrust-vector) part and
/// a yaw remainder about the body z axis: R_e = R_yaw * R_tv.
/// All vectors are in the body frame B.
struct TiltYawDecomposition {
  /// Angle between the current and the desired body z axes, in [0, pi] (eq. 4).
  double rho_tv{0.0};
  /// Unit tilt axis normalize(z_des_B x e3) (eqs. 5-6); n_tv.z() == 0 exactly.
  /// Where z_des_B is parallel to e3 (rho_tv = 0 or pi) the cross product
  /// vanishes and +x (the body x axis) is returned.
  Eigen::Vector3d n_tv{Eigen::Vector3d::UnitX()};
  /// Rot(n_tv, rho_tv): turns z_des_B onto e3.
  Eigen::Matrix3d R_tv{Eigen::Matrix3d::Identity()};
  /// Yaw remainder R_e R_tv^T (eq. 7), a rotation about the body z axis.
  Eigen::Matrix3d R_yaw{Eigen::Matrix3d::Identity()};
  /// Angle of R_yaw, in [0, pi].
  double rho_yaw{0.0};
  /// Axis of R_yaw, +e3 or -e3. +e3 where the sign is undefined
  /// (rho_yaw = 0 or pi).
  Eigen::Vector3d n_yaw{Eigen::Vector3d::UnitZ()};
};

/// Decomposes the rotation error R_e = R_DB (eqs. 4-7). See
/// TiltYawDecomposition for the choices made where an axis is undefined.
TiltYawDecomposition Decompose(const Eigen::Matrix3d& R_e);

/// Tilt angle rho_tv of R_e, radians in [0, pi] (eq. 4).
double rho_tv(const Eigen::Matrix3d& R_e);
/// Unit tilt axis n_tv of R_e in the body frame (eqs. 5-6).
Eigen::Vector3d n_tv(const Eigen::Matrix3d& R_e);
/// Tilt rotation R_tv = Rot(n_tv, rho_tv) of R_e.
Eigen::Matrix3d R_tv(const Eigen::Matrix3d& R_e);
/// Yaw remainder R_yaw = R_e R_tv^T (eq. 7).
Eigen::Matrix3d R_yaw(const Eigen::Matrix3d& R_e);
/// Yaw angle rho_yaw of R_e, radians in [0, pi].
double rho_yaw(const Eigen::Matrix3d& R_e);
/// Yaw axis n_yaw of R_e, +e3 or -e3.
Eigen::Vector3d n_yaw(const Eigen::Matrix3d& R_e);

// ---------------------------------------------------------------------------
// The metrics of Table I
// ---------------------------------------------------------------------------

/// Identifies one metric of Table I.
enum class MetricId { kA, kB, kC, kD, kE, kF, kG, kZYX };

/// Every MetricId, in Table I order.
inline constexpr std::array<MetricId, 8> kAllMetricIds = {
    MetricId::kA, MetricId::kB, MetricId::kC, MetricId::kD,
    MetricId::kE, MetricId::kF, MetricId::kG, MetricId::kZYX};

/// Yaw term of metric D. Eq. (17) has none (kNone); kSin adds
/// sin(rho_yaw) n_yaw, the sin row of Table I's decomposed column, so that a
/// D controller still regulates yaw.
enum class DYawTerm { kNone, kSin };

/// Options of the metrics that have parameters.
struct MetricOptions {
  /// Weight of the full rotation in metric F (eq. 19), in [0, 1]:
  /// 1 gives metric C, 0 gives tilt only.
  double a_yaw = 0.5;
  /// Yaw term of metric D.
  DYawTerm d_yaw = DYawTerm::kSin;

  /// Throws InputError naming the field and its value, e.g.
  /// "MetricOptions: a_yaw (1.5) must be in [0, 1]".
  void Validate() const;
};

/// A: 1/2 (R_e - R_e^T)^vee = sin(rho_e) n_e (eq. 8). Zero at rho_e = pi.
Eigen::Vector3d MetricA(const Eigen::Matrix3d& R_WB,
                        const Eigen::Matrix3d& R_WD);

/// B: 2 sin(rho_e / 2) n_e (eqs. 9-10), computed as 2 sign(q.w) q.vec of the
/// error quaternion q = quat(R_e), with sign(0) = +1. This has no division,
/// so tr R_e = -1 (rho_e = pi, where eq. 9 divides by zero) gives 2 n_e with
/// the sign of n_e picked by the matrix-to-quaternion conversion.
Eigen::Vector3d MetricB(const Eigen::Matrix3d& R_WB,
                        const Eigen::Matrix3d& R_WD);

/// C: the rotation vector rho_e n_e = LogSO3(R_e) (eq. 11). At rho_e = pi the
/// axis sign is that of AxisAngleFromRotation.
Eigen::Vector3d MetricC(const Eigen::Matrix3d& R_WB,
                        const Eigen::Matrix3d& R_WD);

/// D: sin(rho_tv) n_tv for rho_tv <= pi/2, else n_tv (magnitude 1) (eq. 17),
/// plus sin(rho_yaw) n_yaw when d_yaw is kSin. At rho_tv = pi, n_tv is +x.
/// Throws InputError for an out-of-range d_yaw.
Eigen::Vector3d MetricD(const Eigen::Matrix3d& R_WB,
                        const Eigen::Matrix3d& R_WD,
                        DYawTerm d_yaw = DYawTerm::kSin);

/// E: 2 sin(rho_tv / 2) n_tv + 2 sin(rho_yaw / 2) n_yaw (eq. 18).
Eigen::Vector3d MetricE(const Eigen::Matrix3d& R_WB,
                        const Eigen::Matrix3d& R_WD);

/// F: a_yaw rho_e n_e + (1 - a_yaw) rho_tv n_tv (eq. 19).
/// Throws InputError unless a_yaw is in [0, 1].
Eigen::Vector3d MetricF(const Eigen::Matrix3d& R_WB,
                        const Eigen::Matrix3d& R_WD, double a_yaw = 0.5);

/// G: rho_tv n_tv + rho_yaw n_yaw (eq. 20).
Eigen::Vector3d MetricG(const Eigen::Matrix3d& R_WB,
                        const Eigen::Matrix3d& R_WD);

/// ZYX: (wrap(phi - phi_des), wrap(theta - theta_des), wrap(psi - psi_des))
/// with the Euler angles of eq. (21) and wrap to (-pi, pi] (eq. 22). Unlike
/// the others this is not a body-frame rotation vector: it matches theta to
/// first order only when R_WD has no tilt.
Eigen::Vector3d MetricZYX(const Eigen::Matrix3d& R_WB,
                          const Eigen::Matrix3d& R_WD);

/// Evaluates metric `id` with `options`. Throws InputError for
/// invalid options (see MetricOptions::Validate) or an out-of-range id.
Eigen::Vector3d EvalMetric(MetricId id, const Eigen::Matrix3d& R_WB,
                           const Eigen::Matrix3d& R_WD,
                           const MetricOptions& options = MetricOptions{});

/// EvalMetric for options that are already known to be valid (a metric
/// block's parameters are validated when they are set): no check per call,
/// for the control loop. Invalid options give unspecified results.
Eigen::Vector3d EvalMetricPrevalidated(MetricId id, const Eigen::Matrix3d& R_WB,
                                       const Eigen::Matrix3d& R_WD,
                                       const MetricOptions& options);

/// Looks a metric up by its Table I letter ("A".."G", "ZYX"), its
/// descriptive name or its block type name (metric_<name>),
/// case-insensitively:
///   A so3_sin, B quat_half_angle, C rotation_vector, D tilt_prioritized_sin,
///   E decomposed_half_angle, F mixed_angle, G decomposed_angle,
///   ZYX euler_zyx.
/// Throws InputError listing the valid names for an unknown name.
MetricId MetricFromName(std::string_view name);

/// How far from a rotation a matrix may be: every entry of R^T R - I
/// within this (1e-6).
inline constexpr double kRotationTolerance = 1e-6;

/// "" when R is a rotation matrix (finite, orthonormal to
/// kRotationTolerance, determinant > 0), else what is wrong, for messages:
/// "not orthonormal: the largest |entry| of R^T R - I is 0.2 (tolerance
/// 1e-6)". The one check of the project for rotations given by users.
/// `symbol` names the matrix in the message (R_des^T R_des - I).
std::string RotationProblem(const Eigen::Matrix3d& R, std::string_view symbol = "R");

/// Table I letter of `id`: "A".."G" or "ZYX". Throws InputError
/// for an out-of-range id.
std::string_view MetricLetter(MetricId id);

/// Descriptive name of `id` (see MetricFromName). Throws
/// InputError for an out-of-range id.
std::string_view MetricName(MetricId id);

}  // namespace roterr
