// `roterr sweep` run as a user would: the files it writes, the same bytes on
// any number of threads, shards merged, an interrupted sweep resumed, and
// the errors of bad input.

#include <cmath>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "cli_test_support.h"
#include "roterr/framework/errors.h"
#include "roterr/tools/csv_read.h"

namespace roterr::testing {
namespace {

const std::string kSo3 = std::string(ROTERR_SOURCE_DIR) + "/diagrams/sweeps/so3_recovery.json";

// A quick slice of so3_recovery: 2 s runs, the first `limit` runs.
std::string Quick(int limit) {
  return "sweep '" + kSo3 + "' --set simulation.duration_s=2 --limit " + std::to_string(limit) +
         " --progress never";
}

TEST(SweepCliTest, WritesEveryFileAndTheSameBytesOnAnyThreadCount) {
  const fs::path dir = WorkDir();
  const Result a = RunRoterr(dir, Quick(96) + " --jobs 1 --worst 1 --out '" +
                                      (dir / "a").string() + "'");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  for (const char* f : {"sweep.csv", "sweep.json", "summary.csv", "summary.md",
                        "sweep_settling_vs_angle.png", "sweep_settling_vs_angle.svg",
                        "sweep_map.png", "sweep_map.svg", "sweep_settling_cdf.png",
                        "sweep_settling_cdf.svg"})
    EXPECT_TRUE(fs::exists(dir / "a" / f)) << f;
  EXPECT_FALSE(fs::exists(dir / "a" / "INCOMPLETE"));
  EXPECT_FALSE(fs::exists(dir / "a" / "sweep.partial.csv"));
  // One worst run per metric, with its full log.
  int worst = 0;
  for (const auto& e : fs::directory_iterator(dir / "a" / "runs")) {
    EXPECT_TRUE(fs::exists(e.path() / "log.csv")) << e.path();
    ++worst;
  }
  EXPECT_EQ(worst, 8);
  const std::string csv = ReadFile(dir / "a" / "sweep.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 97);
  EXPECT_EQ(csv.rfind("run,plant.initial_R_WB.qw,", 0), 0u);
  // summary.csv: one row per metric.
  const std::string summary = ReadFile(dir / "a" / "summary.csv");
  EXPECT_EQ(summary.rfind("metric.type,runs,converged,failure_rate", 0), 0u) << summary;
  EXPECT_EQ(std::count(summary.begin(), summary.end(), '\n'), 9);

  const Result b = RunRoterr(dir, Quick(96) + " --jobs 2 --no-plot --worst 0 --out '" +
                                      (dir / "b").string() + "'");
  ASSERT_EQ(b.exit_code, 0) << b.err;
  EXPECT_EQ(ReadFile(dir / "b" / "sweep.csv"), csv);
}

TEST(SweepCliTest, ShardsMergeIntoTheSingleProcessFile) {
  const fs::path dir = WorkDir();
  ASSERT_EQ(RunRoterr(dir, Quick(200) + " --no-plot --worst 0 --out '" + (dir / "all").string() +
                               "'").exit_code,
            0);
  std::string dirs;
  for (int k = 1; k <= 3; ++k) {
    const fs::path out = dir / ("shard" + std::to_string(k));
    const Result r = RunRoterr(dir, Quick(200) + " --shard " + std::to_string(k) + "/3 --out '" +
                                        out.string() + "'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    if (k < 3) dirs += " '" + out.string() + "'";
  }
  // A missing shard is named.
  Result m = RunRoterr(dir, "sweep merge" + dirs + " --no-plot --out '" + (dir / "m").string() + "'");
  EXPECT_EQ(m.exit_code, 2);
  EXPECT_NE(m.err.find("missing"), std::string::npos) << m.err;
  dirs += " '" + (dir / "shard3").string() + "'";
  m = RunRoterr(dir, "sweep merge" + dirs + " --no-plot --worst 0 --out '" + (dir / "m").string() + "'");
  ASSERT_EQ(m.exit_code, 0) << m.err;
  EXPECT_EQ(ReadFile(dir / "m" / "sweep.csv"), ReadFile(dir / "all" / "sweep.csv"));
  EXPECT_EQ(ReadFile(dir / "m" / "summary.csv"), ReadFile(dir / "all" / "summary.csv"));
  // Every run built afresh gives the same rows as runs from clones.
  ASSERT_EQ(RunRoterr(dir, Quick(200) + " --fresh-builds --no-plot --worst 0 --out '" +
                               (dir / "fresh").string() + "'")
                .exit_code,
            0);
  EXPECT_EQ(ReadFile(dir / "fresh" / "sweep.csv"), ReadFile(dir / "all" / "sweep.csv"));
  // The same shard twice is refused.
  m = RunRoterr(dir, "sweep merge" + dirs + " '" + (dir / "shard1").string() +
                         "' --no-plot --out '" + (dir / "m2").string() + "'");
  EXPECT_EQ(m.exit_code, 2);
}

TEST(SweepCliTest, AnInterruptedSweepResumesWithoutRepeatingRows) {
  const fs::path dir = WorkDir();
  const std::string out = (dir / "r").string();
  const std::string cmd = "'" + std::string(ROTERR_EXE) + "' " + Quick(1500) +
                          " --jobs 1 --no-plot --worst 0 --out '" + out + "'";
  // SIGTERM (a shell's background job ignores SIGINT) once the first row
  // is in the partial file, so the sweep is running with its handler in
  // place however slowly the build starts (a fixed half second was too
  // short under AddressSanitizer: the default action ended it, exit 143).
  const std::string rows = "'" + out + "/sweep.partial.csv'";
  const int status = std::system(
      ("(" + cmd + " 2> '" + (dir / "err1.txt").string() +
       "' & pid=$!; for i in $(seq 1200); do "
       "[ \"$(wc -l < " + rows + " 2>/dev/null || echo 0)\" -ge 2 ] && break; sleep 0.05; done; "
       "kill -TERM $pid; wait $pid)")
          .c_str());
  ASSERT_EQ(WEXITSTATUS(status), 130) << ReadFile(dir / "err1.txt");
  EXPECT_TRUE(fs::exists(fs::path(out) / "INCOMPLETE"));
  EXPECT_FALSE(fs::exists(fs::path(out) / "sweep.json"));
  const std::string partial = ReadFile(fs::path(out) / "sweep.partial.csv");
  const auto done = std::count(partial.begin(), partial.end(), '\n') - 1;
  EXPECT_GT(done, 0);
  EXPECT_LT(done, 1500);
  const Result r = RunRoterr(dir, Quick(1500) + " --resume --no-plot --worst 0 --out '" + out + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("resuming: " + std::to_string(done) + " of 1500"), std::string::npos)
      << r.err;
  const Result f = RunRoterr(dir, Quick(1500) + " --no-plot --worst 0 --out '" +
                                      (dir / "fresh").string() + "'");
  ASSERT_EQ(f.exit_code, 0) << f.err;
  EXPECT_EQ(ReadFile(fs::path(out) / "sweep.csv"), ReadFile(dir / "fresh" / "sweep.csv"));
  // A resume of another sweep into the folder is refused.
  fs::copy_file(dir / "fresh" / "sweep.csv", dir / "x.csv");
  const Result again = RunRoterr(dir, Quick(1500) + " --resume --out '" + out + "'");
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.err.find("complete"), std::string::npos) << again.err;
}

TEST(SweepCliTest, OnlyWritesOneRunsFullTrajectory) {
  const fs::path dir = WorkDir();
  const Result r = RunRoterr(dir, Quick(10) + " --only 7 --out '" + (dir / "o").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string log = ReadFile(dir / "o" / "run7" / "log.csv");
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 2002);  // header + 2001 samples
  EXPECT_TRUE(fs::exists(dir / "o" / "run7" / "measures.json"));
  const Result bad = RunRoterr(dir, "sweep '" + kSo3 + "' --only 80000 --out '" +
                                        (dir / "o").string() + "'");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("runs 0 to 79999"), std::string::npos) << bad.err;
}

TEST(SweepCliTest, BadInputExitsTwoNamingTheFileAndPath) {
  const fs::path dir = WorkDir();
  WriteFile(dir / "bad.json",
            "{\"format\": \"roterr-sweep\", \"version\": 1, \"base\": \"" +
                std::string(ROTERR_SOURCE_DIR) +
                "/diagrams/paper/exp3_diagonal.json\", \"axes\": [{\"path\": \"metric.type\", "
                "\"values\": [\"A\", \"Z\"]}]}");
  Result r = RunRoterr(dir, "sweep '" + (dir / "bad.json").string() + "' --out '" +
                                (dir / "o").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.json: /axes/0: value 1 (Z)"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "o"));
  r = RunRoterr(dir, "sweep '" + kSo3 + "' --shard 4/3 --out '" + (dir / "o").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--shard 4/3"), std::string::npos) << r.err;
  r = RunRoterr(dir, "sweep '" + kSo3 + "' --group-by colour --limit 8 --set simulation.duration_s=0.1 --no-plot --out '" +
                         (dir / "g").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--group-by colour"), std::string::npos) << r.err;
  r = RunRoterr(dir, "sweep '" + (dir / "missing.json").string() + "' --out '" +
                         (dir / "o").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("missing.json"), std::string::npos) << r.err;
}

TEST(ViewCliTest, AFolderWithoutRunsOrColumnsIsNamed) {
  const fs::path dir = WorkDir();
  fs::create_directories(dir / "empty");
  Result r = RunRoterr(dir, "view '" + (dir / "empty").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("empty: no runs to view"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "empty" / "view" / "index.html"));
  // A log without the attitude: the missing columns are named.
  fs::create_directories(dir / "run");
  WriteFile(dir / "run" / "log.csv", "time,position_W.x,position_W.y,position_W.z\n0,0,0,0\n");
  r = RunRoterr(dir, "view '" + (dir / "run").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("log.csv: needs the columns time, position"), std::string::npos) << r.err;
}

// The viewer and the sweep summary read CSV with one reader: an empty cell
// is no value (the viewer draws a gap; before, it read as 0), text that is
// not a number and a row of the wrong length are errors naming the file,
// line and column.
TEST(ViewCliTest, CsvCellsAreNumbersGapsOrErrors) {
  const fs::path dir = WorkDir();
  const std::string header =
      "time,position_W.x,position_W.y,position_W.z,R_WB.R00,R_WB.R10,R_WB.R20,R_WB.R01,"
      "R_WB.R11,R_WB.R21,R_WB.R02,R_WB.R12,R_WB.R22\n";
  auto view = [&](const std::string& name, const std::string& rows) {
    fs::create_directories(dir / name);
    WriteFile(dir / name / "log.csv", header + rows);
    return RunRoterr(dir, "view '" + (dir / name).string() + "'");
  };
  // The cells themselves: an empty one is NaN, a quoted one keeps its comma.
  EXPECT_TRUE(std::isnan(cli::CsvNumber("", "f")));
  EXPECT_EQ(cli::CsvNumber("-1.5e-3", "f"), -1.5e-3);
  EXPECT_THROW(cli::CsvNumber("1.5x", "f"), InputError);
  EXPECT_EQ(cli::SplitCsvLine("a,\"b,\"\"c\"\"\",,d\r\n"),
            (std::vector<std::string>{"a", "b,\"c\"", "", "d"}));
  Result r = view("gap", "0,1,2,3,1,0,0,0,1,0,0,0,1\n0.1,,2,3,1,0,0,0,1,0,0,0,1\n");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = view("text", "0,1,2,3,1,0,0,0,1,0,0,0,1\n0.1,one,2,3,1,0,0,0,1,0,0,0,1\n");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("log.csv:3, column position_W.x: 'one' is not a number"), std::string::npos)
      << r.err;
  r = view("short", "0,1,2,3,1,0,0,0,1,0,0,0,1\n0.1,1,2\n");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("log.csv:3: 3 cells; the header has 13"), std::string::npos) << r.err;
}

TEST(SweepCliTest, ShippedSweepsLoad) {
  const fs::path dir = WorkDir();
  for (const char* name : {"so3_recovery", "yaw_step", "gains"}) {
    const Result r = RunRoterr(
        dir, "sweep '" + std::string(ROTERR_SOURCE_DIR) + "/diagrams/sweeps/" + name +
                 ".json' --limit 8 --set simulation.duration_s=0.5 --no-plot --worst 0 --out '" +
                 (dir / name).string() + "'");
    EXPECT_EQ(r.exit_code, 0) << name << ": " << r.err;
  }
}

}  // namespace
}  // namespace roterr::testing
