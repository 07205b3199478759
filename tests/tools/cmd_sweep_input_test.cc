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

}  // namespace
}  // namespace roterr::testing
