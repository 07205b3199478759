#pragma once

#include <Eigen/Core>

namespace roterr {

/// What a minimal Simbody model computes: one free body under gravity.
struct SimbodyCheckResult {
  Eigen::Vector3d acceleration_W;  ///< linear acceleration of the body
  int num_q = 0;                   ///< generalized coordinates (7)
  int num_u = 0;                   ///< generalized speeds (6)
};

/// Builds a Simbody MultibodySystem with a free body and gravity along -z,
/// realizes it to Acceleration and returns what it computed. Exists to
/// prove, in every build type, that Simbody links and that the NDEBUG
/// layout trap (docs/simbody.md) is handled: if it were not, this crashes in
/// realizeTopology().
SimbodyCheckResult RunSimbodyCheck(double gravity_mps2);

}  // namespace roterr
