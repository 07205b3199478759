// A metric of the user's own in the standard cascade: through
// CascadeConfig::custom_metric (C++) and through a registry of the user's
// own types loaded from the paper's experiment files (JSON).
#include <memory>
#include <string>

#include <Eigen/Geometry>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "roterr/blocks/metric_block.h"
#include "roterr/diagrams/block_types.h"
#include "roterr/diagrams/cascade.h"
#include "roterr/diagrams/diagram_loader.h"
#include "roterr/diagrams/paper_diagrams.h"
#include "roterr/diagrams/paper_experiments.h"
#include "soft_yaw_metric.h"
#include "roterr/framework/errors.h"
#include "roterr/framework/leaf_system.h"

namespace roterr {
namespace {

using ::testing::HasSubstr;

const std::string kPaperDir = std::string(ROTERR_SOURCE_DIR) + "/diagrams/paper";

ExperimentSpec Experiment(int number) { return PaperExperiments().at(number - 1); }

// The metric of docs/examples/own_metric.cc (written with Eigen's
// AngleAxis, independently of blocks/rotation_metrics).
using SoftYawMetric = roterr_examples::SoftYawRotationVector;

// A metric-shaped block that gets one thing wrong: its output is called
// `output` instead of e_R_B, or its R_WB input is a 3-vector, not a
// rotation.
class WrongMetric final : public LeafSystem {
 public:
  WrongMetric(const std::string& output, bool vector_R_WB) {
    if (vector_R_WB) {
      DeclareVectorInputPort("R_WB", 3);
    } else {
      DeclareRotationInputPort("R_WB");
    }
    DeclareRotationInputPort("R_WD");
    DeclareVectorOutputPort(output, 3, &WrongMetric::Calc, PortDeps::All());
  }
  std::string type_name() const override { return "WrongMetric"; }

 private:
  void Calc(const LeafContext&, VectorOut e) const {
    for (int i = 0; i < 3; ++i) e[i] = 0.0;
  }
};

void ExpectSameLog(const CascadeRun& a, const CascadeRun& b) {
  ASSERT_EQ(a.log.times, b.log.times);
  ASSERT_EQ(a.log.values.size(), b.log.values.size());
  for (size_t i = 0; i < a.log.values.size(); ++i)
    ASSERT_EQ(a.log.values[i], b.log.values[i]) << "value " << i;
}

TEST(CustomMetricTest, ACatalogueBlockMadeByTheFactoryGivesTheSameRun) {
  const ExperimentSpec e = Experiment(2);
  const CascadeConfig builtin = PaperConfig(e, MetricId::kC, PlantType::kRigidBody);
  CascadeConfig custom = builtin;
  custom.metric = "my C";
  custom.custom_metric = [] { return MakeMetricBlock("C", MetricParams{}); };
  const Cascade c = BuildCascade(custom);
  EXPECT_EQ(c.metric, nullptr);
  ASSERT_NE(c.metric_block, nullptr);
  EXPECT_EQ(c.metric_block->type_name(), "metric_rotation_vector");
  const CascadeRun a = RunCascade(builtin);
  const CascadeRun b = RunCascade(custom);
  ExpectSameLog(a, b);
  const RunSummary s = Summarize(e, b);
  EXPECT_EQ(s.metric_label, "my C");
  EXPECT_FALSE(s.metric.has_value());
  EXPECT_EQ(Summarize(e, a).metric, MetricId::kC);
}

TEST(CustomMetricTest, AnOwnMetricChangesTheRunAsItsFormulaSays) {
  // With yaw_weight = 1 the soft-yaw metric is the rotation vector, metric C,
  // computed another way: the same path to rounding.
  const ExperimentSpec e = Experiment(2);
  const CascadeConfig c_cfg = PaperConfig(e, MetricId::kC, PlantType::kRigidBody);
  CascadeConfig soft = c_cfg;
  soft.metric = "soft_yaw";
  roterr_examples::SoftYawParams full;
  full.yaw_weight = 1.0;
  soft.custom_metric = [full] { return std::make_unique<SoftYawMetric>(full); };
  const RunSummary c = Summarize(e, RunCascade(c_cfg));
  const RunSummary same = Summarize(e, RunCascade(soft));
  EXPECT_NEAR(same.max_abs_x_m, c.max_abs_x_m, 1e-9);
  EXPECT_NEAR(same.time_to_0p1m_s, c.time_to_0p1m_s, 1e-9);

  // A pure 90 deg yaw step in hover (experiment 2 with the goal at the
  // start): R_e is a rotation about body z, so e_R = (0, 0, yaw_weight psi) and
  // with J_z alpha_z = J_z (-kR_z e_z - kw_z w_z) the yaw error obeys
  //   psi'' + kw_z psi' + yaw_weight kR_z psi = 0,  kR_z = 30, kw_z = 10.
  // yaw_weight = 1 (metric C): s^2 + 10 s + 30, roots -5 +- 2.2361i; with
  // psi(0) = 90 deg, psi'(0) = 0:
  //   psi(1) = 90 e^-5 (cos 2.2361 + 5 / 2.2361 sin 2.2361)
  //          = 90 (0.0067379) (-0.6173 + 1.7591) = 0.692 deg.
  // yaw_weight = 0.2: s^2 + 10 s + 6, roots (-10 +- sqrt 76) / 2 = -0.6411 and
  // -9.3589; psi = A e^(-0.6411 t) + B e^(-9.3589 t), A + B = 90,
  // 0.6411 A + 9.3589 B = 0 -> A = 96.619, B = -6.619;
  //   psi(1) = 96.619 (0.52670) - 6.619 (0.000086) = 50.888 deg.
  // The 1 kHz hold delays the torque by up to 1 ms: a tolerance of 0.05 deg.
  CascadeConfig hover_c = c_cfg;
  hover_c.reference.p_W = e.initial.p_W;
  hover_c.duration_s = 1.0;
  CascadeConfig hover_soft = hover_c;
  hover_soft.metric = "soft_yaw";
  roterr_examples::SoftYawParams weak;
  weak.yaw_weight = 0.2;
  hover_soft.custom_metric = [weak] { return std::make_unique<SoftYawMetric>(weak); };
  ExperimentSpec hover = e;
  hover.goal_W = e.initial.p_W;
  EXPECT_NEAR(Summarize(hover, RunCascade(hover_c)).final_yaw_error_deg, 0.692, 0.05);
  const RunSummary s = Summarize(hover, RunCascade(hover_soft));
  EXPECT_NEAR(s.final_yaw_error_deg, 50.888, 0.05);
  EXPECT_LT(s.final_position_error_m, 1e-9);  // yaw only: the vehicle stays put
}

TEST(CustomMetricTest, WrongCustomBlocksAreNamedInTheMessage) {
  CascadeConfig cfg = PaperConfig(Experiment(1), MetricId::kE, PlantType::kRigidBody);
  cfg.metric = "mine";
  cfg.custom_metric = [] { return std::unique_ptr<System>(); };
  try {
    BuildCascade(cfg);
    FAIL() << "no error";
  } catch (const InputError& err) {
    EXPECT_THAT(err.what(), HasSubstr("CascadeConfig: custom_metric for 'mine' returned no block"));
  }
  cfg.custom_metric = [] { return std::make_unique<WrongMetric>("error", false); };
  try {
    BuildCascade(cfg);
    FAIL() << "no error";
  } catch (const std::exception& err) {
    EXPECT_THAT(err.what(), HasSubstr("has no output port 'e_R_B'; output ports are: error"));
  }
  cfg.custom_metric = [] { return std::make_unique<WrongMetric>("e_R_B", true); };
  try {
    BuildCascade(cfg);
    FAIL() << "no error";
  } catch (const std::exception& err) {
    EXPECT_THAT(err.what(), HasSubstr("cannot connect 'plant.R_WB' (rotation) to "
                                      "'metric.R_WB' (vector(3)): the types differ"));
  }
  cfg.metric = "";
  try {
    BuildCascade(cfg);
    FAIL() << "no error";
  } catch (const InputError& err) {
    EXPECT_THAT(err.what(), HasSubstr("metric (the custom metric's label) must not be empty"));
  }
}

TEST(CustomMetricTest, AnOwnBlockTypeRunsFromThePaperFiles) {
  BlockRegistry registry;
  AddProjectBlocks(&registry);
  EXPECT_EQ(registry.size(), ProjectBlocks().size());
  registry.Add<roterr_examples::SoftYawParams>(
      "metric_soft_yaw", "rotation vector with its z part scaled by yaw_weight",
      [](const roterr_examples::SoftYawParams& p) { return std::make_unique<SoftYawMetric>(p); });
  const ExperimentSpec e = Experiment(2);
  LoadOptions options;
  options.registry = &registry;
  options.overrides = {{"metric", "type", "metric_soft_yaw"},
                       {"metric", "yaw_weight", "0.2"},
                       {"plant", "type", "rigid_body_quadrotor_plant"},
                       {"simulation", "duration_s", "1"}};
  const DiagramSpec spec = LoadDiagramFile(PaperDiagramPath(kPaperDir, e), options);
  const CascadeRun from_file = RunCascadeDiagram(spec);
  EXPECT_EQ(from_file.config.metric, "metric_soft_yaw");
  // The file's a_yaw and d_yaw were the catalogue metric's: left out, and
  // said so; a --set of one of them is still an error.
  EXPECT_EQ(spec.GetBlock("metric").left_out, (std::vector<std::string>{"a_yaw", "d_yaw"}));
  LoadOptions stray = options;
  stray.overrides.push_back({"metric", "a_yaw", "0.5"});
  try {
    LoadDiagramFile(PaperDiagramPath(kPaperDir, e), stray);
    FAIL() << "no error";
  } catch (const InputError& err) {
    EXPECT_THAT(err.what(), HasSubstr("a_yaw"));
  }

  CascadeConfig cfg = PaperConfig(e, MetricId::kE, PlantType::kRigidBody);
  cfg.duration_s = 1.0;
  cfg.metric = "soft_yaw";
  roterr_examples::SoftYawParams weak;
  weak.yaw_weight = 0.2;
  cfg.custom_metric = [weak] { return std::make_unique<SoftYawMetric>(weak); };
  ExpectSameLog(from_file, RunCascade(cfg));

  // The project's own registry does not know the type, and says which
  // types it knows.
  LoadOptions plain;
  plain.overrides = {{"metric", "type", "metric_soft_yaw"}};
  try {
    LoadDiagramFile(PaperDiagramPath(kPaperDir, e), plain);
    FAIL() << "no error";
  } catch (const std::exception& err) {
    EXPECT_THAT(err.what(), HasSubstr("metric_soft_yaw"));
    EXPECT_THAT(err.what(), HasSubstr("metric_decomposed_half_angle"));
  }
}

}  // namespace
}  // namespace roterr
