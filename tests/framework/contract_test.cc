// The framework checks the promises a block makes: the inputs each output
// reads, the types of its parameters, state and scratch, loops through
// cache entries, and the first contexts of one block made from two threads.
// Tests whose check runs only in checked builds (ROTERR_CHECKED: the debug,
// asan and tsan presets) are skipped elsewhere; the tsan preset runs them in
// scripts/test.sh.

#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "roterr/framework/context.h"
#include "roterr/framework/diagram_builder.h"
#include "roterr/framework/errors.h"
#include "roterr/framework/primitives/constant.h"
#include "roterr/framework/primitives/gain.h"
#include "roterr/framework/primitives/integrator.h"
#include "roterr/framework/simulator.h"
#include "test_blocks.h"

namespace roterr {
namespace {

#ifdef ROTERR_CHECKED
constexpr bool kChecked = true;
#else
constexpr bool kChecked = false;
#endif

void ExpectMessage(const std::exception& e, const std::vector<std::string>& parts) {
  const std::string what = e.what();
  for (const auto& p : parts) EXPECT_NE(what.find(p), std::string::npos) << what;
}

// y = u0 + u1, declared as depending on u0 only: the classic undeclared
// read. Time-independent, so the context would keep y across a change
// that only u1 sees.
class UndeclaredRead final : public LeafSystem {
 public:
  UndeclaredRead() {
    DeclareTimeIndependent();
    u0_ = &DeclareVectorInputPort("u0", 1);
    u1_ = &DeclareVectorInputPort("u1", 1);
    DeclareVectorOutputPort("y", 1, &UndeclaredRead::CalcY, PortDeps::On({0}));
  }
  std::string type_name() const override { return "UndeclaredRead"; }

 private:
  void CalcY(const LeafContext& c, VectorOut y) const {
    y[0] = u0_->Eval(c)[0] + u1_->Eval(c)[0];
  }
  const InputPort *u0_, *u1_;
};

// u0 from a constant (changes never), u1 from an integrator of 1 (the
// time): y's declaration says it can never change.
struct StaleDiagram {
  std::unique_ptr<Diagram> diagram;
  const OutputPort* y;
};
StaleDiagram BuildStaleDiagram() {
  DiagramBuilder b;
  b.AddSystem("one", std::make_unique<Constant>(Eigen::VectorXd::Ones(1)));
  b.AddSystem("clock", std::make_unique<Integrator>(1));
  auto* sum = b.AddSystem("sum", std::make_unique<UndeclaredRead>());
  b.Connect("one.y", "clock.u");
  b.Connect("one.y", "sum.u0");
  b.Connect("clock.y", "sum.u1");
  b.ExportOutput(sum->get_output_port(0), "y");
  auto d = b.Build();
  const OutputPort* y = &d->get_output_port(0);
  return {std::move(d), y};
}

TEST(ContractTest, AnUndeclaredReadIsNamedInCheckedBuilds) {
  if (!kChecked) GTEST_SKIP() << "the read check runs in checked builds only";
  auto s = BuildStaleDiagram();
  auto c = s.diagram->CreateDefaultContext();
  try {
    s.y->Eval(*c);
    FAIL() << "an undeclared read passed";
  } catch (const ContractError& e) {
    ExpectMessage(e, {"block 'sum' (UndeclaredRead)", "output 'y'", "input 'u1' (input 1)",
                      "PortDeps"});
  }
}

TEST(ContractTest, DisablingTheCacheRecomputesAfterEveryChange) {
  if (kChecked) {
    // The read itself is refused there (previous test); what DisableCaching
    // does is seen with blocks that keep their promises.
    DiagramBuilder b;
    b.AddSystem("one", std::make_unique<Constant>(Eigen::VectorXd::Ones(1)));
    b.AddSystem("clock", std::make_unique<Integrator>(1));
    auto* g = b.AddSystem("g", std::make_unique<Gain>(1, 2.0));
    b.Connect("one.y", "clock.u");
    b.Connect("clock.y", "g.u");
    auto d = b.Build();
    auto c = d->CreateDefaultContext();
    c->DisableCaching();
    c->SetContinuousState(Eigen::VectorXd::Constant(1, 3.0));
    EXPECT_EQ(g->get_output_port(0).Eval(*c)[0], 6.0);
    EXPECT_TRUE(c->Clone()->caching_disabled());
    return;
  }
  // Release builds do not check the read: the cached y goes stale, and the
  // same context with the cache off gives the right value.
  auto s = BuildStaleDiagram();
  auto cached = s.diagram->CreateDefaultContext();
  auto uncached = s.diagram->CreateDefaultContext();
  uncached->DisableCaching();
  EXPECT_EQ(s.y->Eval(*cached)[0], 1.0);
  EXPECT_EQ(s.y->Eval(*uncached)[0], 1.0);
  for (Context* c : {cached.get(), uncached.get()})
    c->SetContinuousState(Eigen::VectorXd::Constant(1, 5.0));
  EXPECT_EQ(s.y->Eval(*cached)[0], 1.0);  // stale: what the check is for
  EXPECT_EQ(s.y->Eval(*uncached)[0], 6.0);
  EXPECT_TRUE(uncached->Clone()->caching_disabled());
  EXPECT_FALSE(cached->Clone()->caching_disabled());
}

// An output declared as reading no input, from a cache entry that reads
// the input: connected to itself it is a loop, which the context always
// saw (outputs of blocks with cache entries read every input) and the
// builder did not.
class LoopThroughEntry final : public LeafSystem {
 public:
  LoopThroughEntry() {
    u_ = &DeclareVectorInputPort("u", 1);
    entry_ = DeclareCacheEntry(1, &LoopThroughEntry::CalcEntry);
    DeclareVectorOutputPort("y", 1, &LoopThroughEntry::CalcY, PortDeps::None());
  }
  std::string type_name() const override { return "LoopThroughEntry"; }

 private:
  void CalcEntry(const LeafContext& c, VectorOut e) const { e[0] = 2 * u_->Eval(c)[0]; }
  void CalcY(const LeafContext& c, VectorOut y) const { y = c.EvalCache(entry_); }
  const InputPort* u_;
  int entry_ = -1;
};

TEST(ContractTest, ALoopThroughACacheEntryIsFoundAtBuild) {
  DiagramBuilder b;
  b.AddSystem("a", std::make_unique<LoopThroughEntry>());
  b.AddSystem("g", std::make_unique<Gain>(1, 1.0));
  b.Connect("a.y", "g.u");
  b.Connect("g.y", "a.u");
  try {
    b.Build();
    FAIL() << "a loop through a cache entry passed Build";
  } catch (const InputError& e) {
    ExpectMessage(e, {"algebraic loop", "a.y -> g.u -> g.y -> a.u -> a"});
  }
}

// A cache entry whose calc asks for itself.
class SelfReadingEntry final : public LeafSystem {
 public:
  SelfReadingEntry() {
    entry_ = DeclareCacheEntry(1, &SelfReadingEntry::CalcEntry);
    DeclareCacheOutputPort("y", entry_, 0, 1);
  }
  std::string type_name() const override { return "SelfReadingEntry"; }

 private:
  void CalcEntry(const LeafContext& c, VectorOut e) const { e[0] = 1 + c.EvalCache(entry_)[0]; }
  int entry_ = -1;
};

TEST(ContractTest, AnEntryComputedWhileItIsComputedIsALoopInCheckedBuilds) {
  if (!kChecked) GTEST_SKIP() << "the re-entry check runs in checked builds only";
  SelfReadingEntry block;
  auto c = block.CreateDefaultContext();
  try {
    block.get_output_port(0).Eval(*c);
    FAIL() << "a re-entered cache entry passed";
  } catch (const ContractError& e) {
    ExpectMessage(e, {"algebraic loop", "'<SelfReadingEntry>' cache entry 0 -> '<SelfReadingEntry>' cache entry 0"});
  }
  // The marks were cleared on the way out: the same context still throws
  // the same error rather than a stale one.
  EXPECT_THROW(block.get_output_port(0).Eval(*c), ContractError);
}

struct Gains {
  double k = 1.0;
  static const ParamSchema& Schema() {
    static const ParamSchema schema =
        ParamSchemaBuilder<Gains>("Gains").Real("k", &Gains::k, "-", "a gain").Build();
    return schema;
  }
};
struct OtherGains {
  double k = 1.0;
};

// Reads its parameters, abstract state and scratch as the type `kWrong`
// says (0 right, 1 params, 2 abstract state, 3 scratch).
class TypedBlock final : public LeafSystem {
 public:
  explicit TypedBlock(int wrong) : wrong_(wrong) {
    DeclareParameters(Gains{});
    DeclareAbstractState(std::string("state"));
    DeclareScratch<std::vector<double>>([] { return std::make_unique<std::vector<double>>(3); });
    DeclareVectorOutputPort("y", 1, &TypedBlock::CalcY, PortDeps::None());
  }
  std::string type_name() const override { return "TypedBlock"; }

 private:
  void CalcY(const LeafContext& c, VectorOut y) const {
    double k = wrong_ == 1 ? c.params<OtherGains>().k : c.params<Gains>().k;
    double n = wrong_ == 2 ? static_cast<double>(c.abstract_state<int>())
                           : static_cast<double>(c.abstract_state<std::string>().size());
    double s = wrong_ == 3 ? c.scratch<std::vector<int>>().size()
                           : c.scratch<std::vector<double>>().size();
    y[0] = k * n * s;
  }
  int wrong_;
};

TEST(ContractTest, TypedAccessWithTheWrongTypeNamesBothTypes) {
  {
    TypedBlock right(0);
    auto c = right.CreateDefaultContext();
    EXPECT_EQ(right.get_output_port(0).Eval(*c)[0], 15.0);  // 1 * 5 * 3
  }
  struct Case {
    int wrong;
    std::vector<std::string> parts;
    bool always;
  };
  const std::vector<Case> cases = {
      {1, {"params<roterr::(anonymous namespace)::OtherGains>()",
           "declared its parameters as roterr::(anonymous namespace)::Gains"}, false},
      {2, {"abstract_state<int>()", "std::__cxx11::basic_string"}, true},
      {3, {"scratch<std::vector<int", "declared it as std::vector<double"}, true},
  };
  for (const Case& k : cases) {
    if (!k.always && !kChecked) continue;  // params are checked in checked builds
    TypedBlock block(k.wrong);
    auto c = block.CreateDefaultContext();
    try {
      block.get_output_port(0).Eval(*c);
      ADD_FAILURE() << "case " << k.wrong << " passed";
    } catch (const ContractError& e) {
      ExpectMessage(e, k.parts);
      ExpectMessage(e, {"TypedBlock"});
    }
  }
  // A held value and an abstract port read as the wrong type.
  Value<std::string> text("hello");
  try {
    text.get<double>();
    FAIL();
  } catch (const ContractError& e) {
    ExpectMessage(e, {"holds a std::__cxx11::basic_string", "read as a double"});
  }
  EXPECT_THROW(text.get_mutable<int>(), ContractError);
  EXPECT_EQ(text.get<std::string>(), "hello");
  DiagramBuilder b;
  auto* src = b.AddSystem("src", std::make_unique<test::TextSource>());
  auto d = b.Build();
  auto c = d->CreateDefaultContext();
  EXPECT_THROW(src->get_output_port(0).EvalAbstract<int>(*c), ContractError);
  EXPECT_EQ(src->get_output_port(0).EvalAbstract<std::string>(*c), "t=0");
}

// Run under ThreadSanitizer by the tsan preset: the first contexts of one
// block, made from two threads at once, flatten it once (before, both
// threads wrote the block's flat structure unguarded).
TEST(ContextTest, TwoThreadsMakeTheFirstContextsOfOneLeaf) {
  for (int round = 0; round < 20; ++round) {
    Gain gain(3, 2.0);
    std::unique_ptr<Context> c1, c2;
    std::thread t1([&] { c1 = gain.CreateDefaultContext(); });
    std::thread t2([&] { c2 = gain.CreateDefaultContext(); });
    t1.join();
    t2.join();
    EXPECT_EQ(&c1->flat(), &c2->flat());
    c1->FixInput(gain.get_input_port(0), Eigen::Vector3d(1, 2, 3));
    EXPECT_EQ(gain.get_output_port(0).Eval(*c1)[2], 6.0);
  }
}

}  // namespace
}  // namespace roterr
