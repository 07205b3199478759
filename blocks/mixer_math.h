#pragma once

#include <Eigen/Core>

namespace roterr {

/// How a mixer turns a commanded wrench into rotor thrusts.
struct MixerParams {
  enum class Mode {
    /// Exact inverse of the allocation; thrusts may leave the limits and be
    /// negative.
    kIdeal,
    /// MixSaturated(): every rotor stays in [min, max]; roll/pitch torque
    /// has priority over total thrust, which has priority over yaw torque.
    kSaturated,
  };

  /// Throws InputError naming the field and value if a limit is
  /// not finite or rotor_thrust_min_N > rotor_thrust_max_N.
  void Validate() const;

  Mode mode = Mode::kSaturated;
  double rotor_thrust_min_N = 0.0;
  double rotor_thrust_max_N = 4.0;
};

/// What MixSaturated() kept of the command, for logging and tests.
struct MixSaturationInfo {
  /// Fraction in [0, 1] of the commanded (tau_x, tau_y) kept; the direction
  /// of the roll/pitch torque is always preserved.
  double roll_pitch_scale = 1.0;
  /// Fraction in [0, 1] of the commanded tau_z kept.
  double yaw_scale = 1.0;
  /// Total thrust (N) of the returned rotor thrusts.
  double thrust_N = 0.0;
};

/// Rotor thrusts (N) giving exactly [thrust_N; torque_Nm_B], where A_inv is
/// the inverse of AllocationMatrix(). No limits: thrusts may be negative.
Eigen::Vector4d MixIdeal(const Eigen::Matrix4d& A_inv, double thrust_N,
                         const Eigen::Vector3d& torque_Nm_B);

/// Rotor thrusts (N), each in [rotor_thrust_min_N, rotor_thrust_max_N],
/// chosen by strict priority, as flight stacks do: the tilt (roll/pitch)
/// torque matters most for staying upright, yaw the least.
///
/// Writing the ideal mix as T = b F + P tau_xy + y tau_z (columns of A_inv),
/// the algorithm solves three one-dimensional problems in turn:
/// 1. Roll/pitch: the largest k_rp in [0, 1] such that some total thrust F
///    fits k_rp P tau_xy inside the limits (a closed form over rotor pairs;
///    k_rp < 1 only when the torque alone spreads the rotors wider than
///    max - min). tau_xy is scaled, never rotated.
/// 2. Thrust: F = the commanded thrust clamped into the interval of totals
///    that keep k_rp P tau_xy inside the limits.
/// 3. Yaw: the largest k_yaw in [0, 1] such that adding k_yaw y tau_z keeps
///    every rotor inside the limits, with F and k_rp fixed. Thrust is never
///    traded for yaw.
/// When the command is feasible, the result equals MixIdeal() to round-off.
/// The result is finally clamped to the limits to remove round-off.
///
/// Requires every entry of A_inv's first column to be > 0 (a uniform thrust
/// shift raises every rotor; true when the centre of mass lies inside the
/// rotor polygon) and min <= max; throws InputError otherwise.
/// NaN inputs give NaN thrusts. info, if given, receives what was kept.
Eigen::Vector4d MixSaturated(const Eigen::Matrix4d& A_inv, double thrust_N,
                             const Eigen::Vector3d& torque_Nm_B,
                             double rotor_thrust_min_N,
                             double rotor_thrust_max_N,
                             MixSaturationInfo* info = nullptr);

/// MixIdeal() or MixSaturated() as params.mode says. params is not
/// validated here (call Validate() once when configuring).
Eigen::Vector4d Mix(const MixerParams& params, const Eigen::Matrix4d& A_inv,
                    double thrust_N, const Eigen::Vector3d& torque_Nm_B,
                    MixSaturationInfo* info = nullptr);

/// The wrench [total thrust (N); torque in B (N m)] that the rotor thrusts
/// produce, where A is AllocationMatrix().
Eigen::Vector4d Wrench(const Eigen::Matrix4d& A,
                       const Eigen::Vector4d& rotor_thrusts_N);

}  // namespace roterr
