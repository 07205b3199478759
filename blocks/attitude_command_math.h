#pragma once

#include <Eigen/Core>

namespace roterr {

/// Desired attitude from a thrust direction and a yaw angle, ZYX
/// convention (docs/conventions.md, "Attitude command"):
///   y_c = (-sin psi, cos psi, 0), x_D = normalize(y_c x z_D),
///   y_D = z_D x x_D, R_WD = [x_D y_D z_D].
/// `z_D_W` must be a unit vector. When z_D is parallel to y_c (the cross
/// product vanishes: z_D horizontal and pointing along y_c), x_D is taken as
/// x_c = (cos psi, sin psi, 0), which is then perpendicular to z_D: the
/// body x axis keeps the commanded heading. Never returns NaN.
Eigen::Matrix3d DesiredAttitudeFromThrustAndYaw(const Eigen::Vector3d& z_D_W,
                                                double yaw_rad);

/// The thrust direction of a (mass-normalized) thrust vector f = a + g e3.
/// When |f| is below `min_norm` the direction is undefined; the current
/// body z axis `z_B_W` is returned, so a vanishing thrust command asks for no
/// tilt change. Inline: the attitude command calls it every control step.
inline Eigen::Vector3d ThrustDirection(const Eigen::Vector3d& f_W,
                                       const Eigen::Vector3d& z_B_W,
                                       double min_norm = 1e-9) {
  const double n = f_W.norm();
  if (!(n > min_norm)) return z_B_W;
  return f_W / n;
}

/// Desired body rate and angular acceleration (in the desired frame D) of
/// R_WD(t) defined by the flat outputs: mass-normalized thrust vector
/// f = a + g e3 with its derivatives j = f' (jerk) and s = f'' (snap), and
/// yaw with its derivatives. Computed by differentiating
/// R_WD(t) = DesiredAttitude(f(t), psi(t)) with central differences of the
/// flat outputs' second-order Taylor expansion (step `delta_s`), which is
/// exact to O(delta^2) (about 1e-8 rad/s with the default) and needs no
/// special cases where the closed-form expressions divide by |y_c x z|.
/// When j, s and the yaw rate and acceleration are all zero, both rates
/// are exactly zero.
struct DesiredRates {
  Eigen::Vector3d w_D;      ///< rad/s, desired frame
  Eigen::Vector3d alpha_D;  ///< rad/s^2, desired frame
};
DesiredRates DesiredRatesFromFlatOutputs(const Eigen::Vector3d& f_W,
                                         const Eigen::Vector3d& j_W,
                                         const Eigen::Vector3d& s_W,
                                         double yaw_rad, double yaw_rate_radps,
                                         double yaw_accel_radps2,
                                         double delta_s = 1e-4);

}  // namespace roterr
