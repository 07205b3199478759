#include "roterr/framework/context.h"

#include <thread>

#include <gtest/gtest.h>

#include "roterr/framework/diagram_builder.h"
#include "roterr/framework/primitives/gain.h"
#include "roterr/framework/primitives/integrator.h"
#include "roterr/framework/primitives/logger.h"
#include "roterr/framework/primitives/zero_order_hold.h"
#include "roterr/framework/simulator.h"
#include "test_blocks.h"

namespace roterr {
namespace {

// A sampled feedback loop with a logger: x' = -k * zoh(x) + oscillator.
struct Loop {
  std::unique_ptr<Diagram> diagram;
  const Logger* logger;
  const Integrator* x;
};

Loop BuildLoop() {
  DiagramBuilder b;
  auto* x = b.AddSystem("x", std::make_unique<Integrator>(1, Eigen::VectorXd::Ones(1)));
  b.AddSystem("zoh", std::make_unique<ZeroOrderHold>(1, 0.01));
  b.AddSystem("k", std::make_unique<Gain>(1, -3.0));
  auto* log = b.AddSystem(
      "log", std::make_unique<Logger>(
                 std::vector<LogChannel>{{"x", PortType::kVector, 1, {}}}, 0.005));
  b.Connect("x.y", "zoh.u");
  b.Connect("zoh.y", "k.u");
  b.Connect("k.y", "x.u");
  b.Connect("x.y", "log.x");
  return {b.Build(), log, x};
}

TEST(ContextTest, ClonedContextsGiveBitIdenticalRuns) {
  Loop loop = BuildLoop();
  auto original = loop.diagram->CreateDefaultContext();
  original->leaf(*loop.x).mutable_continuous_state()[0] = 0.7;
  auto clone = original->Clone();
  Simulator a(*loop.diagram, std::move(original));
  Simulator b(*loop.diagram, std::move(clone));
  a.AdvanceTo(2.0);
  b.AdvanceTo(2.0);
  const LogData& la = loop.logger->log(a.context());
  const LogData& lb = loop.logger->log(b.context());
  ASSERT_EQ(la.num_samples(), lb.num_samples());
  EXPECT_EQ(la.values, lb.values);  // bit for bit
  EXPECT_EQ(la.values.front(), 0.7);
}

TEST(ContextTest, CloneCopiesStateParamsAndFixedInputs) {
  Gain gain(1, 2.0);
  auto c = gain.CreateDefaultContext();
  c->FixInput(gain.u(), 5.0);
  c->leaf(gain).SetParam("k", Eigen::VectorXd(Eigen::VectorXd::Constant(1, 4.0)));
  c->SetTime(3.0);
  auto d = c->Clone();
  c->FixInput(gain.u(), 1.0);  // changing the original leaves the clone alone
  EXPECT_EQ(gain.y().Eval(*d)[0], 20.0);
  EXPECT_EQ(gain.y().Eval(*c)[0], 4.0);
  EXPECT_EQ(d->time(), 3.0);
}

TEST(ContextTest, TwoThreadsMatchSerialRuns) {
  Loop loop = BuildLoop();
  auto make = [&](double x0) {
    auto c = loop.diagram->CreateDefaultContext();
    c->leaf(*loop.x).mutable_continuous_state()[0] = x0;
    return c;
  };
  auto run = [&](std::unique_ptr<Context> c) {
    Simulator sim(*loop.diagram, std::move(c));
    sim.AdvanceTo(5.0);
    return loop.logger->log(sim.context()).values;
  };
  const auto serial1 = run(make(1.0));
  const auto serial2 = run(make(-2.0));
  std::vector<double> threaded1, threaded2;
  std::thread t1([&] { threaded1 = run(make(1.0)); });
  std::thread t2([&] { threaded2 = run(make(-2.0)); });
  t1.join();
  t2.join();
  EXPECT_EQ(threaded1, serial1);
  EXPECT_EQ(threaded2, serial2);
  EXPECT_NE(serial1, serial2);
}

TEST(ContextTest, LeafLookupRejectsStrangers) {
  Loop loop = BuildLoop();
  auto c = loop.diagram->CreateDefaultContext();
  Gain stranger(1, 1.0);
  try {
    c->leaf(stranger);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "block '<Gain>' is not a leaf of the system of this "
                           "context ('<Diagram>')");
  }
}

TEST(ContextTest, CacheIsInvalidatedByStateChanges) {
  Integrator x(1, Eigen::VectorXd::Constant(1, 1.0));
  auto c = x.CreateDefaultContext();
  EXPECT_EQ(x.y().Eval(*c)[0], 1.0);
  c->leaf(x).mutable_continuous_state()[0] = 2.0;
  EXPECT_EQ(x.y().Eval(*c)[0], 2.0);
  c->SetContinuousState(Eigen::VectorXd::Constant(1, 3.0));
  EXPECT_EQ(x.y().Eval(*c)[0], 3.0);
}

// Before the fix, mutable_abstract_state() left the cached output of a
// block that reads its abstract state stale.
TEST(ContextTest, CacheIsInvalidatedByAbstractStateChanges) {
  test::AbstractCounter counter;
  auto c = counter.CreateDefaultContext();
  const OutputPort& count = counter.get_output_port(0);
  EXPECT_EQ(c->EvalOutput(count)[0], 0.0);
  c->leaf(counter).mutable_abstract_state<int>() = 5;
  EXPECT_EQ(c->EvalOutput(count)[0], 5.0);
  c->leaf(counter).mutable_abstract_state<int>() += 2;
  EXPECT_EQ(c->EvalOutput(count)[0], 7.0);
}

// A block without outputs (a logger) changes its abstract state on every
// publish; no cached value can depend on it, so the cache stays valid.
TEST(ContextTest, AbstractStateOfABlockWithoutOutputsKeepsTheCache) {
  DiagramBuilder b;
  auto* clock = b.AddSystem("clock", std::make_unique<test::CountingClock>());
  auto* log = b.AddSystem(
      "log", std::make_unique<Logger>(
                 std::vector<LogChannel>{{"t", PortType::kVector, 1, {}}}, 0.1));
  b.Connect("clock.t", "log.t");
  auto d = b.Build();
  auto c = d->CreateDefaultContext();
  c->EvalOutput(clock->get_output_port(0));
  EXPECT_EQ(clock->calls, 1);
  c->leaf(*log).mutable_abstract_state<LogData>();
  c->EvalOutput(clock->get_output_port(0));
  EXPECT_EQ(clock->calls, 1);
}

TEST(ContextTest, AbstractStateOfABlockWithoutOneIsAnError) {
  Gain gain(1, 2.0);
  auto c = gain.CreateDefaultContext();
  try {
    c->leaf(gain).abstract_state<int>();
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "block '<Gain>' has no abstract state");
  }
}

}  // namespace
}  // namespace roterr

namespace roterr {
namespace {

TEST(AbstractPortTest, CarriesAnyTypeAndChecksIt) {
  DiagramBuilder b;
  auto* src = b.AddSystem("src", std::make_unique<test::TextSource>());
  auto* len = b.AddSystem("len", std::make_unique<test::TextLength>());
  b.Connect(src->get_output_port(0), len->get_input_port(0));
  auto d = b.Build();
  auto c = d->CreateDefaultContext();
  c->SetTime(12.0);
  EXPECT_EQ(src->get_output_port(0).EvalAbstract<std::string>(*c), "t=12");
  EXPECT_EQ(len->get_output_port(0).Eval(*c)[0], 4.0);
  // A fixed abstract value of the right type works; another type does not.
  test::TextLength alone;
  auto c2 = alone.CreateDefaultContext();
  c2->FixAbstractInput(alone.get_input_port(0), Value<std::string>("hello"));
  EXPECT_EQ(alone.get_output_port(0).Eval(*c2)[0], 5.0);
  EXPECT_THROW(c2->FixAbstractInput(alone.get_input_port(0), Value<int>(3)), InputError);
  // Connecting an abstract output to a numeric input is a type mismatch.
  DiagramBuilder b2;
  auto* s2 = b2.AddSystem("src", std::make_unique<test::TextSource>());
  auto* g = b2.AddSystem("g", std::make_unique<Gain>(1, 1.0));
  try {
    b2.Connect(s2->get_output_port(0), g->u());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("the types differ"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace roterr
