// Running sweeps: a run's measures against its own full log, divergence as
// a result, the same rows on any number of threads, shards that partition.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "roterr/sweep/sweep_runner.h"

namespace roterr {
namespace {

const std::string kBase = std::string(ROTERR_SOURCE_DIR) + "/diagrams/paper/exp3_diagonal.json";

SweepSpec Load(const std::string& axes, const std::string& set = "") {
  return LoadSweepString(R"({"format": "roterr-sweep", "version": 1, "base": ")" + kBase +
                             R"(", "set": {"plant.type": "rigid_body_quadrotor_plant",
                             "simulation.duration_s": 3)" + set + R"(}, "axes": )" + axes + "}",
                         "test.json");
}

TEST(SweepRunnerTest, MeasuresMatchTheRunsOwnLog) {
  const SweepSpec spec = Load(R"([{"path": "metric.type", "values": ["E"]}])");
  const SweepRunner runner(spec);
  EXPECT_EQ(runner.steps_per_run(), 3000);
  const std::string dir = std::string(TEST_WORK_DIR) + "/logged";
  const RunMeasures m = runner.RunLogged(0, dir);
  EXPECT_EQ(runner.Run(0).Cells(), m.Cells());  // the log does not change the run
  // Experiment 3 settles well within 3 s on metric E.
  EXPECT_TRUE(m.converged);
  EXPECT_GT(m.settling_time_s, 0.5);
  EXPECT_LT(m.settling_time_s, 3.0);
  EXPECT_FALSE(m.diverged);
  // One sample per step (3000 of 1 ms), the end, and one at each crossing
  // of a band the measures time (a few).
  EXPECT_GE(m.samples, 3001);
  EXPECT_LT(m.samples, 3001 + 40);
  // The final position and the lowest altitude from log.csv's state.
  std::ifstream in(dir + "/log.csv");
  std::string line, last;
  std::getline(in, line);
  std::vector<std::string> header;
  {
    std::stringstream h(line);
    std::string c;
    while (std::getline(h, c, ',')) header.push_back(c);
  }
  int x = -1;
  for (size_t i = 0; i < header.size(); ++i)
    if (header[i] == "state.px") {
      x = static_cast<int>(i);
      break;
    }
  ASSERT_GE(x, 0) << line;
  double min_z = INFINITY;
  std::vector<double> v;
  while (std::getline(in, line)) {
    std::stringstream r(line);
    std::string c;
    v.clear();
    while (std::getline(r, c, ',')) v.push_back(std::stod(c));
    min_z = std::min(min_z, v[x + 2]);
  }
  const double final_error = std::hypot(v[x] - 3, v[x + 1] - 3, v[x + 2]);
  EXPECT_NEAR(m.final_position_error_m, final_error, 1e-12);
  EXPECT_NEAR(m.min_altitude_m, min_z, 1e-12);
  // measures.json holds every measure of sweep.csv's row, by the same
  // names, from the one list (RunMeasures::Fields).
  std::ifstream measures(dir + "/measures.json");
  ASSERT_TRUE(measures.good());
  const nlohmann::json j = nlohmann::json::parse(measures);
  const std::vector<std::string>& columns = RunMeasures::Columns();
  ASSERT_EQ(j["measures"].size(), columns.size());
  const std::vector<std::string> cells = m.Cells();
  for (size_t i = 0; i < columns.size(); ++i) {
    SCOPED_TRACE(columns[i]);
    const nlohmann::json& v = j["measures"][columns[i]];
    if (v.is_boolean()) {
      EXPECT_EQ(cells[i], v.get<bool>() ? "1" : "0");
    } else if (v.is_number()) {
      EXPECT_EQ(std::stod(cells[i]), v.get<double>());
    } else if (v.is_null()) {
      EXPECT_EQ(cells[i], "");
    } else {
      EXPECT_EQ(cells[i], v.get<std::string>());
    }
  }
}

TEST(SweepRunnerTest, ADivergingRunIsARowNotTheEnd) {
  // Gains far beyond RK4's stability at 1 ms: the run blows up.
  const SweepSpec spec = Load(
      R"([{"path": "attitude_controller.kR_per_s2", "scale": [1, 1e6]}])",
      R"(, "metric.type": "E", "attitude_controller.max_torque_norm_Nm": 1e9)");
  const SweepRunner runner(spec);
  std::map<int64_t, RunMeasures> rows;
  RunParallel(runner, {0, 1}, 2, nullptr,
              [&](int64_t i, const RunMeasures& m) { rows[i] = m; });
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_FALSE(rows[0].diverged);
  EXPECT_TRUE(rows[1].diverged);
  EXPECT_FALSE(rows[1].converged);
  EXPECT_FALSE(rows[1].diverged_reason.empty());
  EXPECT_LT(rows[1].diverged_time_s, 3.0);
  // Its row is complete CSV: the reason quoted if it holds a comma.
  const std::string line = runner.RowLine(1, rows[1]);
  EXPECT_EQ(line.back(), '\n');
  EXPECT_NE(line.find(",1,"), std::string::npos);
}

TEST(SweepRunnerTest, RowsDoNotDependOnTheThreadCount) {
  const SweepSpec spec = Load(R"([
      {"path": "plant.initial_R_WB", "so3_uniform": {"count": 6, "seed": 11}},
      {"path": "metric.type", "values": ["A", "G"]}])");
  const SweepRunner runner(spec);
  std::vector<int64_t> all;
  for (int64_t i = 0; i < spec.num_runs; ++i) all.push_back(i);
  auto rows = [&](int jobs) {
    std::map<int64_t, std::string> r;
    RunParallel(runner, all, jobs, nullptr,
                [&](int64_t i, const RunMeasures& m) { r[i] = runner.RowLine(i, m); });
    return r;
  };
  const auto one = rows(1);
  ASSERT_EQ(one.size(), 12u);
  EXPECT_EQ(rows(2), one);
  EXPECT_EQ(rows(5), one);
}

TEST(SweepRunnerTest, StopEndsTheRunsEarly) {
  const SweepSpec spec = Load(R"([{"path": "metric.type", "values": ["A", "B", "C", "D"]}])");
  const SweepRunner runner(spec);
  std::atomic<bool> stop{true};
  int n = 0;
  RunParallel(runner, {0, 1, 2, 3}, 1, &stop, [&](int64_t, const RunMeasures&) { ++n; });
  EXPECT_EQ(n, 0);
}

// Runs that differ only in values a context takes (a plant's initial
// attitude, tunable gains and limits) start from clones of one build; each
// equals, bit for bit, the run of a fresh build with all its values
// (RunLogged loads and builds every run afresh). The metric's type needs a
// build of its own.
TEST(SweepRunnerTest, RunsFromClonesOfOneBuildAreFreshRuns) {
  const SweepSpec spec = Load(R"([
      {"path": "plant.initial_R_WB", "so3_uniform": {"count": 3, "seed": 7}},
      {"path": "position_controller.kp_per_s2", "values": [[4, 4, 4], [9, 9, 9]]},
      {"path": "attitude_command.thrust_max_N", "values": [6, 12]},
      {"path": "metric.type", "values": ["E", "A"]}])");
  const SweepRunner runner(spec);
  EXPECT_EQ(runner.rebuild_paths(), std::vector<std::string>{"metric.type"});
  ASSERT_EQ(spec.num_runs, 24);
  std::set<std::string> distinct;
  for (int64_t i = 0; i < spec.num_runs; ++i) {
    const std::vector<std::string> cloned = runner.Run(i).Cells();
    const std::string dir = std::string(TEST_WORK_DIR) + "/fresh/" + std::to_string(i);
    EXPECT_EQ(cloned, runner.RunLogged(i, dir).Cells()) << "run " << i;
    std::string row;
    for (const std::string& c : cloned) row += c + ",";
    distinct.insert(row);
  }
  // Every value took effect: no two runs gave the same measures.
  EXPECT_EQ(distinct.size(), 24u);
  // Running again (from the kept builds) gives the same rows.
  EXPECT_EQ(runner.Run(5).Cells(), runner.Run(5).Cells());
}

TEST(SweepRunnerTest, EachBaseOfSeveralRunsAsItsOwnSweep) {
  // Two tracking diagrams as the bases of one sweep: each run is the run
  // of a sweep of its base alone, and the moving reference is measured.
  const std::string dir = std::string(ROTERR_SOURCE_DIR) + "/diagrams/tracking/";
  auto sweep = [](const std::string& bases) {
    return LoadSweepString(R"({"format": "roterr-sweep", "version": 1, "base": )" + bases +
                               R"(, "set": {"simulation.duration_s": 2},
                               "axes": [{"path": "reference.time_scale", "values": [1, 3]},
                                        {"path": "metric.type", "values": ["A", "G"]}]})",
                           "test.json");
  };
  const SweepSpec both = sweep("[\"" + dir + "circle.json\", \"" + dir + "figure8.json\"]");
  const SweepSpec circle = sweep("\"" + dir + "circle.json\"");
  const SweepSpec eight = sweep("\"" + dir + "figure8.json\"");
  const SweepRunner runner(both), circle_runner(circle), eight_runner(eight);
  EXPECT_EQ(runner.rebuild_paths(),
            (std::vector<std::string>{"base", "reference.time_scale", "metric.type"}));
  ASSERT_EQ(both.num_runs, 8);
  for (int64_t i = 0; i < 8; ++i) {
    const RunMeasures m = runner.Run(i);
    EXPECT_EQ(m.Cells(), (i < 4 ? circle_runner : eight_runner).Run(i % 4).Cells()) << i;
    // A vehicle hovering at the start point lags the moving reference.
    EXPECT_GT(m.max_position_error_m, 0) << i;
    EXPECT_LT(m.max_position_error_m, 1.0) << i;
  }
  EXPECT_EQ(runner.RowLine(5, runner.Run(5)).substr(0, 2 + dir.size() + 12),
            "5," + dir + "figure8.json");
}

TEST(SweepRunnerTest, TheGoalIsEachRunsOwnWhenATunableBlockGivesIt) {
  // Experiment 3 with its set point replaced by constant blocks, whose
  // value is set on each run's context: each run is measured against its
  // own goal, not the build's (the goal was once read from the build).
  nlohmann::json d = nlohmann::json::parse(std::ifstream(kBase));
  for (auto& b : d["blocks"])
    if (b["name"] == "reference") b = {{"name", "goal"}, {"type", "constant"}, {"params", {{"value", {3, 3, 0}}}}};
  d["blocks"].push_back({{"name", "yaw"}, {"type", "constant"}, {"params", {{"value", {0, 0, 0}}}}});
  nlohmann::json wires = nlohmann::json::array();
  for (const auto& c : d["connections"]) {
    const std::string from = c.is_array() ? c[0] : c["from"], to = c.is_array() ? c[1] : c["to"];
    if (from == "reference.p_des_W") wires.push_back({"goal.y", to});
    else if (from == "reference.yaw_des") wires.push_back({"yaw.y", to});
    else if (from.rfind("reference.", 0) != 0) wires.push_back({from, to});
  }
  d["connections"] = wires;
  const std::string base = std::string(TEST_WORK_DIR) + "/constant_goal.json";
  std::filesystem::create_directories(TEST_WORK_DIR);
  std::ofstream(base) << d.dump(2);
  const SweepSpec spec = LoadSweepString(
      R"({"format": "roterr-sweep", "version": 1, "base": ")" + base +
          R"(", "set": {"plant.type": "rigid_body_quadrotor_plant", "simulation.duration_s": 4},
          "axes": [{"path": "goal.value", "values": [[3, 3, 0], [1, -2, 0.5]]}]})",
      "test.json");
  const SweepRunner runner(spec);
  EXPECT_TRUE(runner.rebuild_paths().empty());  // set on the context
  for (int64_t i = 0; i < 2; ++i) {
    const RunMeasures m = runner.Run(i);
    EXPECT_TRUE(m.converged) << i;
    EXPECT_LT(m.final_position_error_m, 0.05) << i;
    EXPECT_EQ(m.Cells(), runner.RunLogged(i, std::string(TEST_WORK_DIR) + "/goal" + std::to_string(i)).Cells()) << i;
  }
}

TEST(SweepRunnerTest, AnInputErrorOfARunNamesIt) {
  // A base without the blocks the measures read is refused up front.
  const std::string msd = std::string(ROTERR_SOURCE_DIR) + "/diagrams/examples/mass_spring_damper.json";
  const SweepSpec spec = LoadSweepString(
      R"({"format": "roterr-sweep", "version": 1, "base": ")" + msd +
          R"(", "axes": [{"path": "simulation.duration_s", "values": [1, 2]}]})",
      "msd.json");
  try {
    SweepRunner runner(spec);
    FAIL() << "accepted a diagram without a quadrotor";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("need a block of type attitude_command"),
              std::string::npos)
        << e.what();
  }
}

TEST(ShardIndicesTest, ShardsPartitionTheRunsInChunks) {
  const int64_t n = 1000;
  std::set<int64_t> seen;
  for (int k = 0; k < 3; ++k) {
    const std::vector<int64_t> s = ShardIndices(n, k, 3);
    for (int64_t i : s) {
      EXPECT_EQ((i / kSweepChunk) % 3, k);
      EXPECT_TRUE(seen.insert(i).second) << i;
    }
  }
  EXPECT_EQ(seen.size(), static_cast<size_t>(n));
  EXPECT_EQ(*seen.rbegin(), n - 1);
  EXPECT_EQ(ShardIndices(10, 1, 2).size(), 0u);  // one chunk: all in shard 0
}

TEST(CsvLineTest, QuotesCellsThatNeedIt) {
  EXPECT_EQ(CsvLine({"a", "b,c", "say \"hi\"", ""}), "a,\"b,c\",\"say \"\"hi\"\"\",\n");
}

}  // namespace
}  // namespace roterr
