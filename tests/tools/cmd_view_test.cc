// `roterr view` run as a user would, on folders and logs that are wrong in
// every way the command reads them: each is exit 2 with a message naming
// the file, line, column and value, and leaves no half-written page.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "cli_test_support.h"

namespace roterr::testing {
namespace {

const std::string kHeader =
    "time,position_W.x,position_W.y,position_W.z,R_WB.R00,R_WB.R10,R_WB.R20,R_WB.R01,"
    "R_WB.R11,R_WB.R21,R_WB.R02,R_WB.R12,R_WB.R22,thrust_N\n";

// A row of kHeader's log at time t: at (t, 0, 1), level, hovering.
std::string Row(const std::string& t, const std::string& y = "0",
                const std::string& thrust = "9.8") {
  return t + ",0," + y + ",1,1,0,0,0,1,0,0,0,1," + thrust + "\n";
}

std::string GoodRows() { return Row("0") + Row("0.1") + Row("0.2") + Row("0.3"); }

bool Has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// `roterr view` of a `roterr run`-like folder NAME holding log.csv.
Result ViewLog(const fs::path& dir, const std::string& name, const std::string& log,
               const std::string& options = "") {
  fs::create_directories(dir / name);
  WriteFile(dir / name / "log.csv", log);
  return RunRoterr(dir, "view '" + (dir / name).string() + "' " + options);
}

// Every line of `text` that is not empty.
int Lines(const std::string& text) {
  int n = 0;
  for (size_t i = 0; i < text.size(); ++i) n += text[i] == '\n';
  return n + (!text.empty() && text.back() != '\n');
}

TEST(ViewCliTest, EveryBadRowOfALogIsNamed) {
  const fs::path dir = WorkDir();
  struct Case {
    const char* name;
    std::string log, message;
  };
  const std::vector<Case> cases = {
      {"short", kHeader + Row("0") + "0.1,1,2\n", "log.csv:3: 3 cells; the header has 14"},
      {"extra", kHeader + Row("0") + "0.1,0,0,1,1,0,0,0,1,0,0,0,1,9.8,7\n",
       "log.csv:3: 15 cells; the header has 14"},
      {"text", kHeader + Row("0") + Row("0.1", "one"),
       "log.csv:3, column position_W.y: 'one' is not a number"},
      {"header_only", kHeader, "log.csv: a header and no samples"},
      {"empty", "", "log.csv:1: no header"},
      {"duplicate", "time,time\n0,0\n", "log.csv:1: column 'time' appears twice (columns 1 and 2)"},
      {"nan_time", kHeader + Row("0") + Row("nan"),
       "log.csv:3, column time: 'nan' (every sample needs a finite time)"},
      {"no_time", kHeader + Row("0") + Row(""),
       "log.csv:3, column time: an empty cell (every sample needs a finite time)"},
      {"inf_time", kHeader + Row("0") + Row("1e400"),
       "log.csv:3, column time: '1e400' (every sample needs a finite time)"},
      {"backwards", kHeader + Row("0") + Row("0.2") + Row("0.1"),
       "log.csv:4, column time: '0.1' is not after the line before's '0.2' (times must increase)"},
      {"repeated", kHeader + Row("0") + Row("0"), "log.csv:3, column time: '0' is not after"},
      {"negative", kHeader + Row("-1") + Row("0"), "log.csv:2, column time: '-1' is before 0"},
      {"not_rotation", kHeader + "0,0,0,1,2,0,0,0,1,0,0,0,1,9.8\n",
       "log.csv:2, column R_WB.R00: R_WB is not a rotation"},
      {"first_nan", kHeader + Row("0", "nan") + Row("0.1"),
       "log.csv:2, column position_W.y: 'nan': the run has no sample with a finite position"},
      {"cut_header", "time,position_W.x,position_W.y,R_WB.R00\n0,0,0,1\n",
       "log.csv:1: column position_W.x is to be followed by position_W.z (column 4), found "
       "'R_WB.R00'"},
  };
  for (const Case& c : cases) {
    const Result r = ViewLog(dir, c.name, c.log);
    EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.err;
    EXPECT_TRUE(Has(r.err, c.message)) << c.name << ": " << r.err;
    EXPECT_TRUE(Has(r.err, (dir / c.name / "log.csv").string())) << c.name << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir / c.name / "view")) << c.name;
  }
  // A quaternion log: a zero quaternion is no attitude.
  const Result r = ViewLog(dir, "zero_q", "time,x_m,y_m,z_m,qw,qx,qy,qz\n0,0,0,0,0,0,0,0\n");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(Has(r.err, "log.csv:2, column qw: the quaternion is zero")) << r.err;
}

// A run that diverged with simulation.check_finite off logs NaN or
// infinity (or a user's file holds 1e400): the page shows the run up to
// its last finite position and attitude and the command says so in one
// line; a non-finite plotted signal is a gap, said nothing about.
TEST(ViewCliTest, ANonFiniteTailIsCutOffWithOneLine) {
  const fs::path dir = WorkDir();
  for (const char* value : {"nan", "inf", "-inf", "1e400", "1e39"}) {
    const std::string name = std::string("tail_") + (value[0] == '-' ? "minus" : value);
    const Result r = ViewLog(dir, name, kHeader + GoodRows() + Row("0.4", value) + Row("0.5"));
    ASSERT_EQ(r.exit_code, 0) << value << ": " << r.err;
    EXPECT_TRUE(Has(r.err, "log.csv:6, column position_W.y: '" + std::string(value) + "': "))
        << r.err;
    EXPECT_TRUE(Has(r.err, "the page shows the run up to t = 0.3 s")) << r.err;
    EXPECT_TRUE(Has(r.err, "2 later samples left out")) << r.err;
    EXPECT_EQ(Lines(r.err), 2) << r.err;  // the warning and "wrote ..."
  }
  const Result r = ViewLog(dir, "gap", kHeader + Row("0") + Row("0.1", "0", "nan") + Row("0.2"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Lines(r.err), 1) << r.err;
}

TEST(ViewCliTest, BadRunJsonIsNamed) {
  const fs::path dir = WorkDir();
  struct Case {
    const char* name;
    std::string json, message;
  };
  const std::vector<Case> cases = {
      {"syntax", "{\"runs\": [\n  {\"csv\": }\n]}",
       "run.json: not valid JSON: at line 2, column 11"},
      {"empty", "", "run.json: not valid JSON"},
      {"array", "[1, 2]", "run.json: not a JSON object"},
      {"runs_object", "{\"runs\": {}}", "run.json: /runs: not an array"},
      {"no_csv", "{\"runs\": [{\"experiment\": \"e\"}]}", "run.json: /runs/0/csv: missing"},
      {"csv_number", "{\"runs\": [{\"csv\": 3, \"experiment\": \"e\"}]}",
       "run.json: /runs/0/csv: 3 is not a name"},
      {"csv_outside", "{\"runs\": [{\"csv\": \"../x.csv\", \"experiment\": \"e\"}]}",
       "run.json: /runs/0/csv: '../x.csv' is not a path inside"},
      {"csv_missing", "{\"runs\": [{\"csv\": \"runs/none.csv\", \"experiment\": \"e\"}]}",
       "runs/none.csv: cannot read"},
      {"goal",
       "{\"diagram\": {\"blocks\": [{\"type\": \"setpoint_reference\", "
       "\"params\": {\"p_W\": [0, \"a\", 0]}}]}}",
       "run.json: /diagram/blocks/0/params/p_W/1: \"a\" is not a finite number"},
      {"goal_size",
       "{\"diagram\": {\"blocks\": [{\"type\": \"setpoint_reference\", "
       "\"params\": {\"p_W\": [0, 0]}}]}}",
       "run.json: /diagram/blocks/0/params/p_W: [0,0] is not 3 numbers"},
      {"blocks", "{\"diagram\": {\"blocks\": 1}}", "run.json: /diagram/blocks: not an array"},
  };
  for (const Case& c : cases) {
    fs::create_directories(dir / c.name);
    WriteFile(dir / c.name / "run.json", c.json);
    const Result r = ViewLog(dir, c.name, kHeader + GoodRows());
    EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.err;
    EXPECT_TRUE(Has(r.err, c.message)) << c.name << ": " << r.err;
    EXPECT_TRUE(Has(r.err, (dir / c.name).string())) << c.name << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir / c.name / "view")) << c.name;
  }
}

TEST(ViewCliTest, BadFoldersAreNamed) {
  const fs::path dir = WorkDir();
  Result r = RunRoterr(dir, "view '" + (dir / "none").string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(Has(r.err, "none: no such folder")) << r.err;
  WriteFile(dir / "file", "x");
  r = RunRoterr(dir, "view '" + (dir / "file").string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(Has(r.err, "file: not a folder")) << r.err;
  // view/ is where the page goes: a file there is the user's to move.
  fs::create_directories(dir / "viewfile");
  WriteFile(dir / "viewfile" / "view", "mine");
  r = ViewLog(dir, "viewfile", kHeader + GoodRows());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(Has(r.err, "viewfile/view: exists and is not a folder")) << r.err;
  EXPECT_EQ(ReadFile(dir / "viewfile" / "view"), "mine");
  // A folder whose command was interrupted.
  fs::create_directories(dir / "cut");
  WriteFile(dir / "cut" / "INCOMPLETE", "roterr run x.json\n");
  r = ViewLog(dir, "cut", kHeader + GoodRows());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(Has(r.err, "cut: holds INCOMPLETE (roterr run x.json)")) << r.err;
  // A run's CSV that is a folder.
  fs::create_directories(dir / "csvdir" / "runs" / "exp_A.csv");
  r = RunRoterr(dir, "view '" + (dir / "csvdir").string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(Has(r.err, "exp_A.csv: a folder, not a CSV file")) << r.err;
}

// The page is written whole or not at all: a bad run after good ones
// leaves no view/ folder, and an earlier page stays as it was.
TEST(ViewCliTest, AFailureLeavesNoHalfWrittenPage) {
  const fs::path dir = WorkDir();
  const fs::path folder = dir / "repro";
  fs::create_directories(folder / "runs");
  WriteFile(folder / "runs" / "exp_A.csv", kHeader + GoodRows());
  WriteFile(folder / "runs" / "exp_B.csv", kHeader + Row("0") + Row("x"));
  Result r = RunRoterr(dir, "view '" + folder.string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(Has(r.err, "exp_B.csv:3, column time: 'x' is not a number")) << r.err;
  EXPECT_FALSE(fs::exists(folder / "view"));
  // Fixed, the page is written; broken again, the old page stays whole.
  WriteFile(folder / "runs" / "exp_B.csv", kHeader + GoodRows());
  r = RunRoterr(dir, "view '" + folder.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string data = ReadFile(folder / "view" / "data.js");
  WriteFile(folder / "view" / "mine.txt", "stale");
  WriteFile(folder / "runs" / "exp_B.csv", kHeader + Row("0") + Row("x"));
  EXPECT_EQ(RunRoterr(dir, "view '" + folder.string() + "'").exit_code, 2);
  EXPECT_EQ(ReadFile(folder / "view" / "data.js"), data);
  EXPECT_TRUE(fs::exists(folder / "view" / "index.html"));
  // A new page replaces the folder whole; no temporary folder is left.
  WriteFile(folder / "runs" / "exp_B.csv", kHeader + GoodRows() + Row("0.4"));
  ASSERT_EQ(RunRoterr(dir, "view '" + folder.string() + "'").exit_code, 0);
  EXPECT_NE(ReadFile(folder / "view" / "data.js"), data);
  EXPECT_FALSE(fs::exists(folder / "view" / "mine.txt"));
  for (const auto& e : fs::directory_iterator(folder))
    EXPECT_EQ(e.path().filename().string().find(".view"), std::string::npos) << e.path();
}

// A `roterr run` folder's one run is named by its diagram: the file's
// name as the experiment, its metric's letter (and the figures' colour)
// as the run, not "run" and "run".
TEST(ViewCliTest, ARunIsLabelledByItsMetric) {
  const fs::path dir = WorkDir();
  const std::string diagram = std::string(ROTERR_SOURCE_DIR) + "/diagrams/paper/exp2_yaw_step.json";
  Result r = Roterr(dir, "run '" + diagram + "' --out out --t-end 0.2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = Roterr(dir, "view out");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string data = ReadFile(dir / "out" / "view" / "data.js");
  EXPECT_TRUE(Has(data,
                  "\"experiment\":\"exp2_yaw_step\",\"label\":\"E\",\"file\":\"log.csv\","
                  "\"color\":\"#ff7f0e\""))
      << data.substr(0, 300);
  // Another metric by --set: its letter.
  r = Roterr(dir, "run '" + diagram + "' --out out2 --t-end 0.2 --set metric.type=A");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(Roterr(dir, "view out2").exit_code, 0);
  EXPECT_TRUE(Has(ReadFile(dir / "out2" / "view" / "data.js"), "\"label\":\"A\""));
}

TEST(ViewCliTest, RateMustBeAFiniteRate) {
  const fs::path dir = WorkDir();
  for (const char* rate : {"nan", "NaN", "inf", "-inf", "1e400", "0", "-5", "0.5", "1001", "x"}) {
    const Result r = ViewLog(dir, "log", kHeader + GoodRows(), std::string("--rate ") + rate);
    EXPECT_EQ(r.exit_code, 2) << rate << ": " << r.err;
    EXPECT_TRUE(Has(r.err, "--rate")) << rate << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir / "log" / "view")) << rate;
  }
  EXPECT_EQ(ViewLog(dir, "log", kHeader + GoodRows(), "--rate 1000").exit_code, 0);
}

// --open where nothing can open the page: one line, naming the page and
// why; the page is written and the command succeeds.
TEST(ViewCliTest, OpenWithoutADisplayIsOneLine) {
  const fs::path dir = WorkDir();
  fs::create_directories(dir / "log");
  WriteFile(dir / "log" / "log.csv", kHeader + GoodRows());
  const std::string view = "view '" + (dir / "log").string() + "' --open";
  const std::string page = (dir / "log" / "view" / "index.html").string();
  Result r = RunRoterr(dir, view, "", "env -u DISPLAY -u WAYLAND_DISPLAY");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_TRUE(Has(r.err, "wrote " + page + "; --open could not open it (no display")) << r.err;
  EXPECT_TRUE(fs::exists(page));
  // A display, but xdg-open fails: its first line is quoted, nothing else.
  fs::create_directories(dir / "bin");
  WriteFile(dir / "bin" / "xdg-open",
            "#!/bin/sh\necho 'xdg-open: no method available for opening it' >&2\n"
            "echo 'more noise' >&2\nexit 3\n");
  fs::permissions(dir / "bin" / "xdg-open", fs::perms::owner_all);
  r = RunRoterr(
      dir, view, "",
      "env -u WAYLAND_DISPLAY DISPLAY=:99 PATH='" + (dir / "bin").string() + ":/usr/bin:/bin'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_TRUE(Has(r.err, "could not open it (" + (dir / "bin" / "xdg-open").string() +
                             " exited with 3: xdg-open: no method available for opening it)"))
      << r.err;
  // No xdg-open at all.
  r = RunRoterr(dir, view, "", "env -u WAYLAND_DISPLAY DISPLAY=:99 PATH=/nonexistent");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_TRUE(Has(r.err, "xdg-open is not on PATH")) << r.err;
}

}  // namespace
}  // namespace roterr::testing
