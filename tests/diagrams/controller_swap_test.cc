// --set controller.type=NAME: the paper's diagrams with a firmware or
// literature controller in place of the metric + attitude_controller pair
// (docs/controllers.md), and the errors of every way to get it wrong.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "roterr/blocks/firmware_controllers.h"
#include "roterr/diagrams/diagram_loader.h"
#include "roterr/diagrams/paper_diagrams.h"
#include "roterr/framework/errors.h"

namespace roterr {
namespace {

using ::testing::HasSubstr;

const std::string kPaperDir = std::string(ROTERR_SOURCE_DIR) + "/diagrams/paper";

DiagramSpec LoadExp(const std::string& key, const std::vector<std::string>& sets) {
  LoadOptions o;
  for (const std::string& s : sets) o.overrides.push_back(DiagramOverride::Parse(s));
  return LoadDiagramFile(kPaperDir + "/" + key + ".json", o);
}

bool Connected(const DiagramSpec& d, const std::string& from, const std::string& to) {
  for (const ConnectionSpec& c : d.connections)
    if (c.from == from && c.to == to) return true;
  return false;
}

std::string ErrorOf(const std::string& key, const std::vector<std::string>& sets) {
  try {
    LoadExp(key, sets);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ControllerSwapTest, EachControllerTakesThePaperControllersPlace) {
  for (const std::string& name : ControllerNames()) {
    SCOPED_TRACE(name);
    const DiagramSpec d =
        LoadExp("exp1_direction_change",
                {"controller.type=" + name, "plant.type=rigid_body_quadrotor_plant"});
    const std::string type = d.GetBlock("attitude_controller").type->name;
    EXPECT_EQ(type, name == "paper" ? "attitude_controller" : name + "_attitude_controller");
    EXPECT_EQ(CascadeConfigOf(d).controller, name);
    // The metric stays as an observer, still fed; its error drives nothing.
    EXPECT_TRUE(Connected(d, "plant.R_WB", "metric.R_WB"));
    EXPECT_EQ(Connected(d, "metric.e_R_B", "attitude_controller.e_R_B"), name == "paper");
    if (name != "paper") {
      EXPECT_TRUE(Connected(d, "plant.R_WB", "attitude_controller.R_WB"));
      EXPECT_TRUE(Connected(d, "attitude_command.R_WD", "attitude_controller.R_WD"));
    }
    const std::string torque =
        name == "px4" ? "rate_controller.torque_Nm_B" : "attitude_controller.torque_Nm_B";
    EXPECT_TRUE(Connected(d, torque, "torque_hold.u"));
    // PX4's rate loop holds its torque itself: the mixer reads it, not the
    // hold behind it (which would add a sample of delay).
    EXPECT_TRUE(Connected(d, name == "px4" ? torque : "torque_hold.y", "mixer.torque_Nm_B"));
    // The file's blocks and connections keep their places (errors name
    // them as in the file): the new ones come after.
    const DiagramSpec file = LoadExp("exp1_direction_change", {});
    for (size_t i = 0; i < file.blocks.size(); ++i)
      EXPECT_EQ(d.blocks[i].name, file.blocks[i].name);
    EXPECT_EQ(d.connections.size(),
              file.connections.size() + (name == "paper" ? 0 : name == "px4" ? 2 : 1));
    for (size_t i = 0; i < file.connections.size(); ++i) {
      if (file.connections[i].to.rfind("attitude_controller.", 0) != 0 &&
          file.connections[i].to != "mixer.torque_Nm_B") {
        EXPECT_EQ(d.connections[i].to, file.connections[i].to) << i;
      }
    }
    EXPECT_EQ(d.FindBlock("rate_controller") != nullptr, name == "px4");
    if (name == "px4") {
      EXPECT_TRUE(Connected(d, "attitude_controller.w_sp_B", "rate_controller.w_sp_B"));
      EXPECT_TRUE(Connected(d, "plant.w_B", "rate_controller.w_B"));
      // The inertia follows the vehicle section, as the paper controller's.
      EXPECT_EQ(d.GetBlock("rate_controller").params.get<RateControllerParams>().inertia_kgm2,
                d.vehicle.inertia_kgm2);
    }
    // It runs, and the vehicle gets home.
    const CascadeRun run = RunCascadeDiagram(d);
    const int x = LogColumn(run, "state.py", "test");
    const double y_end = run.log.at(run.log.num_samples() - 1, x);
    EXPECT_NEAR(y_end, 3.0, 0.05);
  }
}

TEST(ControllerSwapTest, PaperChangesNothing) {
  const DiagramSpec a = LoadExp("exp2_yaw_step", {});
  const DiagramSpec b = LoadExp("exp2_yaw_step", {"controller.type=paper"});
  EXPECT_EQ(SaveDiagramJson(a), SaveDiagramJson(b));
}

TEST(ControllerSwapTest, TheRuleTunesToTheFilesGains) {
  // kR = (100, 80, 20), kw = (20, 16, 8): PX4 gain kR / kw = (5, 5, 2.5)
  // and rate kp = kw; Mellinger kR / 2; Lee the same. Written into the
  // file (a copy), as a file of one's own gives them.
  auto file_with = [](const std::string& kR, const std::string& kw) {
    LoadOptions o;
    o.overrides = {DiagramOverride::Parse("attitude_controller.kR_per_s2=" + kR),
                   DiagramOverride::Parse("attitude_controller.kw_per_s=" + kw)};
    return SaveDiagramJson(LoadDiagramString(
        SaveDiagramJson(LoadExp("exp1_direction_change", {})), "exp1.json", o));
  };
  const std::string tuned_text = file_with("[100, 80, 20]", "[20, 16, 8]");
  auto swap = [&](const std::string& text, const std::vector<std::string>& sets) {
    LoadOptions o;
    for (const std::string& x : sets) o.overrides.push_back(DiagramOverride::Parse(x));
    return LoadDiagramString(text, "tuned.json", o);
  };
  const DiagramSpec px4 = swap(tuned_text, {"controller.type=px4"});
  EXPECT_TRUE(px4.GetBlock("attitude_controller").params.get<Px4AttitudeControllerParams>()
                  .gain_per_s.isApprox(Eigen::Vector3d(5, 5, 2.5)));
  EXPECT_EQ(px4.GetBlock("rate_controller").params.get<RateControllerParams>().kp_per_s,
            Eigen::Vector3d(20, 16, 8));
  EXPECT_EQ(swap(tuned_text, {"controller.type=mellinger"})
                .GetBlock("attitude_controller")
                .params.get<MellingerAttitudeControllerParams>()
                .kR_per_s2,
            Eigen::Vector3d(50, 40, 10));
  EXPECT_EQ(swap(tuned_text, {"controller.type=lee"})
                .GetBlock("attitude_controller")
                .params.get<LeeAttitudeControllerParams>()
                .kw_per_s,
            Eigen::Vector3d(20, 16, 8));
  // Brescianini: tau = kw / kR and tau_rate = 1 / kw, one pair for roll and
  // pitch, so the file's x and y gains must be equal.
  const auto b = swap(file_with("[100, 100, 20]", "[20, 20, 8]"), {"controller.type=brescianini"})
                     .GetBlock("attitude_controller")
                     .params.get<BrescianiniAttitudeControllerParams>();
  EXPECT_DOUBLE_EQ(b.tau_tilt_s, 0.2);
  EXPECT_DOUBLE_EQ(b.tau_yaw_s, 0.4);
  EXPECT_DOUBLE_EQ(b.tau_rate_tilt_s, 0.05);
  EXPECT_DOUBLE_EQ(b.tau_rate_yaw_s, 0.125);
  try {
    swap(tuned_text, {"controller.type=brescianini"});
    ADD_FAILURE() << "unequal roll and pitch gains were tuned for Brescianini";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/params/kR_per_s2: controller.type=brescianini has one "
                                    "time constant for roll and pitch"));
  }
  // The paper's gains given with --set are the paper's too: the rule
  // converts them (a gain sweep compares equal tunings).
  EXPECT_EQ(swap(tuned_text, {"controller.type=mellinger", "attitude_controller.kR_per_s2=[8, 6, 4]"})
                .GetBlock("attitude_controller")
                .params.get<MellingerAttitudeControllerParams>()
                .kR_per_s2,
            Eigen::Vector3d(4, 3, 2));
  // The new block's own parameters are set on its name, after the swap.
  EXPECT_EQ(swap(tuned_text, {"controller.type=px4", "attitude_controller.yaw_weight=0.7"})
                .GetBlock("attitude_controller")
                .params.get<Px4AttitudeControllerParams>()
                .yaw_weight,
            0.7);
  // Given twice, the last one counts.
  EXPECT_EQ(swap(tuned_text, {"controller.type=px4", "controller.type=paper"})
                .GetBlock("attitude_controller").type->name, "attitude_controller");
  EXPECT_EQ(swap(tuned_text, {"controller.type=lee", "controller.type=lee"})
                .GetBlock("attitude_controller").type->name, "lee_attitude_controller");
}

double LargestPositionDifference(const CascadeRun& a, const CascadeRun& b) {
  double worst = 0;
  for (const char* c : {"state.px", "state.py", "state.pz"}) {
    const int ia = LogColumn(a, c, "test"), ib = LogColumn(b, c, "test");
    for (int k = 0; k < a.log.num_samples(); ++k)
      worst = std::max(worst, std::abs(a.log.at(k, ia) - b.log.at(k, ib)));
  }
  return worst;
}

TEST(ControllerSwapTest, LeeFliesMetricAAndBrescianiniMetricE) {
  // Lee's law is the paper's with metric A, operation for operation: the
  // same runs bit for bit. Brescianini's split is metric E's (its rate
  // command times the time constants is -e_E, BrescianiniTest); the laws
  // differ only in the gyroscopic terms w x J w and w x w_des, which it
  // leaves out: equal to rounding in experiment 1 (a roll, w x J w = 0),
  // 1.4 cm apart at most in experiment 2 and 0.9 cm in 3 (measured).
  for (const char* key : {"exp1_direction_change", "exp2_yaw_step", "exp3_diagonal"}) {
    SCOPED_TRACE(key);
    const std::string rigid = "plant.type=rigid_body_quadrotor_plant";
    const CascadeRun a = RunCascadeDiagram(LoadExp(key, {"metric.type=A", rigid}));
    const CascadeRun lee = RunCascadeDiagram(LoadExp(key, {"controller.type=lee", rigid}));
    EXPECT_EQ(LargestPositionDifference(a, lee), 0.0);
    const CascadeRun e = RunCascadeDiagram(LoadExp(key, {"metric.type=E", rigid}));
    const CascadeRun b = RunCascadeDiagram(LoadExp(key, {"controller.type=brescianini", rigid}));
    const double d = LargestPositionDifference(e, b);
    std::printf("%s: Brescianini vs metric E: largest position difference %.3g m\n", key, d);
    EXPECT_LT(d, std::string(key) == "exp1_direction_change" ? 1e-12 : 0.03);
  }
}

TEST(ControllerSwapTest, BadControllerSettingsNameWhatAndWhere) {
  const std::string exp1 = "exp1_direction_change";
  EXPECT_THAT(ErrorOf(exp1, {"controller.type=betaflight"}),
              HasSubstr("--set controller.type=betaflight: unknown controller \"betaflight\"; "
                        "controllers are: paper, px4, mellinger, brescianini, lee"));
  EXPECT_THAT(ErrorOf(exp1, {"controller.kp=1"}), HasSubstr("'controller' takes only type"));
  // The new block's parameters are checked like any block's, named.
  EXPECT_THAT(ErrorOf(exp1, {"controller.type=px4", "attitude_controller.yaw_weight=1.5"}),
              HasSubstr("--set attitude_controller.yaw_weight=1.5: Px4AttitudeControllerParams: "
                        "yaw_weight (1.5) must be in [0, 1]"));
  EXPECT_THAT(ErrorOf(exp1, {"controller.type=px4", "attitude_controller.gain_per_s=[-1, 1, 1]"}),
              HasSubstr("gain_per_s ([-1, 1, 1]) must be finite and >= 0"));
  EXPECT_THAT(
      ErrorOf(exp1, {"controller.type=px4", "attitude_controller.rate_limit_radps=[0, 1, 1]"}),
      HasSubstr("rate_limit_radps ([0, 1, 1]) must be finite and > 0"));
  EXPECT_THAT(ErrorOf(exp1, {"controller.type=px4", "rate_controller.kp_per_s=[16, 16, -1]"}),
              HasSubstr("RateControllerParams: kp_per_s ([16, 16, -1])"));
  EXPECT_THAT(
      ErrorOf(exp1, {"controller.type=mellinger", "attitude_controller.ki_per_s3=[0, -1, 0]"}),
      HasSubstr("--set attitude_controller.ki_per_s3=[0, -1, 0]: "
                "MellingerAttitudeControllerParams: ki_per_s3 ([0, -1, 0])"));
  // The paper's gains with --set are checked as the paper's.
  EXPECT_THAT(
      ErrorOf(exp1, {"controller.type=mellinger", "attitude_controller.kR_per_s2=[-60, 60, 15]"}),
      HasSubstr("--set attitude_controller.kR_per_s2=[-60, 60, 15]: AttitudeControllerParams: "
                "kR_per_s2 ([-60, 60, 15]) must be finite and >= 0"));
  EXPECT_THAT(ErrorOf(exp1, {"controller.type=brescianini", "attitude_controller.tau_yaw_s=0"}),
              HasSubstr("BrescianiniAttitudeControllerParams: tau_yaw_s (0) must be"));
  // A rate loop slower than its attitude stage.
  EXPECT_THAT(ErrorOf(exp1, {"controller.type=px4", "rate_controller.period_s=0.01"}),
              HasSubstr("block 'rate_controller' (rate_controller): period_s (0.01 s) is longer "
                        "than the period_s of its attitude stage 'attitude_controller' (0.005 s)"));
  // The paper's gains the rule cannot use, named where they were given.
  EXPECT_THAT(ErrorOf(exp1, {"controller.type=px4", "attitude_controller.kw_per_s=[0, 16, 10]"}),
              HasSubstr("--set attitude_controller.kw_per_s=[0, 16, 10]: the tuning rule of "
                        "controller.type needs positive attitude gains; kw_per_s is [0, 16, 10]"));
}

TEST(ControllerSwapTest, DiagramsTheSwapDoesNotFit) {
  auto error = [](const std::string& text) {
    LoadOptions o;
    o.overrides = {{"controller", "type", "px4"}};
    try {
      LoadDiagramString(text, "mine.json", o);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string head = R"({"format": "roterr-diagram", "version": 1, "blocks": [)";
  EXPECT_THAT(error(head + R"({"name": "g", "type": "gain", "params": {"k": [1]}}]})"),
              HasSubstr("mine.json: --set controller.type=px4: controller.type replaces the "
                        "paper's block 'attitude_controller'"));
  EXPECT_THAT(error(head + R"({"name": "attitude_controller", "type": "gain",
                               "params": {"k": [1]}}]})"),
              HasSubstr("replaces a block 'attitude_controller' of type attitude_controller; "
                        "/blocks/0 is of type \"gain\""));
  EXPECT_THAT(error(head + R"({"name": "attitude_controller", "type": "attitude_controller"}],
                               "connections": []})"),
              HasSubstr("attitude_controller.e_R_B; that input is not connected"));
  EXPECT_THAT(error(head + R"({"name": "attitude_controller", "type": "attitude_controller",
                               "params": {"kR_per_s2": [0, 120, 30]}}], "connections": []})"),
              HasSubstr("/blocks/0/params/kR_per_s2: the tuning rule of controller.type needs "
                        "positive attitude gains"));
  // The paper block's parameters are checked as without a swap: a typo is
  // an error, not dropped with the block.
  EXPECT_THAT(error(head + R"({"name": "attitude_controller", "type": "attitude_controller",
                               "params": {"kr_per_s2": [1, 1, 1]}}], "connections": []})"),
              HasSubstr("/blocks/0/params/kr_per_s2: unknown parameter 'kr_per_s2' of block "
                        "'attitude_controller' (attitude_controller)"));
  EXPECT_THAT(error(head + R"({"name": "attitude_controller", "type": "attitude_controller"},
                               {"name": "m", "type": "metric_A"}],
                     "connections": [["m.e_R_B", "attitude_controller.e_R_B"],
                                     ["m.e_R_B", "attitude_controller.e_R_B"]]})"),
              HasSubstr("/connections/1: attitude_controller.e_R_B is connected twice"));
  try {
    LoadDiagramString(head + R"({"name": "controller", "type": "gain", "params": {"k": [1]}}]})",
                      "mine.json");
    ADD_FAILURE() << "a block named controller was accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/blocks/0/name: block name 'controller' is reserved"));
  }
}

}  // namespace
}  // namespace roterr
