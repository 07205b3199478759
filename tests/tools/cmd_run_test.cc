// `roterr run`, `validate`, `graph` and `blocks`, run as programs: exit
// codes (0 success, 2 bad input, 1 internal failure), files written,
// messages.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_test_support.h"

namespace {

namespace fs = std::filesystem;
using roterr::testing::ReadFile;
using roterr::testing::Result;
using roterr::testing::Roterr;
using roterr::testing::WorkDir;
using roterr::testing::WriteFile;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

const std::string kSource = ROTERR_SOURCE_DIR;
const std::string kExp1 = kSource + "/diagrams/paper/exp1_direction_change.json";
const std::string kHover = kSource + "/diagrams/examples/hover_step.json";

TEST(CmdRunTest, RunWritesTheLogAndTheResolvedConfiguration) {
  const fs::path dir = WorkDir();
  const Result r = Roterr(dir, "run '" + kHover + "' --out out --set metric.type=A");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("simulated 4 s in 4000 steps"));
  const std::string csv = ReadFile(dir / "out/log.csv");
  EXPECT_THAT(csv, StartsWith("time,position_W.x,position_W.y,position_W.z,velocity_W.x"));
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 401);
  const auto j = nlohmann::json::parse(ReadFile(dir / "out/run.json"));
  EXPECT_EQ(j["roterr_version"], "0.1.0");
  EXPECT_TRUE(j.contains("git_revision"));
  EXPECT_GT(j["wall_time_s"].get<double>(), 0);
  // The band witnesses of the measures watch without ending steps.
  EXPECT_EQ(j["steps"], 4000);
  EXPECT_GT(j["witness_crossings"].get<int>(), 0);
  EXPECT_EQ(j["overrides"][0], "metric.type=A");
  EXPECT_EQ(j["outputs"]["log"], "log.csv");
  // Resolved: the override applied, every default written.
  EXPECT_EQ(j["diagram"]["blocks"][3]["type"], "metric_so3_sin");
  EXPECT_EQ(j["diagram"]["simulation"]["rtol"], 1e-6);
  EXPECT_EQ(j["diagram"]["blocks"][1]["params"]["kp_per_s2"][2], 6.0);
  // No temporary file is left behind.
  for (const auto& e : fs::directory_iterator(dir / "out"))
    EXPECT_THAT(e.path().filename().string(), Not(HasSubstr("tmp")));
}

TEST(CmdRunTest, TheResolvedDiagramRunsAgainToTheSameLog) {
  const fs::path dir = WorkDir();
  ASSERT_EQ(Roterr(dir, "run '" + kHover + "' --out a --t-end 1.5").exit_code, 0);
  const auto j = nlohmann::json::parse(ReadFile(dir / "a/run.json"));
  WriteFile(dir / "resolved.json", j["diagram"].dump(2));
  const Result r = Roterr(dir, "run resolved.json --out b");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(ReadFile(dir / "a/log.csv"), ReadFile(dir / "b/log.csv"));
  EXPECT_THAT(ReadFile(dir / "a/log.csv"), HasSubstr("\n1.5,"));
}

// A run long enough to draw the bar (over 1 s of wall time) gives the same
// numbers with and without it.
TEST(CmdRunTest, ProgressBarDoesNotChangeTheRun) {
  const fs::path dir = WorkDir();
  const std::string run = "run '" + kExp1 + "' --t-end 100 --set log.period_s=0.01 ";
  const Result with = Roterr(dir, run + "--out with --progress always");
  const Result without = Roterr(dir, run + "--out without --progress never");
  ASSERT_EQ(with.exit_code, 0) << with.err;
  ASSERT_EQ(without.exit_code, 0) << without.err;
  EXPECT_THAT(with.err, HasSubstr("] 100%  t = 100 / 100 s"));
  EXPECT_THAT(without.err, Not(HasSubstr("100%")));
  EXPECT_EQ(ReadFile(dir / "with/log.csv"), ReadFile(dir / "without/log.csv"));
  // auto: standard error is a file here, so no bar.
  const Result automatic = Roterr(dir, run + "--out auto");
  EXPECT_THAT(automatic.err, Not(HasSubstr("100%")));
}

TEST(CmdRunTest, BadInputExitsWithTwo) {
  const fs::path dir = WorkDir();
  WriteFile(dir / "broken.json", "{\n  \"format\": \"roterr-diagram\",\n  \"version\": 1,,\n}");
  Result r = Roterr(dir, "run broken.json --out out");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("error: broken.json:3:16: syntax error"));
  EXPECT_FALSE(fs::exists(dir / "out"));
  r = Roterr(dir, "run '" + kHover + "' --out out --set plant.mass_kg=-1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr(": --set plant.mass_kg=-1: QuadrotorPlantBlockParams: mass_kg (-1) "
                               "must be finite and > 0"));
  r = Roterr(dir, "run '" + kHover + "' --out out --set nothing");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("must be of the form block.param=value"));
  r = Roterr(dir, "run '" + kHover + "'");  // --out is required
  EXPECT_EQ(r.exit_code, 2);
  r = Roterr(dir, "run missing.json --out out");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("missing.json: cannot open"));
  r = Roterr(dir, "run '" + kHover + "' --out out --set simulation.step_s=1e-9");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("steps; a run may take at most 1e+08"));
}


TEST(CmdRunTest, ControllerSettingsAreCheckedBeforeTheRun) {
  const fs::path dir = WorkDir();
  const std::string exp1 = "'" + kSource + "/diagrams/paper/exp1_direction_change.json'";
  Result r = Roterr(dir, "run " + exp1 + " --out out --set controller.type=betaflight");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--set controller.type=betaflight: unknown controller "
                               "\"betaflight\"; controllers are: paper, px4, mellinger, "
                               "brescianini, lee"));
  r = Roterr(dir, "run " + exp1 + " --out out --set controller.type=px4 "
                  "--set rate_controller.period_s=0.01");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("period_s (0.01 s) is longer than the period_s of its attitude "
                               "stage 'attitude_controller' (0.005 s)"));
  r = Roterr(dir, "run '" + kHover + "' --out out --set controller.type=mellinger "
                  "--set attitude_controller.ki_per_s3=[0,-1,0]");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--set attitude_controller.ki_per_s3=[0,-1,0]: "
                               "MellingerAttitudeControllerParams: ki_per_s3 ([0, -1, 0])"));
  r = Roterr(dir, "run '" + kHover + "' --out out --set controller.type=lee "
                  "--set attitude_controller.kw_per_s=[16,0,10]");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--set attitude_controller.kw_per_s=[16,0,10]: the tuning rule "
                               "of controller.type needs positive attitude gains"));
  EXPECT_FALSE(fs::exists(dir / "out"));
  // A good one runs, and is measured like the paper's controller.
  r = Roterr(dir, "run " + exp1 + " --out out --set controller.type=brescianini "
                  "--set plant.type=rigid_body_quadrotor_plant");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err + r.out, HasSubstr("settled at the goal from t = "));
}
TEST(CmdRunTest, ASimulationThatBlowsUpExitsWithOne) {
  const fs::path dir = WorkDir();
  WriteFile(dir / "blowup.json", R"({
    "format": "roterr-diagram", "version": 1,
    "blocks": [{"name": "x", "type": "integrator", "params": {"initial_value": [1]}},
               {"name": "k", "type": "gain", "params": {"k": [1e300]}}],
    "connections": [["x.y", "k.u"], ["k.y", "x.u"]],
    "simulation": {"duration_s": 1},
    "log": {"signals": ["x.y"]}})");
  const Result r = Roterr(dir, "run blowup.json --out out");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("error: "));
  EXPECT_FALSE(fs::exists(dir / "out/run.json"));
}

// A step_s longer than a hold's period is cut at its events: said, not
// silent (validate and run check the same).
TEST(CmdRunTest, AStepLongerThanAHoldsPeriodIsNamed) {
  const fs::path dir = WorkDir();
  Result r = Roterr(dir, "validate '" + kExp1 + "' --set simulation.step_s=0.01");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("simulation.step_s (0.01 s) is longer than block '"));
  EXPECT_THAT(r.err, HasSubstr("'s period_s (0.001 s): steps end at its events, so the run "
                               "steps 0.001 s at most"));
  r = Roterr(dir, "validate '" + kExp1 + "'");
  EXPECT_THAT(r.err, ::testing::Not(HasSubstr("is longer than block")));
}

TEST(CmdRunTest, ValidateExitsWithZeroOrTwo) {
  const fs::path dir = WorkDir();
  Result r = Roterr(dir, "validate '" + kExp1 + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("valid (9 blocks, 22 connections, 6 logged signals)"));
  EXPECT_EQ(Roterr(dir, "--quiet validate '" + kExp1 + "'").err, "");
  r = Roterr(dir, "validate '" + kExp1 + "' --set metric.type=metric_Q");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("unknown block type 'metric_Q'; the types like the file's "
                               "metric_decomposed_half_angle (taking its parameters) are: "
                               "metric_so3_sin (metric_A, A), metric_quat_half_angle (metric_B, "
                               "B)"));
  std::string text = ReadFile(kExp1);
  text.replace(text.find("\"plant.w_B\""), 11, "\"plant.w\"");
  WriteFile(dir / "bad_port.json", text);
  r = Roterr(dir, "validate bad_port.json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("bad_port.json: /connections/14/0: block 'plant' "
                               "(SimbodyQuadrotorPlant) has no output port 'w'"));
}

// A rotor-speed mixer wired into a thrust plant, or the reverse: the four
// numbers fit, the units do not. validate and run refuse it with exit 2
// (it used to validate, and the vehicle fell).
TEST(CmdRunTest, RotorSpeedsIntoAThrustInputExitsWithTwo) {
  const fs::path dir = WorkDir();
  const std::string hover = ReadFile(kHover);
  auto edited = [&](const std::string& from, const std::string& to) {
    std::string text = hover;
    const std::string connection =
        R"({"from": "mixer.rotor_thrust_cmd_N", "to": "plant.rotor_thrust_cmd_N"})";
    text.replace(text.find(connection), connection.size(),
                 R"({"from": ")" + from + R"(", "to": ")" + to + R"("})");
    const std::string logged = R"({"from": "mixer.rotor_thrust_cmd_N", "name": "rotor_cmd_N"},)";
    text.replace(text.find(logged), logged.size(), "");
    return text;
  };
  WriteFile(dir / "speeds_into_thrusts.json",
            edited("mixer.rotor_speed_cmd_radps", "plant.rotor_thrust_cmd_N"));
  WriteFile(dir / "thrusts_into_speeds.json",
            edited("mixer.rotor_thrust_cmd_N", "plant.rotor_speed_cmd_radps"));
  const std::string speeds_message =
      "error: speeds_into_thrusts.json: /connections/16: cannot connect "
      "'mixer.rotor_speed_cmd_radps' (vector(4), rad/s) to 'plant.rotor_thrust_cmd_N' "
      "(vector(4), N): the units differ (rad/s vs N)";
  for (const char* cmd : {"validate", "run"}) {
    SCOPED_TRACE(cmd);
    const std::string out = std::string(cmd) == "run" ? " --out out" : "";
    Result r = Roterr(dir, std::string(cmd) +
                               " speeds_into_thrusts.json --set mixer.motor_model=rotor_speed" + out);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_THAT(r.err, HasSubstr(speeds_message));
    r = Roterr(dir, std::string(cmd) +
                        " thrusts_into_speeds.json --set plant.motor_model=rotor_speed" + out);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_THAT(r.err, HasSubstr("cannot connect 'mixer.rotor_thrust_cmd_N' (vector(4), N) to "
                                 "'plant.rotor_speed_cmd_radps' (vector(4), rad/s): the units "
                                 "differ (N vs rad/s)"));
  }
  EXPECT_FALSE(fs::exists(dir / "out/run.json"));
  // With both on rotor speeds, speeds into speeds is valid.
  WriteFile(dir / "speeds_into_speeds.json",
            edited("mixer.rotor_speed_cmd_radps", "plant.rotor_speed_cmd_radps"));
  const Result ok = Roterr(dir, "validate speeds_into_speeds.json --set mixer.motor_model=rotor_speed "
                                "--set plant.motor_model=rotor_speed");
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
}

TEST(CmdRunTest, ACascadeRunIsMeasuredAsASweepRunIs) {
  // The circle of the tracking suite: run.json's measures are the sweep's
  // row for the same run, cell for cell; a diagram that is no cascade has
  // none; bad measure settings exit 2 naming the option.
  const fs::path dir = WorkDir();
  const std::string circle = kSource + "/diagrams/tracking/circle.json";
  Result r = Roterr(dir, "run '" + circle + "' --out c --startup-s 5 --set metric.type=G");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("against the reference from t = 5 s: position error RMS"));
  EXPECT_THAT(r.err, HasSubstr("within 20 mm of the reference from t = 0.95"));
  const auto j = nlohmann::json::parse(ReadFile(dir / "c/run.json"));
  ASSERT_TRUE(j.contains("measures"));
  EXPECT_EQ(j["measure_settings"]["startup_s"], 5.0);
  EXPECT_LT(j["measures"]["rms_position_error_m"].get<double>(), 1e-5);
  EXPECT_GT(j["measures"]["rms_position_error_m"].get<double>(), 0);
  std::ofstream(dir / "one.json")
      << R"({"format": "roterr-sweep", "version": 1, "base": ")" + circle +
             R"(", "axes": [{"path": "metric.type", "values": ["G"]}],
             "measures": {"startup_s": 5}})";
  ASSERT_EQ(Roterr(dir, "sweep one.json --out s --no-plot --worst 0 --progress never").exit_code, 0);
  std::ifstream csv(dir / "s/sweep.csv");
  std::string header, row;
  std::getline(csv, header);
  std::getline(csv, row);
  auto split = [](const std::string& line) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    return cells;
  };
  const auto names = split(header), cells = split(row);
  int compared = 0;
  for (size_t i = 0; i < names.size(); ++i) {
    if (!j["measures"].contains(names[i])) continue;
    const auto& v = j["measures"][names[i]];
    if (v.is_number_float() && !cells[i].empty()) {
      EXPECT_EQ(v.get<double>(), std::stod(cells[i])) << names[i];
      ++compared;
    }
  }
  EXPECT_GE(compared, 15);
  r = Roterr(dir, "run '" + kSource + "/diagrams/examples/mass_spring_damper.json' --out m");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(nlohmann::json::parse(ReadFile(dir / "m/run.json")).contains("measures"));
  for (const char* bad : {"--startup-s -1", "--startup-s nan", "--tube-m 0", "--tube-m 1x"}) {
    r = Roterr(dir, "run '" + circle + "' --out b " + bad);
    EXPECT_EQ(r.exit_code, 2) << bad;
    EXPECT_THAT(r.err, HasSubstr(std::string(bad).substr(0, 10))) << bad;
  }
}

TEST(CmdRunTest, BadTrajectoriesAndFlipsNameTheBlockAndParameter) {
  const fs::path dir = WorkDir();
  const std::string tracking = kSource + "/diagrams/tracking/";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"circle.json' --set reference.period_s=0", "reference.period_s=0: CircleTrajectoryParams: period_s (0) must be finite and > 0"},
      {"circle.json' --set reference.time_scale=0", "time_scale (0) must be finite and > 0"},
      {"circle.json' --set reference.time_scale=nan", "reference.time_scale=nan: 'nan' is not a finite number"},
      {"min_snap_course.json' --set 'reference.times_s=[0,2,2,6,8,11,14]'",
       "times_s must increase strictly; times_s[2] (2) <= times_s[1] (2)"},
      {"min_snap_course.json' --set reference.interior=rest", "a closed loop needs interior \"free\""},
      {"roll_flip.json' --set flip.duration_s=0.3",
       "flip.duration_s=0.3: FlipManeuverParams: duration_s 0.3 is too short for the vehicle"},
  };
  for (const auto& [args, message] : cases) {
    const Result r = Roterr(dir, "validate '" + tracking + args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_THAT(r.err, HasSubstr(message)) << args;
  }
}

TEST(CmdRunTest, GraphWritesDotAndSvg) {
  const fs::path dir = WorkDir();
  Result r = Roterr(dir, "graph '" + kHover + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, StartsWith("digraph"));
  EXPECT_THAT(r.out, HasSubstr("attitude_controller"));
  size_t edges = 0;
  for (size_t at = r.out.find(" -> "); at != std::string::npos; at = r.out.find(" -> ", at + 1))
    ++edges;
  EXPECT_EQ(edges, 17u + 9u) << "one edge per connection and logged signal";
  r = Roterr(dir, "graph '" + kHover + "' --out g.dot");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(ReadFile(dir / "g.dot"), StartsWith("digraph"));
  // Graphviz is installed by scripts/install-deps.sh.
  ASSERT_EQ(std::system("command -v dot > /dev/null"), 0)
      << "Graphviz's dot is missing: run scripts/install-deps.sh";
  r = Roterr(dir, "graph '" + kHover + "' --out g.dot --svg");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(ReadFile(dir / "g.svg"), HasSubstr("<svg"));
  r = Roterr(dir, "graph '" + kHover + "' --svg");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("<svg"));
  // Without dot on PATH, --svg is refused and says what to install.
  const std::string no_dot = "env PATH=/nonexistent '" + std::string(ROTERR_EXE) + "' graph '" +
                             kHover + "' --svg > /dev/null 2> '" + (dir / "e.txt").string() + "'";
  const int status = std::system(no_dot.c_str());
  EXPECT_EQ(WEXITSTATUS(status), 1);
  EXPECT_THAT(ReadFile(dir / "e.txt"), HasSubstr("install the Debian package graphviz"));
}

TEST(CmdRunTest, BlocksListsTypesPortsAndParameters) {
  const fs::path dir = WorkDir();
  Result r = Roterr(dir, "blocks");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("simbody_quadrotor_plant"));
  EXPECT_THAT(r.out, HasSubstr("in: R_WB, R_WD"));
  r = Roterr(dir, "blocks zero_order_hold");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("period_s (real, s)  default 0.001"));
  EXPECT_THAT(r.out, HasSubstr("y                      vector(1)   -     depends on state/time only"));
  // Ports show their units; the mixer's command follows the motor model.
  r = Roterr(dir, "blocks mixer");
  EXPECT_THAT(r.out, HasSubstr("torque_Nm_B            vector(3)   N*m "));
  EXPECT_THAT(r.out, HasSubstr("rotor_thrust_cmd_N     vector(4)   N "));
  r = Roterr(dir, "blocks E");
  EXPECT_THAT(r.out, StartsWith("metric_decomposed_half_angle (aliases: metric_E, E)"));
  r = Roterr(dir, "blocks plant");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("unknown block type 'plant'; valid types are: constant"));
  r = Roterr(dir, "blocks --json");
  ASSERT_EQ(r.exit_code, 0);
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.size(), 43u);
  EXPECT_EQ(j[0]["name"], "constant");
  const auto plant = nlohmann::json::parse(Roterr(dir, "blocks --json simbody_quadrotor_plant").out);
  EXPECT_EQ(plant[0]["params"][0]["name"], "mass_kg");
  EXPECT_EQ(plant[0]["inputs"][1]["optional"], true);
  EXPECT_EQ(plant[0]["inputs"][0]["unit"], "N");
  EXPECT_EQ(plant[0]["inputs"][1]["unit"], "N");
  EXPECT_EQ(plant[0]["outputs"][2]["name"], "R_WB");
  EXPECT_EQ(plant[0]["outputs"][2]["unit"], "");
  EXPECT_EQ(plant[0]["outputs"][3]["unit"], "rad/s");
  EXPECT_EQ(plant[0]["params"][0]["from_vehicle"], true);
  // What a context may not change is marked, in the listing and the JSON.
  r = Roterr(dir, "blocks wind");
  EXPECT_THAT(r.out, HasSubstr("period_s (real, s)  default 0.001, structural: fixed when the "
                               "block is built"));
  const auto wind = nlohmann::json::parse(Roterr(dir, "blocks --json wind").out);
  EXPECT_EQ(wind[0]["params"][4]["name"], "period_s");
  EXPECT_EQ(wind[0]["params"][4]["structural"], true);
  // The schema is the whole file's: with a type or --json it is refused.
  r = Roterr(dir, "blocks --schema");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["title"], "roterr diagram file, format version 1");
  for (const char* bad : {"blocks --schema wind", "blocks --schema --json"}) {
    r = Roterr(dir, bad);
    EXPECT_EQ(r.exit_code, 2) << bad;
    EXPECT_THAT(r.err, HasSubstr("roterr blocks --schema prints the whole diagram-file schema: "
                                 "give it no TYPE and no --json"))
        << bad;
    EXPECT_TRUE(r.out.empty()) << bad;
  }
}

// Every number is checked the same way whatever its source: a file, a
// --set or an option such as --t-end (which is simulation.duration_s).
// Before, --t-end nan was ignored, 1e999 from --set was taken for a string,
// a too-long --t-end was blamed on the file, `example --t-end 1e9` died of
// std::bad_alloc, and an overflow in a file was reported at 1:1.
TEST(CmdRunTest, NumbersFromOptionsAreCheckedLikeNumbersFromFiles) {
  const fs::path dir = WorkDir();
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {
      {"--t-end nan", ": --t-end nan: 'nan' is not a finite number"},
      {"--t-end inf", ": --t-end inf: 'inf' is not a finite number"},
      {"--t-end -1", ": --t-end -1: simulation: duration_s (-1) must be finite and > 0"},
      {"--t-end 1e999", ": --t-end 1e999: the number 1e999 is out of the range of a double"},
      {"--t-end 1e9", ": --t-end 1e9: duration_s (1e+09) / step_s (0.001) = 1e+12 steps; a "
                      "run may take at most 1e+08"},
      {"--t-end 0x10", ": --t-end 0x10: '0x10' is not a JSON number: write it in decimal"},
      {"--set simulation.duration_s=1e999",
       ": --set simulation.duration_s=1e999: the number 1e999 is out of the range of a double"},
      {"--set vehicle.mass_kg=-inf", ": --set vehicle.mass_kg=-inf: '-inf' is not a finite number"},
  };
  for (const Case& c : cases) {
    const Result r = Roterr(dir, "run '" + kHover + "' --out out " + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args;
    EXPECT_THAT(r.err, HasSubstr(c.message)) << c.args;
    EXPECT_FALSE(fs::exists(dir / "out")) << c.args;
  }
  // A fixed-step run over max_steps is refused before it starts, at the
  // setting given last.
  Result over = Roterr(dir, "validate '" + kHover + "' --set simulation.max_steps=100");
  EXPECT_EQ(over.exit_code, 2);
  EXPECT_THAT(over.err, HasSubstr(": --set simulation.max_steps=100: duration_s (4) / step_s "
                                  "(0.001) = 4000 steps, more than max_steps (100)"));
  over = Roterr(dir, "validate '" + kHover + "' --set simulation.step_s=1e-9");
  EXPECT_THAT(over.err, HasSubstr(": --set simulation.step_s=1e-9: duration_s (4) / step_s"));
  over = Roterr(dir, "validate '" + kHover + "' --set simulation.max_steps=-1");
  EXPECT_EQ(over.exit_code, 2);
  EXPECT_THAT(over.err, HasSubstr(": --set simulation.max_steps=-1: simulation: max_steps (-1) "
                                  "must be finite and >= 0"));
  over = Roterr(dir, "validate '" + kHover + "' --set simulation.max_steps=2.5");
  EXPECT_EQ(over.exit_code, 2);
  EXPECT_THAT(over.err, HasSubstr("max_steps expects integer, got a real number (2.5)"));
  // A good --t-end still sets the duration.
  Result r = Roterr(dir, "run '" + kHover + "' --out out --t-end 0.5");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("simulated 0.5 s in 500 steps"));

  for (const std::string bad : {"nan", "1e9", "1e999", "-2"}) {
    r = Roterr(dir, "example --out ex --t-end " + bad);
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.err;
    EXPECT_THAT(r.err, HasSubstr("--t-end " + bad + ":")) << bad;
  }
  r = Roterr(dir, "example --out ex --t-end 1");
  EXPECT_EQ(r.exit_code, 0) << r.err;

  // An overflowing number in a file: its line and column.
  WriteFile(dir / "big.json",
            "{\"format\": \"roterr-diagram\", \"version\": 1,\n"
            "  \"blocks\": [{\"name\": \"c\", \"type\": \"constant\", "
            "\"params\": {\"value\": [1e999]}}]}\n");
  r = Roterr(dir, "validate big.json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("error: big.json:2:69: the number 1e999 is out of the range of "
                               "a double"));
}

// Output that is lost is an error, and a closed pipe is not one: writing
// `blocks` to a full device used to exit 0, and `metrics eval | head -1`
// died of SIGPIPE (exit 141).
TEST(CmdRunTest, LostOutputIsAnErrorAndAClosedPipeIsNot) {
  const fs::path dir = WorkDir();
  for (const std::string& cmd : std::vector<std::string>{
           "blocks", "blocks mixer", "graph '" + kHover + "'", "--help", "sweep --help",
           "--version"}) {
    const int status = std::system(("cd '" + dir.string() + "' && '" + std::string(ROTERR_EXE) +
                                    "' " + cmd + " > /dev/full 2> err.txt")
                                       .c_str());
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1) << cmd << ": " << status;
    EXPECT_THAT(ReadFile(dir / "err.txt"),
                HasSubstr("cannot write standard output: No space left on device"))
        << cmd;
  }
  std::string rows;
  for (int i = 0; i < 20000; ++i) rows += "1,0,0,0,1,0,0,0,1, 0,-1,0,1,0,0,0,0,1\n";
  WriteFile(dir / "pairs.csv", rows);
  const std::string pipeline = "set -o pipefail; '" + std::string(ROTERR_EXE) +
                               "' metrics eval --input pairs.csv | head -1 > head.txt";
  const int status = std::system(("cd '" + dir.string() + "' && bash -c \"" + pipeline + "\"").c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  EXPECT_THAT(ReadFile(dir / "head.txt"), StartsWith("A_x,A_y,A_z,"));
}

// An output path that is not a regular file is written in place: a device
// node stays a device node (renaming over it would replace it with a file),
// a full device is an error, a folder is refused.
TEST(CmdRunTest, OutputsToDevicesAndPipesAreWrittenInPlace) {
  const fs::path dir = WorkDir();
  Result r = Roterr(dir, "graph '" + kHover + "' --out /dev/full");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("cannot write '/dev/full': No space left on device"));
  r = Roterr(dir, "graph '" + kHover + "' --out '" + dir.string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("it is a folder"));
  // A pipe with a reader: the text arrives through it and it stays a pipe.
  ASSERT_EQ(std::system(("mkfifo '" + (dir / "fifo").string() + "'").c_str()), 0);
  const std::string reader =
      "cat '" + (dir / "fifo").string() + "' > '" + (dir / "from_fifo.txt").string() + "' &";
  r = roterr::testing::RunRoterr(dir, "graph '" + kHover + "' --out '" + (dir / "fifo").string() + "'", "",
                reader);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(fs::status(dir / "fifo").type(), fs::file_type::fifo);
  for (int i = 0; i < 100 && ReadFile(dir / "from_fifo.txt").find("}") == std::string::npos; ++i)
    std::system("sleep 0.05");
  EXPECT_THAT(ReadFile(dir / "from_fifo.txt"), StartsWith("digraph"));
  // A copy of /dev/null (a character device; creating one needs root).
  if (std::system(("cp -a /dev/null '" + (dir / "null").string() + "' 2>/dev/null").c_str()) ==
      0) {
    r = Roterr(dir, "graph '" + kHover + "' --out null");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(fs::status(dir / "null").type(), fs::file_type::character);
  }
}

// Diagram files from pipes and standard input, like files.
TEST(CmdRunTest, DiagramsFromPipesAndStandardInput) {
  const fs::path dir = WorkDir();
  for (const std::string& cmd : std::vector<std::string>{"cat '" + kHover + "' | '" + std::string(ROTERR_EXE) + "' validate -",
                                "'" + std::string(ROTERR_EXE) + "' validate /dev/stdin < '" + kHover + "'"}) {
    const int status = std::system(("cd '" + dir.string() + "' && " + cmd + " 2> err.txt").c_str());
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << cmd << ": " << ReadFile(dir / "err.txt");
    EXPECT_THAT(ReadFile(dir / "err.txt"), HasSubstr(": valid (")) << cmd;
  }
}

// What `run` refuses, `validate` refuses too; and limits that keep a file
// from taking gigabytes.
TEST(CmdRunTest, ValidateRefusesWhatRunRefuses) {
  const fs::path dir = WorkDir();
  std::string text = ReadFile(kHover);
  const std::string from = "\"connections\": [";
  text.replace(text.find(from), from.size(),
               "\"exports\": {\"inputs\": {\"f\": \"plant.external_force_N_W\"}},\n  " + from);
  WriteFile(dir / "exported.json", text);
  for (const char* cmd : {"validate exported.json", "run exported.json --out out"}) {
    const Result r = Roterr(dir, cmd);
    EXPECT_EQ(r.exit_code, 2) << cmd;
    EXPECT_THAT(r.err, HasSubstr("/exports/inputs: a diagram with exported inputs cannot run on "
                                 "its own")) << cmd;
  }
  // 200 gains of size 10,000: 4e6 numbers in their ports.
  std::string big = "{\"format\": \"roterr-diagram\", \"version\": 1, \"blocks\": [";
  for (int i = 0; i < 200; ++i)
    big += std::string(i ? "," : "") + "{\"name\": \"g" + std::to_string(i) +
           "\", \"type\": \"gain\", \"params\": {\"size\": 10000}}";
  WriteFile(dir / "big.json", big + "]}");
  const Result r = Roterr(dir, "validate big.json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("big.json: /blocks/50: with block 'g50' the diagram's ports "
                               "carry 1020000 numbers; at most 1000000"));
}

TEST(CmdRunTest, CheckFiniteOffSaysSoWhenTheLogHoldsNan) {
  const fs::path dir = WorkDir();
  const std::string file = R"({"format": "roterr-diagram", "version": 1,
    "blocks": [{"name": "c", "type": "constant", "params": {"value": [-1000]}},
               {"name": "x", "type": "integrator"},
               {"name": "k", "type": "gain", "params": {"k": 1e308}}],
    "connections": [["c.y", "x.u"], ["x.y", "k.u"]],
    "simulation": {"duration_s": 0.1, "check_finite": false},
    "log": {"period_s": 0.01, "signals": ["k.y"]}})";
  WriteFile(dir / "nan.json", file);
  const Result r = Roterr(dir, "run nan.json --out out");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("warning: the logs hold 10 NaN or infinite values: "
                               "simulation.check_finite is off"));
  const auto j = nlohmann::json::parse(ReadFile(dir / "out/run.json"));
  EXPECT_EQ(j["non_finite_values"], 10);
}

// A vector is a flat list, or a single number where one number may do.
TEST(CmdRunTest, VectorsAreFlatListsOrSingleNumbers) {
  const fs::path dir = WorkDir();
  Result r = Roterr(dir, "validate '" + kHover + "' --set 'reference.p_after_W=[[0],[3],[0]]'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("p_after_W expects vector(3), got a 3x1 matrix ([[0], [3], "
                               "[0]]); write a vector as a flat list [a, b, c]"));
  const std::string file = R"({"format": "roterr-diagram", "version": 1,
    "blocks": [{"name": "c", "type": "constant", "params": {"value": 2}},
               {"name": "k", "type": "gain", "params": {"k": 3}},
               {"name": "x", "type": "integrator"}],
    "connections": [["c.y", "k.u"], ["k.y", "x.u"]],
    "simulation": {"duration_s": 1}})";
  WriteFile(dir / "single.json", file);
  r = Roterr(dir, "validate single.json");
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST(CmdRunTest, JobsReportsTheThreadsItUses) {
  const fs::path dir = WorkDir();
  Result r = Roterr(dir, "reproduce --plant rigid_body --no-plot --jobs 1000 --out out");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("on 28 threads"));
  r = Roterr(dir, "reproduce --jobs -1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--jobs: -1 is out of range; give a whole number from 0 to 1024"));
}

// An output folder that cannot be written is found before the run, not
// after it.
TEST(CmdRunTest, ReproduceChecksItsFoldersBeforeRunning) {
  const fs::path dir = WorkDir();
  WriteFile(dir / "file", "not a folder");
  Result r = Roterr(dir, "reproduce --plant rigid_body --no-plot --out out --report file/t.md");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("cannot write output folder 'file': "));
  EXPECT_THAT(r.err, Not(HasSubstr("running 28 simulations")));
  r = Roterr(dir, "reproduce --plant rigid_body --no-plot --out file/out");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("cannot write output folder 'file/out': "));
}

TEST(CmdRunTest, AnUnwritableOutputFolderIsRefusedBeforeRunning) {
  const fs::path dir = WorkDir();
  WriteFile(dir / "file", "not a folder");
  const Result r = Roterr(dir, "run '" + kHover + "' --out file/sub");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("cannot write output folder 'file/sub': "));
  EXPECT_THAT(r.err, HasSubstr("is not a folder"));
  EXPECT_THAT(r.err, Not(HasSubstr("simulated")));
}

}  // namespace
