#pragma once

// Baselines for the framework's cost: the closed loops of plant_bench
// written as one plain C++ loop over Eigen types, with no framework.
//
// HandWrittenCascade runs the same math as BuildCascade's diagram (position
// controller, attitude command, catalogue metric, attitude controller,
// ideal mixer, rigid-body plant; RK4 with the controller sampled once per
// step) by calling the same math functions the blocks call, so that
// framework / hand-written is the framework's own cost. HoverLoop is a much
// simpler controller on the same vehicle: an upper bound on speed, not a
// fair baseline.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "roterr/diagrams/cascade.h"

namespace roterr::bench {

struct HandWrittenRun {
  int64_t steps = 0;
  /// The 13-state rigid-body vector (p_W, v_W, q_WB wxyz, w_B) at the end.
  Eigen::Matrix<double, 13, 1> x_final;
  /// p_W after every step (only when asked for).
  std::vector<Eigen::Vector3d> p_W;
};

/// The cascade of `config` for config.duration_s. Supports what the
/// paper's runs use: rigid-body plant, set-point reference, ideal mixer,
/// no motor lag, RK4 with control_rate_hz = 1 / step_s; throws
/// std::invalid_argument for anything else.
HandWrittenRun HandWrittenCascade(const CascadeConfig& config, bool record_positions = false);

/// A hover loop on the same vehicle: PD on position along z and on the
/// quaternion's vector part for attitude, mixed by the allocation matrix,
/// RK4 at `step_s` for `duration_s`, from a tilted start.
HandWrittenRun HoverLoop(const QuadrotorParams& vehicle, double duration_s, double step_s);

}  // namespace roterr::bench
