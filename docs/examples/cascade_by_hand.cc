// Composing the standard cascade by hand from blocks: the same loop that
// diagrams/cascade.cc builds from a config, written out so you can see
// (and change) every block and wire. Built with the project and run by
// ctest (docs_example_cascade), so it cannot rot.
//
//   reference -> position_controller -> attitude_command -> metric (G)
//     -> attitude_controller -> holds (1 kHz) -> mixer -> plant -> back
//
// Run: build/release/tests/docs_example_cascade

#include <cmath>
#include <cstdio>
#include <memory>

#include "roterr/blocks/attitude_command.h"
#include "roterr/blocks/attitude_controller.h"
#include "roterr/blocks/metric_block.h"
#include "roterr/blocks/mixer.h"
#include "roterr/blocks/position_controller.h"
#include "roterr/blocks/reference_sources.h"
#include "roterr/framework/diagram_builder.h"
#include "roterr/framework/primitives/zero_order_hold.h"
#include "roterr/framework/simulator.h"
#include "roterr/plants/quadrotor_plant.h"

int main() {
  using namespace roterr;

  // The authors' vehicle with ideal motors; start level, yawed 90 deg.
  QuadrotorParams vehicle;
  vehicle.motor_time_constant_s = 0.0;
  PlantInitialState start;
  start.R_WB = PlantInitialState::FromRollPitchYaw(0, 0, M_PI / 2);

  DiagramBuilder b;
  auto* ref = b.AddSystem(
      "reference", std::make_unique<SetpointReference>(Eigen::Vector3d(0, 3, 0), 0.0));
  auto* pos = b.AddSystem("position_controller", std::make_unique<PositionController>());
  AttitudeCommandParams cmd_params;
  cmd_params.mass_kg = vehicle.mass_kg;
  cmd_params.gravity_mps2 = vehicle.gravity_mps2;
  auto* cmd = b.AddSystem("attitude_command", std::make_unique<AttitudeCommand>(cmd_params));
  // Swap the metric here: any letter A-G, ZYX or a name like "rotation_vector".
  auto* metric = b.AddSystem("metric", MakeMetricBlock("G"));
  AttitudeControllerParams att_params;
  att_params.inertia_kgm2 = vehicle.inertia_kgm2;
  auto* att = b.AddSystem("attitude_controller", std::make_unique<AttitudeController>(att_params));
  auto* thrust_hold = b.AddSystem("thrust_hold", std::make_unique<ZeroOrderHold>(1, 1e-3));
  auto* torque_hold = b.AddSystem("torque_hold", std::make_unique<ZeroOrderHold>(3, 1e-3));
  auto* mixer = b.AddSystem("mixer", std::make_unique<Mixer>(vehicle, MixerParams::Mode::kIdeal));
  auto* plant = b.AddSystem(
      "plant", std::make_unique<SimbodyQuadrotorPlant>(vehicle, RotorModel::kForces, start));

  b.Connect(ref->p_des_output(), pos->p_des_input());
  b.Connect(plant->position_output(), pos->position_input());
  b.Connect(plant->velocity_output(), pos->velocity_input());
  b.Connect(pos->a_des_output(), cmd->a_des_input());
  b.Connect(plant->attitude_output(), cmd->attitude_input());
  b.Connect(ref->yaw_output(), cmd->yaw_input());
  b.Connect(plant->attitude_output(), metric->R_WB_input());
  b.Connect(cmd->R_WD_output(), metric->R_WD_input());
  b.Connect(metric->e_R_B_output(), att->e_R_input());
  b.Connect(plant->angular_velocity_output(), att->w_input());
  b.Connect("attitude_command.thrust_N", "thrust_hold.u");  // by name works too
  b.Connect(att->torque_output(), torque_hold->u());
  b.Connect(thrust_hold->y(), mixer->thrust_input());
  b.Connect(torque_hold->y(), mixer->torque_input());
  b.Connect(mixer->rotor_thrust_output(), plant->rotor_thrust_cmd_input());
  std::unique_ptr<Diagram> diagram = b.Build("cascade_by_hand");

  Simulator sim(*diagram);  // RK4 at 1 ms
  double max_abs_x = 0;
  for (int k = 1; k <= 500; ++k) {
    sim.AdvanceTo(0.01 * k);
    max_abs_x = std::max(max_abs_x, std::abs(plant->position_output().Eval(sim.context())[0]));
  }
  const Eigen::Vector3d p = plant->position_output().Eval(sim.context());
  std::printf("after 5 s: p = (%.4f, %.4f, %.4f) m, largest |x| = %.3f m\n", p.x(), p.y(),
              p.z(), max_abs_x);
  const bool converged = (p - Eigen::Vector3d(0, 3, 0)).norm() < 0.01;
  std::printf("%s\n", converged ? "converged" : "did not converge");
  return converged ? 0 : 1;
}
