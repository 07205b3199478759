#pragma once

#include <memory>

#include "roterr/blocks/quadrotor_params.h"
#include "roterr/framework/leaf_system.h"
#include "roterr/plants/rigid_body_dynamics.h"

namespace roterr {

/// Where a quadrotor starts. The attitude may be given as a rotation matrix
/// here; helpers convert roll/pitch/yaw and quaternions.
struct PlantInitialState {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_WB = Eigen::Matrix3d::Identity();
  Eigen::Vector3d w_B = Eigen::Vector3d::Zero();
  /// Actual rotor thrusts at t = 0 (motor state); negative = hover, m g / 4.
  Eigen::Vector4d rotor_thrust_N = Eigen::Vector4d::Constant(-1.0);

  /// R_WB from roll, pitch, yaw (ZYX, radians).
  static Eigen::Matrix3d FromRollPitchYaw(double roll, double pitch, double yaw);
  /// R_WB from a quaternion w, x, y, z (normalized here; must not be 0).
  static Eigen::Matrix3d FromQuaternion(double w, double x, double y, double z);
};

/// What the two plants share: ports, motor model and initial conditions.
///
///     rotor_thrust_cmd_N, external_force_N_W (optional, default 0)
///         -> [QuadrotorPlant] -> position_W, velocity_W, R_WB, w_B,
///                                rotor_thrust_N, state
///
/// `state` is (p_W, v_W, quaternion q_WB as w x y z, w_B): 13 numbers for
/// logging. Motors are first-order lags from commanded to actual rotor
/// thrust with params.motor_time_constant_s, integrated with the rest (or,
/// with params.motor_model kRotorSpeed, lags of the rotor speeds, the
/// thrust k omega^2: see MotorModel, and then the command input is
/// rotor_speed_cmd_radps, the speeds the mixer of such a vehicle puts out,
/// cut to the rotor's limits); with
/// a time constant of 0 the actual thrust is the command (rotor_thrust_N
/// then depends on the input directly). Every output except that one
/// depends on the state only, so loops through the plant are not algebraic.
class QuadrotorPlant : public LeafSystem {
 public:
  const QuadrotorParams& params() const { return params_; }
  bool has_motor_state() const { return params_.motor_time_constant_s > 0; }
  /// The motor states are rotor speeds (rad/s) rather than thrusts
  /// (MotorModel::kRotorSpeed with a time constant above 0).
  bool rotor_speed_motors() const {
    return has_motor_state() && params_.motor_model == MotorModel::kRotorSpeed;
  }

  /// rotor_thrust_cmd_N (N), or rotor_speed_cmd_radps (rad/s) for a
  /// vehicle with rotor-speed motors (MotorModel::kRotorSpeed).
  const InputPort& rotor_thrust_cmd_input() const { return *cmd_; }
  const InputPort& external_force_input() const { return *f_ext_; }
  const OutputPort& position_output() const { return get_output_port(0); }
  const OutputPort& velocity_output() const { return get_output_port(1); }
  const OutputPort& attitude_output() const { return get_output_port(2); }
  const OutputPort& angular_velocity_output() const { return get_output_port(3); }
  const OutputPort& rotor_thrust_output() const { return get_output_port(4); }
  const OutputPort& state_output() const { return get_output_port(5); }

  /// A ground contact (the Ground block): v_W.z becomes -restitution v_W.z
  /// when it is downwards (v_W.z < 0); returns the new upward speed.
  double ReverseVerticalVelocity(LeafContext& context, double restitution) const;

  /// Writes an initial state into the plant's part of `context`.
  void SetInitialState(LeafContext& context, const PlantInitialState& s) const;

 protected:
  /// Where an engine stores p_W, v_W and w_B as plain entries of its
  /// state (-1: not stored, computed by EngineOutputs). Stored ones become
  /// outputs that view the state in place, with no calc at all.
  /// q_WB: where the engine's unit quaternion (w, x, y, z) of R_WB starts
  /// (LeafSystem::DeclareQuaternionState).
  struct StoredOutputs {
    int p_W = -1, v_W = -1, w_B = -1;
    int q_WB = -1;
  };
  QuadrotorPlant(const QuadrotorParams& params, int engine_states,
                 std::vector<std::string> engine_state_names, StoredOutputs stored);
  /// Finishes construction: declares the state from `initial`.
  void Init(const PlantInitialState& initial);

  int engine_states() const { return engine_states_; }
  virtual void EngineInitialState(const PlantInitialState& s,
                                  const Eigen::Vector4d& rotor_thrust_N,
                                  double* x) const = 0;
  /// `context` is the plant's own, for engines that keep per-context work
  /// memory (LeafContext::scratch); x is its engine part of the state.
  virtual void EngineDerivatives(const LeafContext& context, const double* x,
                                 const Eigen::Vector4d& thrust_N,
                                 const Eigen::Vector3d& f_ext_N_W,
                                 double* xdot) const = 0;
  virtual void EngineOutputs(const double* x, Eigen::Vector3d* p_W,
                             Eigen::Vector3d* v_W, Eigen::Matrix3d* R_WB,
                             Eigen::Vector3d* w_B) const = 0;
  /// q_WB, normalised, read from the engine's state for the `state`
  /// output (no round trip through R_WB).
  virtual Eigen::Quaterniond EngineQuaternionWB(const double* x) const = 0;

  /// Thrust motors with no lag and no speed conversion: the rotor thrusts
  /// are the command input itself.
  bool ideal_thrust_motors() const { return ideal_thrust_motors_; }
  void DoCalcTimeDerivatives(const LeafContext& c, VectorOut xdot) const override;

 private:
  Eigen::Vector4d ActualThrust(const LeafContext& c) const;
  Eigen::Vector4d SpeedCommand(const LeafContext& c) const;
  void CalcPosition(const LeafContext& c, VectorOut y) const;
  void CalcVelocity(const LeafContext& c, VectorOut y) const;
  void CalcAttitude(const LeafContext& c, Eigen::Map<Eigen::Matrix3d> R) const;
  void CalcRate(const LeafContext& c, VectorOut y) const;
  void CalcRotors(const LeafContext& c, VectorOut y) const;
  void CalcState(const LeafContext& c, VectorOut y) const;
  Eigen::VectorXd InitialVector(const PlantInitialState& s) const;

  QuadrotorParams params_;
  // Thrust motors with no lag: the actual thrust is the command.
  bool ideal_thrust_motors_ = false;
  int engine_states_;
  int quaternion_offset_;
  int velocity_offset_;  // where v_W is in the engine's state
  std::vector<std::string> engine_state_names_;
  const InputPort *cmd_, *f_ext_;
};

/// The plain Newton-Euler plant (unit quaternion): fast, and the
/// cross-check of the Simbody plant.
class RigidBodyQuadrotorPlant final : public QuadrotorPlant {
 public:
  explicit RigidBodyQuadrotorPlant(const QuadrotorParams& params = {},
                                   const PlantInitialState& initial = {});
  std::string type_name() const override { return "RigidBodyQuadrotorPlant"; }

 private:
  void EngineInitialState(const PlantInitialState& s, const Eigen::Vector4d& thrust,
                          double* x) const override;
  void EngineDerivatives(const LeafContext& context, const double* x,
                         const Eigen::Vector4d& thrust_N, const Eigen::Vector3d& f_ext_N_W,
                         double* xdot) const override;
  void EngineOutputs(const double* x, Eigen::Vector3d* p_W, Eigen::Vector3d* v_W,
                     Eigen::Matrix3d* R_WB, Eigen::Vector3d* w_B) const override;
  Eigen::Quaterniond EngineQuaternionWB(const double* x) const override;
  // With ideal thrust motors, the model straight from the inputs (no
  // engine dispatch); otherwise the plant's motor models.
  void DoCalcTimeDerivatives(const LeafContext& c, VectorOut xdot) const override;

  RigidBodyModel model_;
};

class SimbodyQuadrotorModel;

enum class RotorModel {
  kForces,  ///< rotors as forces at the arm positions
  kBodies,  ///< four rotor bodies on pin joints (gyroscopic effects)
};

/// How the Simbody plant gets its accelerations from Simbody (the same
/// dynamics; see SimbodyQuadrotorModel::DerivativePath).
enum class SimbodyDerivatives {
  kOperators,            ///< forces computed here, Simbody's operators (default)
  kRealizeAcceleration,  ///< force elements, realize Stage::Acceleration
};

/// The Simbody multibody plant. Simbody computes the derivatives of
/// x = [q; u] (set q and u, realize Acceleration, read qdot and udot); the
/// framework's integrator advances them. Simbody's System and State are
/// per-context scratch: every context of a diagram builds its own, since
/// a Simbody System must not be shared between threads even with separate
/// States (docs/simbody.md). Contexts of one diagram can therefore run in
/// parallel threads.
class SimbodyQuadrotorPlant final : public QuadrotorPlant {
 public:
  explicit SimbodyQuadrotorPlant(const QuadrotorParams& params = {},
                                 RotorModel rotor_model = RotorModel::kForces,
                                 const PlantInitialState& initial = {},
                                 SimbodyDerivatives derivatives = SimbodyDerivatives::kOperators);
  ~SimbodyQuadrotorPlant() override;
  std::string type_name() const override { return "SimbodyQuadrotorPlant"; }
  RotorModel rotor_model() const { return rotor_model_; }

 private:
  void EngineInitialState(const PlantInitialState& s, const Eigen::Vector4d& thrust,
                          double* x) const override;
  void EngineDerivatives(const LeafContext& context, const double* x,
                         const Eigen::Vector4d& thrust_N, const Eigen::Vector3d& f_ext_N_W,
                         double* xdot) const override;
  void EngineOutputs(const double* x, Eigen::Vector3d* p_W, Eigen::Vector3d* v_W,
                     Eigen::Matrix3d* R_WB, Eigen::Vector3d* w_B) const override;
  Eigen::Quaterniond EngineQuaternionWB(const double* x) const override;
  RotorModel rotor_model_;
  // For the state layout and the outputs only (const methods that never
  // call Simbody); derivatives use the context's own model (scratch).
  std::unique_ptr<const SimbodyQuadrotorModel> layout_;
};

}  // namespace roterr
