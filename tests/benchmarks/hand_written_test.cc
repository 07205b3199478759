// The hand-written baselines of plant_bench fly what the framework flies:
// the same trajectory to 1e-9 m over 5 s, for every paper experiment and
// metric on the rigid-body plant. Otherwise the benchmark's ratio would
// compare different work.
#include "hand_written.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "roterr/diagrams/paper_experiments.h"

namespace roterr::bench {
namespace {

TEST(HandWrittenCascadeTest, SameTrajectoryAsTheFrameworkForEveryPaperRun) {
  for (const ExperimentSpec& e : PaperExperiments()) {
    for (MetricId m : PaperMetrics()) {
      const CascadeConfig c = PaperConfig(e, m, PlantType::kRigidBody);
      ASSERT_EQ(c.duration_s, 5.0);
      const CascadeRun framework = RunCascade(c);
      const HandWrittenRun hand = HandWrittenCascade(c, /*record_positions=*/true);
      ASSERT_EQ(hand.steps, 5000);
      ASSERT_EQ(framework.steps, hand.steps);
      const int px = LogColumn(framework, "state.px", "the test");
      ASSERT_EQ(framework.log.num_samples(), 5001);  // t = 0, 1 ms, ..., 5 s
      double worst = 0, travelled = 0;
      for (int k = 0; k < 5000; ++k) {
        const double* row =
            &framework.log.values[static_cast<size_t>(k + 1) * framework.log.row_size];
        const Eigen::Vector3d p_W(row[px], row[px + 1], row[px + 2]);
        worst = std::max(worst, (p_W - hand.p_W[k]).norm());
        travelled = std::max(travelled, p_W.norm());
      }
      EXPECT_LT(worst, 1e-9) << "experiment " << e.number << ", metric " << MetricName(m);
      // The runs go somewhere: agreement is not both standing still.
      EXPECT_GT(travelled, 0.5) << "experiment " << e.number;
    }
  }
}

TEST(HandWrittenCascadeTest, RefusesWhatItDoesNotImplement) {
  CascadeConfig c = PaperConfig(PaperExperiments()[0], MetricId::kE, PlantType::kSimbody);
  EXPECT_THROW(HandWrittenCascade(c), std::invalid_argument);
  c.plant = PlantType::kRigidBody;
  c.mixer_mode = MixerParams::Mode::kSaturated;
  EXPECT_THROW(HandWrittenCascade(c), std::invalid_argument);
}

TEST(HoverLoopTest, LevelsTheVehicleAndHoldsAltitude) {
  const HandWrittenRun run = HoverLoop(QuadrotorParams{}, 5.0, 1e-3);
  EXPECT_EQ(run.steps, 5000);
  const Eigen::Quaterniond q(run.x_final[6], run.x_final[7], run.x_final[8], run.x_final[9]);
  const double tilt = std::acos(std::min(1.0, (q.normalized() * Eigen::Vector3d::UnitZ()).z()));
  EXPECT_LT(tilt, 1e-3);                      // started 0.36 rad tilted
  EXPECT_LT(std::abs(run.x_final[2]), 0.05);  // z held near 0
}

}  // namespace
}  // namespace roterr::bench
