#pragma once

#include <Eigen/Core>

#include "roterr/framework/parameters.h"

namespace roterr {

/// Physical parameters of an X-configuration quadrotor, in SI units.
///
/// Frames: W is the world frame (z up, gravity along -z); B is the body
/// frame, origin at the centre of mass, x forward, y left, z up along the
/// rotor axes.
///
/// Rotor numbering, seen from above (x forward on the page, y to the left):
///
///              front (+x)
///        0 (CW)  \   /  3 (CCW)
///                 [B]          y points left (+y <-)
///        1 (CCW) /   \  2 (CW)
///
///   | rotor | position in B                | spin (spin_directions)    |
///   |-------|------------------------------|---------------------------|
///   |   0   | (+L cos a, +L sin a, 0)      | -1 (clockwise from above) |
///   |   1   | (-L cos a, +L sin a, 0)      | +1 (counter-clockwise)    |
///   |   2   | (-L cos a, -L sin a, 0)      | -1 (clockwise)            |
///   |   3   | (+L cos a, -L sin a, 0)      | +1 (counter-clockwise)    |
///
/// with L = arm_length_m and a = arm_angle_rad measured from the body x
/// axis: 0 front-left, 1 back-left, 2 back-right, 3 front-right. Diagonal
/// rotors (0, 2) and (1, 3) spin the same way. The spins match the common
/// PX4 "quad X" layout (front-right and back-left counter-clockwise).
///
/// A spin of +1 means the rotor's angular velocity points along +z_B. Its
/// aerodynamic drag reacts on the frame as a torque
/// -spin * rotor_drag_torque_ratio_m * thrust along z_B, so more thrust on
/// the clockwise rotors (0, 2) yaws the vehicle counter-clockwise (+z).
/// How a rotor's thrust follows its command (QuadrotorParams::motor_model).
enum class MotorModel {
  /// The thrust itself lags the command: T' = (T_cmd - T) / tau.
  kThrustLag,
  /// The rotor speed lags: omega' = (omega_cmd - omega) / tau with
  /// omega_cmd = sqrt(T_cmd / k) (what a speed-controlled motor given a
  /// thrust map does), omega within [sqrt(T_min / k), sqrt(T_max / k)],
  /// and T = k omega^2. The thrust then rises and falls at different
  /// rates, as real rotors do.
  kRotorSpeed,
};

struct QuadrotorParams {
  /// Rotor positions in B for the given arm geometry, in the numbering
  /// above (columns are rotors 0..3; z = 0).
  static Eigen::Matrix<double, 3, 4> RotorPositionsFromArms(
      double arm_length_m, double arm_angle_rad);

  /// Sets arm_length_m, arm_angle_rad and rotor_positions_m_B together.
  /// Does not validate; call Validate() afterwards.
  void SetArmGeometry(double arm_length_m, double arm_angle_rad);

  /// What a parameter set that gives `given` (field names) means for the
  /// rotors: arms given without rotor_positions_m_B move the rotors' x and
  /// y with the arms (their z stays), so that a new arm length alone is
  /// consistent. Diagram files' vehicle sections and blocks use it.
  void ResolveGivenArms(const std::vector<std::string>& given);

  /// Throws InputError naming the first bad field and its value:
  /// non-finite values; mass_kg <= 0; inertia_kgm2 not symmetric, not
  /// positive definite or principal moments violating the triangle
  /// inequality; arm_length_m <= 0; arm_angle_rad outside (0, pi/2);
  /// rotor_positions_m_B whose x, y differ from the arm geometry (set the
  /// arms with SetArmGeometry); spin_directions not +-1 with diagonal rotors
  /// spinning the same way; rotor_drag_torque_ratio_m <= 0;
  /// motor_time_constant_s < 0; rotor_thrust_min_N > rotor_thrust_max_N;
  /// rotor_spin_inertia_kgm2 <= 0; rotor_thrust_coefficient <= 0;
  /// linear_drag_coefficient_Ns_per_m < 0; gravity_mps2 < 0.
  void Validate() const;

  /// The fields (named exactly as the members), their units, documentation
  /// and defaults, for loaders and listings. Single-field rules are field
  /// checks; the rest (inertia, geometry, spins, limits) runs Validate().
  static const ParamSchema& Schema();

  /// Total vehicle mass, rotors included.
  double mass_kg = 0.665;

  /// Total inertia about the centre of mass in B, rotors included (as if
  /// the rotors were locked to the frame).
  Eigen::Matrix3d inertia_kgm2 =
      Eigen::Vector3d(0.005, 0.007, 0.006).asDiagonal();

  /// Distance from the centre of mass to each rotor axis.
  double arm_length_m = 0.153;

  /// Angle of arm 0 from the body x axis (0.88 rad = 50.4 deg stretches the
  /// X along y: roll arms are longer than pitch arms).
  double arm_angle_rad = 0.88;

  /// Rotor hub positions in B (columns = rotors 0..3). Must agree in x, y
  /// with arm_length_m and arm_angle_rad; z may be set freely (a thrust
  /// along z_B produces no torque from the z offset).
  Eigen::Matrix<double, 3, 4> rotor_positions_m_B =
      RotorPositionsFromArms(0.153, 0.88);

  /// +1: rotor angular velocity along +z_B; -1: along -z_B.
  Eigen::Vector4d spin_directions = Eigen::Vector4d(-1.0, 1.0, -1.0, 1.0);

  /// Rotor drag torque magnitude per unit thrust (the paper's 0.015 m).
  double rotor_drag_torque_ratio_m = 0.015;

  /// First-order motor (thrust) time constant; 0 means ideal motors. The
  /// plant engines take thrusts as inputs, so a motor block applies it.
  double motor_time_constant_s = 1.0 / 30.0;

  /// Lower rotor thrust limit: fixed-pitch rotors cannot push downwards.
  double rotor_thrust_min_N = 0.0;

  /// Upper rotor thrust limit: 4 N per rotor gives a thrust-to-weight ratio
  /// of 2.45 for 0.665 kg, typical of a research quadrotor of this size.
  double rotor_thrust_max_N = 4.0;

  /// Moment of inertia of one rotor (propeller plus motor bell) about its
  /// spin axis.
  double rotor_spin_inertia_kgm2 = 3e-5;

  /// k in thrust = k * omega^2, in N / (rad/s)^2. 1.5e-6 puts hover
  /// (1.63 N per rotor) at 1043 rad/s (~10,000 rpm) and 4 N at 1633 rad/s,
  /// plausible for 5-6 inch propellers on a 0.665 kg vehicle.
  double rotor_thrust_coefficient = 1.5e-6;

  /// Translational drag force -c * v_W on the centre of mass.
  double linear_drag_coefficient_Ns_per_m = 0.0;

  /// Magnitude of gravity, acting along -z_W.
  double gravity_mps2 = 9.81;

  /// How the rotors follow their commands (with motor_time_constant_s).
  MotorModel motor_model = MotorModel::kThrustLag;

  /// 0: rotor_thrust_max_N limits each rotor. Above 0 (at least 1): each
  /// rotor's limit is thrust_to_weight * mass_kg * gravity_mps2 / 4, the
  /// ratio of the vehicle's full thrust to its weight (2.0 is a sluggish
  /// vehicle, 4 an agile one), replacing rotor_thrust_max_N.
  double thrust_to_weight = 0.0;

  /// The upper rotor thrust limit in effect (see thrust_to_weight).
  double RotorThrustMaxN() const {
    return thrust_to_weight > 0 ? thrust_to_weight * mass_kg * gravity_mps2 / 4.0
                                : rotor_thrust_max_N;
  }
};

/// Maps the four rotor thrusts (N) to the body wrench
/// [total thrust along z_B (N); tau_x; tau_y; tau_z (N m, in B)]:
/// tau = sum_i r_i x (0, 0, T_i) - spin_i * rotor_drag_torque_ratio_m * T_i
/// * z_B. Does not validate the parameters.
Eigen::Matrix4d AllocationMatrix(const QuadrotorParams& params);

}  // namespace roterr
