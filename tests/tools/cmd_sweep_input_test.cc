// `roterr sweep` against hostile input, one test per class of bad input:
// every case exits 2 (bad input) with a message that names what is wrong,
// before any run, and writes nothing it should not.

#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cli_test_support.h"

namespace roterr::testing {
namespace {

using ::testing::HasSubstr;

const std::string kSo3 = std::string(ROTERR_SOURCE_DIR) + "/diagrams/sweeps/so3_recovery.json";

std::string Sweep(const fs::path& dir, const std::string& args) {
  return "sweep '" + kSo3 + "' --progress never --no-plot --out '" + (dir / "o").string() +
         "' " + args;
}

// Whole-number options take whole numbers in their range, or exit 2: none
// silently means something else (before: --only -1 and --limit 0 ran every
// run, --worst -1 was accepted, a 20-digit --only became 2^63 - 1).
TEST(SweepInputTest, CountOptionsAreWholeNumbersInTheirRange) {
  const fs::path dir = WorkDir();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--only -1", "--only: -1 is out of range; give a whole number >= 0"},
      {"--only 99999999999999999999", "--only: 99999999999999999999 is out of range"},
      {"--only 1.5", "--only: '1.5' is not a whole number"},
      {"--only 80000", "--only 80000: the sweep has runs 0 to 79999"},
      {"--limit 0", "--limit: 0 is out of range; give a whole number >= 1"},
      {"--limit -5", "--limit: -5 is out of range"},
      {"--worst -1", "--worst: -1 is out of range; give a whole number from 0 to 1000"},
      {"--jobs 100000", "--jobs: 100000 is out of range; give a whole number from 0 to 1024"},
      {"--jobs two", "--jobs: 'two' is not a whole number"},
      {"--shard +1/2", "--shard +1/2: K: '+1' is not a whole number"},
      {"--shard 1/0", "--shard 1/0: N: 0 is out of range"},
  };
  for (const auto& [args, message] : cases) {
    const Result r = RunRoterr(dir, Sweep(dir, args));
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    EXPECT_THAT(r.err, HasSubstr(message)) << args;
    EXPECT_FALSE(fs::exists(dir / "o")) << args;
  }
  const Result r = RunRoterr(dir, "sweep merge a b --out x --worst -2");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("--worst: -2 is out of range"));
  const Result p = RunRoterr(dir, "reproduce --jobs 5000 --out x");
  EXPECT_EQ(p.exit_code, 2) << p.err;
  EXPECT_THAT(p.err, HasSubstr("--jobs: 5000 is out of range"));
}

// More threads than runs start no more threads than runs, and sweep.json
// records the threads that ran (before: the asked-for count; 100000 aborted
// with "terminate called without an active exception").
TEST(SweepInputTest, SweepJsonRecordsTheThreadsThatRan) {
  const fs::path dir = WorkDir();
  const Result r = RunRoterr(dir, Sweep(dir, "--limit 3 --jobs 1000 --worst 0"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(ReadFile(dir / "o" / "sweep.json"), HasSubstr("\"threads_per_process\": 3,"));
  EXPECT_THAT(r.err, HasSubstr("x 3 thread(s)"));
}

// A quick two-shard sweep of so3_recovery into dir/s1 and dir/s2.
void TwoShards(const fs::path& dir) {
  for (int k = 1; k <= 2; ++k) {
    const Result r = RunRoterr(
        dir, "sweep '" + kSo3 + "' --set simulation.duration_s=0.2 --limit 16 --shard " +
                 std::to_string(k) + "/2 --progress never --no-plot --worst 0 --out '" +
                 (dir / ("s" + std::to_string(k))).string() + "'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
}

void Replace(const fs::path& file, const std::string& from, const std::string& to) {
  std::string text = ReadFile(file);
  const size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from << " not in " << file;
  text.replace(at, from.size(), to);
  WriteFile(file, text);
}

std::string Merge(const fs::path& dir) {
  return "sweep merge '" + (dir / "s1").string() + "' '" + (dir / "s2").string() +
         "' --no-plot --worst 0 --out '" + (dir / "m").string() + "'";
}

// A shard's rows must be rows this sweep could have written: each row's
// axis values re-derived from the sweep file, its measures finite or empty
// (before: edited axis values and NaN measures were merged).
TEST(SweepInputTest, MergeRefusesRowsTheSweepCouldNotHaveWritten) {
  const fs::path dir = WorkDir();
  TwoShards(dir);
  ASSERT_EQ(RunRoterr(dir, Merge(dir)).exit_code, 0);
  const std::string good = ReadFile(dir / "s1" / "sweep.csv");
  // An edited axis value: run 0's metric.
  Replace(dir / "s1" / "sweep.csv", ",A,", ",B,");
  Result r = RunRoterr(dir, Merge(dir));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("sweep.csv:2: run 0: metric.type is 'B', but the sweep file "
                               "gives run 0 'A'"));
  // A measure written as nan (the sweep writes an empty cell).
  WriteFile(dir / "s1" / "sweep.csv", good);
  std::string text = good;
  const size_t row = text.find('\n') + 1;
  const size_t last = text.find('\n', row);
  const size_t cut = text.rfind(',', last);
  text.replace(cut + 1, last - cut - 1, "nan");
  WriteFile(dir / "s1" / "sweep.csv", text);
  r = RunRoterr(dir, Merge(dir));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("initial_yaw_error_deg is 'nan', not a finite number"));
  // A row beyond the sweep.
  WriteFile(dir / "s1" / "sweep.csv", good + "99" + good.substr(row + 1, last - row));
  r = RunRoterr(dir, Merge(dir));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("run 99 is beyond the sweep (runs 0 to 15)"));
  // A sweep.json without its shard key.
  WriteFile(dir / "s1" / "sweep.csv", good);
  Replace(dir / "s1" / "sweep.json", "\"shard\"", "\"shard_\"");
  r = RunRoterr(dir, Merge(dir));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("sweep.json: no \"shard\""));
}

// --resume takes only rows the sweep could have written (before: a row past
// the last run made the final file one row too long, and edited values
// were kept).
TEST(SweepInputTest, ResumeRefusesRowsTheSweepCouldNotHaveWritten) {
  const fs::path dir = WorkDir();
  const fs::path out = dir / "o";
  const std::string args = "sweep '" + kSo3 +
                           "' --set simulation.duration_s=0.2 --limit 8 --progress never "
                           "--no-plot --worst 0 --out '" + out.string() + "'";
  ASSERT_EQ(RunRoterr(dir, args).exit_code, 0);
  const std::string csv = ReadFile(out / "sweep.csv");
  std::vector<std::string> lines;
  for (size_t at = 0; at < csv.size();) {
    const size_t nl = csv.find('\n', at);
    lines.push_back(csv.substr(at, nl - at + 1));
    at = nl + 1;
  }
  ASSERT_EQ(lines.size(), 9u);
  // What an interrupted run of the same command leaves: its id, the rows
  // done so far, no sweep.json.
  const std::string json = ReadFile(out / "sweep.json");
  const size_t id_at = json.find("\"sweep_id\": \"") + 13;
  WriteFile(out / "sweep.id", json.substr(id_at, 16) + " 8 \n");
  fs::remove(out / "sweep.json");
  fs::remove(out / "sweep.csv");
  std::string beyond = lines[3];
  beyond.replace(0, 1, "8");
  WriteFile(out / "sweep.partial.csv", lines[0] + lines[1] + lines[2] + beyond);
  Result r = RunRoterr(dir, args + " --resume");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("sweep.partial.csv:4: run 8 is beyond the sweep (runs 0 to 7)"));
  std::string edited = lines[2];
  edited.replace(edited.find(",B,"), 3, ",C,");
  WriteFile(out / "sweep.partial.csv", lines[0] + lines[1] + edited);
  r = RunRoterr(dir, args + " --resume");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("run 1: metric.type is 'C', but the sweep file gives run 1 'B'"));
  // The untouched rows resume to the same table as the whole run.
  WriteFile(out / "sweep.partial.csv", lines[0] + lines[1] + lines[2]);
  r = RunRoterr(dir, args + " --resume");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(ReadFile(out / "sweep.csv"), csv);
}

// Reads stop at their limit: an endless stream where the base diagram is,
// and a product of huge axes refused from the sizes as written, at once.
TEST(SweepInputTest, EndlessFilesAndHugeAxesAreRefusedEarly) {
  const fs::path dir = WorkDir();
  WriteFile(dir / "zero.json",
            "{\"format\":\"roterr-sweep\",\"version\":1,\"base\":\"/dev/zero\","
            "\"axes\":[{\"path\":\"metric.type\",\"values\":[\"A\"]}]}");
  Result r = RunRoterr(dir, "sweep '" + (dir / "zero.json").string() + "' --out '" +
                                (dir / "o").string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("/base: cannot read the base diagram '/dev/zero': has more than 16777216 bytes"));
  std::string axes;
  for (const char* p : {"metric.kp", "metric.kd", "plant.mass_kg"})
    axes += std::string(axes.empty() ? "" : ",") + "{\"path\":\"" + p +
            "\",\"uniform\":{\"count\":10000000,\"low\":1,\"high\":2,\"seed\":1}}";
  WriteFile(dir / "huge.json", "{\"format\":\"roterr-sweep\",\"version\":1,\"base\":\"" +
                                   std::string(ROTERR_SOURCE_DIR) +
                                   "/diagrams/paper/exp3_diagonal.json\",\"axes\":[" + axes + "]}");
  r = RunRoterr(dir, "sweep '" + (dir / "huge.json").string() + "' --out '" +
                         (dir / "o").string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("/axes: the product of the axes has 1e+21 runs; at most 100000000"));
  // A shard whose sweep.csv is an endless stream.
  TwoShards(dir);
  fs::remove(dir / "s1" / "sweep.csv");
  fs::create_symlink("/dev/zero", dir / "s1" / "sweep.csv");
  r = RunRoterr(dir, Merge(dir));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("a line longer than 1 MiB"));
}

// A sweep's runs are held to the limits `roterr run` checks up front
// (before: a 1e300 s duration ran, and sweep.json said steps_per_s
// -1.98e+18).
TEST(SweepInputTest, RunsBeyondTheRunLimitsAreRefusedBeforeRunning) {
  const fs::path dir = WorkDir();
  Result r = RunRoterr(dir, Sweep(dir, "--limit 2 --set simulation.duration_s=1e300"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("run 0: "));
  EXPECT_THAT(r.err, HasSubstr("= 1e+303 steps; a run may take at most 1e+08"));
  r = RunRoterr(dir, Sweep(dir, "--limit 2 --set simulation.max_steps=100"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("= 5000 steps, more than max_steps (100)"));
  EXPECT_FALSE(fs::exists(dir / "o" / "sweep.json"));
  r = RunRoterr(dir, "example --t-end 1e5 --out '" + (dir / "ex").string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("more than the simulator's max_steps (10000000); give --t-end at "
                               "most 10000"));
  EXPECT_FALSE(fs::exists(dir / "ex"));
}

// What fails after the runs (here the figures: a matplotlib that cannot
// be imported) keeps the runs: --resume then finishes the folder without
// running them again (before: the partial rows were already gone, and
// --resume said there was nothing to resume).
TEST(SweepInputTest, AFailureAfterTheRunsKeepsThemForResume) {
  const fs::path dir = WorkDir();
  fs::create_directories(dir / "fake" / "matplotlib");
  WriteFile(dir / "fake" / "matplotlib" / "__init__.py", "raise ImportError('not here')\n");
  const std::string args = "sweep '" + kSo3 +
                           "' --set simulation.duration_s=0.2 --limit 8 --worst 1 "
                           "--progress never --out '" + (dir / "o").string() + "'";
  Result r = RunRoterr(dir, args, "", "PYTHONPATH='" + (dir / "fake").string() + "'");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("cannot draw the figures"));
  EXPECT_TRUE(fs::exists(dir / "o" / "INCOMPLETE"));
  EXPECT_TRUE(fs::exists(dir / "o" / "sweep.partial.csv"));
  r = RunRoterr(dir, args + " --resume");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("resuming: 8 of 8 runs done, 0 to go"));
  EXPECT_TRUE(fs::exists(dir / "o" / "sweep.json"));
  EXPECT_FALSE(fs::exists(dir / "o" / "sweep.partial.csv"));
  EXPECT_FALSE(fs::exists(dir / "o" / "INCOMPLETE"));
  // Another sweep into the folder, without worst runs or figures, leaves
  // none of the first one's.
  r = RunRoterr(dir, Sweep(dir, "--limit 4 --worst 0 --set simulation.duration_s=0.2"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(dir / "o" / "runs"));
  EXPECT_FALSE(fs::exists(dir / "o" / "sweep_map.png"));
}

// Control characters from the input never reach the terminal raw: every
// message escapes them (before: --set metric.type=$'\e[2J' cleared the
// terminal, a NUL cut a message short); names that head a file's columns
// refuse them, and two axes may not share a column name.
TEST(SweepInputTest, ControlCharactersAreEscapedInMessagesAndRefusedInNames) {
  const fs::path dir = WorkDir();
  Result r = RunRoterr(dir, Sweep(dir, "--limit 1 --set \"metric.type=$(printf '\\033[2J\\007')\""));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err.find('\x1b'), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\a'), std::string::npos) << r.err;
  EXPECT_THAT(r.err, HasSubstr("metric.type=\\x1B[2J\\x07"));
  // A NUL inside a JSON string: the message goes on after it.
  WriteFile(dir / "nul.json",
            "{\"format\": \"roterr-diagram\", \"version\": 1, \"blocks\": [{\"name\": \"a\", "
            "\"type\": \"con\\u0000stant\"}], \"connections\": []}");
  r = RunRoterr(dir, "validate '" + (dir / "nul.json").string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("con\\x00stant"));
  auto sweep_with_axes = [&](const std::string& axes) {
    WriteFile(dir / "axes.json", "{\"format\":\"roterr-sweep\",\"version\":1,\"base\":\"" +
                                     std::string(ROTERR_SOURCE_DIR) +
                                     "/diagrams/paper/exp3_diagonal.json\",\"axes\":[" + axes +
                                     "]}");
    return RunRoterr(dir, "sweep '" + (dir / "axes.json").string() + "' --out '" +
                              (dir / "o").string() + "'");
  };
  r = sweep_with_axes(R"({"path": "metric.type", "values": ["A"], "name": "m\u001b[2J"})");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("/axes/0/name: 'm\\x1B[2J' holds the control character \\x1B"));
  r = sweep_with_axes(R"({"path": "metric.type", "values": ["A"], "name": "k"},
                         {"path": "metric.kp", "values": [1], "name": "k"})");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("/axes/1/name: 'k' is already a column of /axes/0"));
}

// Small ones: a scale that overflows names its factors (before: "got
// [null,null,null]"); a motor lag RK4 cannot integrate is named at its
// parameter before running (before: the run blew up and the finite-value
// check blamed thrust_hold).
TEST(SweepInputTest, OverflowsAndUnstableLagsAreNamedAtTheirSetting) {
  const fs::path dir = WorkDir();
  WriteFile(dir / "scale.json",
            "{\"format\":\"roterr-sweep\",\"version\":1,\"base\":\"" +
                std::string(ROTERR_SOURCE_DIR) +
                "/diagrams/paper/exp3_diagonal.json\",\"axes\":[{\"path\":"
                "\"position_controller.kp_per_s2\",\"scale\":[1,1e308]}]}");
  Result r = RunRoterr(dir, "sweep '" + (dir / "scale.json").string() + "' --out '" +
                                (dir / "o").string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("scale 1e+308 times the base value"));
  EXPECT_THAT(r.err, HasSubstr("is not a finite number"));
  r = RunRoterr(dir, "validate '" + std::string(ROTERR_SOURCE_DIR) +
                         "/diagrams/paper/exp3_diagonal.json' --set vehicle.motor_time_constant_s=1e-9");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("--set vehicle.motor_time_constant_s=1e-9"));
  EXPECT_THAT(r.err, HasSubstr("motor_time_constant_s (1e-09 s) is below step_s / 2.78"));
  EXPECT_THAT(r.err, ::testing::Not(HasSubstr("thrust_hold")));
  r = RunRoterr(dir, Sweep(dir, "--limit 2 --set vehicle.motor_time_constant_s=1e-9"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("is below step_s / 2.78"));
}

}  // namespace
}  // namespace roterr::testing
