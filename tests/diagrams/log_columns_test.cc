// Summaries and run CSVs read the log's columns by name: a log whose
// columns come in another order gives the same numbers, and a log without
// a column they need is an error that names it. Before, both read fixed
// positions, so a reordered or extended log section gave wrong tables
// without a word.
#include <algorithm>
#include <cmath>
#include <numeric>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "roterr/diagrams/cascade.h"
#include "roterr/diagrams/paper_experiments.h"

namespace roterr {
namespace {

using ::testing::HasSubstr;

// The same run with its columns in the order `order` (indices into the old).
CascadeRun Reordered(const CascadeRun& run, const std::vector<int>& order) {
  CascadeRun out = run;
  out.columns.clear();
  for (int k : order) out.columns.push_back(run.columns[k]);
  out.log.row_size = static_cast<int>(order.size());
  out.log.values.clear();
  for (int i = 0; i < run.log.num_samples(); ++i)
    for (int k : order)
      out.log.values.push_back(run.log.values[static_cast<size_t>(i) * run.log.row_size + k]);
  return out;
}

class LogColumnsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    CascadeConfig config = PaperConfig(exp2_, MetricId::kE, PlantType::kRigidBody);
    config.duration_s = 1.0;
    run_ = RunCascade(config);
  }
  const ExperimentSpec exp2_ = PaperExperiments().at(1);
  CascadeRun run_;
};

TEST_F(LogColumnsTest, ReorderedColumnsGiveTheSameSummaryAndCsv) {
  std::vector<int> order(run_.columns.size());
  std::iota(order.begin(), order.end(), 0);
  std::reverse(order.begin(), order.end());
  // An extra column in front, as a longer log section would add.
  order.insert(order.begin(), 0);
  CascadeRun other = Reordered(run_, order);
  other.columns[0] = "extra";
  const RunSummary a = Summarize(exp2_, run_), b = Summarize(exp2_, other);
  EXPECT_EQ(a.max_abs_x_m, b.max_abs_x_m);
  EXPECT_EQ(a.max_tilt_error_deg, b.max_tilt_error_deg);
  EXPECT_EQ(a.final_position_error_m, b.final_position_error_m);
  EXPECT_EQ(a.final_yaw_error_deg, b.final_yaw_error_deg);
  EXPECT_GT(a.max_abs_x_m, 0.0);
  EXPECT_EQ(RunCsvRows(run_), RunCsvRows(other));
}

TEST_F(LogColumnsTest, AMissingColumnIsNamed) {
  std::vector<int> order;
  for (int k = 0; k < static_cast<int>(run_.columns.size()); ++k)
    if (run_.columns[k] != "state.qw") order.push_back(k);
  const CascadeRun missing = Reordered(run_, order);
  try {
    Summarize(exp2_, missing);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("the summary of experiment 2, metric 'E' needs the logged "
                                    "column 'state.qw', which this run's log does not have; "
                                    "its columns are: "));
    EXPECT_THAT(e.what(), HasSubstr("state.px"));
  }
  try {
    RunCsvRows(missing);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("the run CSV of metric 'E' needs the logged column "
                                    "'state.qw'"));
  }
}

TEST_F(LogColumnsTest, ColumnNamesMustMatchTheRows) {
  CascadeRun bad = run_;
  bad.columns.pop_back();
  try {
    LogColumn(bad, "state.px", "a test");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "a test: the run has 32 column names for rows of 33 values");
  }
}

}  // namespace
}  // namespace roterr

namespace roterr {
namespace {

// log_period_s 0 builds the cascade without a logger (runs that keep only
// what a monitor computes); a negative or non-finite one is an error that
// names the field and the value.
TEST(CascadeWithoutLoggerTest, ZeroPeriodMeansNoLoggerAndNegativeIsAnError) {
  CascadeConfig c = PaperConfig(PaperExperiments()[2], MetricId::kE, PlantType::kRigidBody);
  c.log_period_s = 0;
  const Cascade cascade = BuildCascade(c);
  EXPECT_EQ(cascade.logger, nullptr);
  const CascadeRun run = RunCascade(c);
  EXPECT_EQ(run.steps, 5000);
  EXPECT_TRUE(run.columns.empty());
  EXPECT_EQ(run.log.num_samples(), 0);
  for (double bad : {-0.001, std::nan("")}) {
    c.log_period_s = bad;
    try {
      BuildCascade(c);
      ADD_FAILURE() << "no error for " << bad;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr("CascadeConfig: log_period_s ("));
      EXPECT_THAT(e.what(), HasSubstr("must be finite and >= 0 (0: no logger)"));
    }
  }
}

}  // namespace
}  // namespace roterr
