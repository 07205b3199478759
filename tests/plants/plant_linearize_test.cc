// The quadrotor plants linearized at hover against the hand-derived model:
// with R_WB = R0 Exp(dtheta) and the rotors at m g / 4 each,
//   d(p)/dt = v,  d(v)/dt = R0 [0 g 0; -g 0 0; 0 0 0] dtheta + R0 e_z sum(df) / m,
//   d(dtheta)/dt = w_B,  d(w_B)/dt = J^-1 (torque of df)  (no gyroscopic term at w = 0).
#include <map>
#include <string>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "roterr/framework/linearize.h"
#include "roterr/plants/quadrotor_plant.h"

namespace roterr {
namespace {

QuadrotorParams Ideal() {
  QuadrotorParams p;
  p.motor_time_constant_s = 0;
  return p;
}

LinearModel AtHover(const QuadrotorPlant& plant, double yaw) {
  auto ctx = plant.CreateDefaultContext();
  PlantInitialState s;
  s.p_W = Eigen::Vector3d(1, -2, 3);
  s.R_WB = PlantInitialState::FromRollPitchYaw(0, 0, yaw);
  plant.SetInitialState(ctx->leaf(plant), s);
  const QuadrotorParams& p = plant.params();
  ctx->FixInput(plant.rotor_thrust_cmd_input(),
                Eigen::Vector4d::Constant(p.mass_kg * p.gravity_mps2 / 4));
  return Linearize(plant, *ctx, {&plant.rotor_thrust_cmd_input()}, {&plant.attitude_output()});
}

int Index(const LinearModel& m, const std::string& name) {
  for (size_t i = 0; i < m.state_names.size(); ++i)
    if (m.state_names[i] == name) return static_cast<int>(i);
  ADD_FAILURE() << "no state " << name;
  return 0;
}

void ExpectHandDerived(const LinearModel& m, const QuadrotorParams& p, double yaw,
                       const std::string& w_name) {
  ASSERT_EQ(m.num_states(), 12);
  const double g = p.gravity_mps2;
  Eigen::Matrix3d tilt;
  tilt << 0, g, 0, -g, 0, 0, 0, 0, 0;
  const Eigen::Matrix3d R0 = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d dv_dtheta = R0 * tilt;
  const char* xyz[] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    const int p_i = Index(m, std::string("p_W.") + xyz[i]);
    const int v_i = Index(m, std::string("v_W.") + xyz[i]);
    const int th_i = Index(m, std::string("q_WB.dtheta_") + xyz[i]);
    for (int j = 0; j < 3; ++j) {
      const int v_j = Index(m, std::string("v_W.") + xyz[j]);
      const int th_j = Index(m, std::string("q_WB.dtheta_") + xyz[j]);
      const int w_j = Index(m, w_name + xyz[j]);
      EXPECT_NEAR(m.A(p_i, v_j), i == j ? 1.0 : 0.0, 1e-7);
      EXPECT_NEAR(m.A(v_i, th_j), dv_dtheta(i, j), 1e-6) << i << j;
      EXPECT_NEAR(m.A(th_i, w_j), i == j ? 1.0 : 0.0, 1e-7);
    }
    for (int r = 0; r < 4; ++r) EXPECT_NEAR(m.B(v_i, r), i == 2 ? 1 / p.mass_kg : 0.0, 1e-7);
  }
  // Equal extra thrust on all four rotors turns nothing.
  for (int j = 0; j < 3; ++j) {
    const int w_j = Index(m, w_name + xyz[j]);
    EXPECT_NEAR(m.B.row(w_j).sum(), 0.0, 1e-6);
    EXPECT_LT(m.A.row(w_j).cwiseAbs().maxCoeff(), 1e-6);  // no gyroscopic terms at rest
  }
  // The attitude output in rotation-vector coordinates: C = [0 I 0] on dtheta.
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      EXPECT_NEAR(m.C(i, Index(m, std::string("q_WB.dtheta_") + xyz[j])), i == j, 1e-7);
}

TEST(PlantLinearizeTest, RigidBodyAtHoverLevelAndYawed) {
  RigidBodyQuadrotorPlant plant(Ideal());
  for (double yaw : {0.0, 0.8}) {
    SCOPED_TRACE(yaw);
    ExpectHandDerived(AtHover(plant, yaw), plant.params(), yaw, "w_B.");
  }
}

TEST(PlantLinearizeTest, SimbodyAtLevelHoverIsTheSame) {
  // Simbody's generalized speeds hold w_W; level, it equals w_B.
  SimbodyQuadrotorPlant plant(Ideal());
  const LinearModel m = AtHover(plant, 0.0);
  EXPECT_EQ(m.state_names[0], "q_WB.dtheta_x");
  ExpectHandDerived(m, plant.params(), 0.0, "w_W.");
}

TEST(PlantLinearizeTest, MotorStatesAreLinearizedToo) {
  QuadrotorParams p;  // motors with a time constant: 4 more states
  ASSERT_GT(p.motor_time_constant_s, 0);
  RigidBodyQuadrotorPlant plant(p);
  const LinearModel m = AtHover(plant, 0.0);
  ASSERT_EQ(m.num_states(), 16);
  const int r0 = Index(m, "rotor_thrust_0");
  EXPECT_NEAR(m.A(r0, r0), -1 / p.motor_time_constant_s, 1e-6);
  EXPECT_NEAR(m.B(r0, 0), 1 / p.motor_time_constant_s, 1e-6);
}

}  // namespace
}  // namespace roterr
