// Rotor drag, wind and the state estimate: hand-derived values, statistics
// of the seeded noise, registry entries and errors.

#include <cmath>
#include <numeric>

#include <Eigen/Geometry>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "roterr/blocks/environment.h"
#include "roterr/framework/diagram_builder.h"
#include "roterr/framework/primitives/constant.h"
#include "roterr/framework/simulator.h"

namespace roterr {
namespace {

using ::testing::HasSubstr;

// p_W = (t, 2t, 0), v_W = (1, 2, 0), R_WB = Rz(t), w_B = (0, 0, 1).
class MovingSource final : public LeafSystem {
 public:
  MovingSource() {
    DeclareVectorOutputPort("position_W", 3, &MovingSource::P, PortDeps::None());
    DeclareVectorOutputPort("velocity_W", 3, &MovingSource::V, PortDeps::None());
    DeclareRotationOutputPort("R_WB", &MovingSource::R, PortDeps::None());
    DeclareVectorOutputPort("w_B", 3, &MovingSource::W, PortDeps::None());
  }
  std::string type_name() const override { return "MovingSource"; }

 private:
  void P(const LeafContext& c, VectorOut y) const { y = Eigen::Vector3d(c.time(), 2 * c.time(), 0); }
  void V(const LeafContext&, VectorOut y) const { y = Eigen::Vector3d(1, 2, 0); }
  void R(const LeafContext& c, Eigen::Map<Eigen::Matrix3d> R) const {
    R = Eigen::AngleAxisd(c.time(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  }
  void W(const LeafContext&, VectorOut y) const { y = Eigen::Vector3d(0, 0, 1); }
};

TEST(RotorDragTest, OpposesTheAirspeedWithTheBodyCoefficients) {
  // Yawed 90 deg, flying along +x_W = -y_B: the drag is d_y along -x_W.
  DiagramBuilder b;
  b.AddSystem("v", std::make_unique<Constant>(Eigen::Vector3d(1, 0, 0)));
  b.AddSystem("wind", std::make_unique<Constant>(Eigen::Vector3d(0, 0, 0)));
  auto* src = b.AddSystem("src", std::make_unique<MovingSource>());
  RotorDragParams p;
  p.drag_Ns_per_m_B = Eigen::Vector3d(0.3, 0.2, 0.05);
  auto* drag = b.AddSystem("drag", std::make_unique<RotorDrag>(p));
  (void)src;
  b.Connect("v.y", "drag.velocity_W");
  b.Connect("src.R_WB", "drag.R_WB");
  b.Connect("wind.y", "drag.wind_W");
  auto d = b.Build();
  auto c = d->CreateDefaultContext();
  c->SetTime(M_PI / 2);
  const Eigen::Vector3d f = drag->GetOutputPort("force_N_W").Eval(*c);
  EXPECT_NEAR(f.x(), -0.2, 1e-15);
  EXPECT_NEAR(f.y(), 0.0, 1e-15);
  EXPECT_NEAR(f.z(), 0.0, 1e-15);
}

TEST(RotorDragTest, NoForceWhenMovingWithTheWind) {
  DiagramBuilder b;
  b.AddSystem("v", std::make_unique<Constant>(Eigen::Vector3d(3, -1, 0.5)));
  auto* src = b.AddSystem("src", std::make_unique<MovingSource>());
  (void)src;
  auto* drag = b.AddSystem("drag", std::make_unique<RotorDrag>());
  b.Connect("v.y", "drag.velocity_W");
  b.Connect("v.y", "drag.wind_W");
  b.Connect("src.R_WB", "drag.R_WB");
  auto d = b.Build();
  auto c = d->CreateDefaultContext();
  c->SetTime(0.7);
  EXPECT_EQ(Eigen::Vector3d(drag->GetOutputPort("force_N_W").Eval(*c)), Eigen::Vector3d::Zero());
  RotorDragParams bad;
  bad.drag_Ns_per_m_B.x() = -1;
  try {
    RotorDrag r(bad);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("drag_Ns_per_m_B"));
  }
}

TEST(WindTest, WithoutTurbulenceItIsTheMean) {
  WindParams p;
  p.turbulence_stddev_mps.setZero();
  DiagramBuilder b;
  auto* w = b.AddSystem("wind", std::make_unique<Wind>(p));
  auto d = b.Build();
  Simulator sim(*d);
  sim.AdvanceTo(0.5);
  EXPECT_EQ(Eigen::Vector3d(w->GetOutputPort("wind_W").Eval(sim.context())), p.mean_W);
}

TEST(WindTest, TurbulenceHasItsStandardDeviationAndCorrelationTime) {
  // sigma 0.6 m/s, L = 5 m at 5 m/s: correlation time 1 s. 2000 s of it
  // holds about 1000 independent stretches, so the estimates are within a
  // few percent.
  WindParams p;
  p.mean_W = Eigen::Vector3d(5, 0, 0);
  p.turbulence_stddev_mps = Eigen::Vector3d(0.6, 0.6, 0.6);
  p.length_scale_m = Eigen::Vector3d(5, 5, 5);
  p.period_s = 0.01;
  p.seed = 3;
  DiagramBuilder b;
  auto* w = b.AddSystem("wind", std::make_unique<Wind>(p));
  auto d = b.Build();
  SimulatorOptions o;
  o.step_s = 0.01;
  Simulator sim(*d, nullptr, o);
  std::vector<double> g;
  for (int k = 0; k < 200000; ++k) {
    sim.AdvanceTo(k * 0.01);
    g.push_back(w->GetOutputPort("wind_W").Eval(sim.context())[1]);
  }
  const double mean = std::accumulate(g.begin(), g.end(), 0.0) / g.size();
  double var = 0, lag = 0;
  for (size_t i = 0; i < g.size(); ++i) var += (g[i] - mean) * (g[i] - mean);
  for (size_t i = 0; i + 100 < g.size(); ++i) lag += (g[i] - mean) * (g[i + 100] - mean);
  var /= g.size();
  lag /= g.size() - 100;
  EXPECT_NEAR(std::sqrt(var), 0.6, 0.6 * 0.1);
  EXPECT_NEAR(lag / var, std::exp(-1.0), 0.08);  // correlation after 1 s
  EXPECT_NEAR(mean, 0.0, 0.1);
}

TEST(StateEstimateTest, WithoutNoiseItIsTheStateDelayed) {
  StateEstimateParams p;
  p.position_stddev_m = p.velocity_stddev_mps = p.attitude_stddev_rad = p.rate_stddev_radps = 0;
  p.period_s = 0.01;
  p.delay_steps = 5;
  DiagramBuilder b;
  b.AddSystem("src", std::make_unique<MovingSource>());
  auto* est = b.AddSystem("est", std::make_unique<StateEstimate>(p));
  for (const char* port : {"position_W", "velocity_W", "R_WB", "w_B"})
    b.Connect(std::string("src.") + port, std::string("est.") + port);
  auto d = b.Build();
  Simulator sim(*d);
  sim.AdvanceTo(0.03);  // the first sample (t = 0) until t = 0.05
  EXPECT_NEAR(est->GetOutputPort("position_W").Eval(sim.context())[0], 0.0, 1e-15);
  sim.AdvanceTo(0.205);  // the sample of t = 0.15
  const Eigen::Vector3d p_W = est->GetOutputPort("position_W").Eval(sim.context());
  EXPECT_NEAR(p_W.x(), 0.15, 1e-12);
  EXPECT_NEAR(p_W.y(), 0.30, 1e-12);
  const Eigen::Matrix3d R = est->GetOutputPort("R_WB").EvalRotation(sim.context());
  EXPECT_TRUE(R.isApprox(Eigen::AngleAxisd(0.15, Eigen::Vector3d::UnitZ()).toRotationMatrix(),
                         1e-12));
  EXPECT_EQ(Eigen::Vector3d(est->GetOutputPort("w_B").Eval(sim.context())),
            Eigen::Vector3d(0, 0, 1));
}

TEST(StateEstimateTest, NoiseHasItsStandardDeviationAndAttitudesStayRotations) {
  StateEstimateParams p;
  p.position_stddev_m = 0.02;
  p.attitude_stddev_rad = 0.01;
  p.delay_steps = 0;
  p.period_s = 0.001;
  p.seed = 9;
  DiagramBuilder b;
  b.AddSystem("src", std::make_unique<MovingSource>());
  auto* est = b.AddSystem("est", std::make_unique<StateEstimate>(p));
  for (const char* port : {"position_W", "velocity_W", "R_WB", "w_B"})
    b.Connect(std::string("src.") + port, std::string("est.") + port);
  auto d = b.Build();
  Simulator sim(*d);
  double sum2 = 0, angle2 = 0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    sim.AdvanceTo(k * 0.001);
    const double t = sim.context().time();
    const Eigen::Vector3d p_W = est->GetOutputPort("position_W").Eval(sim.context());
    sum2 += (p_W.x() - t) * (p_W.x() - t);
    const Eigen::Matrix3d R = est->GetOutputPort("R_WB").EvalRotation(sim.context());
    ASSERT_NEAR((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 0, 1e-12);
    const Eigen::Matrix3d E =
        Eigen::AngleAxisd(t, Eigen::Vector3d::UnitZ()).toRotationMatrix().transpose() * R;
    angle2 += std::pow(Eigen::AngleAxisd(E).angle(), 2);
  }
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.02, 0.02 * 0.05);
  // The angle of a rotation vector with 3 N(0, s^2) components: E[angle^2] = 3 s^2.
  EXPECT_NEAR(std::sqrt(angle2 / n), std::sqrt(3.0) * 0.01, 0.01 * 0.1);
}

}  // namespace
}  // namespace roterr
