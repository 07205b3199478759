#pragma once

#include <memory>

#include "roterr/framework/diagram.h"
#include "roterr/framework/primitives/logger.h"

namespace roterr {

struct MassSpringDamperParams {
  double mass_kg = 1.0;
  double stiffness_N_per_m = 4.0;
  double damping_Ns_per_m = 0.4;
  double force_N = 1.0;  ///< constant external force
  double x0_m = 0.5;     ///< initial position
  double v0_mps = 0.0;   ///< initial velocity
  double log_period_s = 0.01;

  /// Throws InputError naming the field and value.
  void Validate() const;
  /// The analytic position at time t (underdamped, critically damped or
  /// overdamped), for tests and the example's check.
  double ExactPosition(double t) const;
};

/// The mass-spring-damper m x'' = F - k x - c x', built from primitive
/// blocks only: two integrators, two gains, a constant and an adder, with
/// a logger recording position and velocity.
///
///     force -> adder -> accel_gain(1/m) -> int_v -> int_x
///                ^  ^                        |        |
///                |  +---- damping(-c) <------+        |
///                +------- spring(-k)  <---------------+
struct MassSpringDamper {
  std::unique_ptr<Diagram> diagram;
  const Logger* logger = nullptr;
};
MassSpringDamper BuildMassSpringDamper(const MassSpringDamperParams& p);

}  // namespace roterr
