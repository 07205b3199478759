// The diagram file loader and saver: one test per class of error (the
// message names the file, the JSON path and what is wrong), overrides,
// rotations, and save/load round trips that give the same trajectories bit
// for bit.
#include "roterr/diagrams/diagram_loader.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "roterr/diagrams/block_types.h"
#include "roterr/diagrams/mass_spring_damper.h"
#include "roterr/framework/diagram_builder.h"
#include "roterr/framework/primitives/constant.h"
#include "roterr/framework/primitives/gain.h"
#include "roterr/plants/quadrotor_plant.h"

namespace roterr {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::StartsWith;

// constant -> gain -> integrator, logged.
const char* const kBase = R"({
  "format": "roterr-diagram",
  "version": 1,
  "blocks": [
    {"name": "c", "type": "constant", "params": {"value": [1]}},
    {"name": "k", "type": "gain", "params": {"k": [2]}},
    {"name": "x", "type": "integrator"}
  ],
  "connections": [["c.y", "k.u"], ["k.y", "x.u"]],
  "simulation": {"duration_s": 1},
  "log": {"period_s": 0.1, "signals": ["x.y"]}
})";

// kBase with `from` replaced by `to` (which must occur exactly once).
std::string Edit(const std::string& from, const std::string& to,
                 std::string text = kBase) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  EXPECT_EQ(text.find(from, at + 1), std::string::npos) << from << " occurs twice";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

DiagramSpec Load(const std::string& text, std::vector<std::string> sets = {}) {
  LoadOptions o;
  for (const auto& s : sets) o.overrides.push_back(DiagramOverride::Parse(s));
  return LoadDiagramString(text, "t.json", o);
}

// Loads and builds; returns the DiagramError (or fails the test).
DiagramError ErrorOf(const std::string& text, std::vector<std::string> sets = {}) {
  try {
    BuildDiagram(Load(text, sets));
  } catch (const DiagramError& e) {
    return e;
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return DiagramError("", "", "");
}

// The message is "t.json: <where>: <detail>" and contains every part.
void ExpectError(const std::string& text, const std::string& where,
                 const std::vector<std::string>& parts, std::vector<std::string> sets = {}) {
  const DiagramError e = ErrorOf(text, sets);
  EXPECT_EQ(e.file(), "t.json");
  EXPECT_EQ(e.where(), where) << e.what();
  EXPECT_THAT(e.what(), StartsWith("t.json: " + where + ": ")) << e.what();
  for (const auto& p : parts) EXPECT_THAT(e.what(), HasSubstr(p));
}

TEST(DiagramLoaderTest, LoadsTheBaseDiagram) {
  const DiagramSpec spec = Load(kBase);
  ASSERT_EQ(spec.blocks.size(), 3u);
  EXPECT_EQ(spec.blocks[1].type->name, "gain");
  EXPECT_EQ(spec.blocks[1].params.get<GainBlockParams>().k, Eigen::VectorXd::Constant(1, 2));
  EXPECT_EQ(spec.connections.size(), 2u);
  EXPECT_EQ(spec.simulation.duration_s, 1.0);
  EXPECT_EQ(spec.simulation.step_s, 1e-3);  // the default
  EXPECT_EQ(spec.log.period_s, 0.1);
  const BuiltDiagram built = BuildDiagram(spec);
  ASSERT_NE(built.log, nullptr);
  Simulator sim(*built.diagram, nullptr, spec.simulation.options());
  sim.AdvanceTo(1.0);
  const LogData& log = built.log->log(sim.context());
  // x(t) = 2 t: RK4 integrates a constant exactly (up to rounding).
  EXPECT_NEAR(log.at(log.num_samples() - 1, 0), 2.0, 1e-12);
}

// --- one test per error class -------------------------------------------

TEST(DiagramLoaderTest, MalformedJsonGivesLineAndColumn) {
  const std::string text = "{\n  \"format\": \"roterr-diagram\",\n  \"version\": 1,\n"
                           "  \"blocks\": [tru]\n}\n";
  const DiagramError e = ErrorOf(text);
  EXPECT_EQ(e.line(), 4);
  EXPECT_EQ(e.column(), 17);  // nlohmann's: the last character read, ']'
  EXPECT_THAT(e.what(), StartsWith("t.json:4:17: syntax error while parsing value"));
  EXPECT_THAT(e.what(), HasSubstr("invalid literal"));
  const DiagramError empty = ErrorOf("");
  EXPECT_THAT(empty.what(), StartsWith("t.json:1:1: syntax error"));
  EXPECT_THAT(ErrorOf("{\"format\": 1,}").what(), StartsWith("t.json:1:14: syntax error"));
}

TEST(DiagramLoaderTest, MissingRequiredKey) {
  ExpectError(Edit(R"({"name": "x", "type": "integrator"})", R"({"name": "x"})"), "/blocks/2",
              {"missing required key 'type'"});
  ExpectError(Edit(R"("format": "roterr-diagram",)", ""), "/",
              {"missing required key 'format' (\"roterr-diagram\")"});
  ExpectError(Edit(R"(["c.y", "k.u"])", R"({"from": "c.y"})"), "/connections/0",
              {"missing required key 'to'"});
}

TEST(DiagramLoaderTest, UnknownKeysAreErrors) {
  ExpectError(Edit("\"params\": {\"k\"", "\"parms\": {\"k\""), "/blocks/1/parms",
              {"unknown key 'parms' in a block", "valid keys are: name, type, params, description"});
  ExpectError(Edit("\"connections\"", "\"conections\""), "/conections",
              {"unknown key 'conections' in the top level", "connections"});
  ExpectError(Edit("{\"duration_s\": 1}", "{\"duration\": 1}"), "/simulation/duration",
              {"unknown key 'duration' of \"simulation\"", "valid keys are: duration_s"});
  ExpectError(Edit("\"period_s\": 0.1,", "\"period\": 0.1,"), "/log/period",
              {"unknown key 'period' in \"log\"", "period_s, signals"});
  ExpectError(Edit("[\"x.y\"]", "[{\"from\": \"x.y\", \"units\": \"m\"}]"), "/log/signals/0/units",
              {"unknown key 'units' in a log signal"});
}

TEST(DiagramLoaderTest, DuplicateJsonKeysAreErrors) {
  ExpectError(Edit("{\"k\": [2]}", "{\"k\": [2], \"k\": [3]}"), "/blocks/1/params/k",
              {"duplicate key 'k'"});
}

TEST(DiagramLoaderTest, UnknownBlockTypeListsValidTypes) {
  ExpectError(Edit("\"gain\"", "\"gian\""), "/blocks/1/type",
              {"unknown block type 'gian'; valid types are: constant, gain, adder",
               "simbody_quadrotor_plant"});
}

TEST(DiagramLoaderTest, UnknownParameterListsValidOnes) {
  ExpectError(Edit("{\"k\": [2]}", "{\"kk\": [2]}"), "/blocks/1/params/kk",
              {"unknown parameter 'kk' of block 'k' (gain); valid parameters are: size, k"});
}

TEST(DiagramLoaderTest, WrongTypeOrSizeOfAValue) {
  ExpectError(Edit("{\"k\": [2]}", "{\"k\": \"two\"}"), "/blocks/1/params/k",
              {"GainBlockParams: k expects vector, got a string (\"two\")"});
  ExpectError(Edit("{\"k\": [2]}", "{\"size\": 1.5}"), "/blocks/1/params/size",
              {"GainBlockParams: size expects integer, got a real number (1.5)"});
  const std::string plant = Edit(R"({"name": "x", "type": "integrator"})",
                                 R"({"name": "x", "type": "integrator"},
    {"name": "p", "type": "rigid_body_quadrotor_plant", "params": {"initial_p_W": [1, 2]}})");
  ExpectError(plant, "/blocks/3/params/initial_p_W",
              {"initial_p_W expects vector(3), got a vector of size 2 ([1, 2])"});
  ExpectError(Edit("{\"k\": [2]}", "{\"k\": [[1, 2], [3]]}"), "/blocks/1/params/k",
              {"a matrix is a list of rows of equal length; row 1 is [3]"});
  ExpectError(Edit("{\"k\": [2]}", "{\"k\": null}"), "/blocks/1/params/k",
              {"k expects vector, got null"});
  ExpectError(Edit("\"version\": 1", "\"version\": \"1\""), "/version",
              {"must be an integer, got a string"});
  ExpectError(Edit("[\"c.y\", \"k.u\"]", "[\"c.y\", 3]"), "/connections/0/1",
              {"must be a string, got an integer (3)"});
}

TEST(DiagramLoaderTest, ValueThatFailsValidation) {
  const std::string plant = Edit(R"({"name": "x", "type": "integrator"})",
                                 R"({"name": "x", "type": "integrator"},
    {"name": "p", "type": "rigid_body_quadrotor_plant", "params": {"mass_kg": -1}})");
  ExpectError(plant, "/blocks/3/params/mass_kg",
              {"QuadrotorPlantBlockParams: mass_kg (-1) must be finite and > 0"});
  // A rule over several fields points at the field it names.
  ExpectError(Edit("{\"k\": [2]}", "{\"k\": [1, 2]}"), "/blocks/1/params/k",
              {"GainBlockParams: k ([1, 2]) must have size 1 or size (1)"});
  ExpectError(Edit("{\"duration_s\": 1}", "{\"duration_s\": -1}"), "/simulation/duration_s",
              {"simulation: duration_s (-1) must be finite and > 0"});
  const std::string inertia = Edit(
      R"({"name": "x", "type": "integrator"})",
      R"({"name": "x", "type": "integrator"},
    {"name": "p", "type": "rigid_body_quadrotor_plant",
     "params": {"inertia_kgm2": [[1, 0.5, 0], [0, 1, 0], [0, 0, 1]]}})");
  ExpectError(inertia, "/blocks/3/params/inertia_kgm2", {"must be symmetric"});
}

TEST(DiagramLoaderTest, DuplicateBlockName) {
  ExpectError(Edit("{\"name\": \"x\"", "{\"name\": \"k\""), "/blocks/2/name",
              {"duplicate block name 'k' (also /blocks/1)"});
  ExpectError(Edit("{\"name\": \"x\"", "{\"name\": \"log\""), "/blocks/2/name",
              {"block name 'log' is reserved"});
  ExpectError(Edit("{\"name\": \"x\"", "{\"name\": \"a.b\""), "/blocks/2/name",
              {"block name 'a.b' must be 1 to 64 characters, each a letter, a digit"});
  ExpectError(Edit("{\"name\": \"x\"", "{\"name\": \"a\\u0007b\""), "/blocks/2/name",
              {"block name 'a\\x07b' must be 1 to 64 characters"});
}

TEST(DiagramLoaderTest, UnknownBlockOrPortInAConnectionListsValidOnes) {
  ExpectError(Edit("[\"c.y\", \"k.u\"]", "[\"cc.y\", \"k.u\"]"), "/connections/0/0",
              {"no block named 'cc'; blocks are: c, k, x"});
  ExpectError(Edit("[\"c.y\", \"k.u\"]", "[\"c.y\", \"k.v\"]"), "/connections/0/1",
              {"block 'k' (Gain) has no input port 'v'; input ports are: u"});
  ExpectError(Edit("[\"c.y\", \"k.u\"]", "[\"k.u\", \"c.y\"]"), "/connections/0/0",
              {"has no output port 'u'; output ports are: y",
               "'k.u' is an input: a connection goes from an output to an input"});
  ExpectError(Edit("[\"c.y\", \"k.u\"]", "[\"c\", \"k.u\"]"), "/connections/0/0",
              {"'c' is not of the form block.port"});
  ExpectError(Edit("[\"x.y\"]", "[\"x.z\"]"), "/log/signals/0", {"no output port 'z'"});
}

TEST(DiagramLoaderTest, TypeOrSizeMismatch) {
  const std::string rotation = Edit(R"({"name": "x", "type": "integrator"})",
                                    R"({"name": "x", "type": "integrator"},
    {"name": "p", "type": "rigid_body_quadrotor_plant"},
    {"name": "g", "type": "gain", "params": {"size": 3}})");
  ExpectError(Edit("[\"k.y\", \"x.u\"]", "[\"k.y\", \"x.u\"], [\"p.R_WB\", \"g.u\"]", rotation),
              "/connections/2",
              {"cannot connect 'p.R_WB' (rotation) to 'g.u' (vector(3)): the types differ"});
  ExpectError(Edit("{\"name\": \"x\", \"type\": \"integrator\"}",
                   "{\"name\": \"x\", \"type\": \"integrator\", \"params\": {\"size\": 2}}"),
              "/connections/1",
              {"cannot connect 'k.y' (vector(1)) to 'x.u' (vector(2)): the sizes differ (1 vs 2)"});
}

// A mixer feeding a plant, each with its own motor model (a block's own
// params override the vehicle's): the command's unit follows it.
std::string MixerIntoPlant(const std::string& mixer_motors, const std::string& plant_motors,
                           const std::string& command) {
  return R"({
  "format": "roterr-diagram",
  "version": 1,
  "blocks": [
    {"name": "thrust", "type": "constant", "params": {"value": [6.5]}},
    {"name": "torque", "type": "constant", "params": {"value": [0, 0, 0]}},
    {"name": "mixer", "type": "mixer", "params": {"motor_model": ")" + mixer_motors + R"("}},
    {"name": "plant", "type": "rigid_body_quadrotor_plant",
     "params": {"motor_model": ")" + plant_motors + R"("}}
  ],
  "connections": [
    ["thrust.y", "mixer.thrust_N"],
    ["torque.y", "mixer.torque_Nm_B"],
    )" + command + R"(
  ],
  "simulation": {"duration_s": 0.1}
})";
}

TEST(DiagramLoaderTest, RotorSpeedsIntoThrustsOrTheReverseIsRefused) {
  // Before ports had units, both passed validate (4 numbers each way).
  ExpectError(MixerIntoPlant("rotor_speed", "thrust_lag",
                             R"(["mixer.rotor_speed_cmd_radps", "plant.rotor_thrust_cmd_N"])"),
              "/connections/2",
              {"cannot connect 'mixer.rotor_speed_cmd_radps' (vector(4), rad/s) to "
               "'plant.rotor_thrust_cmd_N' (vector(4), N): the units differ (rad/s vs N)"});
  ExpectError(MixerIntoPlant("thrust_lag", "rotor_speed",
                             R"({"from": "mixer.rotor_thrust_cmd_N", "to": "plant.rotor_speed_cmd_radps"})"),
              "/connections/2",
              {"cannot connect 'mixer.rotor_thrust_cmd_N' (vector(4), N) to "
               "'plant.rotor_speed_cmd_radps' (vector(4), rad/s): the units differ (N vs rad/s)"});
  // Matching motor models build, in both modes.
  EXPECT_NO_THROW(BuildDiagram(Load(MixerIntoPlant(
      "rotor_speed", "rotor_speed", R"(["mixer.rotor_speed_cmd_radps", "plant.rotor_speed_cmd_radps"])"))));
  EXPECT_NO_THROW(BuildDiagram(Load(MixerIntoPlant(
      "thrust_lag", "thrust_lag", R"(["mixer.rotor_thrust_cmd_N", "plant.rotor_thrust_cmd_N"])"))));
  // A unit-less block between them is the user's explicit conversion.
  const std::string through_gain = Edit(
      R"({"name": "thrust", "type": "constant", "params": {"value": [6.5]}},)",
      R"({"name": "thrust", "type": "constant", "params": {"value": [6.5]}},
    {"name": "k", "type": "gain", "params": {"size": 4, "k": [1, 1, 1, 1]}},)",
      MixerIntoPlant("rotor_speed", "thrust_lag",
                     R"(["mixer.rotor_speed_cmd_radps", "k.u"], ["k.y", "plant.rotor_thrust_cmd_N"])"));
  EXPECT_NO_THROW(BuildDiagram(Load(through_gain)));
}

TEST(DiagramLoaderTest, InputConnectedTwice) {
  ExpectError(Edit("[\"k.y\", \"x.u\"]", "[\"k.y\", \"x.u\"], [\"c.y\", \"x.u\"]"),
              "/connections/2",
              {"input 'x.u' is already connected (from 'k.y'); an input takes one source"});
}

TEST(DiagramLoaderTest, UnconnectedInput) {
  ExpectError(Edit(", [\"k.y\", \"x.u\"]", ""), "/blocks/2",
              {"input x.u (vector(1)) is not connected"});
}

// Errors point at a field by their type, not by the words of the message:
// a block's factory that throws a ParamError about `beta` is located at
// beta even when its message names alpha first, and an InputError that
// is no ParamError is the block's, whatever fields its message names.
// (Before ParamError, the loader searched the message for the first field
// name and got both wrong.)
struct PickyParams {
  double alpha = 1, beta = 1;
  static const ParamSchema& Schema() {
    static const ParamSchema s = ParamSchemaBuilder<PickyParams>("PickyParams")
                                     .Real("alpha", &PickyParams::alpha, "", "a number")
                                     .Real("beta", &PickyParams::beta, "", "a number")
                                     .Build();
    return s;
  }
};

TEST(DiagramLoaderTest, ErrorsAreLocatedByTheirTypeNotTheirWords) {
  BlockRegistry registry;
  registry.Add<PickyParams>("picky", "refuses alpha + beta > 3",
                            [](const PickyParams& p) -> std::unique_ptr<LeafSystem> {
                              if (p.alpha + p.beta > 3)
                                throw ParamError("beta", "PickyParams: alpha + beta must be <= 3; "
                                                         "lower beta (" +
                                                             FormatParamValue(p.beta) + ")");
                              if (p.alpha < 0)
                                throw InputError("PickyParams: beta cannot make up for alpha");
                              return std::make_unique<Constant>(Eigen::VectorXd::Ones(1));
                            });
  auto build = [&](const std::string& params) {
    LoadOptions o;
    o.registry = &registry;
    const std::string text = R"({"format": "roterr-diagram", "version": 1,
      "blocks": [{"name": "p", "type": "picky", "params": )" + params + R"(}],
      "simulation": {"duration_s": 1}})";
    try {
      BuildDiagram(LoadDiagramString(text, "t.json", o));
    } catch (const DiagramError& e) {
      return std::string(e.where());
    }
    return std::string("no error");
  };
  EXPECT_EQ(build(R"({"alpha": 2, "beta": 2})"), "/blocks/0/params/beta");
  EXPECT_EQ(build(R"({"alpha": -1})"), "/blocks/0");
  EXPECT_EQ(build(R"({"alpha": 1})"), "no error");
}

// The loop is found by the error's type (AlgebraicLoopError), so it is
// located at /connections whatever the message says.
TEST(DiagramLoaderTest, AnAlgebraicLoopIsItsOwnErrorType) {
  DiagramBuilder b;
  b.AddSystem("a", std::make_unique<Gain>(1, 0.5));
  b.AddSystem("b", std::make_unique<Gain>(1, 0.5));
  b.Connect("a.y", "b.u");
  b.Connect("b.y", "a.u");
  EXPECT_THROW(b.Build(), AlgebraicLoopError);
}

TEST(DiagramLoaderTest, AlgebraicLoopPrintsTheCycle) {
  ExpectError(Edit("[[\"c.y\", \"k.u\"], [\"k.y\", \"x.u\"]]",
                   "[[\"c.y\", \"x.u\"], [\"k.y\", \"k2.u\"], [\"k2.y\", \"k.u\"]]",
                   Edit(R"({"name": "x", "type": "integrator"})",
                        R"({"name": "x", "type": "integrator"},
    {"name": "k2", "type": "gain"})")),
              "/connections", {"algebraic loop: k.y -> k2.u -> k2.y -> k.u -> k"});
}

TEST(DiagramLoaderTest, UnsupportedFormatVersion) {
  ExpectError(Edit("\"version\": 1", "\"version\": 2"), "/version",
              {"unsupported format version 2; this roterr reads version 1"});
  ExpectError(Edit("\"roterr-diagram\"", "\"simulink\""), "/format",
              {"must be \"roterr-diagram\", got \"simulink\""});
}

// --- limits ---------------------------------------------------------------

TEST(DiagramLoaderTest, DeepNestingAndHugeSizesAreRefused) {
  std::string deep = "{\"format\": \"roterr-diagram\", \"version\": 1, \"blocks\": [], "
                     "\"description\": ";
  for (int i = 0; i < 100; ++i) deep += "[";
  EXPECT_THAT(ErrorOf(deep).what(), HasSubstr("nesting deeper than 64 levels"));
  ExpectError(Edit("{\"k\": [2]}", "{\"size\": 1000000000}"), "/blocks/1/params/size",
              {"size (1000000000) must be in [1, 10000]"});
  // A run that would not end is refused before it starts.
  const DiagramSpec spec =
      Load(Edit("{\"duration_s\": 1}", "{\"duration_s\": 1e7, \"step_s\": 1}"));
  const BuiltDiagram built = BuildDiagram(spec);
  try {
    CheckRunSize(spec, *built.diagram, spec.simulation.duration_s);
    ADD_FAILURE() << "no error";
  } catch (const DiagramError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/log/period_s: logger 'log' would record"));
  }
  const DiagramSpec steps = Load(Edit("{\"duration_s\": 1}", "{\"duration_s\": 1e6, \"step_s\": 1e-3}"));
  try {
    CheckRunSize(steps, *BuildDiagram(steps).diagram, steps.simulation.duration_s);
    ADD_FAILURE() << "no error";
  } catch (const DiagramError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/simulation/duration_s: duration_s (1e+06) / step_s (0.001) = 1e+09 steps"));
  }
}

TEST(DiagramLoaderTest, MissingFileNamesIt) {
  try {
    LoadDiagramFile("/nonexistent/d.json");
    ADD_FAILURE();
  } catch (const DiagramError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/d.json: cannot open: No such file or directory");
  }
  try {
    LoadDiagramFile(ROTERR_SOURCE_DIR);
    ADD_FAILURE();
  } catch (const DiagramError& e) {
    EXPECT_THAT(e.what(), HasSubstr(": is a folder, not a diagram file"));
  }
}

// --- overrides ------------------------------------------------------------

TEST(DiagramLoaderTest, OverridesSetParametersAndTypes) {
  const DiagramSpec spec = Load(kBase, {"k.k=[3]", "simulation.duration_s=2", "log.period_s=0.5",
                                        "x.type=zero_order_hold", "x.period_s=0.25"});
  EXPECT_EQ(spec.GetBlock("k").params.get<GainBlockParams>().k[0], 3.0);
  EXPECT_EQ(spec.simulation.duration_s, 2.0);
  EXPECT_EQ(spec.log.period_s, 0.5);
  EXPECT_EQ(spec.GetBlock("x").type->name, "zero_order_hold");
  EXPECT_EQ(spec.GetBlock("x").params.get<ZeroOrderHoldBlockParams>().period_s, 0.25);
  // Bare text is a string; `G` is the alias of metric G's type.
  const std::string metric = Edit(R"({"name": "x", "type": "integrator"})",
                                  R"({"name": "x", "type": "integrator"},
    {"name": "metric", "type": "metric_so3_sin"})");
  EXPECT_EQ(Load(metric, {"metric.type=G"}).GetBlock("metric").type->name,
            "metric_decomposed_angle");
  EXPECT_EQ(Load(metric, {"metric.type=\"ZYX\""}).GetBlock("metric").type->name,
            "metric_euler_zyx");
}

TEST(DiagramLoaderTest, OverrideErrorsNameTheSet) {
  ExpectError(kBase, "--set k.k=-x", {"k expects vector, got a string (\"-x\")"}, {"k.k=-x"});
  ExpectError(kBase, "--set kk.k=1", {"no block named 'kk'; blocks are: c, k, x"}, {"kk.k=1"});
  ExpectError(kBase, "--set k.type=gian", {"unknown block type 'gian'"}, {"k.type=gian"});
  ExpectError(kBase, "--set simulation.step_s=0", {"step_s (0) must be finite and > 0"},
              {"simulation.step_s=0"});
  ExpectError(kBase, "--set k.k=[1,2]", {"k ([1, 2]) must have size 1 or size (1)"}, {"k.k=[1,2]"});
  EXPECT_THROW(DiagramOverride::Parse("k.k"), InputError);
  EXPECT_THROW(DiagramOverride::Parse("k=1"), InputError);
  EXPECT_THROW(DiagramOverride::Parse(".k=1"), InputError);
}

// --- rotations ------------------------------------------------------------

Eigen::Matrix3d InitialR(const std::string& value) {
  const DiagramSpec spec = Load(Edit(R"({"name": "x", "type": "integrator"})",
                                     R"({"name": "x", "type": "integrator"},
    {"name": "p", "type": "simbody_quadrotor_plant", "params": {"initial_R_WB": )" +
                                         value + "}}"));
  return spec.GetBlock("p").params.get<QuadrotorPlantBlockParams>().initial.R_WB;
}

TEST(DiagramLoaderTest, RotationsAsMatrixRollPitchYawOrQuaternion) {
  const Eigen::Matrix3d Rx90 = PlantInitialState::FromRollPitchYaw(M_PI / 2, 0, 0);
  EXPECT_EQ(InitialR("{\"rpy_deg\": [90, 0, 0]}"), Rx90);
  EXPECT_TRUE(InitialR("{\"quat_wxyz\": [0.7071067811865476, 0.7071067811865476, 0, 0]}")
                  .isApprox(Rx90, 1e-15));
  EXPECT_TRUE(InitialR("[[1, 0, 0], [0, 0, -1], [0, 1, 0]]").isApprox(Rx90, 1e-15));
  EXPECT_EQ(InitialR("{\"rpy_deg\": [0, 0, 90]}")(1, 0), 1.0);  // yaw: x_B along y_W
  auto error = [](const std::string& value) {
    return ErrorOf(Edit(R"({"name": "x", "type": "integrator"})",
                        R"({"name": "x", "type": "integrator"},
    {"name": "p", "type": "simbody_quadrotor_plant", "params": {"initial_R_WB": )" +
                            value + "}}"));
  };
  EXPECT_THAT(error("{\"rpy_deg\": [1, 2]}").what(),
              HasSubstr("/blocks/3/params/initial_R_WB: QuadrotorPlantBlockParams: "
                        "initial_R_WB: rpy_deg must be an array of 3 numbers"));
  EXPECT_THAT(error("{\"quat_wxyz\": [0, 0, 0, 0]}").what(), HasSubstr("must be finite and non-zero"));
  EXPECT_THAT(error("{\"euler\": [0, 0, 0]}").what(), HasSubstr("{\"rpy_deg\": [roll, pitch, yaw]}"));
  EXPECT_THAT(error("[[1, 0, 0], [0, 1, 0], [0, 0, 2]]").what(),
              HasSubstr("initial_R_WB ([[1, 0, 0], [0, 1, 0], [0, 0, 2]]) must be a rotation"));
  // Only rotation parameters take the object forms.
  ExpectError(Edit("{\"k\": [2]}", "{\"k\": {\"rpy_deg\": [0, 0, 0]}}"), "/blocks/1/params/k",
              {"k expects vector, got an object"});
}

// --- saving ---------------------------------------------------------------

// Runs a spec for its duration and returns the "log" record.
LogData RunLog(const DiagramSpec& spec) {
  const BuiltDiagram built = BuildDiagram(spec);
  Simulator sim(*built.diagram, nullptr, spec.simulation.options());
  sim.AdvanceTo(spec.simulation.duration_s);
  return built.log->log(sim.context());
}

void ExpectSameLog(const LogData& a, const LogData& b, const std::string& what) {
  ASSERT_EQ(a.times, b.times) << what;
  ASSERT_EQ(a.values.size(), b.values.size()) << what;
  for (size_t i = 0; i < a.values.size(); ++i)
    ASSERT_EQ(a.values[i], b.values[i]) << what << ": value " << i;
}

std::vector<fs::path> ShippedDiagrams() {
  std::vector<fs::path> files;
  // diagrams/sweeps/ holds sweep files, not diagrams (tests/sweep/).
  for (const auto& e : fs::recursive_directory_iterator(fs::path(ROTERR_SOURCE_DIR) / "diagrams"))
    if (e.path().extension() == ".json" &&
        e.path().string().find("/diagrams/sweeps/") == std::string::npos)
      files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

TEST(DiagramLoaderTest, EveryShippedDiagramLoadsAndBuilds) {
  const auto files = ShippedDiagrams();
  EXPECT_GE(files.size(), 5u);
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    const DiagramSpec spec = LoadDiagramFile(f.string());
    const BuiltDiagram built = BuildDiagram(spec);
    EXPECT_NO_THROW(CheckRunSize(spec, *built.diagram, spec.simulation.duration_s));
    EXPECT_FALSE(spec.description.empty());
  }
}

TEST(DiagramLoaderTest, SavedDiagramLoadsBackToTheSameDiagramAndTrajectory) {
  for (const auto& f : ShippedDiagrams()) {
    SCOPED_TRACE(f.string());
    const DiagramSpec spec = LoadDiagramFile(f.string());
    const std::string saved = SaveDiagramJson(spec);
    const DiagramSpec again = LoadDiagramString(saved, "saved.json");
    EXPECT_EQ(SaveDiagramJson(again), saved);
    ASSERT_EQ(again.blocks.size(), spec.blocks.size());
    for (size_t i = 0; i < spec.blocks.size(); ++i) {
      EXPECT_EQ(again.blocks[i].name, spec.blocks[i].name);
      EXPECT_EQ(again.blocks[i].type, spec.blocks[i].type);
      for (const auto& field : spec.blocks[i].params.schema().fields())
        EXPECT_EQ(FormatParamValue(again.blocks[i].params.Get(field.name)),
                  FormatParamValue(spec.blocks[i].params.Get(field.name)))
            << spec.blocks[i].name << "." << field.name;
    }
    ASSERT_EQ(again.connections.size(), spec.connections.size());
    for (size_t i = 0; i < spec.connections.size(); ++i) {
      EXPECT_EQ(again.connections[i].from, spec.connections[i].from);
      EXPECT_EQ(again.connections[i].to, spec.connections[i].to);
    }
    ExpectSameLog(RunLog(spec), RunLog(again), f.string());
  }
}

// Every section and value form, including what the shipped files leave out.
const char* const kEverything = R"({
  "$schema": "../docs/diagram.schema.json",
  "format": "roterr-diagram",
  "version": 1,
  "description": "all of it",
  "blocks": [
    {"name": "traj", "type": "minimum_jerk_trajectory", "description": "two segments",
     "params": {"times_s": [0, 0.5, 1], "positions_W": [0, 0, 0, 1, 2, 3, 1, 1, 1],
                "yaws_rad": [0, 0.1, 0.2]}},
    {"name": "sum", "type": "adder", "params": {"size": 3, "signs": [1, -1]}},
    {"name": "int", "type": "integrator", "params": {"size": 3, "initial_value": [0.1, 0.2, 0.3]}},
    {"name": "hold", "type": "zero_order_hold", "params": {"size": 3, "period_s": 0.05, "offset_s": 0.01}},
    {"name": "rec", "type": "logger", "params": {"num_inputs": 1, "size": 3, "period_s": 0.2}},
    {"name": "free", "type": "gain", "params": {"size": 2, "k": [1, 2]}}
  ],
  "connections": [
    ["traj.v_des_W", "sum.u0"], ["traj.p_des_W", "sum.u1"], {"from": "sum.y", "to": "int.u"},
    ["int.y", "hold.u"], ["hold.y", "rec.u0"]
  ],
  "exports": {"inputs": {"u": "free.u"}, "outputs": {"y": "free.y", "x": "int.y"}},
  "simulation": {"duration_s": 1, "integrator": "dormand_prince", "step_s": 0.01,
                 "rtol": 1e-8, "atol": 1e-10},
  "log": {"period_s": 0.1, "signals": ["int.y", {"from": "hold.y", "name": "held", "components": ["a", "b", "c"]}]}
})";

TEST(DiagramLoaderTest, RoundTripOfEverySection) {
  const DiagramSpec spec = Load(kEverything);
  EXPECT_EQ(spec.schema_ref, "../docs/diagram.schema.json");
  EXPECT_EQ(spec.exported_outputs.size(), 2u);
  const std::string saved = SaveDiagramJson(spec);
  EXPECT_THAT(saved, HasSubstr("\"exports\": {\"inputs\": {\"u\": \"free.u\"}"));
  EXPECT_THAT(saved, HasSubstr("\"description\": \"two segments\""));
  const DiagramSpec again = LoadDiagramString(saved, "saved.json");
  EXPECT_EQ(SaveDiagramJson(again), saved);
  // The exported input must be fed; a fixed value stands in for a parent.
  for (const DiagramSpec* s : {&spec, &again}) {
    const BuiltDiagram built = BuildDiagram(*s);
    EXPECT_EQ(built.diagram->num_input_ports(), 1);
    EXPECT_EQ(built.diagram->num_output_ports(), 2);
    ASSERT_EQ(built.logger_blocks.size(), 1u);
  }
  auto run = [](const DiagramSpec& s) {
    const BuiltDiagram built = BuildDiagram(s);
    Simulator sim(*built.diagram, nullptr, s.simulation.options());
    sim.context().FixInput(built.diagram->get_input_port(0), Eigen::Vector2d(1, 1));
    sim.AdvanceTo(s.simulation.duration_s);
    return std::make_pair(built.log->log(sim.context()),
                          built.logger_blocks[0].second->log(sim.context()));
  };
  const auto a = run(spec), b = run(again);
  ExpectSameLog(a.first, b.first, "log");
  ExpectSameLog(a.second, b.second, "rec");
  EXPECT_EQ(a.second.num_samples(), 6);
}

TEST(DiagramLoaderTest, MassSpringDamperFileMatchesTheCppBuilder) {
  const DiagramSpec spec = LoadDiagramFile(std::string(ROTERR_SOURCE_DIR) +
                                           "/diagrams/examples/mass_spring_damper.json");
  MassSpringDamperParams p;
  MassSpringDamper cpp = BuildMassSpringDamper(p);
  SimulatorOptions opt;
  opt.step_s = 1e-3;
  Simulator sim(*cpp.diagram, nullptr, opt);
  sim.AdvanceTo(spec.simulation.duration_s);
  ExpectSameLog(RunLog(spec), cpp.logger->log(sim.context()), "mass_spring_damper");
}

}  // namespace
}  // namespace roterr
