#include "roterr/framework/diagram_builder.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "roterr/framework/context.h"
#include "roterr/framework/primitives/adder.h"
#include "roterr/framework/primitives/constant.h"
#include "roterr/framework/primitives/gain.h"
#include "roterr/framework/primitives/integrator.h"
#include "roterr/framework/primitives/zero_order_hold.h"
#include "roterr/framework/simulator.h"
#include "test_blocks.h"

namespace roterr {
namespace {

// Runs `f` and returns the InputError message it throws ("" if none).
template <typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(DiagramBuilderTest, ConnectAfterBuildIsRejected) {
  DiagramBuilder b;
  auto* k = b.AddSystem("k", std::make_unique<Gain>(1, 2.0));
  auto* x = b.AddSystem("x", std::make_unique<Integrator>(1));
  b.Connect(x->y(), k->u());
  b.Connect(k->y(), x->u());
  auto d = b.Build();
  EXPECT_EQ(ErrorOf([&] { b.Connect(x->y(), k->u()); }),
            "DiagramBuilder: Connect('x.y', 'k.u') called after Build");
  EXPECT_EQ(ErrorOf([&] { b.Build(); }), "DiagramBuilder: Build called after Build");
  EXPECT_EQ(ErrorOf([&] { b.AddSystem("z", std::make_unique<Gain>(1, 1.0)); }),
            "DiagramBuilder: AddSystem called after Build");
}

TEST(DiagramBuilderTest, SystemNotInBuilderIsRejected) {
  DiagramBuilder b;
  auto* k = b.AddSystem("k", std::make_unique<Gain>(1, 2.0));
  Integrator stranger(1);
  EXPECT_EQ(ErrorOf([&] { b.Connect(stranger.y(), k->u()); }),
            "DiagramBuilder: cannot connect '<Integrator>.y' to 'k.u': block "
            "'<Integrator>' is not in this builder");
}

TEST(DiagramBuilderTest, InputConnectedTwiceIsRejected) {
  DiagramBuilder b;
  auto* c1 = b.AddSystem("c1", std::make_unique<Constant>(Eigen::VectorXd::Ones(1)));
  auto* c2 = b.AddSystem("c2", std::make_unique<Constant>(Eigen::VectorXd::Ones(1)));
  auto* k = b.AddSystem("k", std::make_unique<Gain>(1, 2.0));
  b.Connect(c1->y(), k->u());
  EXPECT_EQ(ErrorOf([&] { b.Connect(c2->y(), k->u()); }),
            "DiagramBuilder: cannot connect 'c2.y' to 'k.u': input 'k.u' is "
            "already connected (from 'c1.y'); an input takes one source");
}

TEST(DiagramBuilderTest, TypeMismatchIsRejected) {
  DiagramBuilder b;
  auto* c = b.AddSystem("c", std::make_unique<Constant>(Eigen::VectorXd::Ones(9)));
  auto* r = b.AddSystem("r", std::make_unique<test::RotationSink>());
  EXPECT_EQ(ErrorOf([&] { b.Connect(c->y(), r->get_input_port(0)); }),
            "DiagramBuilder: cannot connect 'c.y' (vector(9)) to 'r.R_WB' "
            "(rotation): the types differ");
}

TEST(DiagramBuilderTest, SizeMismatchIsRejected) {
  DiagramBuilder b;
  auto* c = b.AddSystem("c", std::make_unique<Constant>(Eigen::VectorXd::Ones(3)));
  auto* k = b.AddSystem("k", std::make_unique<Gain>(4, 1.0));
  EXPECT_EQ(ErrorOf([&] { b.Connect(c->y(), k->u()); }),
            "DiagramBuilder: cannot connect 'c.y' (vector(3)) to 'k.u' "
            "(vector(4)): the sizes differ (3 vs 4)");
}

TEST(DiagramBuilderTest, MisspeltNamesListTheValidOnes) {
  DiagramBuilder b;
  b.AddSystem("gain", std::make_unique<Gain>(1, 2.0));
  b.AddSystem("integ", std::make_unique<Integrator>(1));
  EXPECT_EQ(ErrorOf([&] { b.Connect("integ.y", "gian.u"); }),
            "DiagramBuilder: no block named 'gian'; blocks are: gain, integ");
  EXPECT_EQ(ErrorOf([&] { b.Connect("integ.out", "gain.u"); }),
            "block 'integ' (Integrator) has no output port 'out'; output "
            "ports are: y");
  EXPECT_EQ(ErrorOf([&] { b.Connect("integ.y", "gain.in"); }),
            "block 'gain' (Gain) has no input port 'in'; input ports are: u");
  EXPECT_EQ(ErrorOf([&] { b.Connect("integ", "gain.u"); }),
            "DiagramBuilder: 'integ' is not of the form block.port");
}

TEST(DiagramBuilderTest, DuplicateAndBadNamesAreRejected) {
  DiagramBuilder b;
  b.AddSystem("gain", std::make_unique<Gain>(1, 2.0));
  EXPECT_EQ(ErrorOf([&] { b.AddSystem("gain", std::make_unique<Gain>(1, 1.0)); }),
            "DiagramBuilder: a block named 'gain' already exists");
  EXPECT_EQ(ErrorOf([&] { b.AddSystem("a.b", std::make_unique<Gain>(1, 1.0)); }),
            "DiagramBuilder: block name 'a.b' must be 1 to 64 characters, each a letter, "
            "a digit, '_' or '-'");
  // Control characters are refused and shown escaped.
  EXPECT_EQ(ErrorOf([&] { b.AddSystem("a\x01" "b", std::make_unique<Gain>(1, 1.0)); }),
            "DiagramBuilder: block name 'a\\x01b' must be 1 to 64 characters, each a "
            "letter, a digit, '_' or '-'");
  EXPECT_EQ(ErrorOf([&] { b.AddSystem(std::string(65, 'n'), std::make_unique<Gain>(1, 1.0)); }),
            "DiagramBuilder: block name '" + std::string(65, 'n') +
                "' must be 1 to 64 characters, each a letter, a digit, '_' or '-'");
  b.AddSystem("rotor-2_b", std::make_unique<Gain>(1, 1.0));  // '-' and '_' are fine
}

TEST(DiagramBuilderTest, UnconnectedInputsAreListedAtBuild) {
  DiagramBuilder b;
  b.AddSystem("k", std::make_unique<Gain>(1, 2.0));
  b.AddSystem("sum", std::make_unique<Adder>(2, 1));
  b.Connect("k.y", "sum.u0");
  EXPECT_EQ(ErrorOf([&] { b.Build(); }),
            "DiagramBuilder: inputs k.u (vector(1)), sum.u1 (vector(1)) are "
            "not connected; connect, export or give a default to each");
}

TEST(DiagramBuilderTest, AlgebraicLoopIsPrinted) {
  DiagramBuilder b;
  b.AddSystem("a", std::make_unique<Gain>(1, 0.5));
  b.AddSystem("b", std::make_unique<Gain>(1, 0.5));
  b.AddSystem("c", std::make_unique<Integrator>(1));
  b.Connect("a.y", "b.u");
  b.Connect("b.y", "a.u");
  b.Connect("b.y", "c.u");
  EXPECT_EQ(ErrorOf([&] { b.Build(); }),
            "DiagramBuilder: algebraic loop: a.y -> b.u -> b.y -> a.u -> a");
}

TEST(DiagramBuilderTest, LoopThroughStateIsNotAlgebraic) {
  DiagramBuilder b;
  b.AddSystem("k", std::make_unique<Gain>(1, -1.0));
  b.AddSystem("x", std::make_unique<Integrator>(1, Eigen::VectorXd::Ones(1)));
  b.AddSystem("zoh", std::make_unique<ZeroOrderHold>(1, 0.1));
  b.Connect("x.y", "zoh.u");
  b.Connect("zoh.y", "k.u");
  b.Connect("k.y", "x.u");
  EXPECT_NO_THROW(b.Build());
}

// A nested diagram: inner = gain with exported input and output; the outer
// loop runs through an integrator.
TEST(DiagramBuilderTest, NestedDiagramsExportPorts) {
  DiagramBuilder inner_b;
  auto* k = inner_b.AddSystem("k", std::make_unique<Gain>(1, -2.0));
  inner_b.ExportInput(k->u(), "in");
  inner_b.ExportOutput(k->y(), "out");
  auto inner = inner_b.Build("inner");
  EXPECT_EQ(inner->num_input_ports(), 1);
  EXPECT_EQ(inner->GetInputPort("in").size(), 1);

  DiagramBuilder b;
  b.AddSystem("inner", std::move(inner));
  b.AddSystem("x", std::make_unique<Integrator>(1, Eigen::VectorXd::Ones(1)));
  b.Connect("x.y", "inner.in");
  b.Connect("inner.out", "x.u");
  auto d = b.Build("outer");
  EXPECT_EQ(d->GetSubsystemByPath("inner/k").PathName(), "inner/k");
  EXPECT_EQ(ErrorOf([&] { d->GetSubsystemByPath("inner/q"); }),
            "diagram 'inner' has no block 'q'; blocks are: k");

  SimulatorOptions opt;
  opt.integrator = IntegratorType::kDormandPrince;
  opt.rtol = 1e-10;
  opt.atol = 1e-12;
  opt.step_s = 0.1;
  Simulator sim(*d, nullptr, opt);
  sim.AdvanceTo(1.0);
  EXPECT_NEAR(sim.context().continuous_state()[0], std::exp(-2.0), 1e-9);
}

TEST(DiagramBuilderTest, NestedLoopIsFoundThroughExports) {
  DiagramBuilder inner_b;
  auto* k = inner_b.AddSystem("k", std::make_unique<Gain>(1, -2.0));
  inner_b.ExportInput(k->u(), "in");
  inner_b.ExportOutput(k->y(), "out");
  DiagramBuilder b;
  b.AddSystem("inner", inner_b.Build("inner"));
  b.AddSystem("g", std::make_unique<Gain>(1, 1.0));
  b.Connect("inner.out", "g.u");
  b.Connect("g.y", "inner.in");
  EXPECT_EQ(ErrorOf([&] { b.Build(); }),
            "DiagramBuilder: algebraic loop: inner/k.y -> g.u -> g.y -> "
            "inner/k.u -> inner/k");
}

TEST(DiagramBuilderTest, ExportedInputCanBeFixed) {
  DiagramBuilder b;
  auto* k = b.AddSystem("k", std::make_unique<Gain>(2, 3.0));
  b.ExportInput(k->u(), "u");
  b.ExportOutput(k->y(), "y");
  auto d = b.Build();
  auto c = d->CreateDefaultContext();
  EXPECT_EQ(ErrorOf([&] { d->GetOutputPort("y").Eval(*c); }),
            "input port 'k.u' has no value: connect it, or fix it in the "
            "context");
  EXPECT_EQ(ErrorOf([&] { c->FixInput(d->GetInputPort("u"), Eigen::Vector3d(1, 2, 3)); }),
            "input port '<Diagram>.u' has size 2, the fixed value has size 3");
  c->FixInput(d->GetInputPort("u"), Eigen::Vector2d(1, 2));
  EXPECT_EQ(Eigen::Vector2d(d->GetOutputPort("y").Eval(*c)), Eigen::Vector2d(3, 6));
}

}  // namespace
}  // namespace roterr
