// `roterr reproduce`, the main job, run end to end as a program on the
// rigid-body plant: its summary.csv against the paper's findings and
// against the same runs made in this process through the C++ path
// (PaperConfig + RunCascade + Summarize), its run.json against the
// experiment files, and one run that draws the figures.
#include <unistd.h>

#include <cmath>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_test_support.h"
#include "roterr/diagrams/diagram_loader.h"
#include "roterr/diagrams/paper_diagrams.h"
#include "roterr/diagrams/paper_experiments.h"

namespace roterr {
namespace {

namespace fs = std::filesystem;
using testing::ReadFile;
using testing::Result;
using testing::Roterr;
using testing::WorkDir;

const std::string kPaperDir = std::string(ROTERR_SOURCE_DIR) + "/diagrams/paper";

// summary.csv as rows of name -> cell.
std::vector<std::map<std::string, std::string>> ReadCsv(const std::string& text) {
  std::vector<std::map<std::string, std::string>> rows;
  std::istringstream in(text);
  std::string line;
  std::vector<std::string> header;
  auto split = [](const std::string& l) {
    std::vector<std::string> cells;
    std::string cell;
    std::istringstream s(l);
    while (std::getline(s, cell, ',')) cells.push_back(cell);
    if (!l.empty() && l.back() == ',') cells.push_back("");
    return cells;
  };
  std::getline(in, line);
  header = split(line);
  while (std::getline(in, line)) {
    const auto cells = split(line);
    EXPECT_EQ(cells.size(), header.size()) << line;
    std::map<std::string, std::string> row;
    for (size_t i = 0; i < header.size() && i < cells.size(); ++i) row[header[i]] = cells[i];
    rows.push_back(row);
  }
  return rows;
}

double Cell(const std::map<std::string, std::string>& row, const std::string& name) {
  const auto it = row.find(name);
  EXPECT_NE(it, row.end()) << name;
  if (it == row.end() || it->second.empty()) return std::nan("");
  return std::stod(it->second);
}

// The cell's text is the value printed with %.<digits>g: compare at that
// precision, relative.
void ExpectPrinted(double printed, double value, int digits, const std::string& what) {
  if (std::isnan(value)) {
    EXPECT_TRUE(std::isnan(printed)) << what;
    return;
  }
  EXPECT_NEAR(printed, value, 0.5 * std::pow(10.0, 1 - digits) * std::abs(value) + 1e-300)
      << what;
}

class ReproduceTest : public ::testing::Test {
 protected:
  // One run of the tool for the suite (about a second). ctest runs each
  // test in a process of its own, in parallel: one folder per process.
  static void SetUpTestSuite() {
    dir_ = fs::path(TEST_WORK_DIR) / ("ReproduceTest." + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    result_ = Roterr(dir_, "reproduce --plant rigid_body --no-plot --jobs 2 --out out");
  }
  static fs::path dir_;
  static Result result_;
};
fs::path ReproduceTest::dir_;
Result ReproduceTest::result_;

TEST_F(ReproduceTest, WritesEveryFile) {
  ASSERT_EQ(result_.exit_code, 0) << result_.err;
  EXPECT_THAT(result_.out, ::testing::HasSubstr("simulated 28 runs in "));
  for (const char* f : {"summary.csv", "summary.md", "run.json"})
    EXPECT_TRUE(fs::exists(dir_ / "out" / f)) << f;
  int csvs = 0;
  for (const auto& entry : fs::directory_iterator(dir_ / "out/runs")) {
    ++csvs;
    EXPECT_EQ(entry.path().extension(), ".csv");
  }
  EXPECT_EQ(csvs, 28);
  EXPECT_FALSE(fs::exists(dir_ / "out/figures"));
}

TEST_F(ReproduceTest, SummaryHoldsThePapersFindings) {
  ASSERT_EQ(result_.exit_code, 0) << result_.err;
  std::map<std::pair<int, std::string>, std::map<std::string, std::string>> by;
  for (const auto& row : ReadCsv(ReadFile(dir_ / "out/summary.csv")))
    by[{std::stoi(row.at("experiment")), row.at("metric")}] = row;
  ASSERT_EQ(by.size(), 24u);
  // Exp. 1: the SO(3) sine metric A settles its roll at least 1.25x later
  // than the rotation vector C and the half-angle metrics B and E.
  for (const char* m : {"B", "C", "E"})
    EXPECT_GT(Cell(by[{1, "A"}], "roll_settling_s"),
              1.25 * Cell(by[{1, m}], "roll_settling_s")) << m;
  // Exp. 2 and 3: the decomposed metrics E and G stay near the straight
  // path; A, B and C leave it by several times more.
  for (const char* m : {"E", "G"}) {
    EXPECT_LT(Cell(by[{2, m}], "max_abs_x_m"), 0.1) << m;
    EXPECT_LT(Cell(by[{3, m}], "max_line_deviation_m"), 0.1) << m;
  }
  for (const char* m : {"A", "B", "C"}) {
    EXPECT_GT(Cell(by[{2, m}], "max_abs_x_m"), 0.25) << m;
    EXPECT_GT(Cell(by[{3, m}], "max_line_deviation_m"), 0.15) << m;
  }
  // Every run reaches its goal.
  for (const auto& [key, row] : by)
    EXPECT_LT(Cell(row, "final_position_error_m"), 0.01) << key.first << " " << key.second;
}

TEST_F(ReproduceTest, SummaryIsWhatTheCppPathComputes) {
  ASSERT_EQ(result_.exit_code, 0) << result_.err;
  const auto rows = ReadCsv(ReadFile(dir_ / "out/summary.csv"));
  std::vector<CascadeConfig> configs;
  std::vector<ExperimentSpec> which;
  for (const ExperimentSpec& e : PaperExperiments())
    for (MetricId m : PaperMetrics()) {
      configs.push_back(PaperConfig(e, m, PlantType::kRigidBody));
      which.push_back(e);
    }
  const std::vector<CascadeRun> runs = RunAll(configs, 2);
  ASSERT_EQ(rows.size(), runs.size());
  for (size_t i = 0; i < runs.size(); ++i) {
    const RunSummary s = Summarize(which[i], runs[i]);
    const auto& row = rows[i];
    const std::string what = row.at("experiment") + " " + row.at("metric");
    EXPECT_EQ(std::stoi(row.at("experiment")), s.experiment) << what;
    EXPECT_EQ(row.at("metric"), s.metric_label) << what;
    ExpectPrinted(Cell(row, "roll_settling_s"), s.roll_settling_s, 4, what);
    ExpectPrinted(Cell(row, "max_tilt_error_deg"), s.max_tilt_error_deg, 4, what);
    ExpectPrinted(Cell(row, "max_abs_x_m"), s.max_abs_x_m, 4, what);
    ExpectPrinted(Cell(row, "max_line_deviation_m"), s.max_line_deviation_m, 4, what);
    ExpectPrinted(Cell(row, "time_to_0p1m_s"), s.time_to_0p1m_s, 4, what);
    ExpectPrinted(Cell(row, "final_position_error_m"), s.final_position_error_m, 3, what);
    ExpectPrinted(Cell(row, "final_yaw_error_deg"), s.final_yaw_error_deg, 3, what);
  }
}

TEST_F(ReproduceTest, RunJsonRecordsTheFilesAsRun) {
  ASSERT_EQ(result_.exit_code, 0) << result_.err;
  const auto j = nlohmann::json::parse(ReadFile(dir_ / "out/run.json"));
  EXPECT_EQ(j["plant"], "rigid_body");
  ASSERT_EQ(j["runs"].size(), 28u);
  const auto experiments = PaperExperiments();
  // The main 24 runs: every experiment with every metric, in that order.
  MetricParams paper;
  paper.a_yaw = 0.5;
  paper.d_yaw = DYawTerm::kSin;
  size_t i = 0;
  for (const ExperimentSpec& e : experiments)
    for (MetricId m : PaperMetrics()) {
      const auto& r = j["runs"][i++];
      EXPECT_EQ(r["experiment"], e.key);
      const DiagramSpec spec = LoadPaperDiagram(kPaperDir, e, m, paper, PlantType::kRigidBody);
      EXPECT_EQ(r["diagram"], nlohmann::json::parse(SaveDiagramJson(spec)))
          << e.key << " " << MetricLetter(m);
      EXPECT_EQ(r["diagram_file"], PaperDiagramPath(kPaperDir, e));
      EXPECT_EQ(r["steps"], 5000);
    }
}

// A run that fails says which one: the experiment file and the metric
// and plant it was switched to (28 run in parallel).
TEST(ReproduceErrorTest, AFailedRunIsNamed) {
  const fs::path dir = WorkDir();
  fs::create_directories(dir / "paper");
  for (const ExperimentSpec& e : PaperExperiments()) {
    std::string text = ReadFile(PaperDiagramPath(kPaperDir, e));
    if (e.number == 2) {
      // Adaptive, so the step budget is met during the run, not refused
      // up front as a fixed-step run's is.
      const std::string from = "\"integrator\": \"rk4\"";
      const size_t at = text.find(from);
      ASSERT_NE(at, std::string::npos);
      text.replace(at, from.size(), "\"integrator\": \"dormand_prince\", \"max_steps\": 100");
    }
    testing::WriteFile(dir / "paper" / (e.key + ".json"), text);
  }
  // With the figures on, the plot script has started before the runs and
  // waits for data: the failure must end it too, not hang.
  for (const char* plot : {"--no-plot", ""}) {
    SCOPED_TRACE(std::string("'") + plot + "'");
    const Result r = Roterr(dir, std::string("reproduce --plant rigid_body ") + plot +
                                     " --diagrams paper --out out");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_THAT(r.err, ::testing::HasSubstr("paper/exp2_yaw_step.json (metric metric_"));
    EXPECT_FALSE(fs::exists(dir / "out/figures"));
  }
  const Result r = Roterr(dir, "reproduce --plant rigid_body --no-plot --diagrams paper --out out");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, ::testing::HasSubstr("paper/exp2_yaw_step.json (metric metric_"));
  EXPECT_THAT(r.err, ::testing::HasSubstr(", plant rigid_body_quadrotor_plant): Simulator: at "
                                          "t = "));
  EXPECT_THAT(r.err, ::testing::HasSubstr(" s, the run reached max_steps (100 steps"));
  EXPECT_FALSE(fs::exists(dir / "out/run.json"));
}

TEST(ReproduceControllersTest, FliesEachControllerBesideThePapersLaw) {
  const fs::path dir = WorkDir();
  const Result r = Roterr(dir, "reproduce --plant rigid_body --jobs 2 --out out "
                               "--controllers paper,px4,lee");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = ReadCsv(ReadFile(dir / "out/controllers.csv"));
  // The paper's law with 8 metrics and two other controllers, 3 experiments.
  ASSERT_EQ(rows.size(), 30u);
  std::map<std::pair<int, std::string>, std::map<std::string, std::string>> by;
  for (const auto& row : rows)
    by[{std::stoi(row.at("experiment")),
        row.at("controller") == "paper" ? row.at("metric") : row.at("controller")}] = row;
  for (int n = 1; n <= 3; ++n) {
    // Lee's law is metric A's: every cell the same.
    auto lee = by.at({n, "lee"}), a = by.at({n, "A"});
    for (const char* k : {"roll_settling_s", "max_abs_x_m", "max_line_deviation_m",
                          "time_to_0p1m_s", "final_position_error_m"})
      EXPECT_EQ(lee.at(k), a.at(k)) << n << " " << k;
    EXPECT_NE(by.at({n, "px4"}).at("time_to_0p1m_s"), a.at("time_to_0p1m_s")) << n;
    EXPECT_TRUE(fs::exists(dir / "out/runs" / (PaperExperiments()[n - 1].key + "_px4.csv")));
  }
  EXPECT_THAT(ReadFile(dir / "out/controllers.md"), ::testing::HasSubstr("| px4 | "));
  for (const char* f : {"controllers_exp1_direction_change.png", "controllers_exp2_yaw_step.png",
                        "controllers_exp3_diagonal.png"})
    EXPECT_GT(fs::file_size(dir / "out/figures" / f), 10000u) << f;
  // The paper's own outputs are those of a run without --controllers.
  const fs::path plain = WorkDir();
  ASSERT_EQ(Roterr(plain, "reproduce --plant rigid_body --no-plot --out out").exit_code, 0);
  auto without_wall = [](std::vector<std::map<std::string, std::string>> rows) {
    for (auto& row : rows) row.erase("wall_time_s");  // the one cell that varies
    return rows;
  };
  EXPECT_EQ(without_wall(ReadCsv(ReadFile(dir / "out/summary.csv"))),
            without_wall(ReadCsv(ReadFile(plain / "out/summary.csv"))));
}

TEST(ReproduceControllersTest, BadListsAreRefusedBeforeAnyRun) {
  const fs::path dir = WorkDir();
  for (const auto& [list, message] :
       {std::pair<std::string, std::string>{
            "paper,betaflight", "--controllers: 'betaflight' is not a controller; they are: "
                                "paper, px4, mellinger, brescianini, lee"},
        {"px4,px4", "--controllers: 'px4' is listed twice"},
        {"px4,", "--controllers: '' is not a controller"}}) {
    const Result r = Roterr(dir, "reproduce --no-plot --out out --controllers '" + list + "'");
    EXPECT_EQ(r.exit_code, 2) << list;
    EXPECT_THAT(r.err, ::testing::HasSubstr(message)) << list;
    EXPECT_FALSE(fs::exists(dir / "out")) << list;
  }
}

TEST(ReproduceFiguresTest, DrawsEveryFigure) {
  const fs::path dir = WorkDir();
  const Result r = Roterr(dir, "reproduce --plant rigid_body --jobs 2 --out out");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  int png = 0, svg = 0;
  for (const auto& entry : fs::directory_iterator(dir / "out/figures")) {
    EXPECT_GT(fs::file_size(entry.path()), 10000u) << entry.path();
    png += entry.path().extension() == ".png";
    svg += entry.path().extension() == ".svg";
  }
  EXPECT_GE(png, 4);
  EXPECT_EQ(png, svg);
  for (const char* f : {"fig2_direction_change.png", "fig3_yaw_step.png", "fig4_diagonal.png"})
    EXPECT_TRUE(fs::exists(dir / "out/figures" / f)) << f;
}

// A matplotlib that cannot be imported (first on PYTHONPATH): the plot
// script, started before the runs, exits at once; reproduce still writes
// the CSVs and the summaries, then names the Debian package and exits 1.
TEST(ReproduceFiguresTest, MissingMatplotlibIsReported) {
  const fs::path dir = WorkDir();
  fs::create_directories(dir / "fake" / "matplotlib");
  testing::WriteFile(dir / "fake" / "matplotlib" / "__init__.py",
                     "raise ImportError('no matplotlib in this test')\n");
  const Result r = testing::RunRoterr(dir, "reproduce --plant rigid_body --out out", "",
                             "PYTHONPATH='" + (dir / "fake").string() + "'", dir);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, ::testing::HasSubstr("the Python package matplotlib is missing for "
                                          "/usr/bin/python3; install the Debian package "
                                          "python3-matplotlib"));
  EXPECT_TRUE(fs::exists(dir / "out/summary.md"));
  EXPECT_TRUE(fs::exists(dir / "out/runs/exp3_diagonal_E.csv"));
  EXPECT_FALSE(fs::exists(dir / "out/run.json"));
  EXPECT_TRUE(fs::exists(dir / "out/INCOMPLETE"));
}

}  // namespace
}  // namespace roterr
