#pragma once

// What the run measures read in a built cascade diagram, and one sample of
// them from a context: the plant's position_W and R_WB, the attitude
// command's R_WD and thrust_N, the attitude controller's torque_Nm_B, the
// mixer's rotor commands, and the position reference (whatever is wired
// into the position controller's p_des_W). Used by the sweep runner and by
// `roterr run`.

#include <functional>
#include <string>

#include <Eigen/Core>

#include "roterr/diagrams/diagram_spec.h"
#include "roterr/framework/context.h"
#include "roterr/framework/diagram.h"
#include "roterr/framework/simulator.h"
#include "roterr/sweep/measures.h"

namespace roterr {

class CascadeProbe {
 public:
  /// Finds the blocks and ports in `diagram` (built from `d`; `context` one
  /// of its contexts). Throws InputError naming what is missing: a plant,
  /// an attitude command or controller, a mixer, a position controller, or
  /// the reference's wiring.
  CascadeProbe(const DiagramSpec& d, const Diagram& diagram, const Context& context);

  /// What a run's samples need from the run's own context, read once at
  /// its start: the limits a sample calls saturated, and the goal (the
  /// reference's position and yaw at the end of the run), both as this
  /// run's parameters make them (a sweep may vary a limit, or a tunable
  /// block upstream of the reference).
  struct Limits {
    double thrust_min_N = 0, thrust_max_N = 0, max_torque_Nm = 0;
    Eigen::Vector3d goal_W = Eigen::Vector3d::Zero();
    double goal_yaw = 0;
  };
  /// Throws InputError when the goal is not finite.
  Limits LimitsIn(const Context& context, double duration_s) const;
  /// The sample of `context`'s current time and state.
  void Read(const Context& context, const Limits& limits, MeasureSample* s) const;
  /// Watches, with observer witnesses of `sim`, the borders of the bands
  /// the measures time: the position tolerance about the goal, the tilt
  /// tolerance, level (R_WB(2,2) against the tilt tolerance) and the tube
  /// about the reference. At each crossing, located within the witness
  /// tolerance, `add` gets the sample there, between the samples of the
  /// step's start and end, so the accumulator's settling, tilt-settling,
  /// level and tube times are crossing times, the same at any step size.
  /// The run itself is not changed.
  void AddBandWitnesses(Simulator* sim, const Limits& limits, const MeasureSettings& settings,
                        std::function<void(const MeasureSample&)> add) const;
  const std::string& plant() const { return plant_; }
  /// The reference does not change with time (a set point).
  bool constant_reference() const { return constant_reference_; }

 private:
  std::string plant_, attitude_command_, attitude_controller_;
  int p_i_ = -1, R_i_ = -1, Rd_i_ = -1, thrust_i_ = -1, torque_i_ = -1, rotors_i_ = -1,
      p_ref_i_ = -1;
  bool speeds_ = false, mixer_saturates_ = false, constant_reference_ = false,
       constant_yaw_ = false;
  double rotor_min_N_ = 0, rotor_max_N_ = 0, rotor_k_ = 1;
  int yaw_i_ = -1;
  std::string file_;
};

}  // namespace roterr
