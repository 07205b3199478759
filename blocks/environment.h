#pragma once

// The vehicle's surroundings and sensing, as blocks a diagram wires in:
// aerodynamic drag of the rotors (RotorDrag), wind with turbulence (Wind)
// and a noisy, late state estimate (StateEstimate). docs/robustness.md
// describes the models and their parameters.

#include <cstdint>

#include "roterr/framework/leaf_system.h"

namespace roterr {

struct RotorDragParams {
  /// Drag coefficients along body x, y, z (N s/m): the force on the vehicle
  /// is F_B = -diag(d) v_air_B, v_air_B = R_WB^T (v_W - wind_W). Rotors in
  /// forward flight drag roughly in proportion to the body-frame airspeed
  /// in the rotor plane; along z the drag is much smaller.
  Eigen::Vector3d drag_Ns_per_m_B = Eigen::Vector3d(0.3, 0.3, 0.05);
  static const ParamSchema& Schema();
  void Validate() const { Schema().Validate(this); }
};

/// Linear rotor drag in the body frame:
///   F_W = -R_WB diag(d) R_WB^T (v_W - wind_W).
///
///     velocity_W, R_WB, wind_W (optional, default 0) -> [RotorDrag] -> force_N_W
///
/// Wire force_N_W to the plant's external_force_N_W. The plant's outputs
/// depend on its state only, so the loop plant -> drag -> plant is not
/// algebraic, and the force is evaluated at every integrator stage.
class RotorDrag final : public LeafSystem {
 public:
  explicit RotorDrag(const RotorDragParams& params = {});
  std::string type_name() const override { return "RotorDrag"; }

 private:
  void CalcForce(const LeafContext& context, VectorOut f_W) const;
  const InputPort *v_, *R_, *wind_;
};

struct WindParams {
  /// The mean wind in W (m/s).
  Eigen::Vector3d mean_W = Eigen::Vector3d(3, 0, 0);
  /// Turbulence: standard deviation (m/s) and length scale (m) per axis of
  /// W; 0 stddev is no turbulence.
  Eigen::Vector3d turbulence_stddev_mps = Eigen::Vector3d(0.6, 0.6, 0.3);
  Eigen::Vector3d length_scale_m = Eigen::Vector3d(50, 50, 10);
  /// The speed with which the vehicle crosses the turbulence (m/s), for
  /// its time scale length / airspeed; 0 uses |mean_W| (at least 1 m/s).
  double airspeed_mps = 0;
  /// The update period (s): structural, fixed when the block is built.
  double period_s = 0.001;
  int seed = 0;
  static const ParamSchema& Schema();
  void Validate() const { Schema().Validate(this); }
};

/// Constant wind plus turbulence of the Dryden kind: each axis is a
/// first-order Gauss-Markov process (the Dryden spectrum's longitudinal
/// form, sigma^2 2L/(pi V) / (1 + (L w / V)^2)), discretized exactly at
/// period_s: g_{k+1} = a g_k + sigma sqrt(1 - a^2) n_k with a =
/// exp(-V period_s / L) and n_k seeded Gaussian numbers; g_0 is drawn from
/// the stationary distribution. wind_W = mean_W + g.
///
///     (no inputs) -> [Wind] -> wind_W
class Wind final : public LeafSystem {
 public:
  explicit Wind(const WindParams& params = {});
  std::string type_name() const override { return "Wind"; }

 private:
  void Update(const LeafContext& context, VectorOut next) const;
  void CalcWind(const LeafContext& context, VectorOut wind_W) const;
  // The update period, fixed at construction (structural); every other
  // parameter is read from the context at each update.
  double period_s_;
};

struct StateEstimateParams {
  /// Gaussian noise, standard deviation per component: position (m),
  /// velocity (m/s), attitude (rad, a rotation by a random rotation vector
  /// applied in the body frame) and body rate (rad/s).
  double position_stddev_m = 0.01;
  double velocity_stddev_mps = 0.02;
  double attitude_stddev_rad = 0.005;
  double rate_stddev_radps = 0.01;
  /// The estimate is sampled every period_s and put out delay_steps samples
  /// later. Both are structural: fixed when the block is built (they set the
  /// update's period and the state's size).
  double period_s = 0.001;
  int delay_steps = 5;
  int seed = 0;
  static const ParamSchema& Schema();
  void Validate() const { Schema().Validate(this); }
};

/// What the controllers see instead of the true state: sampled every
/// period_s with seeded Gaussian noise, and delayed by delay_steps samples.
/// Until the first sample has gone through the delay it puts out the first
/// sample (t = 0, with its noise).
///
///     position_W, velocity_W, R_WB, w_B -> [StateEstimate]
///         -> position_W, velocity_W, R_WB, w_B
class StateEstimate final : public LeafSystem {
 public:
  explicit StateEstimate(const StateEstimateParams& params = {});
  std::string type_name() const override { return "StateEstimate"; }

  /// Numbers per sample: p (3), v (3), R_WB (9, column-major), w (3).
  static constexpr int kSample = 18;

 private:
  void Shift(const LeafContext& context, VectorOut next) const;
  void CalcP(const LeafContext& context, VectorOut y) const;
  void CalcV(const LeafContext& context, VectorOut y) const;
  void CalcR(const LeafContext& context, Eigen::Map<Eigen::Matrix3d> R) const;
  void CalcW(const LeafContext& context, VectorOut y) const;
  // A noisy sample of the inputs at sample index k.
  void Sample(const LeafContext& context, int64_t k, double* out) const;
  const InputPort *p_, *v_, *R_, *w_;
  // Fixed at construction: they shape the state and the update.
  int delay_steps_;
  double period_s_;
};

}  // namespace roterr
