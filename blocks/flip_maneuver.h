#pragma once

// A flip: an attitude-level manoeuvre that takes over the attitude
// command's outputs for its duration and hands back to position control.

#include <Eigen/Core>

#include "roterr/framework/leaf_system.h"

namespace roterr {

enum class FlipAxis { kRoll, kPitch };

struct FlipManeuverParams {
  /// When the turn starts and how long it takes.
  double t_start_s = 0.0;
  double duration_s = 0.7;  // feasible as a roll and as a pitch on the default vehicle
  FlipAxis axis = FlipAxis::kRoll;
  /// Whole turns (1: one full flip; negative: the other way).
  double turns = 1.0;
  /// The collective thrust during the turn, as a share of the weight:
  /// m g (inverted + (1 - inverted) (1 + cos phi) / 2), so the weight when
  /// level and inverted_thrust_fraction of it upside down.
  double inverted_thrust_fraction = 0.1;
  /// Command the turn's body rate and acceleration too; off, only the
  /// attitude (the controller then chases it, with errors of tens of
  /// degrees, where the metrics differ).
  bool feedforward = true;
  /// The vehicle (from the diagram's vehicle section): the feasibility
  /// check compares the turn's largest angular acceleration with what the
  /// rotors give.
  double mass_kg = 0.665;
  double gravity_mps2 = 9.81;
  Eigen::Matrix3d inertia_kgm2 = Eigen::Vector3d(0.005, 0.007, 0.006).asDiagonal();
  double arm_length_m = 0.153;
  double arm_angle_rad = 0.88;
  double rotor_thrust_max_N = 4.0;

  /// The turn angle's largest acceleration, 10 / sqrt(3) * 2 pi turns /
  /// duration^2 (the quintic profile's, at tau = 1/2 -+ 1/(2 sqrt 3)), in
  /// rad/s^2.
  double PeakAngularAccel() const;
  /// The largest torque about the turn's axis the rotors can give at that
  /// moment: the lever (L sin a for roll, L cos a for pitch, a the arm
  /// angle from body x) times the most two rotors can differ from the
  /// other two while the four sum to the commanded collective S, which is
  /// min(S, 4 T_max - S) (each rotor within [0, T_max]).
  double AvailableTorque() const;
  static const ParamSchema& Schema();
  void Validate() const { Schema().Validate(this); }
};

/// Outside [t_start, t_start + duration] the attitude command's outputs
/// pass through unchanged; inside, the commanded attitude turns about the
/// body x (roll) or y (pitch) axis of the heading frame by
/// phi(t) = 2 pi turns s(tau), s = 10 tau^3 - 15 tau^4 + 6 tau^5 (rate and
/// acceleration zero at both ends), tau = (t - t_start) / duration:
///
///   R_WD = Rz(yaw) R_axis(phi), w_des_D = phi' e_axis, alpha_des_D = phi'' e_axis,
///
/// expressed in the current body frame as the attitude command's are, and
/// the thrust follows the profile above.
///
///     R_WD_in, thrust_in_N, w_des_in_B, alpha_des_in_B, R_WB, yaw_des
///         -> [FlipManeuver] -> R_WD, thrust_N, w_des_B, alpha_des_B
class FlipManeuver final : public LeafSystem {
 public:
  explicit FlipManeuver(const FlipManeuverParams& params = {});
  std::string type_name() const override { return "FlipManeuver"; }

 private:
  void CalcCommand(const LeafContext& c, VectorOut command) const;
  const InputPort *R_in_, *thrust_in_, *w_in_, *alpha_in_, *R_WB_, *yaw_;
};

}  // namespace roterr
