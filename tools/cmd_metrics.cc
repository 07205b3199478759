// `roterr metrics eval` and `roterr metrics curve`: the metrics of Table I on
// rotation pairs read from a file, and their response curves.

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <Eigen/LU>

#include "roterr/blocks/rotation_metrics.h"
#include "roterr/framework/csv_writer.h"
#include "roterr/framework/errors.h"
#include "roterr/tools/cli_common.h"
#include "roterr/tools/commands.h"
#include "roterr/tools/plot_runner.h"

extern char** environ;

namespace roterr::cli {
namespace {

// Entries of R^T R - I may differ from 0 by this much (the messages say
// 1e-6); matrices printed with 9 digits are well inside it.


struct MetricCliOptions {
  double a_yaw = 0.5;
  std::string d_yaw = "sin";

  MetricOptions ToOptions() const {
    // NaN fails this test too.
    if (!(a_yaw >= 0.0 && a_yaw <= 1.0))
      throw InputError("--a-yaw (" + FormatFull(a_yaw) + ") must be in [0, 1]");
    MetricOptions o;
    o.a_yaw = a_yaw;
    o.d_yaw = d_yaw == "none" ? DYawTerm::kNone : DYawTerm::kSin;
    return o;
  }
};

void AddMetricOptions(CLI::App* cmd, MetricCliOptions* o) {
  cmd->add_option("--a-yaw", o->a_yaw,
                  "weight of the full rotation in metric F (eq. 19), in [0, 1]")
      ->capture_default_str();
  cmd->add_option("--d-yaw", o->d_yaw,
                  "yaw term of metric D: none (exactly eq. 17) or sin")
      ->capture_default_str()
      ->check(CLI::IsMember({"none", "sin"}));
}

// %.17g, with -0 written as 0.
std::string Num(double x) { return FormatFull(x + 0.0); }

// ------------------------------------------------------------------- eval

std::string Trim(const std::string& s) {
  const char* ws = " \t\r";
  const auto b = s.find_first_not_of(ws);
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(ws);
  return s.substr(b, e - b + 1);
}

std::vector<std::string> SplitCommas(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    fields.push_back(Trim(line.substr(start, comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return fields;
}

// "R row 2, column 3" for value index 5 (0-based) of a line.
std::string ValueName(int index) {
  const int in_matrix = index % 9;
  return std::string(index < 9 ? "R" : "R_des") + " row " +
         std::to_string(in_matrix / 3 + 1) + ", column " +
         std::to_string(in_matrix % 3 + 1);
}

double ParseNumber(const std::string& token, int index,
                   const std::string& where) {
  const std::string what = where + ": value " + std::to_string(index + 1) +
                           " (" + ValueName(index) + ") ";
  if (token.empty()) throw InputError(what + "is empty");
  errno = 0;
  char* end = nullptr;
  const double x = std::strtod(token.c_str(), &end);
  if (end != token.c_str() + token.size())
    throw InputError(what + "'" + token + "' is not a number");
  if (!std::isfinite(x))
    throw InputError(what + "'" + token + "' is not a finite number");
  return x;
}

std::string EvalHeader() {
  std::string h;
  for (MetricId id : kAllMetricIds) {
    const std::string L(MetricLetter(id));
    for (const char* c : {"_x", "_y", "_z"})
      h += (h.empty() ? "" : ",") + L + c;
  }
  return h + "\n";
}

// Limits of `metrics eval` input (docs/metrics.md): a line of 18 numbers
// needs well under 4096 characters, and the output is kept whole until the
// input has been checked, so the rows are bounded too.
constexpr size_t kMaxEvalLineChars = 4096;
constexpr int kMaxEvalRows = 1000000;

// std::getline with a length limit: a stream without newlines cannot grow
// the line without bound.
bool ReadLine(std::istream& in, std::string* line, const std::string& source, int number) {
  line->clear();
  int c;
  bool any = false;
  while ((c = in.get()) != EOF) {
    any = true;
    if (c == '\n') return true;
    if (line->size() >= kMaxEvalLineChars)
      throw InputError(source + " line " + std::to_string(number) + ": longer than " +
                       std::to_string(kMaxEvalLineChars) + " characters");
    line->push_back(static_cast<char>(c));
  }
  return any;
}

// Reads the whole input and returns the CSV; throws InputError naming the
// first bad line, before anything is written.
std::string EvalStream(std::istream& in, const std::string& source,
                       const MetricOptions& options) {
  std::string out = EvalHeader();
  std::string line;
  int line_number = 0;
  int rows = 0;
  while (ReadLine(in, &line, source, line_number + 1)) {
    ++line_number;
    if (++rows > kMaxEvalRows)
      throw InputError(source + ": more than " + std::to_string(kMaxEvalRows) +
                       " lines; split the input");
    if (Trim(line).empty()) continue;  // blank lines are skipped
    const std::string where = source + " line " + std::to_string(line_number);
    const std::vector<std::string> fields = SplitCommas(line);
    if (fields.size() != 18)
      throw InputError(where +
                       ": expected 18 comma-separated numbers (R "
                       "then R_des, row-major), got " +
                       std::to_string(fields.size()));
    double v[18];
    for (int i = 0; i < 18; ++i) v[i] = ParseNumber(fields[i], i, where);
    // Row-major in the file; Eigen's << fills row by row.
    Eigen::Matrix3d R_WB, R_WD;
    R_WB << v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8];
    R_WD << v[9], v[10], v[11], v[12], v[13], v[14], v[15], v[16], v[17];
    const Eigen::Matrix3d* matrices[] = {&R_WB, &R_WD};
    const char* symbols[] = {"R", "R_des"};
    const char* values[] = {"values 1-9", "values 10-18"};
    for (int m = 0; m < 2; ++m) {
      const std::string problem = RotationProblem(*matrices[m], symbols[m]);
      if (!problem.empty())
        throw InputError(where + ": " + symbols[m] + " (" + values[m] +
                         ") is not a rotation: " + problem);
    }
    std::string row;
    for (MetricId id : kAllMetricIds) {
      const Eigen::Vector3d e = EvalMetric(id, R_WB, R_WD, options);
      for (int k = 0; k < 3; ++k) row += (row.empty() ? "" : ",") + Num(e[k]);
    }
    out += row + "\n";
  }
  if (in.bad())
    throw InputError("cannot read " + source + ": " + std::strerror(errno));
  return out;
}

void RunEval(const std::string& input, const MetricCliOptions& cli) {
  const MetricOptions options = cli.ToOptions();
  std::string csv;
  if (input.empty() || input == "-") {
    csv = EvalStream(std::cin, "stdin", options);
  } else {
    if (std::filesystem::is_directory(input))
      throw InputError("cannot read input file '" + input +
                       "': it is a folder");
    std::ifstream file(input);
    if (!file)
      throw InputError("cannot open input file '" + input +
                       "': " + std::strerror(errno));
    csv = EvalStream(file, "'" + input + "'", options);
  }
  WriteStdout(csv);
}

// ------------------------------------------------------------------ curve

constexpr double kPi = 3.14159265358979323846;

// sin and cos of an integer number of degrees, exact at multiples of 90 so
// that 180 deg hits the documented singular-case choices exactly.
void SinCosDeg(int deg, double* s, double* c) {
  const int d = ((deg % 360) + 360) % 360;
  if (d % 90 == 0) {
    const double sin_quadrant[] = {0.0, 1.0, 0.0, -1.0};
    *s = sin_quadrant[d / 90];
    *c = sin_quadrant[(d / 90 + 1) % 4];
    return;
  }
  *s = std::sin(deg * kPi / 180.0);
  *c = std::cos(deg * kPi / 180.0);
}

Eigen::Matrix3d RxDeg(int deg) {
  double s, c;
  SinCosDeg(deg, &s, &c);
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, c, -s, 0, s, c;
  return R;
}

Eigen::Matrix3d RzDeg(int deg) {
  double s, c;
  SinCosDeg(deg, &s, &c);
  Eigen::Matrix3d R;
  R << c, -s, 0, s, c, 0, 0, 0, 1;
  return R;
}

struct CurveCase {
  const char* file;
  // The current attitude at `deg`; the desired attitude is I, so R_e = R_WB.
  Eigen::Matrix3d (*R_WB)(int deg);
};

const CurveCase kCurveCases[] = {
    {"metrics_roll.csv", &RxDeg},
    {"metrics_yaw.csv", &RzDeg},
    // R_e = Rz(90) Rx(deg) = R_yaw R_tv: tilt deg about +x, yaw 90 about +z.
    {"metrics_combined.csv",
     [](int deg) { return Eigen::Matrix3d(RzDeg(90) * RxDeg(deg)); }},
};

std::vector<std::string> CurveHeader() {
  std::vector<std::string> h = {"angle_deg"};
  for (MetricId id : kAllMetricIds) {
    const std::string L(MetricLetter(id));
    for (const char* part : {"_norm", "_tilt", "_yaw"}) h.push_back(L + part);
  }
  return h;
}

void Plot(const std::string& dir, const MetricCliOptions& cli) {
  std::string names;
  for (MetricId id : kAllMetricIds)
    names += (names.empty() ? "" : ",") + std::string(MetricLetter(id)) + ":" +
             std::string(MetricName(id));
  char a_yaw[32];  // for the legend: 0.1, not 0.10000000000000001
  std::snprintf(a_yaw, sizeof(a_yaw), "%g", cli.a_yaw);
  RunPlotScript("plot_metrics.py",
                {"--dir", dir, "--names", names, "--a-yaw", Num(cli.a_yaw),
                 "--d-yaw", cli.d_yaw},
                "The CSV files are written in '" + dir + "'.");
}

void RunCurve(const std::string& dir, bool plot, const MetricCliOptions& cli) {
  const MetricOptions options = cli.ToOptions();
  EnsureDirectory(dir);
  for (const CurveCase& c : kCurveCases) {
    std::vector<std::vector<double>> rows;
    for (int deg = 0; deg <= 180; ++deg) {
      const Eigen::Matrix3d R_WB = c.R_WB(deg);
      const Eigen::Matrix3d R_WD = Eigen::Matrix3d::Identity();
      std::vector<double> row = {static_cast<double>(deg)};
      for (MetricId id : kAllMetricIds) {
        const Eigen::Vector3d e = EvalMetric(id, R_WB, R_WD, options);
        row.push_back(e.norm());
        row.push_back(std::hypot(e.x(), e.y()));
        row.push_back(std::abs(e.z()));
      }
      rows.push_back(std::move(row));
    }
    const std::string path = (std::filesystem::path(dir) / c.file).string();
    WriteCsv(path, CurveHeader(), rows);
    spdlog::info("wrote {}", path);
  }
  if (!plot) return;
  Plot(dir, cli);
  spdlog::info("wrote {}/metrics_curves.png and .svg", dir);
}

}  // namespace

void AddMetricsCommand(CLI::App& app) {
  auto* metrics = app.add_subcommand(
      "metrics", "The rotation error metrics of Table I (A-G, ZYX)");
  metrics->require_subcommand(1);

  auto* eval = metrics->add_subcommand(
      "eval", "Evaluate every metric on rotation pairs, CSV to stdout");
  eval->footer(
      "Input: one rotation pair per line, 18 comma-separated numbers: the\n"
      "current attitude R (R_WB, body to world) row-major, then the desired\n"
      "attitude R_des (R_WD) row-major. Blank lines are skipped. Each matrix\n"
      "must be orthonormal to 1e-6 with determinant +1.\n"
      "Output (stdout): the header A_x,A_y,A_z,B_x,...,ZYX_z, then one row\n"
      "per input line: e_R(R, R_des) of every metric, body frame, %.17g.\n"
      "The whole input is read and checked before anything is written: on a\n"
      "bad line stdout stays empty, the error names the line, exit code 2.");
  static std::string input;
  static MetricCliOptions eval_opt;
  eval->add_option("--input", input,
                   "input file; '-' or no --input reads stdin");
  AddMetricOptions(eval, &eval_opt);
  eval->callback([]() { RunEval(input, eval_opt); });

  auto* curve = metrics->add_subcommand(
      "curve", "Response curves of every metric: CSV files and a figure");
  curve->footer(
      "Cases (R_des = I, so R_e = R): pure roll errors 0..180 deg about body\n"
      "x, pure yaw errors 0..180 deg about body z, and tilt errors 0..180 deg\n"
      "about body x with a 90 deg yaw error (R = Rz(90) Rx(angle)).\n"
      "Writes metrics_roll.csv, metrics_yaw.csv, metrics_combined.csv to DIR\n"
      "(angle_deg, then <L>_norm,<L>_tilt,<L>_yaw = |e_R|, |e_R,xy|, |e_R,z|\n"
      "per metric), then metrics_curves.png and .svg drawn by plot_metrics.py\n"
      "with /usr/bin/python3 (needs the Debian package python3-matplotlib;\n"
      "without it the CSVs are written and the exit code is 1).");
  static std::string out;
  static bool no_plot = false;
  static MetricCliOptions curve_opt;
  curve->add_option("--out", out, "output folder")->required();
  curve->add_flag("--no-plot", no_plot, "write the CSV files only");
  AddMetricOptions(curve, &curve_opt);
  curve->callback([]() { RunCurve(out, !no_plot, curve_opt); });
}

}  // namespace roterr::cli
