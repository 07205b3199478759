#include "roterr/framework/context.h"

#include <cmath>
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

// The simulator's finite check scans the outputs that something reads.
// Outputs that view the state in place (an integrator's, a hold's) are
// covered by the check of the state itself, so they lie outside that part
// of the buffer, even once looked up.
TEST(ContextTest, TheFiniteCheckScansComputedOutputsNotStateViews) {
  const Loop loop = BuildLoop();
  auto c = loop.diagram->CreateDefaultContext();
  const int k_y = c->OutputIndex(loop.diagram->GetSubsystem("k").get_output_port(0));
  EXPECT_EQ(c->output_offset(k_y), 0);
  EXPECT_EQ(c->checked_outputs_size(), 1);  // k.y only: x.y and zoh.y are views
  const int x_y = c->OutputIndex(loop.x->y());
  EXPECT_GE(c->output_offset(x_y), 1);
  EXPECT_EQ(c->checked_outputs_size(), 1);
  EXPECT_EQ(c->EvalGlobalOutput(x_y)[0], 1.0);  // read from the state
  // Also when read through a diagram's export of it: a view has no values
  // in the buffer, and the checked part must not reach past its end.
  DiagramBuilder b;
  auto* x = b.AddSystem("x", std::make_unique<Integrator>(2));
  b.ExportInput(x->get_input_port(0), "u");
  b.ExportOutput(x->y(), "x");
  auto d = b.Build();
  auto cx = d->CreateDefaultContext();
  EXPECT_EQ(d->get_output_port(0).Eval(*cx).size(), 2);
  EXPECT_EQ(cx->checked_outputs_size(), 0);
  EXPECT_TRUE(cx->output_buffer().empty());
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

namespace roterr {
namespace {

// y = u0 + 10 u1 through a cache entry that reads both inputs, while the
// output declares that it depends on input 0 only: the context must still
// see changes of input 1 (outputs of blocks with cache entries count as
// depending on every input). Counts its cache computations.
class CachedSum final : public LeafSystem {
 public:
  CachedSum() {
    DeclareTimeIndependent();
    u0_ = &DeclareVectorInputPort("u0", 1);
    u1_ = &DeclareVectorInputPort("u1", 1);
    sum_ = DeclareCacheEntry(1, &CachedSum::CalcSum);
    DeclareVectorOutputPort("y", 1, &CachedSum::CalcY, PortDeps::On({0}));
  }
  mutable int computed = 0;

 private:
  void CalcSum(const LeafContext& c, VectorOut s) const {
    ++computed;
    s[0] = u0_->Eval(c)[0] + 10 * u1_->Eval(c)[0];
  }
  void CalcY(const LeafContext& c, VectorOut y) const { y[0] = c.EvalCache(sum_)[0]; }
  const InputPort *u0_, *u1_;
  int sum_ = -1;
};

// One cache entry (sin u, cos u, u^2) and outputs that view it in place:
// "sc" the first two numbers, "c" the cosine alone. Counts its
// computations.
class SinCosViews final : public LeafSystem {
 public:
  SinCosViews() {
    DeclareTimeIndependent();
    u_ = &DeclareVectorInputPort("u", 1);
    const int entry = DeclareCacheEntry(3, &SinCosViews::CalcEntry);
    DeclareCacheOutputPort("sc", entry, 0, 2, PortType::kVector, {"sin", "cos"});
    DeclareCacheOutputPort("c", entry, 1, 1, PortType::kScalar);
  }
  mutable int computed = 0;

 private:
  void CalcEntry(const LeafContext& c, VectorOut e) const {
    ++computed;
    const double u = u_->Eval(c)[0];
    e << std::sin(u), std::cos(u), u * u;
  }
  const InputPort* u_;
};

// Declares one cache entry of 3 numbers and a view of it as given.
class CacheViewDeclaration final : public LeafSystem {
 public:
  CacheViewDeclaration(int entry, int offset, int size, PortType type) {
    DeclareCacheEntry(3, &CacheViewDeclaration::CalcEntry);
    DeclareCacheOutputPort("y", entry, offset, size, type);
  }

 private:
  void CalcEntry(const LeafContext&, VectorOut e) const { e.setZero(); }
};

// Reads the time although it said it would not.
class LyingClock final : public LeafSystem {
 public:
  LyingClock() {
    DeclareTimeIndependent();
    DeclareVectorOutputPort("t", 1, &LyingClock::CalcT, PortDeps::None());
  }

 private:
  void CalcT(const LeafContext& c, VectorOut y) const { y[0] = c.time(); }
};

TEST(CacheEntryTest, OutputsSeeEveryInputTheirEntriesRead) {
  DiagramBuilder b;
  auto* x = b.AddSystem("x", std::make_unique<Integrator>(1));  // x' = 1 (fixed below)
  b.AddSystem("hold", std::make_unique<ZeroOrderHold>(1, 1.0));
  auto* sum = b.AddSystem("sum", std::make_unique<CachedSum>());
  b.Connect("hold.y", "sum.u0");
  b.Connect("x.y", "sum.u1");
  b.Connect("x.y", "hold.u");
  b.ExportInput(x->get_input_port(0), "rate");
  b.ExportOutput(sum->get_output_port(0), "y");
  auto d = b.Build();
  auto c = d->CreateDefaultContext();
  c->FixInput(d->get_input_port(0), 1.0);
  const OutputPort& y = d->get_output_port(0);
  c->SetContinuousState(Eigen::VectorXd::Constant(1, 2.0));
  EXPECT_EQ(y.Eval(*c)[0], 20.0);  // hold 0, x 2
  EXPECT_EQ(y.Eval(*c)[0], 20.0);
  EXPECT_EQ(sum->computed, 1);  // kept while nothing changed
  c->SetContinuousState(Eigen::VectorXd::Constant(1, 3.0));  // only input 1 sees it
  EXPECT_EQ(y.Eval(*c)[0], 30.0);
  c->SetDiscreteState(Eigen::VectorXd::Constant(1, 1.0));  // input 0 changes
  EXPECT_EQ(y.Eval(*c)[0], 31.0);
  EXPECT_EQ(sum->computed, 3);
}

TEST(CacheEntryTest, OutputsViewTheirEntryInPlaceComputedOnce) {
  DiagramBuilder b;
  auto* views = b.AddSystem("views", std::make_unique<SinCosViews>());
  auto* gain = b.AddSystem("gain", std::make_unique<Gain>(2, 10.0));
  b.Connect("views.sc", "gain.u");
  b.ExportInput(views->get_input_port(0), "u");
  b.ExportOutput(views->get_output_port(1), "c");
  b.ExportOutput(gain->get_output_port(0), "y");
  auto d = b.Build();
  auto c = d->CreateDefaultContext();
  c->FixInput(d->get_input_port(0), 0.5);
  // Through a connected input (the gain) and read directly (exported).
  EXPECT_EQ(d->get_output_port(1).Eval(*c)[0], 10 * std::sin(0.5));
  EXPECT_EQ(d->get_output_port(1).Eval(*c)[1], 10 * std::cos(0.5));
  EXPECT_EQ(d->get_output_port(0).Eval(*c)[0], std::cos(0.5));
  EXPECT_EQ(views->computed, 1);  // one entry for both views
  const int sc = c->OutputIndex(views->get_output_port(0));
  EXPECT_EQ(c->EvalGlobalOutput(sc)[1], std::cos(0.5));
  EXPECT_EQ(views->computed, 1);
  // A change of the input reaches both views through the entry.
  c->FixInput(d->get_input_port(0), -1.0);
  EXPECT_EQ(d->get_output_port(0).Eval(*c)[0], std::cos(-1.0));
  EXPECT_EQ(d->get_output_port(1).Eval(*c)[0], 10 * std::sin(-1.0));
  EXPECT_EQ(views->computed, 2);
  // A clone views its own entry.
  auto copy = c->Clone();
  copy->FixInput(d->get_input_port(0), 2.0);
  EXPECT_EQ(d->get_output_port(0).Eval(*copy)[0], std::cos(2.0));
  EXPECT_EQ(d->get_output_port(0).Eval(*c)[0], std::cos(-1.0));
  // Views take no room in the finite check's part of the buffer beyond
  // the entry itself (3 numbers) and the gain's output (2), also when read
  // through the diagram's export of one.
  EXPECT_EQ(c->checked_outputs_size(), 5);
  EXPECT_LE(c->checked_outputs_size(), static_cast<int>(c->output_buffer().size()));
}

TEST(CacheEntryTest, ACacheViewOutsideItsEntryIsAnError) {
  auto message = [](int entry, int offset, int size, PortType type) {
    try {
      CacheViewDeclaration block(entry, offset, size, type);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(1, 0, 1, PortType::kVector)
                .find("views cache entry 1, but the block has 1 (declare the entry first"),
            std::string::npos)
      << message(1, 0, 1, PortType::kVector);
  EXPECT_NE(message(0, 2, 2, PortType::kVector)
                .find("views [2, 4) of cache entry 0, which has 3 numbers"),
            std::string::npos)
      << message(0, 2, 2, PortType::kVector);
  EXPECT_NE(message(0, 0, 2, PortType::kScalar).find("not scalar of size 2"), std::string::npos)
      << message(0, 0, 2, PortType::kScalar);
  EXPECT_EQ(message(0, 0, 3, PortType::kVector), "no error");
}

TEST(CacheEntryTest, ATimeIndependentBlockThatReadsTimeIsAnError) {
  LyingClock clock;
  auto c = clock.CreateDefaultContext();
  try {
    clock.get_output_port(0).Eval(*c);
    FAIL() << "no error";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("declared itself independent of time"),
              std::string::npos)
        << e.what();
  }
}

// A fixed-size read of a port of another size names the port and both sizes.
class WrongSizeReader final : public LeafSystem {
 public:
  WrongSizeReader() {
    u_ = &DeclareVectorInputPort("u", 2);
    DeclareVectorOutputPort("y", 1, &WrongSizeReader::CalcY);
  }

 private:
  void CalcY(const LeafContext& c, VectorOut y) const { y[0] = u_->EvalFixed<3>(c)[0]; }
  const InputPort* u_;
};

TEST(CacheEntryTest, AFixedSizeReadOfAnotherSizeIsAnError) {
  DiagramBuilder b;
  auto* reader = b.AddSystem("reader", std::make_unique<WrongSizeReader>());
  b.ExportInput(reader->get_input_port(0), "u");
  b.ExportOutput(reader->get_output_port(0), "y");
  auto d = b.Build();
  auto c = d->CreateDefaultContext();
  c->FixInput(d->get_input_port(0), Eigen::Vector2d(1, 2));
  try {
    d->get_output_port(0).Eval(*c);
    FAIL() << "no error";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("input port 'reader.u' has 2 components, read as 3"),
              std::string::npos)
        << e.what();
  }
}

// The mixer-behind-the-holds case: a time-independent block fed only by a
// hold is computed once per hold update, not at every RK4 stage.
TEST(CacheEntryTest, BlocksBehindHoldsAreComputedOncePerUpdate) {
  DiagramBuilder b;
  b.AddSystem("x", std::make_unique<Integrator>(1));
  b.AddSystem("hold", std::make_unique<ZeroOrderHold>(1, 0.01));
  auto* sum = b.AddSystem("sum", std::make_unique<CachedSum>());
  auto* sink = b.AddSystem("gain", std::make_unique<Gain>(1, -1.0));
  b.Connect("x.y", "hold.u");
  b.Connect("hold.y", "sum.u0");
  b.Connect("hold.y", "sum.u1");
  b.Connect("sum.y", "gain.u");
  b.Connect("gain.y", "x.u");
  (void)sink;
  auto d = b.Build();
  SimulatorOptions opt;
  opt.step_s = 0.001;  // 10 RK4 steps (40 stages) per hold period
  Simulator sim(*d, nullptr, opt);
  sim.AdvanceTo(0.1);
  EXPECT_EQ(sim.num_steps(), 100);
  EXPECT_LE(sum->computed, 11);  // once per update (t = 0, 0.01, ..., 0.1)
  EXPECT_GE(sum->computed, 10);
}

}  // namespace
}  // namespace roterr
