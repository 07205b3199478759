#include "roterr/blocks/mixer.h"

#include <algorithm>

#include <Eigen/LU>

namespace roterr {

Mixer::Mixer(const QuadrotorParams& vehicle, MixerParams::Mode mode) {
  DeclareTimeIndependent();
  vehicle.Validate();
  params_.mode = mode;
  params_.rotor_thrust_min_N = vehicle.rotor_thrust_min_N;
  params_.rotor_thrust_max_N = vehicle.RotorThrustMaxN();
  params_.Validate();
  A_ = AllocationMatrix(vehicle);
  A_inv_ = A_.inverse();
  thrust_ = &DeclareScalarInputPort("thrust_N");
  torque_ = &DeclareVectorInputPort("torque_Nm_B", 3, {"x", "y", "z"});
  SetUnit(*thrust_, units::kNewton);
  SetUnit(*torque_, units::kNewtonMeter);
  rotor_speed_ = vehicle.motor_model == MotorModel::kRotorSpeed;
  k_ = vehicle.rotor_thrust_coefficient;
  speed_min_T_ = std::max(0.0, vehicle.rotor_thrust_min_N);
  // The command's unit follows the motor model, as the plant's input does:
  // a speed command cannot reach a thrust input, nor the reverse.
  if (rotor_speed_) {
    SetUnit(DeclareVectorOutputPort<&Mixer::CalcSpeeds>("rotor_speed_cmd_radps", 4,
                                                        PortDeps::All(), {"0", "1", "2", "3"}),
            units::kRadianPerSecond);
  } else {
    SetUnit(DeclareVectorOutputPort<&Mixer::CalcRotors>("rotor_thrust_cmd_N", 4, PortDeps::All(),
                                                        {"0", "1", "2", "3"}),
            units::kNewton);
  }
  SetUnit(DeclareVectorOutputPort("achieved_wrench", 4, &Mixer::CalcWrench, PortDeps::All(),
                                  {"thrust", "tau_x", "tau_y", "tau_z"}),
          "thrust N, tau N*m");
}

void Mixer::CalcRotors(const LeafContext& c, VectorOut rotors) const {
  Eigen::Map<Eigen::Vector4d>(rotors.data()) =
      Mix(params_, A_inv_, thrust_->EvalScalar(c), torque_->EvalFixed<3>(c));
}

Eigen::Vector4d Mixer::SpeedThrusts(const LeafContext& c) const {
  // The thrusts rotor speeds can give: within [max(0, min), max].
  const Eigen::Vector4d T = Mix(params_, A_inv_, thrust_->EvalScalar(c), torque_->EvalFixed<3>(c));
  return T.cwiseMax(speed_min_T_).cwiseMin(params_.rotor_thrust_max_N);
}

void Mixer::CalcSpeeds(const LeafContext& c, VectorOut speeds) const {
  Eigen::Map<Eigen::Vector4d>(speeds.data()) = (SpeedThrusts(c) / k_).cwiseSqrt();
}

void Mixer::CalcWrench(const LeafContext& c, VectorOut wrench) const {
  const Eigen::Vector4d rotors =
      rotor_speed_ ? SpeedThrusts(c)
                   : Mix(params_, A_inv_, thrust_->EvalScalar(c), torque_->EvalFixed<3>(c));
  wrench = Wrench(A_, rotors);
}

}  // namespace roterr
