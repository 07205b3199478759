// The ground block: a falling quadrotor's contact located to 1e-9 s, the
// run stopped there or the plant bounced with its restitution.
#include <cmath>
#include <memory>

#include <gtest/gtest.h>

#include "roterr/framework/diagram_builder.h"
#include "roterr/framework/errors.h"
#include "roterr/framework/simulator.h"
#include "roterr/plants/ground.h"
#include "roterr/plants/quadrotor_plant.h"

namespace roterr {
namespace {

// A plant dropped from h with the rotors off, onto the ground.
std::unique_ptr<Diagram> Drop(double h, const GroundParams& ground, bool simbody) {
  QuadrotorParams p;
  p.motor_time_constant_s = 0;
  PlantInitialState s;
  s.p_W = Eigen::Vector3d(0.3, -0.2, h);
  DiagramBuilder b;
  if (simbody)
    b.AddSystem("plant", std::make_unique<SimbodyQuadrotorPlant>(p, RotorModel::kForces, s));
  else
    b.AddSystem("plant", std::make_unique<RigidBodyQuadrotorPlant>(p, s));
  b.AddSystem("ground", std::make_unique<Ground>(ground));
  b.Connect("plant.position_W", "ground.position_W");
  b.ExportInput(b.GetSystem("plant").GetInputPort("rotor_thrust_cmd_N"), "cmd");
  return b.Build("drop");
}

TEST(GroundTest, StopsAtTheContactTime) {
  for (bool simbody : {false, true}) {
    GroundParams g;
    g.height_m = 0.5;
    auto d = Drop(2.5, g, simbody);
    Simulator sim(*d);
    sim.context().FixInput(d->GetInputPort("cmd"), Eigen::Vector4d::Zero());
    sim.AdvanceTo(5.0);
    ASSERT_TRUE(sim.stopped()) << simbody;
    // Free fall from 2.5 m to 0.5 m: t = sqrt(2 * 2 / g).
    EXPECT_NEAR(sim.context().time(), std::sqrt(4.0 / 9.81), 1e-9) << simbody;
    EXPECT_NE(sim.stop_reason().find("block 'ground'"), std::string::npos);
  }
}

TEST(GroundTest, BouncesWithItsRestitutionUntilLanded) {
  GroundParams g;
  g.contact = GroundContact::kBounce;
  g.restitution = 0.5;
  g.min_bounce_speed_mps = 0.5;
  auto d = Drop(1.0, g, false);
  Simulator sim(*d);
  sim.context().FixInput(d->GetInputPort("cmd"), Eigen::Vector4d::Zero());
  // Impact speed sqrt(2 g h) = 4.43 m/s; bounces at 2.21, 1.11, 0.55, then
  // 0.28 m/s < 0.5: landed, the run ends at the fourth contact.
  const double g0 = 9.81, t1 = std::sqrt(2.0 / g0), v1 = g0 * t1;
  const double t4 = t1 + 2 * (0.5 + 0.25 + 0.125) * v1 / g0;
  sim.AdvanceTo(10.0);
  ASSERT_TRUE(sim.stopped());
  EXPECT_NEAR(sim.context().time(), t4, 1e-9);
  EXPECT_EQ(sim.num_witness_crossings(), 4);
}

TEST(GroundTest, ParametersAreChecked) {
  GroundParams g;
  g.restitution = 1.5;
  EXPECT_THROW(Ground{g}, InputError);
  g.restitution = 0.5;
  g.min_bounce_speed_mps = -1;
  EXPECT_THROW(Ground{g}, InputError);
}

}  // namespace
}  // namespace roterr
