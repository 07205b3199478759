// The paper's findings (Section III, docs/conventions.md) as numbers: every experiment
// for every metric on both plants, then the claims checked on the summaries.
#include <map>

#include <gtest/gtest.h>

#include "roterr/diagrams/paper_experiments.h"

namespace roterr {
namespace {

using M = MetricId;

class PaperFindingsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    for (PlantType plant : {PlantType::kSimbody, PlantType::kRigidBody}) {
      std::vector<CascadeConfig> configs;
      std::vector<int> exp_of;
      for (const auto& e : PaperExperiments())
        for (MetricId m : PaperMetrics()) {
          configs.push_back(PaperConfig(e, m, plant));
          exp_of.push_back(e.number);
        }
      std::vector<CascadeRun> runs = RunAll(configs, 2);
      const auto experiments = PaperExperiments();
      for (size_t i = 0; i < runs.size(); ++i) {
        const auto& e = experiments[exp_of[i] - 1];
        const Key k{plant, e.number, MetricFromName(runs[i].config.metric)};
        summaries_[k] = Summarize(e, runs[i]);
        runs_[k] = std::move(runs[i]);
      }
    }
  }
  struct Key {
    PlantType plant;
    int experiment;
    MetricId metric;
    bool operator<(const Key& o) const {
      return std::tie(plant, experiment, metric) < std::tie(o.plant, o.experiment, o.metric);
    }
  };
  static const RunSummary& S(PlantType p, int e, MetricId m) { return summaries_.at({p, e, m}); }
  static const CascadeRun& R(PlantType p, int e, MetricId m) { return runs_.at({p, e, m}); }
  static std::map<Key, RunSummary> summaries_;
  static std::map<Key, CascadeRun> runs_;
};
std::map<PaperFindingsTest::Key, RunSummary> PaperFindingsTest::summaries_;
std::map<PaperFindingsTest::Key, CascadeRun> PaperFindingsTest::runs_;

const PlantType kPlants[] = {PlantType::kSimbody, PlantType::kRigidBody};

TEST_F(PaperFindingsTest, Exp1SinScalingConvergesSlowly) {
  for (PlantType p : kPlants) {
    const double a = S(p, 1, M::kA).roll_settling_s;
    for (MetricId m : {M::kB, M::kC, M::kE}) {
      EXPECT_GE(a, 1.25 * S(p, 1, m).roll_settling_s)
          << "A " << a << " vs " << MetricLetter(m) << " " << S(p, 1, m).roll_settling_s;
    }
  }
}

TEST_F(PaperFindingsTest, Exp1BAndEGiveTheSameTrajectory) {
  for (PlantType p : kPlants) {
    const LogData& b = R(p, 1, M::kB).log;
    const LogData& e = R(p, 1, M::kE).log;
    ASSERT_EQ(b.num_samples(), e.num_samples());
    double worst = 0;
    for (int i = 0; i < b.num_samples(); ++i)
      for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(b.at(i, k) - e.at(i, k)));
    EXPECT_LT(worst, 1e-9);
  }
}

TEST_F(PaperFindingsTest, Exp2DecomposedMetricsKeepX) {
  for (PlantType p : kPlants) {
    const double full = std::min({S(p, 2, M::kA).max_abs_x_m, S(p, 2, M::kB).max_abs_x_m,
                                  S(p, 2, M::kC).max_abs_x_m});
    EXPECT_LT(S(p, 2, M::kE).max_abs_x_m, 0.5 * full);
    EXPECT_LT(S(p, 2, M::kG).max_abs_x_m, 0.5 * full);
  }
}

TEST_F(PaperFindingsTest, Exp3DecomposedMetricsFollowTheDiagonal) {
  for (PlantType p : kPlants) {
    const double full =
        std::min({S(p, 3, M::kA).max_line_deviation_m, S(p, 3, M::kB).max_line_deviation_m,
                  S(p, 3, M::kC).max_line_deviation_m});
    EXPECT_LT(S(p, 3, M::kE).max_line_deviation_m, 0.5 * full);
    EXPECT_LT(S(p, 3, M::kG).max_line_deviation_m, 0.5 * full);
  }
}

TEST_F(PaperFindingsTest, AllRunsConverge) {
  for (const auto& [k, s] : summaries_)
    EXPECT_LT(s.final_position_error_m, 0.01)
        << "exp " << k.experiment << " metric " << MetricLetter(k.metric);
}

TEST_F(PaperFindingsTest, PlantsAgreeOnEveryRun) {
  for (const auto& e : PaperExperiments())
    for (MetricId m : PaperMetrics()) {
      const LogData& a = R(PlantType::kSimbody, e.number, m).log;
      const LogData& b = R(PlantType::kRigidBody, e.number, m).log;
      ASSERT_EQ(a.num_samples(), b.num_samples());
      double worst = 0;
      for (int i = 0; i < a.num_samples(); ++i)
        for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(a.at(i, k) - b.at(i, k)));
      EXPECT_LT(worst, 1e-6) << e.key << " " << MetricLetter(m);
    }
}

}  // namespace
}  // namespace roterr
