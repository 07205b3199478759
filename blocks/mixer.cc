#include "roterr/blocks/mixer.h"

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
  DeclareVectorOutputPort<&Mixer::CalcRotors>("rotor_thrust_cmd_N", 4, PortDeps::All(),
                                              {"0", "1", "2", "3"});
  DeclareVectorOutputPort("achieved_wrench", 4, &Mixer::CalcWrench,
                          PortDeps::All(), {"thrust", "tau_x", "tau_y", "tau_z"});
}

void Mixer::CalcRotors(const LeafContext& c, VectorOut rotors) const {
  Eigen::Map<Eigen::Vector4d>(rotors.data()) =
      Mix(params_, A_inv_, thrust_->EvalScalar(c), torque_->EvalFixed<3>(c));
}

void Mixer::CalcWrench(const LeafContext& c, VectorOut wrench) const {
  const Eigen::Vector4d rotors =
      Mix(params_, A_inv_, thrust_->EvalScalar(c), torque_->EvalFixed<3>(c));
  wrench = Wrench(A_, rotors);
}

}  // namespace roterr
