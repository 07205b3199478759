// The Simbody plant's default derivative path (forces computed by the
// plant, Simbody's operators) flies every paper run as the force-element
// path that realizes Stage::Acceleration does: the same positions to
// 1e-9 m at every logged millisecond of the 5 s runs.
#include <gtest/gtest.h>

#include "roterr/diagrams/paper_experiments.h"

namespace roterr {
namespace {

TEST(SimbodyPathsTest, SameTrajectoriesOnThePaperRuns) {
  for (const ExperimentSpec& e : PaperExperiments()) {
    for (MetricId m : PaperMetrics()) {
      CascadeConfig c = PaperConfig(e, m, PlantType::kSimbody);
      c.simbody_derivatives = SimbodyDerivatives::kOperators;
      const CascadeRun fast = RunCascade(c);
      c.simbody_derivatives = SimbodyDerivatives::kRealizeAcceleration;
      const CascadeRun reference = RunCascade(c);
      ASSERT_EQ(fast.log.num_samples(), reference.log.num_samples());
      ASSERT_EQ(fast.log.num_samples(), 5001);
      const int px = LogColumn(fast, "state.px", "the test");
      double worst = 0;
      for (int k = 0; k < fast.log.num_samples(); ++k)
        for (int j = 0; j < 3; ++j) {
          const size_t at = static_cast<size_t>(k) * fast.log.row_size + px + j;
          worst = std::max(worst, std::abs(fast.log.values[at] - reference.log.values[at]));
        }
      EXPECT_LT(worst, 1e-9) << "experiment " << e.number << ", metric " << MetricName(m);
    }
  }
}

}  // namespace
}  // namespace roterr
