#pragma once

#include "roterr/blocks/mixer_math.h"
#include "roterr/blocks/quadrotor_params.h"
#include "roterr/framework/leaf_system.h"

namespace roterr {

/// Thrust and body torque to the four rotor thrusts, through the allocation
/// matrix of the vehicle's geometry (rotor numbering: QuadrotorParams).
///
///     thrust_N, torque_Nm_B -> [Mixer] -> rotor_thrust_cmd_N, achieved_wrench
///
/// `ideal`: exact inverse, negative thrust allowed (the paper's simulator
/// applies thrust and torque directly). `saturated`: every rotor within the
/// vehicle's [rotor_thrust_min_N, rotor_thrust_max_N]; roll/pitch torque is
/// kept first, then total thrust, and yaw torque is given up first.
/// achieved_wrench = [thrust; tau_x; tau_y; tau_z] of the rotor thrusts,
/// so a run can show what saturation took away.
///
/// For a vehicle with rotor-speed motors (QuadrotorParams::motor_model
/// kRotorSpeed) the first output is rotor_speed_cmd_radps instead: each
/// rotor's thrust command, cut to [max(0, rotor_thrust_min_N), the upper
/// limit], as the speed sqrt(T / k) that gives it, for the plant's input of
/// the same name.
class Mixer final : public LeafSystem {
 public:
  Mixer(const QuadrotorParams& vehicle, MixerParams::Mode mode);
  std::string type_name() const override { return "Mixer"; }

  const InputPort& thrust_input() const { return *thrust_; }
  const InputPort& torque_input() const { return *torque_; }
  /// rotor_thrust_cmd_N, or rotor_speed_cmd_radps for rotor-speed motors.
  const OutputPort& rotor_thrust_output() const { return get_output_port(0); }
  bool rotor_speed_commands() const { return rotor_speed_; }
  const OutputPort& achieved_wrench_output() const { return get_output_port(1); }
  MixerParams::Mode mode() const { return params_.mode; }

 private:
  void CalcRotors(const LeafContext& c, VectorOut rotors) const;
  void CalcWrench(const LeafContext& c, VectorOut wrench) const;
  void CalcSpeeds(const LeafContext& c, VectorOut speeds) const;
  Eigen::Vector4d SpeedThrusts(const LeafContext& c) const;
  Eigen::Matrix4d A_, A_inv_;
  bool rotor_speed_ = false;
  double k_ = 1, speed_min_T_ = 0;
  MixerParams params_;
  const InputPort *thrust_, *torque_;
};

}  // namespace roterr
