#include "roterr/framework/simulator.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "roterr/framework/diagram_builder.h"
#include "roterr/framework/primitives/constant.h"
#include "roterr/framework/primitives/gain.h"
#include "roterr/framework/primitives/integrator.h"
#include "roterr/framework/primitives/logger.h"
#include "roterr/framework/primitives/zero_order_hold.h"
#include "test_blocks.h"

namespace roterr {
namespace {

using ::testing::HasSubstr;

// The SimulationError that stops sim.AdvanceTo(t), or a test failure.
std::string StopMessage(Simulator* sim, double t) {
  try {
    sim->AdvanceTo(t);
  } catch (const SimulationError& e) {
    return e.what();
  }
  ADD_FAILURE() << "AdvanceTo(" << t << ") did not stop with a SimulationError";
  return "";
}

// x' = -lambda x as a gain feeding an integrator: x(t) = x0 exp(-lambda t).
std::unique_ptr<Diagram> Decay(double lambda, double x0) {
  DiagramBuilder b;
  auto* x = b.AddSystem("x", std::make_unique<Integrator>(1, Eigen::VectorXd::Constant(1, x0)));
  auto* k = b.AddSystem("k", std::make_unique<Gain>(1, -lambda));
  b.Connect(x->y(), k->u());
  b.Connect(k->y(), x->u());
  return b.Build("decay");
}

double FinalDecayError(double step, IntegratorType type) {
  auto d = Decay(2.0, 1.0);
  SimulatorOptions opt;
  opt.integrator = type;
  opt.step_s = step;
  Simulator sim(*d, nullptr, opt);
  sim.AdvanceTo(1.0);
  return std::abs(sim.context().continuous_state()[0] - std::exp(-2.0));
}

TEST(SimulatorTest, Rk4ExponentialDecay) {
  EXPECT_LT(FinalDecayError(1e-3, IntegratorType::kRk4), 1e-13);
}

TEST(SimulatorTest, Rk4HarmonicOscillator) {
  test::Oscillator osc(3.0, 1.0, 0.0);
  SimulatorOptions opt;
  opt.step_s = 1e-3;
  Simulator sim(osc, nullptr, opt);
  sim.AdvanceTo(2.0);
  const auto x = sim.context().continuous_state();
  EXPECT_NEAR(x[0], std::cos(6.0), 1e-10);
  EXPECT_NEAR(x[1], -3.0 * std::sin(6.0), 1e-10);
  EXPECT_EQ(sim.num_steps(), 2000);
}

TEST(SimulatorTest, Rk4ConvergesWithOrderFour) {
  // Halving the step divides the error by 2^p; measure p on the oscillator.
  auto error = [](double h) {
    test::Oscillator osc(3.0, 1.0, 0.0);
    SimulatorOptions opt;
    opt.step_s = h;
    Simulator sim(osc, nullptr, opt);
    sim.AdvanceTo(2.0);
    return std::abs(sim.context().continuous_state()[0] - std::cos(6.0));
  };
  const double e1 = error(0.02), e2 = error(0.01), e3 = error(0.005);
  const double p1 = std::log2(e1 / e2), p2 = std::log2(e2 / e3);
  EXPECT_NEAR(p1, 4.0, 0.2);
  EXPECT_NEAR(p2, 4.0, 0.2);
}

TEST(SimulatorTest, DormandPrinceMeetsToleranceAndAdaptsStepCount) {
  auto run = [](double tol, int64_t* steps) {
    test::Oscillator osc(3.0, 1.0, 0.0);
    SimulatorOptions opt;
    opt.integrator = IntegratorType::kDormandPrince;
    opt.rtol = tol;
    opt.atol = tol;
    opt.step_s = 10.0;
    Simulator sim(osc, nullptr, opt);
    sim.AdvanceTo(2.0);
    *steps = sim.num_steps();
    return std::abs(sim.context().continuous_state()[0] - std::cos(6.0));
  };
  int64_t tight = 0, loose = 0;
  const double e_tight = run(1e-10, &tight);
  const double e_loose = run(1e-5, &loose);
  // Local error control keeps the global error within a small multiple of
  // the tolerance over a few periods.
  EXPECT_LT(e_tight, 1e-8);
  EXPECT_LT(e_loose, 1e-3);
  EXPECT_LT(loose, tight);
  EXPECT_GT(tight, 3 * loose);
}

TEST(SimulatorTest, DormandPrinceExponentialDecay) {
  auto d = Decay(2.0, 1.0);
  SimulatorOptions opt;
  opt.integrator = IntegratorType::kDormandPrince;
  opt.rtol = 1e-9;
  opt.atol = 1e-12;
  opt.step_s = 1.0;
  Simulator sim(*d, nullptr, opt);
  sim.AdvanceTo(1.0);
  EXPECT_NEAR(sim.context().continuous_state()[0], std::exp(-2.0), 1e-8);
  EXPECT_LT(sim.num_steps(), 100);
}

// Periodic updates land exactly on offset + k * period, also when the RK4
// step (0.003) does not divide the period (0.01).
TEST(SimulatorTest, PeriodicUpdatesFireAtExactTimes) {
  for (IntegratorType type : {IntegratorType::kRk4, IntegratorType::kDormandPrince}) {
    DiagramBuilder b;
    auto* ticks = b.AddSystem("ticks", std::make_unique<test::TickCounter>(0.01, 0.0025));
    b.AddSystem("x", std::make_unique<test::Oscillator>(3.0, 1.0, 0.0));
    auto* log = b.AddSystem(
        "log", std::make_unique<Logger>(
                   std::vector<LogChannel>{LogChannel::Like(ticks->get_output_port(0))},
                   0.01));
    b.Connect("ticks.ticks", "log.ticks");
    auto d = b.Build();
    SimulatorOptions opt;
    opt.integrator = type;
    opt.step_s = 0.003;
    Simulator sim(*d, nullptr, opt);
    sim.AdvanceTo(1.0);
    // Ticks at 0.0025, 0.0125, ..., 0.9925: 100 of them.
    const LeafContext& lc = sim.context().leaf(*ticks);
    EXPECT_EQ(lc.discrete_state()[0], 100);
    EXPECT_EQ(lc.discrete_state()[1], 0.0025 + 99 * 0.01);
    const LogData& data = log->log(sim.context());
    ASSERT_EQ(data.num_samples(), 101);
    for (int k = 0; k < data.num_samples(); ++k) {
      EXPECT_EQ(data.times[k], k * 0.01) << "sample " << k;
      // At t = k * 0.01 the tick of 0.0025 + (k-1) * 0.01 is the last one.
      if (k > 0) {
        EXPECT_EQ(data.at(k, 1), 0.0025 + (k - 1) * 0.01);
      }
    }
  }
}

// With a period that is exact in binary, t / period is exactly an integer
// at every event: each event must still fire once.
TEST(SimulatorTest, EventsOnExactBinaryTimesFireOnce) {
  DiagramBuilder b;
  auto* ticks = b.AddSystem("ticks", std::make_unique<test::TickCounter>(0.25, 0.0));
  b.AddSystem("x", std::make_unique<test::Oscillator>(3.0, 1.0, 0.0));
  auto d = b.Build();
  Simulator sim(*d);
  sim.AdvanceTo(1.0);
  // t = 0, 0.25, 0.5, 0.75, 1.0.
  EXPECT_EQ(sim.context().leaf(*ticks).discrete_state()[0], 5);
  sim.AdvanceTo(1.0);  // nothing more at the same time
  EXPECT_EQ(sim.context().leaf(*ticks).discrete_state()[0], 5);
}

TEST(SimulatorTest, AdvanceToInPiecesEqualsOneCall) {
  auto run = [](bool pieces) {
    DiagramBuilder b;
    b.AddSystem("ticks", std::make_unique<test::TickCounter>(0.01, 0.0));
    b.AddSystem("x", std::make_unique<test::Oscillator>(3.0, 1.0, 0.0));
    auto d = b.Build();
    Simulator sim(*d);
    if (pieces) {
      for (int i = 1; i <= 7; ++i) sim.AdvanceTo(0.1 * i);
    } else {
      sim.AdvanceTo(0.7);
    }
    return std::make_pair(sim.context().continuous_state(),
                          sim.context().discrete_state());
  };
  const auto a = run(true), b = run(false);
  EXPECT_EQ(a.second, b.second);
  EXPECT_NEAR((a.first - b.first).norm(), 0.0, 1e-14);
}

TEST(SimulatorTest, StateBecomingInfiniteStopsTheRun) {
  test::BlowUp blow(1.0);  // x(t) = 1 / (1 - t)
  SimulatorOptions opt;
  opt.step_s = 0.01;
  Simulator sim(blow, nullptr, opt);
  {
    const std::string e = StopMessage(&sim, 2.0);
    EXPECT_THAT(e, HasSubstr("Simulator: at t = "));
    EXPECT_THAT(e, HasSubstr("continuous state 'height' (index 0) of "
                                    "block '<BlowUp>' became "));
    EXPECT_THAT(e, HasSubstr("; the run was stopped"));
  }
  EXPECT_GT(sim.context().time(), 0.9);
  EXPECT_LT(sim.context().time(), 1.2);
}

// A bad value is found wherever it sits: in a state the RK4 step has just
// written (its check is in the step's final loop, of each state size up to
// 16 and of the general one above), in a state written between two calls
// (the scan on entry to AdvanceTo), and in an output (the scan of the
// output buffer, in blocks of values: shorter than one block, one block,
// several and a part).
TEST(SimulatorTest, TheFiniteCheckFindsABadStateAtEveryIndex) {
  for (int n = 1; n <= 19; ++n) {
    for (int k = 0; k < n; ++k) {
      const std::string name = "continuous state 's" + std::to_string(k) + "' (index " +
                               std::to_string(k) + ") of block '<BlowUpAt>' became ";
      SimulatorOptions opt;
      opt.step_s = 0.01;
      test::BlowUpAt blow(n, k);
      {
        Simulator sim(blow, nullptr, opt);
        EXPECT_THAT(StopMessage(&sim, 2.0), HasSubstr(name)) << "n = " << n << ", k = " << k;
      }
      {
        // Written between two calls, well before the blow-up.
        Simulator sim(blow, nullptr, opt);
        sim.AdvanceTo(0.1);
        Eigen::VectorXd x = sim.context().continuous_state();
        x[k] = std::numeric_limits<double>::quiet_NaN();
        sim.context().SetTimeAndContinuousState(sim.context().time(), x);
        EXPECT_THAT(StopMessage(&sim, 0.2), HasSubstr(name + "nan"))
            << "between calls, n = " << n << ", k = " << k;
      }
    }
  }
}

TEST(SimulatorTest, TheFiniteCheckFindsABadOutputValueAtEveryIndex) {
  for (int n = 1; n <= 19; ++n) {
    for (int k = 0; k < n; ++k) {
      for (double bad : {std::numeric_limits<double>::quiet_NaN(),
                         std::numeric_limits<double>::infinity(),
                         -std::numeric_limits<double>::infinity()}) {
        DiagramBuilder b;
        b.AddSystem("source", std::make_unique<test::BadValueAt>(n, k, bad));
        b.AddSystem("log", std::make_unique<Logger>(
                               std::vector<LogChannel>{{"y", PortType::kVector, n, {}}}, 0.1));
        b.Connect("source.y", "log.y");
        auto d = b.Build();
        Simulator sim(*d);
        const std::string e = StopMessage(&sim, 1.0);
        EXPECT_THAT(e, HasSubstr("at t = 0.6 s, output 'source.y' component " +
                                 std::to_string(k) + " became "))
            << "n = " << n << ", k = " << k << ", value " << bad;
      }
    }
  }
}

// A context reset to its start for a second run: the start-time events
// (the tick at t = 0, the log sample at t = 0) fire again, as in the first.
TEST(SimulatorTest, ARunFromAResetContextFiresItsStartEventsAgain) {
  DiagramBuilder b;
  auto* ticks = b.AddSystem("ticks", std::make_unique<test::TickCounter>(0.25, 0.0));
  b.AddSystem("x", std::make_unique<test::Oscillator>(3.0, 1.0, 0.0));
  auto* log = b.AddSystem(
      "log", std::make_unique<Logger>(
                 std::vector<LogChannel>{LogChannel::Like(ticks->get_output_port(0))}, 0.5));
  b.Connect("ticks.ticks", "log.ticks");
  auto d = b.Build();
  Simulator sim(*d);
  auto fresh = d->CreateDefaultContext();
  sim.AdvanceTo(1.0);
  const Eigen::VectorXd first_xc = sim.context().continuous_state();
  const Eigen::VectorXd first_xd = sim.context().discrete_state();
  EXPECT_EQ(first_xd[0], 5);  // t = 0, 0.25, 0.5, 0.75, 1.0
  EXPECT_EQ(log->log(sim.context()).num_samples(), 3);
  // Back to the start: time, state and the log's record.
  Context& c = sim.context();
  c.SetTime(0.0);
  c.SetContinuousState(fresh->continuous_state());
  c.SetDiscreteState(fresh->discrete_state());
  c.leaf(*log).mutable_abstract_state<LogData>() = fresh->leaf(*log).abstract_state<LogData>();
  sim.AdvanceTo(1.0);
  EXPECT_EQ(sim.context().discrete_state(), first_xd);
  EXPECT_EQ(sim.context().continuous_state(), first_xc);
  const LogData& data = log->log(sim.context());
  ASSERT_EQ(data.num_samples(), 3);
  EXPECT_EQ(data.times[0], 0.0);
  // Initialize() by hand before AdvanceTo fires the start events once, not
  // twice.
  c.SetTime(0.0);
  c.SetDiscreteState(fresh->discrete_state());
  sim.Initialize();
  EXPECT_EQ(sim.context().discrete_state()[0], 1);
  sim.AdvanceTo(0.5);
  EXPECT_EQ(sim.context().discrete_state()[0], 3);  // 0, 0.25, 0.5
}

// An event a rounding error above the time asked for fires at that time:
// the run ends exactly there, and asking for the same time again is a
// no-op rather than an error.
TEST(SimulatorTest, AnEventJustAboveTheEndFiresAtTheEnd) {
  const double t_end = 0.3;
  const double t_event = std::nextafter(t_end, 1.0);  // within the tolerance
  ASSERT_GT(t_event, t_end);
  for (IntegratorType type : {IntegratorType::kRk4, IntegratorType::kDormandPrince}) {
    DiagramBuilder b;
    auto* ticks = b.AddSystem("ticks", std::make_unique<test::TickCounter>(1.0, t_event));
    b.AddSystem("x", std::make_unique<test::Oscillator>(3.0, 1.0, 0.0));
    auto d = b.Build();
    SimulatorOptions opt;
    opt.integrator = type;
    Simulator sim(*d, nullptr, opt);
    sim.AdvanceTo(t_end);
    EXPECT_EQ(sim.context().time(), t_end);
    EXPECT_EQ(sim.context().leaf(*ticks).discrete_state()[0], 1);
    EXPECT_NO_THROW(sim.AdvanceTo(t_end));
    EXPECT_EQ(sim.context().leaf(*ticks).discrete_state()[0], 1);
    sim.AdvanceTo(1.2);
    EXPECT_EQ(sim.context().leaf(*ticks).discrete_state()[0], 1);  // next at 1.3
  }
}

// y = x except NaN within 1e-9 of `bad`, for x' = x from x = 1: with RK4's
// step of 0.1, `bad` is the accepted state at t = 0.1, which no stage
// reaches (stage 4 is 1e-4 away). The check must see y at the accepted
// state, as the next step computes it; the fourth stage's y is finite.
class NanAtState final : public LeafSystem {
 public:
  explicit NanAtState(double bad) : bad_(bad) {
    DeclareContinuousState(Eigen::VectorXd::Ones(1), {"x"});
    DeclareVectorOutputPort("y", 1, &NanAtState::CalcY, PortDeps::None());
  }
  std::string type_name() const override { return "NanAtState"; }

 private:
  void CalcY(const LeafContext& c, VectorOut y) const {
    const double x = c.continuous_state()[0];
    y[0] = std::abs(x - bad_) < 1e-9 ? std::numeric_limits<double>::quiet_NaN() : x;
  }
  void DoCalcTimeDerivatives(const LeafContext& c, VectorOut xdot) const override {
    xdot = c.continuous_state();
  }
  double bad_;
};

TEST(SimulatorTest, Rk4ChecksOutputsAtTheAcceptedState) {
  const double h = 0.1;
  // RK4 on x' = x: x1 = 1 + h + h^2/2 + h^3/6 + h^4/24.
  const double x1 = 1 + h + h * h / 2 + h * h * h / 6 + h * h * h * h / 24;
  DiagramBuilder b;
  b.AddSystem("src", std::make_unique<NanAtState>(x1));
  b.AddSystem("sink", std::make_unique<Integrator>(1));
  b.Connect("src.y", "sink.u");
  auto d = b.Build();
  SimulatorOptions opt;
  opt.step_s = h;
  Simulator sim(*d, nullptr, opt);
  // Before, the step's output check read stage 4's y (finite); the NaN
  // reached the sink's state a step later and was reported there.
  EXPECT_EQ(StopMessage(&sim, 1.0),
            "Simulator: at t = 0.1 s, output 'src.y' component 0 became nan; the run was "
            "stopped");
}

TEST(SimulatorTest, OutputBecomingNanStopsTheRun) {
  DiagramBuilder b;
  b.AddSystem("source", std::make_unique<test::NanAfter>(0.5));
  auto* log = b.AddSystem(
      "log", std::make_unique<Logger>(
                 std::vector<LogChannel>{{"s", PortType::kVector, 2, {}}}, 0.1));
  b.Connect("source.signal", "log.s");
  auto d = b.Build();
  Simulator sim(*d);
  {
    const std::string e = StopMessage(&sim, 1.0);
    EXPECT_EQ(e,
                 "Simulator: at t = 0.6 s, output 'source.signal' component b "
                 "became nan; the run was stopped");
  }
  EXPECT_EQ(log->log(sim.context()).num_samples(), 7);
}

// Events change only the discrete state, so the check after them covers it
// (and names it before the output it came from: states come first).
TEST(SimulatorTest, DiscreteStateBecomingNanStopsTheRun) {
  DiagramBuilder b;
  b.AddSystem("source", std::make_unique<test::NanAfter>(0.5));
  b.AddSystem("hold", std::make_unique<ZeroOrderHold>(2, 0.1));
  b.Connect("source.signal", "hold.u");
  auto d = b.Build();
  Simulator sim(*d);
  const std::string e = StopMessage(&sim, 1.0);
  EXPECT_THAT(e, HasSubstr("Simulator: at t = 0.6 s, discrete state '"));
  EXPECT_THAT(e, HasSubstr("(index 1) of block 'hold' became nan; the run was stopped"));
}

// A cache entry (sqrt(0.5 - u), u) with one output viewing `viewed` of its
// two numbers in place.
class SqrtEntry final : public LeafSystem {
 public:
  explicit SqrtEntry(int viewed) {
    DeclareTimeIndependent();
    u_ = &DeclareVectorInputPort("u", 1);
    const int entry = DeclareCacheEntry(2, &SqrtEntry::CalcEntry);
    DeclareCacheOutputPort("y", entry, viewed, 1);
  }

 private:
  void CalcEntry(const LeafContext& c, VectorOut e) const {
    const double u = u_->Eval(c)[0];
    e << std::sqrt(0.5 - u), u;
  }
  const InputPort* u_;
};

// Outputs that view a cache entry are checked with the entry: a NaN in the
// viewed part is named as the output, one elsewhere as the entry.
TEST(SimulatorTest, CacheEntryBecomingNanStopsTheRun) {
  for (int viewed : {0, 1}) {
    SCOPED_TRACE(viewed);
    DiagramBuilder b;
    b.AddSystem("rate", std::make_unique<Constant>(Eigen::VectorXd::Ones(1)));
    b.AddSystem("x", std::make_unique<Integrator>(1));
    auto* entry = b.AddSystem("entry", std::make_unique<SqrtEntry>(viewed));
    b.Connect("rate.y", "x.u");
    b.Connect("x.y", "entry.u");
    auto d = b.Build();
    SimulatorOptions opt;
    opt.step_s = 0.1;
    Simulator sim(*d, nullptr, opt);
    const int g = sim.context().OutputIndex(entry->get_output_port(0));
    sim.set_monitor([&](const Simulator& s) { s.context().EvalGlobalOutput(g); }, 1);
    const std::string e = StopMessage(&sim, 1.0);
    // sqrt of a negative number is a NaN with the sign bit set here.
    EXPECT_THAT(e, HasSubstr(viewed == 0 ? "output 'entry.y' component 0 became "
                                         : "cache entry 0 of block 'entry' value 0 became "));
    EXPECT_THAT(e, HasSubstr("nan; the run was stopped"));
    EXPECT_LT(sim.context().time(), 0.75);
  }
}

// Between two AdvanceTo calls the caller may write any state; the next call
// checks it before stepping, whatever the integrator would have seen.
TEST(SimulatorTest, NanWrittenIntoTheStateBetweenCallsIsReported) {
  DiagramBuilder b;
  b.AddSystem("hold", std::make_unique<ZeroOrderHold>(2, 0.1));
  b.AddSystem("x", std::make_unique<test::Oscillator>(3.0, 1.0, 0.0));
  b.Connect("x.state", "hold.u");
  auto d = b.Build();
  for (bool continuous : {true, false}) {
    SCOPED_TRACE(continuous ? "continuous" : "discrete");
    Simulator sim(*d);
    sim.AdvanceTo(0.25);
    Context& c = sim.context();
    if (continuous) {
      Eigen::VectorXd x = c.continuous_state();
      x[1] = std::numeric_limits<double>::infinity();
      c.SetTimeAndContinuousState(c.time(), x);
    } else {
      Eigen::VectorXd xd = c.discrete_state();
      xd[0] = std::numeric_limits<double>::quiet_NaN();
      c.SetDiscreteState(xd);
    }
    const std::string e = StopMessage(&sim, 0.5);
    EXPECT_THAT(e, HasSubstr("Simulator: at t = 0.25 s, "));
    EXPECT_THAT(e, HasSubstr(continuous ? "continuous state '" : "discrete state '"));
    EXPECT_THAT(e, HasSubstr(continuous ? "of block 'x' became inf" : "of block 'hold' became nan"));
    EXPECT_NEAR(sim.context().time(), 0.25, 1e-12);
  }
}

// An output that nothing is connected to is never evaluated by the run,
// so the finite check skips it; once a monitor looks it up with
// OutputIndex and reads it, the check covers it.
TEST(SimulatorTest, UnconnectedOutputReadByAMonitorIsChecked) {
  DiagramBuilder b;
  const OutputPort& signal =
      b.AddSystem("source", std::make_unique<test::NanAfter>(0.5))->get_output_port(0);
  b.AddSystem("rate", std::make_unique<Constant>(Eigen::VectorXd::Ones(1)));
  b.AddSystem("x", std::make_unique<Integrator>(1));
  b.Connect("rate.y", "x.u");
  auto d = b.Build();
  SimulatorOptions opt;
  opt.step_s = 0.1;
  {
    Simulator sim(*d, nullptr, opt);
    sim.AdvanceTo(1.0);  // nothing reads source.signal: no stop
    EXPECT_NEAR(sim.context().time(), 1.0, 1e-12);
  }
  Simulator sim(*d, nullptr, opt);
  const int g = sim.context().OutputIndex(signal);
  double b_seen = 0;
  sim.set_monitor([&](const Simulator& s) { b_seen = s.context().EvalGlobalOutput(g)[1]; }, 1);
  const std::string e = StopMessage(&sim, 1.0);
  EXPECT_THAT(e, HasSubstr("output 'source.signal' component b became nan"));
  EXPECT_TRUE(std::isnan(b_seen));
  EXPECT_LT(sim.context().time(), 0.75);
}

// Before the fix, the first trial step (0.5 s, far past x = 0 at 0.2 s)
// gave NaN and the run stopped instead of retrying with a smaller step.
TEST(SimulatorTest, DormandPrinceRetriesATrialStepThatLeavesTheDomain) {
  test::SqrtDecay decay(0.01);  // x(t) = (0.1 - t / 2)^2, 0 at t = 0.2
  SimulatorOptions opt;
  opt.integrator = IntegratorType::kDormandPrince;
  opt.step_s = 1.0;
  opt.initial_step_s = 0.5;
  Simulator sim(decay, nullptr, opt);
  sim.AdvanceTo(0.1);
  EXPECT_NEAR(sim.context().continuous_state()[0], 0.0025, 1e-7);
  EXPECT_GE(sim.num_rejected_steps(), 1);
}

// The monitor sees each state a step starts from once: a rejected trial
// leaves the context where it was, and before the fix the monitor saw that
// state again for every retry (so per-sample measures counted it twice).
TEST(SimulatorTest, MonitorSeesEachAcceptedStateOnceAlsoAfterRejectedTrials) {
  test::SqrtDecay decay(0.01);
  SimulatorOptions opt;
  opt.integrator = IntegratorType::kDormandPrince;
  opt.step_s = 1.0;
  opt.initial_step_s = 0.5;
  Simulator sim(decay, nullptr, opt);
  std::vector<double> times;
  sim.set_monitor([&](const Simulator& s) { times.push_back(s.context().time()); }, 1);
  sim.AdvanceTo(0.1);
  ASSERT_GE(sim.num_rejected_steps(), 1);
  // One call before each accepted step: the start and every step's end but
  // the last (AdvanceTo ends there).
  EXPECT_EQ(static_cast<int64_t>(times.size()), sim.num_steps());
  for (size_t i = 1; i < times.size(); ++i) EXPECT_LT(times[i - 1], times[i]) << i;
  // The next AdvanceTo starts by showing where the last one ended.
  sim.AdvanceTo(0.15);
  EXPECT_EQ(static_cast<int64_t>(times.size()), sim.num_steps());
  EXPECT_NE(std::find(times.begin(), times.end(), 0.1), times.end());
}

TEST(SimulatorTest, DormandPrinceReportsADomainItCannotStayIn) {
  test::NanDerivativeAfter block(0.5);
  SimulatorOptions opt;
  opt.integrator = IntegratorType::kDormandPrince;
  opt.step_s = 0.1;
  Simulator sim(block, nullptr, opt);
  {
    const std::string e = StopMessage(&sim, 1.0);
    EXPECT_THAT(e, HasSubstr("Simulator: at t = 0.5"));
    EXPECT_THAT(e, HasSubstr("every Dormand-Prince trial step down to "));
    EXPECT_THAT(e, HasSubstr("gives a time derivative of nan for continuous "
                                    "state 'x' (index 0) of block '<NanDerivativeAfter>'"));
    EXPECT_THAT(e, HasSubstr("the dynamics leave their domain there; the run "
                                    "was stopped"));
  }
  EXPECT_NEAR(sim.context().time(), 0.5, 1e-9);
}

TEST(SimulatorTest, MaxStepsStopsAStiffRunAndNamesTheState) {
  test::StiffTracker stiff(1e8);  // needs steps of about 3e-8 s
  SimulatorOptions opt;
  opt.integrator = IntegratorType::kDormandPrince;
  opt.max_steps = 20000;
  Simulator sim(stiff, nullptr, opt);
  {
    const std::string e = StopMessage(&sim, 10.0);
    EXPECT_THAT(e, HasSubstr("the run reached max_steps (20000 steps, "));
    EXPECT_THAT(e, HasSubstr("the largest error estimate is in continuous state "
                                    "'tracked' (index 0) of block '<StiffTracker>'"));
    EXPECT_THAT(e, HasSubstr("raise max_steps, or loosen rtol and atol"));
  }
  EXPECT_EQ(sim.num_steps() + sim.num_rejected_steps(), 20000);
  EXPECT_LT(sim.context().time(), 0.01);
}

TEST(SimulatorTest, MaxStepsBoundsRk4Too) {
  test::Oscillator osc(1, 1, 0);
  SimulatorOptions opt;
  opt.max_steps = 100;
  Simulator sim(osc, nullptr, opt);
  sim.AdvanceTo(0.0995);  // 100 steps: allowed
  {
    const std::string e = StopMessage(&sim, 0.2);
    EXPECT_THAT(e, HasSubstr("the run reached max_steps (100 steps, 0 of them "
                                    "rejected) with the step at 0.001 s; the run was stopped "
                                    "(raise max_steps, or make step_s larger)"));
  }
}

// A foreign exception from a block (Simbody's, say) reaches the user with
// the time and the block; before, it came through raw.
TEST(SimulatorTest, ForeignExceptionsGetTheTimeAndTheBlock) {
  DiagramBuilder b;
  b.AddSystem("engine", std::make_unique<test::ThrowsAfter>(0.25));
  auto d = b.Build();
  Simulator sim(*d);
  {
    const std::string e = StopMessage(&sim, 1.0);
    EXPECT_THAT(e, HasSubstr("Simulator: at t = 0.25"));
    EXPECT_THAT(e, HasSubstr(" s, computing the time derivatives of block 'engine' "
                                    "(or of an output it reads) failed: the engine gave up; "
                                    "the run was stopped"));
  }
}

// The step monitor sees the run between steps, every N steps, without
// changing it (progress reports of long runs).
TEST(SimulatorTest, MonitorIsCalledEveryNStepsAndDoesNotChangeTheRun) {
  test::Oscillator osc(2.0, 1.0, 0.0);
  Simulator plain(osc);
  plain.AdvanceTo(1.0);
  Simulator watched(osc);
  std::vector<double> times;
  watched.set_monitor([&](const Simulator& s) { times.push_back(s.context().time()); }, 100);
  watched.AdvanceTo(1.0);
  ASSERT_EQ(times.size(), 10u);  // 1000 steps, every 100th
  EXPECT_NEAR(times[0], 0.099, 1e-12);  // before step 100, after 99 of 1 ms
  EXPECT_EQ(watched.context().continuous_state(), plain.context().continuous_state());
  EXPECT_THROW(watched.set_monitor(nullptr, 0), InputError);
  try {
    watched.set_monitor(nullptr, -3);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "Simulator::set_monitor: every_steps (-3) must be >= 1");
  }
  SimulatorOptions negative;
  negative.max_steps = -1;
  try {
    Simulator bad(osc, nullptr, negative);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "SimulatorOptions: max_steps (-1) must be >= 0 (0: no limit)");
  }
}

TEST(SimulatorTest, BadOptionsAndTimesAreRejected) {
  test::Oscillator osc(1, 1, 0);
  SimulatorOptions opt;
  opt.step_s = -1;
  try {
    Simulator sim(osc, nullptr, opt);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "SimulatorOptions: step_s (-1) must be finite and > 0");
  }
  Simulator sim(osc);
  sim.AdvanceTo(1.0);
  try {
    sim.AdvanceTo(0.5);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "Simulator::AdvanceTo: t (0.5) must be finite and >= "
                           "the context's time (1)");
  }
}

}  // namespace
}  // namespace roterr
