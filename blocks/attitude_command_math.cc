#include "roterr/blocks/attitude_command_math.h"

#include <cmath>

#include <Eigen/Geometry>

#include "roterr/blocks/rotation_metrics.h"

namespace roterr {

Eigen::Matrix3d DesiredAttitudeFromThrustAndYaw(const Eigen::Vector3d& z_D_W,
                                                double yaw_rad) {
  const Eigen::Vector3d y_c(-std::sin(yaw_rad), std::cos(yaw_rad), 0.0);
  Eigen::Vector3d x_D = y_c.cross(z_D_W);
  const double n = x_D.norm();
  if (n > 1e-9) {
    x_D /= n;
  } else {
    // z_D is parallel to y_c: x_c is perpendicular to both.
    x_D = Eigen::Vector3d(std::cos(yaw_rad), std::sin(yaw_rad), 0.0);
    x_D = (x_D - x_D.dot(z_D_W) * z_D_W).normalized();
  }
  const Eigen::Vector3d y_D = z_D_W.cross(x_D);
  Eigen::Matrix3d R_WD;
  R_WD.col(0) = x_D;
  R_WD.col(1) = y_D;
  R_WD.col(2) = z_D_W;
  return R_WD;
}

DesiredRates DesiredRatesFromFlatOutputs(const Eigen::Vector3d& f_W,
                                         const Eigen::Vector3d& j_W,
                                         const Eigen::Vector3d& s_W,
                                         double yaw_rad, double yaw_rate_radps,
                                         double yaw_accel_radps2,
                                         double delta_s) {
  // A reference at rest in thrust and yaw (a set point) has R_WD(t)
  // constant: its rates are zero exactly, not the difference quotients'
  // round-off (about 1e-10 rad/s^2 in alpha).
  if (j_W.isZero(0) && s_W.isZero(0) && yaw_rate_radps == 0 && yaw_accel_radps2 == 0)
    return DesiredRates{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  auto attitude_at = [&](double dt) {
    const Eigen::Vector3d f = f_W + j_W * dt + 0.5 * s_W * dt * dt;
    const double psi =
        yaw_rad + yaw_rate_radps * dt + 0.5 * yaw_accel_radps2 * dt * dt;
    const double n = f.norm();
    const Eigen::Vector3d z = n > 1e-9 ? Eigen::Vector3d(f / n)
                                       : Eigen::Vector3d::UnitZ();
    return DesiredAttitudeFromThrustAndYaw(z, psi);
  };
  const double h = delta_s;
  const Eigen::Matrix3d R0 = attitude_at(0.0);
  const Eigen::Matrix3d Rp = attitude_at(h);
  const Eigen::Matrix3d Rm = attitude_at(-h);
  // R(t + h) = R(t) Exp(phi(h)), phi(h) = w h + alpha h^2 / 2 + O(h^3):
  // the central difference of phi gives w, the second difference alpha.
  const Eigen::Vector3d phi_p = LogSO3(R0.transpose() * Rp);
  const Eigen::Vector3d phi_m = LogSO3(R0.transpose() * Rm);
  DesiredRates r;
  r.w_D = (phi_p - phi_m) / (2 * h);
  r.alpha_D = (phi_p + phi_m) / (h * h);
  return r;
}

}  // namespace roterr
