// The experiment files in diagrams/paper/ against the C++ builder: same
// configuration, same trajectories bit for bit, so the files and
// PaperConfig + BuildCascade cannot drift apart.
#include <gtest/gtest.h>

#include "roterr/diagrams/diagram_loader.h"
#include "roterr/diagrams/paper_diagrams.h"
#include "roterr/blocks/rotation_metrics.h"

namespace roterr {
namespace {

const std::string kPaperDir = std::string(ROTERR_SOURCE_DIR) + "/diagrams/paper";

// Every number of both records equal (== on doubles, so -0 == 0 would
// pass, but any other difference fails).
void ExpectSameLog(const LogData& a, const LogData& b, const std::string& what) {
  ASSERT_EQ(a.row_size, b.row_size) << what;
  ASSERT_EQ(a.times.size(), b.times.size()) << what;
  ASSERT_EQ(a.values.size(), b.values.size()) << what;
  for (size_t i = 0; i < a.times.size(); ++i) ASSERT_EQ(a.times[i], b.times[i]) << what;
  for (size_t i = 0; i < a.values.size(); ++i)
    ASSERT_EQ(a.values[i], b.values[i])
        << what << ": sample " << i / a.row_size << ", column " << i % a.row_size;
}

// The fields BuildCascade reads, compared one by one.
void ExpectSameConfig(const CascadeConfig& a, const CascadeConfig& b) {
  EXPECT_EQ(a.metric, b.metric);
  EXPECT_EQ(a.metric_params.a_yaw, b.metric_params.a_yaw);
  EXPECT_EQ(a.metric_params.d_yaw, b.metric_params.d_yaw);
  EXPECT_EQ(a.position.kp_per_s2, b.position.kp_per_s2);
  EXPECT_EQ(a.position.kv_per_s, b.position.kv_per_s);
  EXPECT_EQ(a.attitude.kR_per_s2, b.attitude.kR_per_s2);
  EXPECT_EQ(a.attitude.kw_per_s, b.attitude.kw_per_s);
  EXPECT_EQ(a.attitude.max_torque_norm_Nm, b.attitude.max_torque_norm_Nm);
  EXPECT_EQ(a.command.thrust_mode, b.command.thrust_mode);
  EXPECT_EQ(a.command.thrust_min_N, b.command.thrust_min_N);
  EXPECT_EQ(a.command.thrust_max_N, b.command.thrust_max_N);
  EXPECT_EQ(a.command.tracking_feedforward, b.command.tracking_feedforward);
  // The file sets the command's mass and gravity and the controller's
  // inertia itself; BuildCascade takes them from the vehicle.
  EXPECT_EQ(a.command.mass_kg, b.vehicle.mass_kg);
  EXPECT_EQ(a.command.gravity_mps2, b.vehicle.gravity_mps2);
  EXPECT_EQ(a.attitude.inertia_kgm2, b.vehicle.inertia_kgm2);
  const QuadrotorParams& v = a.vehicle;
  const QuadrotorParams& w = b.vehicle;
  EXPECT_EQ(v.mass_kg, w.mass_kg);
  EXPECT_EQ(v.inertia_kgm2, w.inertia_kgm2);
  EXPECT_EQ(v.arm_length_m, w.arm_length_m);
  EXPECT_EQ(v.arm_angle_rad, w.arm_angle_rad);
  EXPECT_EQ(v.rotor_positions_m_B, w.rotor_positions_m_B);
  EXPECT_EQ(v.spin_directions, w.spin_directions);
  EXPECT_EQ(v.rotor_drag_torque_ratio_m, w.rotor_drag_torque_ratio_m);
  EXPECT_EQ(v.motor_time_constant_s, w.motor_time_constant_s);
  EXPECT_EQ(v.rotor_thrust_min_N, w.rotor_thrust_min_N);
  EXPECT_EQ(v.rotor_thrust_max_N, w.rotor_thrust_max_N);
  EXPECT_EQ(v.rotor_spin_inertia_kgm2, w.rotor_spin_inertia_kgm2);
  EXPECT_EQ(v.rotor_thrust_coefficient, w.rotor_thrust_coefficient);
  EXPECT_EQ(v.linear_drag_coefficient_Ns_per_m, w.linear_drag_coefficient_Ns_per_m);
  EXPECT_EQ(v.gravity_mps2, w.gravity_mps2);
  EXPECT_EQ(a.plant, b.plant);
  EXPECT_EQ(a.rotor_model, b.rotor_model);
  EXPECT_EQ(a.mixer_mode, b.mixer_mode);
  EXPECT_EQ(a.control_rate_hz, b.control_rate_hz);
  EXPECT_EQ(a.simulator.integrator, b.simulator.integrator);
  EXPECT_EQ(a.simulator.step_s, b.simulator.step_s);
  EXPECT_EQ(a.initial.p_W, b.initial.p_W);
  EXPECT_EQ(a.initial.v_W, b.initial.v_W);
  EXPECT_EQ(a.initial.R_WB, b.initial.R_WB);
  EXPECT_EQ(a.initial.w_B, b.initial.w_B);
  EXPECT_EQ(a.initial.rotor_thrust_N, b.initial.rotor_thrust_N);
  EXPECT_EQ(a.reference.kind, b.reference.kind);
  EXPECT_EQ(a.reference.p_W, b.reference.p_W);
  EXPECT_EQ(a.reference.yaw_rad, b.reference.yaw_rad);
  EXPECT_EQ(a.duration_s, b.duration_s);
  EXPECT_EQ(a.log_period_s, b.log_period_s);
}

// PaperConfig reads the library's built-in copies of the files; the
// source tree's files must say the same, field by field, and resolve to
// the same diagram text (a stale build or an edited install would not).
TEST(PaperDiagramsTest, BuiltInCopiesAreTheFiles) {
  for (const ExperimentSpec& e : PaperExperiments()) {
    const DiagramSpec disk = LoadDiagramFile(PaperDiagramPath(kPaperDir, e));
    const DiagramSpec built_in = LoadBuiltInPaperDiagram(e.key);
    EXPECT_EQ(SaveDiagramJson(disk), SaveDiagramJson(built_in)) << e.key;
  }
  try {
    LoadBuiltInPaperDiagram("exp4");
    FAIL() << "no error";
  } catch (const InputError& err) {
    EXPECT_STREQ(err.what(), "no built-in paper experiment file 'exp4.json'; they are: "
                             "exp1_direction_change, exp2_yaw_step, exp3_diagonal");
  }
}

// The authors' setup (the paper and their simulator), typed here by hand
// from the paper, against what the files say.
TEST(PaperDiagramsTest, TheFilesHoldTheAuthorsSetup) {
  const auto experiments = PaperExperiments();
  ASSERT_EQ(experiments.size(), 3u);
  const CascadeConfig c = PaperConfig(experiments[1], MetricId::kF, PlantType::kRigidBody);
  EXPECT_EQ(c.position.kp_per_s2, Eigen::Vector3d(7, 7, 6));
  EXPECT_EQ(c.position.kv_per_s, Eigen::Vector3d(4, 4, 4));
  EXPECT_EQ(c.attitude.kR_per_s2, Eigen::Vector3d(120, 120, 30));
  EXPECT_EQ(c.attitude.kw_per_s, Eigen::Vector3d(16, 16, 10));
  EXPECT_EQ(c.vehicle.mass_kg, 0.665);
  EXPECT_EQ(c.vehicle.inertia_kgm2, Eigen::Vector3d(0.005, 0.007, 0.006).asDiagonal().toDenseMatrix());
  EXPECT_EQ(c.vehicle.motor_time_constant_s, 0.0);
  EXPECT_EQ(c.metric_params.a_yaw, 0.5);
  EXPECT_EQ(c.metric_params.d_yaw, DYawTerm::kSin);
  EXPECT_EQ(c.control_rate_hz, 1000.0);
  EXPECT_EQ(c.simulator.step_s, 1e-3);
  EXPECT_EQ(c.duration_s, 5.0);
  EXPECT_EQ(c.mixer_mode, MixerParams::Mode::kIdeal);
  EXPECT_EQ(experiments[0].initial.v_W, Eigen::Vector3d(0, -5, 0));
  EXPECT_NEAR(EulerZYXFromRotation(experiments[0].initial.R_WB)[0], 80 * M_PI / 180, 1e-12);
  EXPECT_NEAR(EulerZYXFromRotation(experiments[1].initial.R_WB)[2], 90 * M_PI / 180, 1e-12);
  EXPECT_EQ(experiments[0].goal_W, Eigen::Vector3d(0, 3, 0));
  EXPECT_EQ(experiments[1].goal_W, Eigen::Vector3d(0, 3, 0));
  EXPECT_EQ(experiments[2].goal_W, Eigen::Vector3d(3, 3, 0));
  for (const auto& e : experiments) EXPECT_EQ(e.goal_yaw_rad, 0.0) << e.key;
}

TEST(PaperDiagramsTest, FilesSayWhatPaperConfigSays) {
  for (const ExperimentSpec& e : PaperExperiments())
    for (MetricId m : PaperMetrics())
      for (PlantType p : {PlantType::kSimbody, PlantType::kRigidBody}) {
        SCOPED_TRACE(e.key + " " + std::string(MetricLetter(m)));
        const CascadeConfig want = PaperConfig(e, m, p);
        ExpectSameConfig(CascadeConfigOf(LoadPaperDiagram(kPaperDir, e, m, want.metric_params, p)),
                         want);
      }
}

TEST(PaperDiagramsTest, DefaultMetricIsE) {
  for (const ExperimentSpec& e : PaperExperiments()) {
    const DiagramSpec spec = LoadDiagramFile(PaperDiagramPath(kPaperDir, e));
    const CascadeConfig c = CascadeConfigOf(spec);
    EXPECT_EQ(c.metric, "E") << e.key;
    EXPECT_EQ(c.plant, PlantType::kSimbody) << e.key;
  }
}

// The files as they are (metric E, Simbody) and with the overrides
// `roterr reproduce` uses, against PaperConfig + BuildCascade.
TEST(PaperDiagramsTest, JsonAndCppGiveIdenticalTrajectories) {
  struct Case {
    MetricId metric;
    PlantType plant;
    bool tilt_only;
  };
  const Case cases[] = {{MetricId::kE, PlantType::kSimbody, false},
                        {MetricId::kA, PlantType::kRigidBody, false},
                        {MetricId::kD, PlantType::kRigidBody, true},
                        {MetricId::kZYX, PlantType::kRigidBody, false}};
  for (const ExperimentSpec& e : PaperExperiments()) {
    for (const Case& k : cases) {
      CascadeConfig config = PaperConfig(e, k.metric, k.plant);
      if (k.tilt_only) config.metric_params.d_yaw = DYawTerm::kNone;
      const std::string what = e.key + " metric " + config.metric;
      const DiagramSpec spec =
          k.metric == MetricId::kE && k.plant == PlantType::kSimbody
              ? LoadDiagramFile(PaperDiagramPath(kPaperDir, e))
              : LoadPaperDiagram(kPaperDir, e, k.metric, config.metric_params, k.plant);
      const CascadeRun from_json = RunCascadeDiagram(spec);
      const CascadeRun from_cpp = RunCascade(config);
      ExpectSameLog(from_json.log, from_cpp.log, what);
      EXPECT_EQ(from_json.steps, from_cpp.steps) << what;
      EXPECT_GT(from_json.log.num_samples(), 4000) << what;
    }
  }
}

}  // namespace
}  // namespace roterr
