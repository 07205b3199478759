// Runs the `roterr metrics eval` and `roterr metrics curve` commands as a
// user would, and checks their output files, stdout, stderr and exit codes.

#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cli_test_support.h"

namespace {

namespace fs = std::filesystem;
using roterr::testing::ReadFile;
using roterr::testing::Result;
using roterr::testing::RunRoterr;
using roterr::testing::WorkDir;
using roterr::testing::WriteFile;
using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;
const double kSqrt2 = std::sqrt(2.0);

const char* const kHeader =
    "A_x,A_y,A_z,B_x,B_y,B_z,C_x,C_y,C_z,D_x,D_y,D_z,E_x,E_y,E_z,F_x,F_y,F_z,"
    "G_x,G_y,G_z,ZYX_x,ZYX_y,ZYX_z";

// Exact rotations, row-major: identity, 90 deg about x, 90 deg about z, and
// Rz(90) Rx(90).
const char* const kI = "1,0,0, 0,1,0, 0,0,1";
const char* const kRx90 = "1,0,0, 0,0,-1, 0,1,0";
const char* const kRz90 = "0,-1,0, 1,0,0, 0,0,1";
const char* const kRz90Rx90 = "0,0,1, 1,0,0, 0,1,0";


std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  for (std::string f; std::getline(in, f, ',');) out.push_back(f);
  return out;
}

std::vector<double> Numbers(const std::string& line) {
  std::vector<double> v;
  for (const auto& f : Split(line)) v.push_back(std::stod(f));
  return v;
}

// e_R of all metrics for a rotation about one body axis: every metric's
// three components, with `value` of metric L on `axis`.
std::vector<double> AlongAxis(int axis, const std::vector<double>& per_metric) {
  std::vector<double> row;
  for (double value : per_metric)
    for (int k = 0; k < 3; ++k) row.push_back(k == axis ? value : 0.0);
  return row;
}

void ExpectRowNear(const std::string& line, const std::vector<double>& want,
                   double tol) {
  const std::vector<double> got = Numbers(line);
  ASSERT_EQ(got.size(), want.size()) << line;
  const std::vector<std::string> names = Split(kHeader);
  for (std::size_t i = 0; i < want.size(); ++i)
    EXPECT_NEAR(got[i], want[i], tol) << names[i] << " in row: " << line;
}

// A (sin), B (2 sin half), C (angle), D (sin, d_yaw = sin), E (2 sin half),
// F (a_yaw = 0.5), G (angle), ZYX (angle) for a 90 deg error.
const std::vector<double> kRoll90 = {1,      kSqrt2,  kPi / 2, 1,
                                     kSqrt2, kPi / 2, kPi / 2, kPi / 2};
const std::vector<double> kYaw90 = {1,      kSqrt2,  kPi / 2, 1,
                                    kSqrt2, kPi / 4, kPi / 2, kPi / 2};

TEST(MetricsEvalTest, GoldenRowsFromAFile) {
  const fs::path dir = WorkDir();
  std::string input;
  input += std::string(kI) + "," + kI + "\n";                 // line 1
  input += "\n   \n";                                         // lines 2, 3
  input += std::string("  ") + kRx90 + " , " + kI + " \r\n";  // line 4
  input += std::string(kRz90) + "," + kI + "\n";              // line 5
  input += std::string(kRz90Rx90) + "," + kRz90 + "\n";       // line 6
  WriteFile(dir / "pairs.csv", input);
  const Result r = RunRoterr(
      dir, "metrics eval --input '" + (dir / "pairs.csv").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const auto lines = Lines(r.out);
  ASSERT_EQ(lines.size(), 5u) << r.out;  // header + 4 rows, blanks skipped
  EXPECT_EQ(lines[0], kHeader);
  // Identity pair: exactly zero everywhere, written as "0" (no "-0").
  EXPECT_EQ(lines[1], "0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0");
  // The tolerance needs the 17 significant digits of the output.
  ExpectRowNear(lines[2], AlongAxis(0, kRoll90), 1e-15);
  ExpectRowNear(lines[3], AlongAxis(2, kYaw90), 1e-15);
  // R_des yawed by 90 deg, R rolled 90 deg about its own x beyond that:
  // R_e = R_des^T R = Rx(90), +x in the body frame (not the world's y).
  ExpectRowNear(lines[4], AlongAxis(0, kRoll90), 1e-15);
}

TEST(MetricsEvalTest, StdinAndOptions) {
  const fs::path dir = WorkDir();
  const std::string yaw90 = std::string(kRz90) + "," + kI + "\n";
  std::vector<double> want = kYaw90;
  want[3] = 0.0;      // D with d_yaw = none: exactly eq. (17), no yaw term
  want[5] = kPi / 2;  // F with a_yaw = 1 is C
  for (const std::string input_arg : {"", "--input - "}) {
    SCOPED_TRACE(input_arg);
    const Result r = RunRoterr(
        dir, "metrics eval " + input_arg + "--d-yaw none --a-yaw 1", yaw90);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto lines = Lines(r.out);
    ASSERT_EQ(lines.size(), 2u) << r.out;
    EXPECT_EQ(lines[0], kHeader);
    ExpectRowNear(lines[1], AlongAxis(2, want), 1e-15);
  }
  // No data lines: the header only.
  const Result empty = RunRoterr(dir, "metrics eval", "\n\n");
  ASSERT_EQ(empty.exit_code, 0) << empty.err;
  EXPECT_EQ(empty.out, std::string(kHeader) + "\n");
}

TEST(MetricsEvalTest, BadLinesAreErrorsNamingTheLine) {
  const fs::path dir = WorkDir();
  const std::string good = std::string(kI) + "," + kRx90 + "\n";
  struct Case {
    std::string bad_line;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"1,0,0,0,1,0,0,0,1,1,0,0,0,1,0,0,0",
       "stdin line 3: expected 18 comma-separated numbers (R then R_des, "
       "row-major), got 17"},
      {good.substr(0, good.size() - 1) + ",1",
       "stdin line 3: expected 18 comma-separated numbers (R then R_des, "
       "row-major), got 19"},
      {"1,0,0,0,abc,0,0,0,1,1,0,0,0,1,0,0,0,1",
       "stdin line 3: value 5 (R row 2, column 2) 'abc' is not a number"},
      {"1,0,0,0,1,0,0,0,1,1,0,0,0,1,0,0,0,1x",
       "stdin line 3: value 18 (R_des row 3, column 3) '1x' is not a number"},
      {"1,0,0,0,1,0,0,0,1,nan,0,0,0,1,0,0,0,1",
       "stdin line 3: value 10 (R_des row 1, column 1) 'nan' is not a finite "
       "number"},
      {"1,0,0,0,1,0,0,0,1,1,0,0,0,1,0,0,-inf,1",
       "stdin line 3: value 17 (R_des row 3, column 2) '-inf' is not a "
       "finite number"},
      {"1e999,0,0,0,1,0,0,0,1,1,0,0,0,1,0,0,0,1",
       "stdin line 3: value 1 (R row 1, column 1) '1e999' is not a finite "
       "number"},
      {"1,0,0,0,1,0,0,0,1,1,,0,0,1,0,0,0,1",
       "stdin line 3: value 11 (R_des row 1, column 2) is empty"},
      {"1,0,0,0,1,0,0,0,1,1,0,0,0,1.00001,0,0,0,1",
       "stdin line 3: R_des (values 10-18) is not a rotation: not "
       "orthonormal: the largest |entry| of R_des^T R_des - I is 2e-05 "
       "(tolerance 1e-6)"},
      {"-1,0,0,0,1,0,0,0,1,1,0,0,0,1,0,0,0,1",
       "stdin line 3: R (values 1-9) is not a rotation: determinant is -1 "
       "(a reflection), must be +1"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.bad_line);
    // A good line, a blank line (counted), the bad line, a good line.
    const Result r =
        RunRoterr(dir, "metrics eval", good + "\n" + c.bad_line + "\n" + good);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.out, "");  // nothing written, not even the good rows
    EXPECT_THAT(r.err, HasSubstr(c.message));
  }
  // Within the tolerance is fine.
  const Result near = RunRoterr(
      dir, "metrics eval", "1,0,0,0,1,0,0,0,1,1,0,0,0,1.0000001,0,0,0,1\n");
  EXPECT_EQ(near.exit_code, 0) << near.err;

  // Errors from a file name the file.
  WriteFile(dir / "bad.csv", good + "1,2,3\n");
  const Result f = RunRoterr(
      dir, "metrics eval --input '" + (dir / "bad.csv").string() + "'");
  EXPECT_EQ(f.exit_code, 2);
  EXPECT_EQ(f.out, "");
  EXPECT_THAT(f.err, HasSubstr("'" + (dir / "bad.csv").string() +
                               "' line 2: expected 18"));
}

TEST(MetricsEvalTest, BadFileAndOptionsAreErrors) {
  const fs::path dir = WorkDir();
  const std::string missing = (dir / "no_such.csv").string();
  Result r = RunRoterr(dir, "metrics eval --input '" + missing + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_THAT(r.err, HasSubstr("cannot open input file '" + missing +
                               "': No such file or directory"));

  r = RunRoterr(dir, "metrics eval --input '" + dir.string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("it is a folder"));

  const std::string pair = std::string(kI) + "," + kI + "\n";
  r = RunRoterr(dir, "metrics eval --a-yaw 1.5", pair);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_THAT(r.err, HasSubstr("--a-yaw (1.5) must be in [0, 1]"));
  r = RunRoterr(dir, "metrics eval --a-yaw nan", pair);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--a-yaw (nan) must be in [0, 1]"));
  r = RunRoterr(dir, "metrics eval --d-yaw cos", pair);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_THAT(r.err, HasSubstr("--d-yaw: cos not in {none,sin}"));
}

// The curve CSV of one case: column name -> values, one per degree.
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  double at(int deg, const std::string& column) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == column) return rows.at(deg).at(i);
    ADD_FAILURE() << "no column " << column;
    return NAN;
  }
};

Table ReadTable(const fs::path& p) {
  Table t;
  const auto lines = Lines(ReadFile(p));
  if (lines.empty()) return t;
  t.header = Split(lines[0]);
  for (std::size_t i = 1; i < lines.size(); ++i)
    t.rows.push_back(Numbers(lines[i]));
  return t;
}

TEST(MetricsCurveTest, WritesOneCsvPerCase) {
  const fs::path dir = WorkDir();
  const fs::path out = dir / "curves";
  const Result r =
      RunRoterr(dir, "metrics curve --no-plot --out '" + out.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(out / "metrics_curves.png"));

  std::vector<std::string> header = {"angle_deg"};
  for (const char* L : {"A", "B", "C", "D", "E", "F", "G", "ZYX"})
    for (const char* part : {"_norm", "_tilt", "_yaw"})
      header.push_back(std::string(L) + part);

  const Table roll = ReadTable(out / "metrics_roll.csv");
  const Table yaw = ReadTable(out / "metrics_yaw.csv");
  const Table both = ReadTable(out / "metrics_combined.csv");
  for (const Table* t : {&roll, &yaw, &both}) {
    EXPECT_EQ(t->header, header);
    ASSERT_EQ(t->rows.size(), 181u);
    for (int deg = 0; deg <= 180; ++deg) EXPECT_EQ(t->rows[deg][0], deg);
  }
  const double tol = 1e-12;
  // Pure roll: A peaks at 90 deg and is back to 0 at 180; B and E reach 2;
  // C and G are the angle; D stays at 1 beyond 90 deg. No yaw part.
  EXPECT_NEAR(roll.at(90, "A_norm"), 1.0, tol);
  EXPECT_NEAR(roll.at(180, "A_norm"), 0.0, tol);
  EXPECT_NEAR(roll.at(90, "B_norm"), kSqrt2, tol);
  EXPECT_NEAR(roll.at(180, "B_norm"), 2.0, tol);
  EXPECT_NEAR(roll.at(180, "E_tilt"), 2.0, tol);
  EXPECT_NEAR(roll.at(180, "C_norm"), kPi, tol);
  EXPECT_NEAR(roll.at(135, "G_tilt"), 0.75 * kPi, tol);
  EXPECT_NEAR(roll.at(45, "D_norm"), std::sin(kPi / 4), tol);
  EXPECT_NEAR(roll.at(135, "D_norm"), 1.0, tol);
  EXPECT_NEAR(roll.at(180, "D_norm"), 1.0, tol);
  for (int deg = 0; deg <= 180; ++deg) {
    for (const char* L : {"A", "B", "C", "D", "E", "F", "G", "ZYX"}) {
      EXPECT_NEAR(roll.at(deg, std::string(L) + "_yaw"), 0.0, tol);
      // Pure yaw: every metric points along z.
      EXPECT_NEAR(yaw.at(deg, std::string(L) + "_tilt"), 0.0, tol);
    }
    // Tilt with 90 deg yaw: the decomposed metrics keep their yaw part
    // constant and their tilt part as for a pure roll.
    EXPECT_NEAR(both.at(deg, "E_yaw"), kSqrt2, tol) << deg;
    EXPECT_NEAR(both.at(deg, "G_yaw"), kPi / 2, tol) << deg;
    EXPECT_NEAR(both.at(deg, "D_yaw"), 1.0, tol) << deg;
    EXPECT_NEAR(both.at(deg, "G_tilt"), roll.at(deg, "G_tilt"), tol) << deg;
    EXPECT_NEAR(both.at(deg, "E_tilt"), roll.at(deg, "E_tilt"), tol) << deg;
    EXPECT_NEAR(both.at(deg, "D_tilt"), roll.at(deg, "D_tilt"), tol) << deg;
  }
  EXPECT_NEAR(yaw.at(90, "F_norm"), kPi / 4, tol);  // a_yaw = 0.5
  EXPECT_NEAR(yaw.at(180, "A_norm"), 0.0, tol);
  // The full-rotation metrics mix: A's yaw part shrinks as the tilt grows.
  EXPECT_NEAR(both.at(0, "A_yaw"), 1.0, tol);
  EXPECT_NEAR(both.at(90, "A_yaw"), 0.5, tol);
  EXPECT_NEAR(both.at(90, "A_tilt"), std::sqrt(0.5), tol);
}

bool HaveMatplotlib() {
  return std::system("/usr/bin/python3 -c 'import matplotlib' 2>/dev/null") ==
         0;
}

TEST(MetricsCurveTest, DrawsTheFigure) {
  // matplotlib is a dependency (scripts/install-deps.sh installs it).
  ASSERT_TRUE(HaveMatplotlib()) << "/usr/bin/python3 has no matplotlib: run scripts/install-deps.sh";
  const fs::path dir = WorkDir();
  const fs::path out = dir / "curves";
  const Result r = RunRoterr(dir, "metrics curve --out '" + out.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string png = ReadFile(out / "metrics_curves.png");
  ASSERT_GT(png.size(), 10000u);
  EXPECT_EQ(png.substr(0, 8), "\x89PNG\r\n\x1a\n");
  EXPECT_THAT(ReadFile(out / "metrics_curves.svg"), HasSubstr("<svg"));
  EXPECT_THAT(r.err, HasSubstr("metrics_curves.png"));
}

// A matplotlib that cannot be imported (put first on PYTHONPATH) gives a
// message naming the Debian package, exit code 1, and the CSVs are written.
TEST(MetricsCurveTest, MissingMatplotlibIsReported) {
  ASSERT_EQ(std::system("test -x /usr/bin/python3"), 0)
      << "no /usr/bin/python3: run scripts/install-deps.sh";
  const fs::path dir = WorkDir();
  fs::create_directories(dir / "fake" / "matplotlib");
  WriteFile(dir / "fake" / "matplotlib" / "__init__.py",
            "raise ImportError('no matplotlib in this test')\n");
  const fs::path out = dir / "curves";
  const Result r =
      RunRoterr(dir, "metrics curve --out '" + out.string() + "'", "",
                "PYTHONPATH='" + (dir / "fake").string() + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("the Python package matplotlib is missing for "
                               "/usr/bin/python3; install the Debian package "
                               "python3-matplotlib"));
  EXPECT_TRUE(fs::exists(out / "metrics_roll.csv"));
  EXPECT_TRUE(fs::exists(out / "metrics_combined.csv"));
  EXPECT_FALSE(fs::exists(out / "metrics_curves.png"));
}

TEST(MetricsCurveTest, BadOutputFolderIsAnError) {
  const fs::path dir = WorkDir();
  WriteFile(dir / "a_file", "x");
  const Result r = RunRoterr(
      dir, "metrics curve --no-plot --out '" + (dir / "a_file").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("cannot create output folder '" +
                               (dir / "a_file").string() + "'"));
  const Result no_out = RunRoterr(dir, "metrics curve");
  EXPECT_EQ(no_out.exit_code, 2);
  EXPECT_THAT(no_out.err, HasSubstr("--out is required"));
}

// Input without newlines cannot grow a line without bound.
TEST(MetricsEvalTest, OverlongLinesAreRefused) {
  const fs::path dir = WorkDir();
  const Result r = RunRoterr(dir, "metrics eval", std::string(100000, '1'));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("stdin line 1: longer than 4096 characters"));
  EXPECT_EQ(r.out, "");
}

}  // namespace
