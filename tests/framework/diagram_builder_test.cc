#include "roterr/framework/diagram_builder.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "roterr/framework/context.h"
#include "roterr/framework/leaf_system.h"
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

// y = u, 4 numbers each, with the given units ("" for none); u is
// optional, so a test need not feed it.
class UnitPass final : public LeafSystem {
 public:
  UnitPass(const std::string& in_unit, const std::string& out_unit) {
    const InputPort& u = DeclareVectorInputPort("u", 4);
    SetInputDefault(u, Eigen::Vector4d::Zero());
    if (!in_unit.empty()) SetUnit(u, in_unit);
    const OutputPort& y = DeclareVectorOutputPort("y", 4, &UnitPass::CalcY);
    if (!out_unit.empty()) SetUnit(y, out_unit);
  }
  std::string type_name() const override { return "UnitPass"; }
  using LeafSystem::SetUnit;  // public here, for the tests of its checks

 private:
  void CalcY(const LeafContext& c, VectorOut y) const { y = get_input_port(0).Eval(c); }
};

// A block with an abstract input, for SetUnit's check of abstract ports.
class TextIn final : public LeafSystem {
 public:
  TextIn() { DeclareAbstractInputPort<std::string>("text"); }
  std::string type_name() const override { return "TextIn"; }
  using LeafSystem::SetUnit;
};

TEST(DiagramBuilderTest, UnitMismatchIsRejectedNamingBothPortsAndUnits) {
  // Rotor speeds into a thrust input, and thrusts into a speed input: the
  // sizes and types agree, the units do not.
  DiagramBuilder b;
  auto* speeds = b.AddSystem("mixer", std::make_unique<UnitPass>("N", "rad/s"));
  auto* thrusts = b.AddSystem("plant", std::make_unique<UnitPass>("N", "N"));
  EXPECT_EQ(ErrorOf([&] { b.Connect(speeds->get_output_port(0), thrusts->get_input_port(0)); }),
            "DiagramBuilder: cannot connect 'mixer.y' (vector(4), rad/s) to 'plant.u' "
            "(vector(4), N): the units differ (rad/s vs N)");
  auto* speed_plant = b.AddSystem("speed_plant", std::make_unique<UnitPass>("rad/s", "rad/s"));
  EXPECT_EQ(ErrorOf([&] { b.Connect("plant.y", "speed_plant.u"); }),
            "DiagramBuilder: cannot connect 'plant.y' (vector(4), N) to 'speed_plant.u' "
            "(vector(4), rad/s): the units differ (N vs rad/s)");
  // The same unit connects.
  b.Connect(speeds->get_output_port(0), speed_plant->get_input_port(0));
  EXPECT_NO_THROW(b.Build());
}

TEST(DiagramBuilderTest, UnitlessPortsConnectToAnyUnit) {
  DiagramBuilder b;
  auto* c = b.AddSystem("c", std::make_unique<Constant>(Eigen::VectorXd::Ones(4)));
  auto* thrusts = b.AddSystem("thrusts", std::make_unique<UnitPass>("N", "N"));
  auto* k = b.AddSystem("k", std::make_unique<Gain>(4, 2.0));
  auto* speeds = b.AddSystem("speeds", std::make_unique<UnitPass>("rad/s", "rad/s"));
  auto* none = b.AddSystem("none", std::make_unique<UnitPass>("", ""));
  EXPECT_TRUE(k->u().unit().empty());
  EXPECT_EQ(k->u().UnitDescription(), "no unit");
  EXPECT_EQ(thrusts->get_input_port(0).unit(), "N");
  b.Connect(c->y(), thrusts->get_input_port(0));   // none -> N
  b.Connect(thrusts->get_output_port(0), k->u());  // N -> none
  b.Connect(k->y(), speeds->get_input_port(0));    // none -> rad/s (a gain converts)
  b.Connect(speeds->get_output_port(0), none->get_input_port(0));
  auto d = b.Build();
  auto ctx = d->CreateDefaultContext();
  EXPECT_EQ(Eigen::Vector4d(none->get_output_port(0).Eval(*ctx)), Eigen::Vector4d::Constant(2));
}

TEST(DiagramBuilderTest, ExportedPortsKeepTheirUnits) {
  DiagramBuilder inner_b;
  auto* plant = inner_b.AddSystem("plant", std::make_unique<UnitPass>("N", "m"));
  auto* also = inner_b.AddSystem("also", std::make_unique<UnitPass>("", ""));
  auto* speed = inner_b.AddSystem("speed", std::make_unique<UnitPass>("rad/s", ""));
  inner_b.ExportInput(also->get_input_port(0), "cmd");  // unit-less first ...
  inner_b.ExportInput(plant->get_input_port(0), "cmd");  // ... then N: cmd is in N
  EXPECT_EQ(ErrorOf([&] { inner_b.ExportInput(speed->get_input_port(0), "cmd"); }),
            "DiagramBuilder: diagram input 'cmd' (N) feeds 'also.u'; cannot also feed "
            "'speed.u' (vector(4), rad/s): the units differ (N vs rad/s)");
  inner_b.ExportOutput(plant->get_output_port(0), "position");
  auto inner = inner_b.Build("inner");
  EXPECT_EQ(inner->GetInputPort("cmd").unit(), "N");
  EXPECT_EQ(inner->GetOutputPort("position").unit(), "m");

  DiagramBuilder b;
  b.AddSystem("inner", std::move(inner));
  b.AddSystem("mixer", std::make_unique<UnitPass>("", "rad/s"));
  b.AddSystem("speeds", std::make_unique<UnitPass>("rad/s", ""));
  EXPECT_EQ(ErrorOf([&] { b.Connect("mixer.y", "inner.cmd"); }),
            "DiagramBuilder: cannot connect 'mixer.y' (vector(4), rad/s) to 'inner.cmd' "
            "(vector(4), N): the units differ (rad/s vs N)");
  EXPECT_EQ(ErrorOf([&] { b.Connect("inner.position", "speeds.u"); }),
            "DiagramBuilder: cannot connect 'inner.position' (vector(4), m) to 'speeds.u' "
            "(vector(4), rad/s): the units differ (m vs rad/s)");
}

TEST(DiagramBuilderTest, SetUnitChecksThePortAndTheUnit) {
  UnitPass a("", ""), b("", "");
  TextIn text;
  EXPECT_EQ(ErrorOf([&] { a.SetUnit(b.get_input_port(0), "N"); }),
            "block '<UnitPass>': SetUnit on port '<UnitPass>.u' of another block");
  EXPECT_EQ(ErrorOf([&] { text.SetUnit(text.get_input_port(0), "N"); }),
            "block '<TextIn>': SetUnit on port '<TextIn>.text': an abstract port carries a C++ "
            "type, not a unit");
  EXPECT_EQ(ErrorOf([&] { a.SetUnit(a.get_output_port(0), ""); }),
            "block '<UnitPass>': SetUnit on port '<UnitPass>.y': unit '' is empty (leave the "
            "port unit-less instead)");
  EXPECT_EQ(ErrorOf([&] { a.SetUnit(a.get_output_port(0), "N\n"); }),
            "block '<UnitPass>': SetUnit on port '<UnitPass>.y': unit 'N\\x0A' has a character "
            "outside [A-Za-z0-9*/^ ,()-]");
  a.SetUnit(a.get_output_port(0), "N*m");
  EXPECT_EQ(a.get_output_port(0).unit(), "N*m");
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
