#pragma once

#include <vector>

#include <Eigen/Core>

#include "roterr/blocks/mixer_math.h"
#include "roterr/blocks/quadrotor_params.h"
#include "roterr/framework/block_registry.h"
#include "roterr/framework/parameters.h"
#include "roterr/framework/primitives/random_source.h"
#include "roterr/plants/quadrotor_plant.h"

namespace roterr {

/// Every block type of the project (framework primitives, quadrotor blocks,
/// environment blocks, plants), registered once, followed by the types of
/// the plugins loaded so far (LoadPlugin, diagrams/plugins.h). The type names are what
/// diagram files use; `roterr blocks` lists them all, with their ports and
/// parameters (metric types: one per metric of Table I, with the aliases
/// metric_<letter> and <letter>).
///
/// Each type's parameters are the struct below (or the block's own
/// `...Params`), with the same names, units and defaults.
const BlockRegistry& ProjectBlocks();

namespace internal {
/// ProjectBlocks() for LoadPlugin to add to; nothing else changes it.
BlockRegistry& MutableProjectBlocks();
}  // namespace internal

/// Registers every built-in type of ProjectBlocks() in `registry`, so that a
/// program can add block types of its own beside them and load diagram
/// files that use both (LoadOptions::registry; docs/own_metric.md). Throws
/// std::logic_error if `registry` already has one of the names.
void AddProjectBlocks(BlockRegistry* registry);

// Construction parameters of blocks whose C++ constructors take plain
// arguments. They live here rather than in the blocks' headers because they
// only describe how the registry calls those constructors.

/// Gain(size, GainParams{k}).
struct GainBlockParams {
  int size = 1;  ///< number of components of u and y
  /// One gain per component, or one gain for all (size 1).
  Eigen::VectorXd k = Eigen::VectorXd::Ones(1);
  static const ParamSchema& Schema();
};

/// Adder(signs, size): one input per sign.
struct AdderBlockParams {
  int size = 1;
  Eigen::VectorXd signs = Eigen::VectorXd::Ones(2);  ///< each +1 or -1
  static const ParamSchema& Schema();
};

/// Integrator(size, initial_value).
struct IntegratorBlockParams {
  int size = 1;
  /// x(0): one value per component, or one value for all (size 1).
  Eigen::VectorXd initial_value = Eigen::VectorXd::Zero(1);
  static const ParamSchema& Schema();
};

/// ZeroOrderHold(size, period_s, offset_s, initial_value): a controller
/// running at 1 / period_s.
struct ZeroOrderHoldBlockParams {
  int size = 1;
  double period_s = 0.001;
  double offset_s = 0.0;
  /// Held value before the first sample: per component or one for all.
  Eigen::VectorXd initial_value = Eigen::VectorXd::Zero(1);
  static const ParamSchema& Schema();
};

/// Saturation(lower, upper) of `size` components.
struct SaturationBlockParams {
  int size = 1;
  /// Limits per component, or one for all (size 1); lower <= upper.
  Eigen::VectorXd lower = Eigen::VectorXd::Constant(1, -1.0);
  Eigen::VectorXd upper = Eigen::VectorXd::Constant(1, 1.0);
  static const ParamSchema& Schema();
};

/// FirstOrderLag(time_constant_s, initial_value) of `size` components.
struct FirstOrderLagBlockParams {
  int size = 1;
  double time_constant_s = 0.03;
  /// y(0): per component or one for all (size 1).
  Eigen::VectorXd initial_value = Eigen::VectorXd::Zero(1);
  static const ParamSchema& Schema();
};

/// DiscreteDelay(period_s, delay_steps, initial_value, offset_s).
struct DiscreteDelayBlockParams {
  int size = 1;
  double period_s = 0.001;
  int delay_steps = 1;
  double offset_s = 0.0;
  Eigen::VectorXd initial_value = Eigen::VectorXd::Zero(1);
  static const ParamSchema& Schema();
};

/// Mux(sizes) / Demux(sizes).
struct MuxBlockParams {
  /// The size of each input u0, u1, ... (Mux) or output y0, y1, ... (Demux).
  Eigen::VectorXd sizes = Eigen::VectorXd::Constant(2, 1.0);
  static const ParamSchema& Schema();
};

/// RandomSource(options).
struct RandomSourceBlockParams {
  int size = 1;
  RandomDistribution distribution = RandomDistribution::kGaussian;
  double mean = 0.0, stddev = 1.0, low = 0.0, high = 1.0;
  int seed = 0;
  double period_s = 0.001;
  double offset_s = 0.0;
  static const ParamSchema& Schema();
};

/// A Logger with `num_inputs` vector inputs u0, u1, ... of one size. The
/// diagram file's "log" section makes a logger shaped like the logged
/// ports instead, which is what most diagrams want.
struct LoggerBlockParams {
  int num_inputs = 1;
  int size = 1;
  double period_s = 0.001;
  static const ParamSchema& Schema();
};

/// SetpointReference(p_W, yaw_rad).
struct SetpointReferenceParams {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  static const ParamSchema& Schema();
};

/// StepReference(p_before_W, yaw_before_rad, p_after_W, yaw_after_rad,
/// t_step_s).
struct StepReferenceParams {
  Eigen::Vector3d p_before_W = Eigen::Vector3d::Zero();
  double yaw_before_rad = 0.0;
  Eigen::Vector3d p_after_W = Eigen::Vector3d::Zero();
  double yaw_after_rad = 0.0;
  double t_step_s = 1.0;
  static const ParamSchema& Schema();
};

/// MinimumJerkTrajectory(times_s, positions_W, yaws_rad). The positions
/// are one flat list x0, y0, z0, x1, y1, z1, ... (three per waypoint),
/// since a parameter matrix has a fixed number of rows.
struct MinimumJerkTrajectoryParams {
  Eigen::VectorXd times_s = Eigen::Vector2d(0.0, 1.0);
  Eigen::VectorXd positions_W = Eigen::VectorXd::Zero(6);
  Eigen::VectorXd yaws_rad = Eigen::VectorXd::Zero(2);
  std::vector<Eigen::Vector3d> positions() const;
  static const ParamSchema& Schema();
};

/// Mixer(vehicle, mode). The vehicle's fields are QuadrotorParams' own
/// names (the mixer reads the geometry, spins and rotor thrust limits).
struct MixerBlockParams {
  QuadrotorParams vehicle;
  MixerParams::Mode mode = MixerParams::Mode::kSaturated;
  static const ParamSchema& Schema();
};

/// Both quadrotor plants: the vehicle (QuadrotorParams' own field names),
/// the Simbody rotor model (ignored by the rigid-body plant, so a diagram
/// can switch plant type without editing its parameters) and the initial
/// state. Initial conditions are parameters of the plant: one place per
/// block, settable with `--set plant.initial_v_W=[0,-5,0]`.
struct QuadrotorPlantBlockParams {
  QuadrotorParams vehicle;
  RotorModel rotor_model = RotorModel::kForces;
  /// In files: initial_p_W, initial_v_W, initial_R_WB, initial_w_B and
  /// initial_rotor_thrust_N (negative: hover thrust m g / 4 on every rotor).
  PlantInitialState initial;
  static const ParamSchema& Schema();
};

}  // namespace roterr
