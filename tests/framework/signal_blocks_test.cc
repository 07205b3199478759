// The signal primitives: saturation, first-order lag, discrete delay, mux
// and demux, random source. Topology, values worked out by hand, errors.

#include <cmath>
#include <numeric>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "roterr/framework/diagram_builder.h"
#include "roterr/framework/primitives/constant.h"
#include "roterr/framework/primitives/discrete_delay.h"
#include "roterr/framework/primitives/first_order_lag.h"
#include "roterr/framework/primitives/integrator.h"
#include "roterr/framework/primitives/mux.h"
#include "roterr/framework/primitives/random_source.h"
#include "roterr/framework/primitives/saturation.h"
#include "roterr/framework/simulator.h"

namespace roterr {
namespace {

using ::testing::HasSubstr;

template <typename F>
std::string ErrorOf(F make) {
  try {
    make();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(SaturationTest, ClampsEachComponent) {
  DiagramBuilder b;
  b.AddSystem("c", std::make_unique<Constant>(Eigen::Vector3d(-5, 0.5, 7)));
  auto* s = b.AddSystem("s", std::make_unique<Saturation>(Eigen::Vector3d(-1, 0, 0),
                                                          Eigen::Vector3d(1, 1, 2)));
  b.Connect("c.y", "s.u");
  auto d = b.Build();
  EXPECT_EQ(s->num_input_ports(), 1);
  EXPECT_EQ(s->u().size(), 3);
  auto c = d->CreateDefaultContext();
  EXPECT_EQ(Eigen::Vector3d(s->y().Eval(*c)), Eigen::Vector3d(-1, 0.5, 2));
  EXPECT_THAT(ErrorOf([] { Saturation(Eigen::Vector2d(0, 2), Eigen::Vector2d(1, 1)); }),
              HasSubstr("component 1 has lower 2"));
  EXPECT_THAT(ErrorOf([] { Saturation(Eigen::Vector2d(0, 0), Eigen::Vector3d(1, 1, 1)); }),
              HasSubstr("one size"));
}

TEST(FirstOrderLagTest, StepResponseIsOneMinusExp) {
  DiagramBuilder b;
  b.AddSystem("one", std::make_unique<Constant>(Eigen::Vector2d(1, -2)));
  auto* lag = b.AddSystem("lag", std::make_unique<FirstOrderLag>(0.1, Eigen::Vector2d(0, 0)));
  b.Connect("one.y", "lag.u");
  auto d = b.Build();
  SimulatorOptions o;
  o.step_s = 1e-4;
  Simulator sim(*d, nullptr, o);
  sim.AdvanceTo(0.1);
  const Eigen::Vector2d y = lag->y().Eval(sim.context());
  // y(tau) = u (1 - e^-1).
  EXPECT_NEAR(y[0], 1 - std::exp(-1.0), 1e-9);
  EXPECT_NEAR(y[1], -2 * (1 - std::exp(-1.0)), 1e-9);
  EXPECT_THAT(ErrorOf([] { FirstOrderLag(0.0, Eigen::VectorXd::Zero(1)); }),
              HasSubstr("time_constant_s is 0"));
}

TEST(DiscreteDelayTest, PutsOutTheSampleTakenDelayStepsEarlier) {
  // A ramp u = t, sampled every 0.1 s and delayed 3 samples.
  DiagramBuilder b;
  b.AddSystem("one", std::make_unique<Constant>(Eigen::VectorXd::Ones(1)));
  b.AddSystem("ramp", std::make_unique<Integrator>(1));
  auto* delay = b.AddSystem(
      "delay", std::make_unique<DiscreteDelay>(0.1, 3, Eigen::VectorXd::Constant(1, -1.0)));
  b.Connect("one.y", "ramp.u");
  b.Connect("ramp.y", "delay.u");
  auto d = b.Build();
  Simulator sim(*d);
  auto y = [&] { return delay->y().Eval(sim.context())[0]; };
  sim.AdvanceTo(0.25);  // samples at 0, 0.1, 0.2: none through yet
  EXPECT_EQ(y(), -1.0);
  sim.AdvanceTo(0.35);  // the sample at 0.3 put out the one from t = 0
  EXPECT_NEAR(y(), 0.0, 1e-12);
  sim.AdvanceTo(0.75);  // at 0.7: the sample from 0.4
  EXPECT_NEAR(y(), 0.4, 1e-12);
  EXPECT_EQ(delay->y().state_view(), OutputPort::StateView::kDiscrete);
  EXPECT_THAT(ErrorOf([] { DiscreteDelay(0.1, -1, Eigen::VectorXd::Zero(1)); }),
              HasSubstr("delay_steps is -1"));
}

TEST(DiscreteDelayTest, ZeroStepsIsAZeroOrderHold) {
  DiagramBuilder b;
  b.AddSystem("one", std::make_unique<Constant>(Eigen::VectorXd::Ones(1)));
  b.AddSystem("ramp", std::make_unique<Integrator>(1));
  auto* delay = b.AddSystem("delay",
                            std::make_unique<DiscreteDelay>(0.1, 0, Eigen::VectorXd::Zero(1)));
  b.Connect("one.y", "ramp.u");
  b.Connect("ramp.y", "delay.u");
  auto d = b.Build();
  Simulator sim(*d);
  sim.AdvanceTo(0.25);
  EXPECT_NEAR(delay->y().Eval(sim.context())[0], 0.2, 1e-12);
}

TEST(MuxDemuxTest, StackAndSplitRoundTrip) {
  DiagramBuilder b;
  b.AddSystem("a", std::make_unique<Constant>(Eigen::Vector2d(1, 2)));
  b.AddSystem("b", std::make_unique<Constant>(Eigen::VectorXd::Constant(1, 3)));
  b.AddSystem("c", std::make_unique<Constant>(Eigen::Vector3d(4, 5, 6)));
  auto* mux = b.AddSystem("mux", std::make_unique<Mux>(std::vector<int>{2, 1, 3}));
  auto* demux = b.AddSystem("demux", std::make_unique<Demux>(std::vector<int>{4, 2}));
  b.Connect("a.y", "mux.u0");
  b.Connect("b.y", "mux.u1");
  b.Connect("c.y", "mux.u2");
  b.Connect("mux.y", "demux.u");
  auto d = b.Build();
  EXPECT_EQ(mux->num_input_ports(), 3);
  EXPECT_EQ(mux->y().size(), 6);
  EXPECT_EQ(demux->num_output_ports(), 2);
  auto c = d->CreateDefaultContext();
  EXPECT_EQ(Eigen::Vector4d(demux->get_output_port(0).Eval(*c)), Eigen::Vector4d(1, 2, 3, 4));
  EXPECT_EQ(Eigen::Vector2d(demux->get_output_port(1).Eval(*c)), Eigen::Vector2d(5, 6));
  EXPECT_EQ(demux->get_output_port(1).name(), "y1");
  EXPECT_THAT(ErrorOf([] { Mux(std::vector<int>{2, 0}); }), HasSubstr("size 1 is 0"));
  EXPECT_THAT(ErrorOf([] { Demux(std::vector<int>(17, 1)); }), HasSubstr("1 to 16 sizes"));
}

TEST(RandomSourceTest, SeededGaussianWithItsMomentsAndHeldBetweenSamples) {
  RandomSource::Options o;
  o.size = 2;
  o.mean = 1.0;
  o.stddev = 0.5;
  o.seed = 42;
  o.period_s = 0.01;
  DiagramBuilder b;
  auto* r = b.AddSystem("r", std::make_unique<RandomSource>(o));
  auto d = b.Build();
  Simulator sim(*d);
  std::vector<double> x;
  double held = 0;
  for (int k = 0; k < 20000; ++k) {
    sim.AdvanceTo(k * 0.01 + 0.005);
    const Eigen::Vector2d y = r->y().Eval(sim.context());
    // The value is the counter-based number of sample k.
    ASSERT_EQ(y[0], 1.0 + 0.5 * CounterGaussian(42, k, 0)) << k;
    x.push_back(y[0]);
    x.push_back(y[1]);
    if (k == 100) held = y[0];
  }
  const double mean = std::accumulate(x.begin(), x.end(), 0.0) / x.size();
  double var = 0;
  for (double v : x) var += (v - mean) * (v - mean);
  var /= x.size() - 1;
  EXPECT_NEAR(mean, 1.0, 0.01);          // 4 sigma of the mean: 4 * 0.5 / 200
  EXPECT_NEAR(std::sqrt(var), 0.5, 0.01);
  EXPECT_NE(held, 0.0);
  // Another seed, other numbers; the same seed, the same.
  EXPECT_NE(CounterGaussian(43, 100, 0), CounterGaussian(42, 100, 0));
  EXPECT_EQ(CounterGaussian(42, 100, 0), CounterGaussian(42, 100, 0));
  EXPECT_NE(CounterGaussian(42, 100, 0), CounterGaussian(42, 100, 1));
}

TEST(RandomSourceTest, UniformStaysInItsInterval) {
  double lo = 1, hi = 0, sum = 0;
  const int n = 100000;
  for (int k = 0; k < n; ++k) {
    const double u = CounterUniform01(7, k, 0);
    lo = std::min(lo, u);
    hi = std::max(hi, u);
    sum += u;
  }
  EXPECT_GE(lo, 0.0);
  EXPECT_LT(hi, 1.0);
  EXPECT_NEAR(sum / n, 0.5, 0.005);
  RandomSource::Options o;
  o.distribution = RandomDistribution::kUniform;
  o.low = 2;
  o.high = 1;
  EXPECT_THAT(ErrorOf([&] { RandomSource r(o); }), HasSubstr("must be below high"));
  o.distribution = RandomDistribution::kGaussian;
  o.stddev = -1;
  EXPECT_THAT(ErrorOf([&] { RandomSource r(o); }), HasSubstr("stddev is -1"));
}

}  // namespace
}  // namespace roterr
