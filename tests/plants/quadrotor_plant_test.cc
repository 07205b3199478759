// The plants as framework blocks: ports, hover, free fall, motor lag,
// initial conditions, and the Simbody plant against the rigid-body plant
// inside diagrams.
#include "roterr/plants/quadrotor_plant.h"

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "roterr/framework/diagram_builder.h"
#include "roterr/framework/primitives/constant.h"
#include "roterr/framework/simulator.h"

namespace roterr {
namespace {

using ::testing::HasSubstr;

std::unique_ptr<QuadrotorPlant> MakePlant(bool simbody, const QuadrotorParams& p,
                                          const PlantInitialState& s = {}) {
  if (simbody) return std::make_unique<SimbodyQuadrotorPlant>(p, RotorModel::kForces, s);
  return std::make_unique<RigidBodyQuadrotorPlant>(p, s);
}

TEST(QuadrotorPlantTest, Ports) {
  RigidBodyQuadrotorPlant plant;
  EXPECT_EQ(plant.rotor_thrust_cmd_input().size(), 4);
  EXPECT_TRUE(plant.external_force_input().has_default());
  EXPECT_EQ(plant.attitude_output().type(), PortType::kRotation);
  EXPECT_EQ(plant.state_output().size(), 13);
  EXPECT_EQ(plant.GetOutputPort("w_B").size(), 3);
  // Motors with a time constant carry 4 more states.
  EXPECT_EQ(plant.num_continuous_states(), 17);
  QuadrotorParams ideal;
  ideal.motor_time_constant_s = 0;
  EXPECT_EQ(RigidBodyQuadrotorPlant(ideal).num_continuous_states(), 13);
  EXPECT_EQ(SimbodyQuadrotorPlant(ideal).num_continuous_states(), 13);
  EXPECT_EQ(SimbodyQuadrotorPlant(ideal, RotorModel::kBodies).num_continuous_states(), 21);
}

TEST(QuadrotorPlantTest, HoverStaysPut) {
  for (bool simbody : {false, true}) {
    QuadrotorParams p;
    const double hover = p.mass_kg * p.gravity_mps2 / 4;
    DiagramBuilder b;
    auto* plant = b.AddSystem("plant", MakePlant(simbody, p));
    b.AddSystem("cmd", std::make_unique<Constant>(Eigen::VectorXd::Constant(4, hover)));
    b.Connect("cmd.y", "plant.rotor_thrust_cmd_N");
    auto d = b.Build();
    Simulator sim(*d);
    sim.AdvanceTo(1.0);
    const Eigen::Vector3d pos = plant->position_output().Eval(sim.context());
    const Eigen::Vector3d vel = plant->velocity_output().Eval(sim.context());
    // Acceleration below 1e-9 m/s^2 over 1 s: |v| < 1e-9, |p| < 1e-9.
    EXPECT_LT(vel.norm(), 1e-9) << (simbody ? "simbody" : "rigid body");
    EXPECT_LT(pos.norm(), 1e-9);
    EXPECT_TRUE(Eigen::Vector4d(plant->rotor_thrust_output().Eval(sim.context()))
                    .isApprox(Eigen::Vector4d::Constant(hover), 1e-12));
  }
}

TEST(QuadrotorPlantTest, FreeFallAndMotorLag) {
  for (bool simbody : {false, true}) {
    QuadrotorParams p;
    PlantInitialState s;
    s.rotor_thrust_N.setZero();  // motors start at zero thrust
    DiagramBuilder b;
    auto* plant = b.AddSystem("plant", MakePlant(simbody, p, s));
    b.AddSystem("cmd", std::make_unique<Constant>(Eigen::VectorXd::Zero(4)));
    b.Connect("cmd.y", "plant.rotor_thrust_cmd_N");
    auto d = b.Build();
    SimulatorOptions opt;
    opt.step_s = 1e-3;
    Simulator sim(*d, nullptr, opt);
    sim.AdvanceTo(1.0);
    EXPECT_NEAR(plant->position_output().Eval(sim.context())[2], -0.5 * 9.81, 1e-9);
  }
  // Motor lag: a step command from 0 to 1 N reaches 1 - 1/e at t = tau.
  QuadrotorParams p;
  PlantInitialState s;
  s.rotor_thrust_N.setZero();
  DiagramBuilder b;
  auto* plant = b.AddSystem("plant", std::make_unique<RigidBodyQuadrotorPlant>(p, s));
  b.AddSystem("cmd", std::make_unique<Constant>(Eigen::VectorXd::Ones(4)));
  b.Connect("cmd.y", "plant.rotor_thrust_cmd_N");
  auto d = b.Build();
  SimulatorOptions opt;
  opt.step_s = p.motor_time_constant_s / 100;
  Simulator sim(*d, nullptr, opt);
  sim.AdvanceTo(p.motor_time_constant_s);
  EXPECT_NEAR(plant->rotor_thrust_output().Eval(sim.context())[0], 1 - std::exp(-1.0), 1e-9);
}

TEST(QuadrotorPlantTest, RotorSpeedMotorsHoverAndLagTheSpeed) {
  for (bool simbody : {false, true}) {
    QuadrotorParams p;
    p.motor_model = MotorModel::kRotorSpeed;
    p.motor_time_constant_s = 0.03;
    const double k = p.rotor_thrust_coefficient;
    const double hover = p.mass_kg * p.gravity_mps2 / 4;
    // The hover speed gives m g: sqrt(1.631 / 1.5e-6) = 1043 rad/s.
    const double omega_hover = std::sqrt(hover / k);
    EXPECT_NEAR(omega_hover, 1042.7, 0.1);
    {
      DiagramBuilder b;
      auto* plant = b.AddSystem("plant", MakePlant(simbody, p));
      // The command is a rotor speed.
      EXPECT_EQ(plant->rotor_thrust_cmd_input().name(), "rotor_speed_cmd_radps");
      b.AddSystem("cmd", std::make_unique<Constant>(Eigen::VectorXd::Constant(4, omega_hover)));
      b.Connect("cmd.y", "plant.rotor_speed_cmd_radps");
      auto d = b.Build();
      Simulator sim(*d);
      sim.AdvanceTo(0.5);
      EXPECT_LT(Eigen::Vector3d(plant->velocity_output().Eval(sim.context())).norm(), 1e-9);
      // The motor states are the speeds.
      const auto x = sim.context().leaf(*plant).continuous_state();
      EXPECT_NEAR(x[x.size() - 1], omega_hover, 1e-9);
    }
    // A step of the command to the speed of 9 N, cut to that of 4 N (the
    // limit): the speed lags, omega(t) = w1 + (w0 - w1) e^(-t / tau); the
    // thrust is k omega^2, not a lag of the thrust.
    DiagramBuilder b;
    auto* plant = b.AddSystem("plant", MakePlant(simbody, p));
    b.AddSystem("cmd", std::make_unique<Constant>(Eigen::VectorXd::Constant(4, std::sqrt(9.0 / k))));
    b.Connect("cmd.y", "plant.rotor_speed_cmd_radps");
    auto d = b.Build();
    SimulatorOptions o;
    o.step_s = 1e-4;
    Simulator sim(*d, nullptr, o);
    sim.AdvanceTo(0.03);
    const double w1 = std::sqrt(p.rotor_thrust_max_N / k);
    const double w = w1 + (omega_hover - w1) * std::exp(-1.0);
    const Eigen::Vector4d T = plant->rotor_thrust_output().Eval(sim.context());
    EXPECT_NEAR(T[0], k * w * w, 1e-6) << (simbody ? "simbody" : "rigid body");
    const double thrust_lag = p.rotor_thrust_max_N + (hover - p.rotor_thrust_max_N) * std::exp(-1.0);
    EXPECT_GT(std::abs(T[0] - thrust_lag), 0.05);  // a different model
  }
}

TEST(QuadrotorPlantTest, ThrustToWeightSetsTheRotorLimit) {
  QuadrotorParams p;
  p.thrust_to_weight = 2.0;
  EXPECT_NEAR(p.RotorThrustMaxN(), 2.0 * 0.665 * 9.81 / 4, 1e-12);
  p.Validate();
  p.thrust_to_weight = 0.8;
  try {
    p.Validate();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("thrust_to_weight"));
    EXPECT_THAT(e.what(), HasSubstr("at least 1"));
  }
  // Rotor-speed motors stop at the limit.
  QuadrotorParams q;
  q.motor_model = MotorModel::kRotorSpeed;
  q.thrust_to_weight = 2.0;
  DiagramBuilder b;
  auto* plant = b.AddSystem("plant", std::make_unique<RigidBodyQuadrotorPlant>(q));
  b.AddSystem("cmd", std::make_unique<Constant>(Eigen::VectorXd::Constant(4, 1e5)));
  b.Connect("cmd.y", "plant.rotor_speed_cmd_radps");
  auto d = b.Build();
  Simulator sim(*d);
  sim.AdvanceTo(1.0);
  const Eigen::Vector4d T = plant->rotor_thrust_output().Eval(sim.context());
  EXPECT_NEAR(T[0], q.RotorThrustMaxN(), 1e-6);
}

TEST(QuadrotorPlantTest, InitialStateFromRollPitchYawAndQuaternion) {
  PlantInitialState s;
  s.R_WB = PlantInitialState::FromRollPitchYaw(0.3, -0.2, 1.1);
  s.p_W = Eigen::Vector3d(1, 2, 3);
  s.w_B = Eigen::Vector3d(0.1, 0.2, 0.3);
  for (bool simbody : {false, true}) {
    auto plant = MakePlant(simbody, QuadrotorParams{}, s);
    auto c = plant->CreateDefaultContext();
    c->FixInput(plant->rotor_thrust_cmd_input(), Eigen::Vector4d::Zero());
    EXPECT_TRUE(plant->attitude_output().EvalRotation(*c).isApprox(s.R_WB, 1e-14));
    EXPECT_TRUE(Eigen::Vector3d(plant->angular_velocity_output().Eval(*c)).isApprox(s.w_B, 1e-14));
    const Eigen::VectorXd st = plant->state_output().Eval(*c);
    const Eigen::Quaterniond q(s.R_WB);
    EXPECT_NEAR(std::abs(st[6] * q.w() + st[7] * q.x() + st[8] * q.y() + st[9] * q.z()), 1.0, 1e-14);
    EXPECT_GE(st[6], 0.0);
  }
  const Eigen::Matrix3d R = PlantInitialState::FromQuaternion(0, 0, 0, 2);  // yaw 180 deg
  EXPECT_TRUE(R.isApprox(Eigen::Vector3d(-1, -1, 1).asDiagonal().toDenseMatrix(), 1e-15));
  EXPECT_THROW(PlantInitialState::FromQuaternion(0, 0, 0, 0), InputError);
  PlantInitialState bad;
  bad.R_WB(0, 0) = 2;
  try {
    RigidBodyQuadrotorPlant plant(QuadrotorParams{}, bad);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("initial R_WB is not a rotation"));
  }
}

TEST(QuadrotorPlantTest, SimbodyMatchesRigidBodyInADiagram) {
  // Different constant thrusts per rotor: the vehicle tumbles and climbs.
  QuadrotorParams p;
  p.motor_time_constant_s = 0.05;
  Eigen::VectorXd cmd(4);
  cmd << 1.9, 1.5, 1.7, 1.6;
  auto run = [&](bool simbody) {
    DiagramBuilder b;
    auto* plant = b.AddSystem("plant", MakePlant(simbody, p));
    b.AddSystem("cmd", std::make_unique<Constant>(cmd));
    b.Connect("cmd.y", "plant.rotor_thrust_cmd_N");
    auto d = b.Build();
    Simulator sim(*d);
    sim.AdvanceTo(2.0);
    return std::make_pair(Eigen::Vector3d(plant->position_output().Eval(sim.context())),
                          Eigen::Matrix3d(plant->attitude_output().EvalRotation(sim.context())));
  };
  const auto a = run(false), b = run(true);
  EXPECT_LT((a.first - b.first).norm(), 1e-8);
  EXPECT_LT(Eigen::AngleAxisd(a.second.transpose() * b.second).angle(), 1e-8);
  EXPECT_GT(Eigen::AngleAxisd(a.second).angle(), 0.1);  // it did rotate
}

}  // namespace
}  // namespace roterr
