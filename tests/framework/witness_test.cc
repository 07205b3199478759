// Witness functions: crossings located to the tolerance, actions fired in
// time order, and a witness that never crosses changes nothing.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "roterr/framework/context.h"
#include "roterr/framework/errors.h"
#include "roterr/framework/leaf_system.h"
#include "roterr/framework/simulator.h"

namespace roterr {
namespace {

constexpr double kG = 9.81;

// A ball: state (z, v), z'' = -g; at z = 0 falling it bounces (v = -e v)
// or stops the run. Bounce times go to its abstract state.
class Ball final : public LeafSystem {
 public:
  Ball(double z0, double e, bool stop) : e_(e) {
    DeclareContinuousState(Eigen::Vector2d(z0, 0.0), {"z", "v"});
    DeclareAbstractState(std::vector<double>{});
    if (stop)
      DeclareWitnessFunction("contact", WitnessDirection::kFalling, &Ball::Height,
                             WitnessFunction::Action::kStop);
    else
      DeclareWitnessFunction("contact", WitnessDirection::kFalling, &Ball::Height, &Ball::Bounce);
  }
  std::string type_name() const override { return "Ball"; }

 private:
  double Height(const LeafContext& c) const { return c.continuous_state()[0]; }
  bool Bounce(Context&, LeafContext& c) const {
    c.mutable_abstract_state<std::vector<double>>().push_back(c.time());
    auto x = c.mutable_continuous_state();
    x[1] = -e_ * x[1];
    return false;
  }
  void DoCalcTimeDerivatives(const LeafContext& c, VectorOut xdot) const override {
    xdot[0] = c.continuous_state()[1];
    xdot[1] = -kG;
  }
  double e_;
};

// The bounce times of a ball dropped from h0: t1 = sqrt(2 h0 / g), then
// each flight lasts 2 e^k v1 / g with v1 = g t1.
std::vector<double> BounceTimes(double h0, double e, int n) {
  std::vector<double> t = {std::sqrt(2 * h0 / kG)};
  const double v1 = kG * t[0];
  for (int k = 1; k < n; ++k) t.push_back(t.back() + 2 * std::pow(e, k) * v1 / kG);
  return t;
}

struct IntegratorCase {
  IntegratorType type;
  double step_s;
};

class BouncingBallTest : public ::testing::TestWithParam<IntegratorCase> {};

TEST_P(BouncingBallTest, BounceTimesMatchTheClosedFormTo1e9) {
  const double h0 = 1.0, e = 0.8;
  Ball ball(h0, e, false);
  SimulatorOptions o;
  o.integrator = GetParam().type;
  o.step_s = GetParam().step_s;
  Simulator sim(ball, nullptr, o);
  const std::vector<double> expected = BounceTimes(h0, e, 6);
  sim.AdvanceTo(expected.back() + 0.01);
  const auto& got = sim.context().leaf(ball).abstract_state<std::vector<double>>();
  ASSERT_EQ(got.size(), expected.size());
  double worst = 0;
  for (size_t k = 0; k < got.size(); ++k) {
    EXPECT_NEAR(got[k], expected[k], 1e-9) << k;
    worst = std::max(worst, std::abs(got[k] - expected[k]));
  }
  RecordProperty("largest_bounce_time_error_s", std::to_string(worst));
  std::printf("largest bounce time error: %.2e s\n", worst);
  EXPECT_EQ(sim.num_witness_crossings(), 6);
  EXPECT_FALSE(sim.stopped());
}

INSTANTIATE_TEST_SUITE_P(
    Integrators, BouncingBallTest,
    ::testing::Values(IntegratorCase{IntegratorType::kRk4, 1e-3},
                      IntegratorCase{IntegratorType::kRk4, 7e-3},
                      IntegratorCase{IntegratorType::kDormandPrince, 0.05}),
    [](const auto& info) {
      return std::string(info.param.type == IntegratorType::kRk4 ? "Rk4" : "DormandPrince") +
             std::to_string(static_cast<int>(info.param.step_s * 1000)) + "ms";
    });

TEST(WitnessTest, StopEndsTheRunAtTheCrossing) {
  Ball ball(2.0, 0.5, true);
  Simulator sim(ball);
  sim.AdvanceTo(10.0);
  ASSERT_TRUE(sim.stopped());
  EXPECT_NEAR(sim.context().time(), std::sqrt(2 * 2.0 / kG), 1e-9);
  EXPECT_NE(sim.stop_reason().find("witness 'contact' of block"), std::string::npos)
      << sim.stop_reason();
  const double t_stop = sim.context().time();
  sim.AdvanceTo(20.0);  // still stopped: returns at once
  EXPECT_EQ(sim.context().time(), t_stop);
  // Set back to the start, it runs again.
  sim.context().SetTime(0.0);
  sim.context().SetContinuousState(Eigen::Vector2d(2.0, 0.0));
  sim.AdvanceTo(0.5);
  EXPECT_FALSE(sim.stopped());
  EXPECT_DOUBLE_EQ(sim.context().time(), 0.5);
}

// x' = 1 from 0: witnesses x - a cross at t = a exactly.
class Clock final : public LeafSystem {
 public:
  Clock(double a, double b) : a_(a), b_(b) {
    DeclareContinuousState(Eigen::VectorXd::Zero(1), {"x"});
    DeclareAbstractState(std::vector<std::pair<std::string, double>>{});
    // Declared first but crossing later: fires second.
    DeclareWitnessFunction("late", WitnessDirection::kRising, &Clock::Late, &Clock::OnLate);
    DeclareWitnessFunction("early", WitnessDirection::kRising, &Clock::Early, &Clock::OnEarly);
    DeclareWitnessFunction("down", WitnessDirection::kFalling, &Clock::Early, &Clock::OnDown);
  }
  std::string type_name() const override { return "Clock"; }

 private:
  double Late(const LeafContext& c) const { return c.continuous_state()[0] - b_; }
  double Early(const LeafContext& c) const { return c.continuous_state()[0] - a_; }
  void Record(LeafContext& c, const char* name) const {
    c.mutable_abstract_state<std::vector<std::pair<std::string, double>>>().push_back(
        {name, c.time()});
  }
  void OnLate(LeafContext& c) const { Record(c, "late"); }
  void OnEarly(LeafContext& c) const { Record(c, "early"); }
  void OnDown(LeafContext& c) const { Record(c, "down"); }
  void DoCalcTimeDerivatives(const LeafContext&, VectorOut xdot) const override { xdot[0] = 1; }
  double a_, b_;
};

TEST(WitnessTest, TwoCrossingsInOneStepFireInTimeOrder) {
  Clock clock(0.0003, 0.0007);  // both inside the first 1 ms step
  Simulator sim(clock);
  sim.AdvanceTo(0.002);
  const auto& log =
      sim.context().leaf(clock).abstract_state<std::vector<std::pair<std::string, double>>>();
  ASSERT_EQ(log.size(), 2u);  // "down" is falling only: it never fires
  EXPECT_EQ(log[0].first, "early");
  EXPECT_NEAR(log[0].second, 0.0003, 1e-10);
  EXPECT_EQ(log[1].first, "late");
  EXPECT_NEAR(log[1].second, 0.0007, 1e-10);
  EXPECT_DOUBLE_EQ(sim.context().time(), 0.002);  // the run still ends where asked
}

TEST(WitnessTest, ObserverCrossingIsTheSameAtTwoStepSizes) {
  // y = cos(w t) crosses 0.3 falling at acos(0.3) / w: the same to 1e-9 at
  // 1 ms and 5 ms steps (the trajectory differs by RK4's error only).
  class Oscillator2 final : public LeafSystem {
   public:
    Oscillator2() { DeclareContinuousState(Eigen::Vector2d(1.0, 0.0), {"x", "v"}); }
    std::string type_name() const override { return "Oscillator2"; }

   private:
    void DoCalcTimeDerivatives(const LeafContext& c, VectorOut xdot) const override {
      xdot[0] = c.continuous_state()[1];
      xdot[1] = -4.0 * c.continuous_state()[0];
    }
  };
  Oscillator2 osc;
  std::vector<double> crossings;
  for (double step : {1e-3, 5e-3}) {
    SimulatorOptions o;
    o.step_s = step;
    Simulator sim(osc, nullptr, o);
    double t_cross = -1;
    sim.AddWitness(
        "band", WitnessDirection::kFalling,
        [](const Context& c) { return c.continuous_state()[0] - 0.3; },
        [&](double t, const Context&) {
          if (t_cross < 0) t_cross = t;
        });
    sim.AdvanceTo(1.0);
    crossings.push_back(t_cross);
  }
  // Observers do not end steps: the run is bit for bit the run without one.
  {
    Simulator with(osc), without(osc);
    with.AddWitness(
        "band", WitnessDirection::kBoth,
        [](const Context& c) { return c.continuous_state()[0] - 0.3; },
        [](double, const Context&) {});
    with.AdvanceTo(1.0);
    without.AdvanceTo(1.0);
    EXPECT_GT(with.num_witness_crossings(), 0);
    EXPECT_EQ(with.num_steps(), without.num_steps());
    EXPECT_EQ(with.context().continuous_state(), without.context().continuous_state());
  }
  const double exact = std::acos(0.3) / 2.0;
  EXPECT_NEAR(crossings[0], exact, 1e-9);
  EXPECT_NEAR(crossings[1], exact, 1e-7);  // RK4's own error at 5 ms
  EXPECT_NEAR(crossings[0], crossings[1], 1e-6);
}

// A witness that never crosses leaves the run bit for bit as it was.
class Decay final : public LeafSystem {
 public:
  explicit Decay(bool witness) {
    DeclareContinuousState(Eigen::Vector2d(1.0, -0.5), {"a", "b"});
    if (witness)
      DeclareWitnessFunction("never", WitnessDirection::kBoth, &Decay::Never,
                             WitnessFunction::Action::kStop);
  }
  std::string type_name() const override { return "Decay"; }

 private:
  double Never(const LeafContext& c) const { return 10.0 + c.continuous_state()[0]; }
  void DoCalcTimeDerivatives(const LeafContext& c, VectorOut xdot) const override {
    xdot[0] = -c.continuous_state()[0] + c.continuous_state()[1];
    xdot[1] = -2.0 * c.continuous_state()[1];
  }
};

TEST(WitnessTest, AWitnessThatNeverCrossesChangesNothing) {
  for (IntegratorType type : {IntegratorType::kRk4, IntegratorType::kDormandPrince}) {
    SimulatorOptions o;
    o.integrator = type;
    Decay plain(false), watched(true);
    Simulator a(plain, nullptr, o), b(watched, nullptr, o);
    a.AdvanceTo(3.0);
    b.AdvanceTo(3.0);
    EXPECT_EQ(a.context().continuous_state(), b.context().continuous_state());
    EXPECT_EQ(a.num_steps(), b.num_steps());
    EXPECT_EQ(b.num_witness_crossings(), 0);
  }
}

// A discrete update counts the crossings of x = cos(2 t) through 0, both ways.
class ZeroCounter final : public LeafSystem {
 public:
  ZeroCounter() {
    DeclareContinuousState(Eigen::Vector2d(1.0, 0.0), {"x", "v"});
    DeclareDiscreteState(Eigen::VectorXd::Zero(1), {"count"});
    DeclareWitnessFunction("zero", WitnessDirection::kBoth, &ZeroCounter::X, &ZeroCounter::Count);
  }
  std::string type_name() const override { return "ZeroCounter"; }

 private:
  double X(const LeafContext& c) const { return c.continuous_state()[0]; }
  void Count(const LeafContext& c, VectorOut next) const { next[0] = c.discrete_state()[0] + 1; }
  void DoCalcTimeDerivatives(const LeafContext& c, VectorOut xdot) const override {
    xdot[0] = c.continuous_state()[1];
    xdot[1] = -4.0 * c.continuous_state()[0];
  }
};

TEST(WitnessTest, DiscreteUpdateAction) {
  ZeroCounter z;
  Simulator sim(z);
  sim.AdvanceTo(10.0);  // zeros of cos(2t) at pi/4 + k pi/2: 6 below 10 s (k = 0..5)
  EXPECT_EQ(sim.context().discrete_state()[0], 6.0);
}

TEST(WitnessTest, BadDeclarationsAndOptionsAreRefused) {
  SimulatorOptions o;
  o.witness_time_tolerance_s = 0;
  Ball ball(1, 0.5, true);
  EXPECT_THROW(Simulator(ball, nullptr, o), InputError);
  Simulator sim(ball);
  EXPECT_THROW(sim.AddWitness("x", WitnessDirection::kBoth, nullptr, nullptr), InputError);
}

}  // namespace
}  // namespace roterr
