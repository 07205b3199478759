// `roterr view`: the browser replay of a folder's runs (tools/viewer/).

#include "roterr/tools/view_writer.h"

#include <fcntl.h>
#include <stdio.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cerrno>
#include <cstdio>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "roterr/framework/csv_writer.h"
#include "roterr/tools/csv_read.h"
#include "roterr/framework/errors.h"
#include "roterr/tools/plot_runner.h"
#include "roterr/blocks/rotation_metrics.h"

namespace roterr::cli {
namespace {

namespace fs = std::filesystem;

// The static figures' colours (tools/metric_style.py, which every plot
// script imports; tests/tools/plot_figures_test.py keeps the two equal).
const std::map<std::string, std::string> kColors = {
    {"A", "#d62728"}, {"B", "#1f77b4"}, {"C", "#2ca02c"}, {"D", "#8c564b"},
    {"E", "#ff7f0e"}, {"F", "#9467bd"}, {"G", "#17becf"}, {"ZYX", "#7f7f7f"},
    {"px4", "#2f4f4f"}, {"mellinger", "#b8860b"}, {"brescianini", "#9acd32"},
    {"lee", "#ff1493"}};
const std::vector<std::string> kExtraColors = {"#e377c2", "#bcbd22", "#393b79", "#637939",
                                               "#8c6d31", "#843c39", "#7b4173", "#3182bd"};

struct Table {
  std::string file;  // as named in messages
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  std::vector<int> lines;  // each row's line in the file (the header is line 1)
  int Col(std::initializer_list<const char*> names) const {
    for (const char* n : names)
      if (const int i = Col(std::string(n)); i >= 0) return i;
    return -1;
  }
  int Col(const std::string& name) const {
    for (size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    return -1;
  }
  // A cell as written in the file ("" for an empty one), read again for a
  // message.
  std::string Text(size_t row, int col) const {
    std::ifstream in(file);
    std::string line;
    for (int n = 0; n < lines[row] && std::getline(in, line);) ++n;
    const std::vector<std::string> cells = SplitCsvLine(line);
    return col < static_cast<int>(cells.size()) ? cells[col] : std::string();
  }
  // The same, quoted, or "an empty cell".
  std::string Value(size_t row, int col) const {
    const std::string text = Text(row, col);
    return text.empty() ? std::string("an empty cell") : "'" + text + "'";
  }
  // "FILE:LINE, column NAME" of a cell, for messages.
  std::string Where(size_t row, int col) const {
    return file + ":" + std::to_string(lines[row]) + ", column " + header[col];
  }
};

Table ReadCsv(const fs::path& p) {
  std::ifstream in(p);
  Table t;
  t.file = p.string();
  std::error_code ec;
  if (fs::is_directory(p, ec)) throw InputError(t.file + ": a folder, not a CSV file");
  if (!in) throw InputError(t.file + ": cannot read");
  std::string line;
  if (!std::getline(in, line) || line.empty() || line == "\r")
    throw InputError(t.file + ":1: no header (an empty file)");
  t.header = SplitCsvLine(line);
  for (size_t i = 0; i < t.header.size(); ++i) {
    if (t.header[i].empty())
      throw InputError(t.file + ":1: column " + std::to_string(i + 1) + " has no name");
    for (size_t j = 0; j < i; ++j)
      if (t.header[j] == t.header[i])
        throw InputError(t.file + ":1: column '" + t.header[i] + "' appears twice (columns " +
                         std::to_string(j + 1) + " and " + std::to_string(i + 1) + ")");
  }
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty() || line == "\r") continue;
    const std::vector<std::string> cells = SplitCsvLine(line);
    const std::string where = t.file + ":" + std::to_string(number);
    if (cells.size() != t.header.size())
      throw InputError(where + ": " + std::to_string(cells.size()) + " cells; the header has " +
                       std::to_string(t.header.size()));
    std::vector<double> r(cells.size());
    // An empty cell is no value (NaN, drawn as a gap), never a zero.
    for (size_t i = 0; i < cells.size(); ++i)
      r[i] = CsvNumber(cells[i], where + ", column " + t.header[i]);
    t.rows.push_back(std::move(r));
    t.lines.push_back(number);
  }
  if (in.bad()) throw InputError(t.file + ": cannot read");
  if (t.rows.empty()) throw InputError(t.file + ": a header and no samples: nothing to show");
  return t;
}

struct Run {
  std::string experiment, label, file;
  std::vector<double> goal;  // the set-point reference's p_W, when known
  // The log columns of the reference position (the signal wired into a
  // p_des_W input, as the diagram logs it), when the diagram says.
  std::vector<std::string> reference_columns;
};

// run.json, read strictly: it is roterr's own record of the folder, so a
// file that is not what roterr writes is an error, never skipped.
class RunJson {
 public:
  explicit RunJson(const fs::path& p) : file_(p.string()) {
    std::ifstream in(p);
    if (!in) throw InputError(file_ + ": cannot read");
    try {
      j_ = nlohmann::json::parse(in);
    } catch (const nlohmann::json::parse_error& e) {
      // nlohmann's message: "[json.exception.parse_error.101] parse error
      // at line 3, column 5: ..."; the bracket is for programmers.
      std::string what = e.what();
      const size_t at = what.find("at line ");
      throw InputError(file_ + ": not valid JSON: " +
                       (at == std::string::npos ? what : what.substr(at)));
    }
    if (!j_.is_object()) throw InputError(file_ + ": not a JSON object");
  }
  const nlohmann::json& json() const { return j_; }
  // An error at a JSON pointer of the file: "run.json: /runs/0/csv: ...".
  [[noreturn]] void Fail(const std::string& pointer, const std::string& what) const {
    throw InputError(file_ + ": " + pointer + ": " + what);
  }

 private:
  std::string file_;
  nlohmann::json j_;
};

// The set-point goal of a resolved diagram (run.json's "diagram" at
// `pointer`), when it has a setpoint_reference with a p_W.
std::vector<double> GoalOf(const RunJson& file, const nlohmann::json& diagram,
                           const std::string& pointer) {
  if (!diagram.is_object()) file.Fail(pointer, "not a JSON object (a resolved diagram)");
  if (!diagram.contains("blocks")) return {};
  if (!diagram["blocks"].is_array()) file.Fail(pointer + "/blocks", "not an array");
  for (size_t i = 0; i < diagram["blocks"].size(); ++i) {
    const auto& b = diagram["blocks"][i];
    const std::string at = pointer + "/blocks/" + std::to_string(i);
    if (!b.is_object()) file.Fail(at, "not a JSON object (a block)");
    if (!b.contains("type") || !b["type"].is_string() || b["type"] != "setpoint_reference" ||
        !b.contains("params") || !b["params"].is_object() || !b["params"].contains("p_W"))
      continue;
    const auto& p = b["params"]["p_W"];
    if (!p.is_array() || p.size() != 3)
      file.Fail(at + "/params/p_W", p.dump() + " is not 3 numbers");
    std::vector<double> goal;
    for (size_t c = 0; c < 3; ++c) {
      if (!p[c].is_number() || !std::isfinite(p[c].get<double>()))
        file.Fail(at + "/params/p_W/" + std::to_string(c), p[c].dump() + " is not a finite number");
      goal.push_back(p[c].get<double>());
    }
    return goal;
  }
  return {};
}

// The Table I letter of the diagram's metric block (its colour in the
// figures), or "" when it has none, several or a metric of its own.
std::string MetricOf(const nlohmann::json& diagram) {
  if (!diagram.is_object() || !diagram.contains("blocks") || !diagram["blocks"].is_array())
    return "";
  std::string letter;
  for (const auto& b : diagram["blocks"]) {
    if (!b.is_object() || !b.contains("type") || !b["type"].is_string()) continue;
    const std::string type = b["type"];
    std::string found;
    for (const std::string& name :
         {type, type.rfind("metric_", 0) == 0 ? type.substr(7) : std::string()}) {
      if (name.empty() || !found.empty()) continue;
      try {
        found = MetricLetter(MetricFromName(name));
      } catch (const InputError&) {
      }
    }
    if (found.empty()) continue;
    if (!letter.empty() && letter != found) return "";
    letter = found;
  }
  return letter;
}

// The log column holding the x of the position reference: the diagram's
// log signal whose source is wired into an input named p_des_W (the
// position controller's, whatever block feeds it: a step, a set point, a
// trajectory): its three columns, or none when the diagram does not log it.
std::vector<std::string> ReferenceColumnsOf(const nlohmann::json& diagram) {
  if (!diagram.is_object() || !diagram.contains("connections") ||
      !diagram["connections"].is_array() || !diagram.contains("log") ||
      !diagram["log"].is_object() || !diagram["log"].contains("signals") ||
      !diagram["log"]["signals"].is_array())
    return {};
  std::string source;
  for (const auto& c : diagram["connections"]) {
    std::string from, to;
    if (c.is_array() && c.size() == 2 && c[0].is_string() && c[1].is_string()) {
      from = c[0];
      to = c[1];
    } else if (c.is_object() && c.contains("from") && c.contains("to") && c["from"].is_string() &&
               c["to"].is_string()) {
      from = c["from"];
      to = c["to"];
    }
    const std::string port = ".p_des_W";
    if (to.size() > port.size() && to.compare(to.size() - port.size(), port.size(), port) == 0) {
      source = from;
      break;
    }
  }
  if (source.empty()) return {};
  for (const auto& sig : diagram["log"]["signals"]) {
    std::string from, name;
    if (sig.is_string()) {
      from = sig;
    } else if (sig.is_object() && sig.contains("from") && sig["from"].is_string()) {
      from = sig["from"];
      if (sig.contains("name") && sig["name"].is_string()) name = sig["name"];
    }
    if (from != source) continue;
    if (name.empty()) name = from.substr(from.find('.') + 1);  // the port's name
    std::vector<std::string> columns;
    const bool named = sig.is_object() && sig.contains("components") &&
                       sig["components"].is_array() && sig["components"].size() == 3;
    for (int c = 0; c < 3; ++c) {
      const auto& component = named ? sig["components"][c] : nlohmann::json();
      columns.push_back(name + "." +
                        (component.is_string() ? component.get<std::string>()
                                               : std::string(1, static_cast<char>('x' + c))));
    }
    return columns;
  }
  return {};
}

std::string Pointer(size_t i, const char* key) {
  return "/runs/" + std::to_string(i) + "/" + key;
}

std::vector<Run> FindRuns(const fs::path& dir) {
  std::vector<Run> runs;
  std::error_code ec;
  std::optional<RunJson> run_json;
  if (fs::exists(fs::symlink_status(dir / "run.json", ec))) run_json.emplace(dir / "run.json");
  // roterr reproduce's run.json names each run's CSV and experiment.
  if (run_json && run_json->json().contains("runs")) {
    const nlohmann::json& list = run_json->json()["runs"];
    if (!list.is_array()) run_json->Fail("/runs", "not an array");
    for (size_t i = 0; i < list.size(); ++i) {
      const nlohmann::json& r = list[i];
      if (!r.is_object()) run_json->Fail("/runs/" + std::to_string(i), "not a JSON object");
      for (const char* key : {"csv", "experiment"})
        if (!r.contains(key) || !r[key].is_string() || r[key].get<std::string>().empty())
          run_json->Fail(Pointer(i, key), r.contains(key) ? r[key].dump() + " is not a name"
                                                          : "missing");
      const std::string csv = r["csv"], experiment = r["experiment"];
      const fs::path csv_path(csv);
      if (csv_path.is_absolute() ||
          std::find(csv_path.begin(), csv_path.end(), fs::path("..")) != csv_path.end())
        run_json->Fail(Pointer(i, "csv"), "'" + csv + "' is not a path inside " + dir.string());
      const std::string stem = fs::path(csv).stem().string();
      const std::string label = stem.rfind(experiment + "_", 0) == 0
                                    ? stem.substr(experiment.size() + 1)
                                    : stem;
      runs.push_back({experiment, label, csv,
                      r.contains("diagram") ? GoalOf(*run_json, r["diagram"], Pointer(i, "diagram"))
                                            : std::vector<double>{},
                      r.contains("diagram") ? ReferenceColumnsOf(r["diagram"])
                                            : std::vector<std::string>{}});
    }
    if (!runs.empty()) return runs;
  }
  if (fs::is_regular_file(dir / "log.csv", ec)) {
    std::vector<double> goal;
    std::string label = "run", experiment = "run";
    std::vector<std::string> reference;
    if (run_json && run_json->json().contains("diagram")) {
      const nlohmann::json& diagram = run_json->json()["diagram"];
      goal = GoalOf(*run_json, diagram, "/diagram");
      if (const std::string metric = MetricOf(diagram); !metric.empty()) label = metric;
      reference = ReferenceColumnsOf(diagram);
    }
    if (run_json && run_json->json().contains("file") && run_json->json()["file"].is_string()) {
      const std::string stem = fs::path(run_json->json()["file"].get<std::string>()).stem();
      if (!stem.empty()) experiment = stem;
    }
    runs.push_back({experiment, label, "log.csv", goal, reference});
  }
  if (fs::is_directory(dir / "runs", ec)) {
    std::vector<fs::path> entries;
    for (const auto& e : fs::directory_iterator(dir / "runs", ec)) entries.push_back(e.path());
    if (ec) throw InputError((dir / "runs").string() + ": cannot read: " + ec.message());
    std::sort(entries.begin(), entries.end());
    for (const fs::path& e : entries) {
      if (e.extension() == ".csv") {
        // reproduce: <experiment key>_<metric label>.csv; the label is the
        // part after the last underscore.
        const std::string stem = e.stem().string();
        const size_t u = stem.rfind('_');
        runs.push_back({u == std::string::npos ? "runs" : stem.substr(0, u),
                        u == std::string::npos ? stem : stem.substr(u + 1),
                        "runs/" + e.filename().string(), {}, {}});
      } else if (fs::is_regular_file(e / "log.csv", ec)) {
        runs.push_back({"worst runs", e.filename().string(),
                        "runs/" + e.filename().string() + "/log.csv", {}, {}});
      }
    }
  }
  return runs;
}

void AppendNumber(std::string& out, double v) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  char b[32];
  std::snprintf(b, sizeof b, "%.5g", v);
  out += b;
}

// Base64 (RFC 4648, with padding) of raw bytes.
std::string Base64(const unsigned char* bytes, size_t n) {
  static const char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  for (size_t i = 0; i < n; i += 3) {
    const uint32_t b = (uint32_t{bytes[i]} << 16) | (i + 1 < n ? uint32_t{bytes[i + 1]} << 8 : 0u) |
                       (i + 2 < n ? uint32_t{bytes[i + 2]} : 0u);
    out += kAlphabet[(b >> 18) & 63];
    out += kAlphabet[(b >> 12) & 63];
    out += i + 1 < n ? kAlphabet[(b >> 6) & 63] : '=';
    out += i + 2 < n ? kAlphabet[b & 63] : '=';
  }
  return out;
}

// Numbers as the base64 of their little-endian IEEE 754 bytes (float64 or
// float32): the page decodes them into typed arrays without parsing text.
template <typename Float, typename Bits>
std::string EncodeSeries(const std::vector<double>& values) {
  static_assert(std::numeric_limits<Float>::is_iec559 && sizeof(Float) == sizeof(Bits));
  std::vector<unsigned char> bytes;
  bytes.reserve(values.size() * sizeof(Float));
  for (double v : values) {
    const Float f = static_cast<Float>(v);
    Bits bits;
    std::memcpy(&bits, &f, sizeof bits);
    // Least significant byte first, whatever this machine's byte order.
    for (size_t k = 0; k < sizeof bits; ++k)
      bytes.push_back(static_cast<unsigned char>(bits >> (8 * k)));
  }
  return Base64(bytes.data(), bytes.size());
}

std::string Quote(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    if (c == '<') {
      o += "\\u003c";
      continue;
    }
    o += c;
  }
  return o + "\"";
}

// A logged rotation far from one (the page only draws it, so rounded
// logs pass): every entry of R^T R - I within 1e-3, a positive determinant.
std::string NotARotation(const Eigen::Matrix3d& R) {
  if (!R.allFinite()) return "";  // a diverged run: cut off by the caller
  const double off = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (off > 1e-3) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3g", off);
    return std::string("is not a rotation: the largest |entry| of R^T R - I is ") + b;
  }
  if (R.determinant() <= 0) return "is not a rotation: its determinant is not positive";
  return "";
}

// A number as its shortest text that reads back the same (0.1, not
// 0.10000000000000001), for messages.
std::string Shortest(double v) {
  char b[40];
  const auto r = std::to_chars(b, b + sizeof b, v);
  return std::string(b, r.ptr);
}

// A value the page can hold: finite as a float32 too.
bool Showable(double v) { return std::isfinite(static_cast<float>(v)); }

// One run as a JSON object: decimated time, position, quaternion and the
// plotted signals. Checks what the page relies on: times that increase and
// a unit-normable attitude; a run whose position or attitude stops being
// finite (a diverged run with simulation.check_finite off) is shown up to
// its last finite sample, with a warning.
std::string RunData(const Run& run, Table t, double rate_hz, const std::string& color) {
  const int time = t.Col({"time_s", "time"});
  const int x = t.Col({"x_m", "state.px", "position_W.x"});
  int qw = t.Col({"qw", "state.qw"});
  const int r00_wb = t.Col({"R_WB.R00"});
  if (time < 0 || x < 0 || (qw < 0 && r00_wb < 0))
    throw InputError(t.file +
                     ": needs the columns time, position (x_m, state.px or "
                     "position_W.x) and attitude (qw, state.qw or R_WB.R00...): log "
                     "the plant's state or its position_W and R_WB");
  // A vector's first column is followed by its other entries, named so.
  auto need = [&](int first, const std::vector<std::string>& rest) {
    for (size_t k = 0; k < rest.size(); ++k) {
      const size_t at = first + 1 + k;
      if (at >= t.header.size() || t.header[at] != rest[k])
        throw InputError(
            t.file + ":1: column " + t.header[first] + " is to be followed by " + rest[k] +
            " (column " + std::to_string(at + 1) + "), found " +
            (at < t.header.size() ? "'" + t.header[at] + "'" : "the end of the header"));
    }
  };
  // The entries after a column named PREFIX + FIRST, for each suffix.
  auto entries = [&](int first, const std::string& strip,
                     const std::vector<std::string>& suffixes) {
    const std::string& name = t.header[first];
    const std::string prefix = name.substr(0, name.size() - strip.size());
    std::vector<std::string> rest;
    for (const std::string& s : suffixes) rest.push_back(prefix + s);
    need(first, rest);
  };
  const std::vector<std::string> kR = {"R10", "R20", "R01", "R11", "R21", "R02", "R12", "R22"};
  if (t.header[x] == "x_m")
    need(x, {"y_m", "z_m"});
  else
    entries(x, "x", {"y", "z"});
  if (qw >= 0)
    entries(qw, "w", {"x", "y", "z"});
  else
    entries(r00_wb, "R00", kR);
  // Time: a number in every row, from 0 on, increasing.
  for (size_t i = 0; i < t.rows.size(); ++i) {
    const double v = t.rows[i][time];
    if (!std::isfinite(v))
      throw InputError(t.Where(i, time) + ": " + t.Value(i, time) +
                       " (every sample needs a finite time)");
    if (i == 0 && v < 0)
      throw InputError(t.Where(i, time) + ": " + t.Value(i, time) + " is before 0");
    if (i > 0 && !(v > t.rows[i - 1][time]))
      throw InputError(t.Where(i, time) + ": " + t.Value(i, time) +
                       " is not after the line before's " + t.Value(i - 1, time) +
                       " (times must increase)");
  }
  // Position and attitude: the first sample that is not finite ends the
  // run for the page; an attitude that is no rotation is an error.
  size_t end = t.rows.size();
  int bad_col = -1;
  for (size_t i = 0; i < t.rows.size() && bad_col < 0; ++i) {
    const auto& r = t.rows[i];
    std::vector<int> cols = {x, x + 1, x + 2};
    for (int c = 0; c < (qw >= 0 ? 4 : 9); ++c) cols.push_back((qw >= 0 ? qw : r00_wb) + c);
    for (int c : cols)
      if (!Showable(r[c])) {
        bad_col = c;
        end = i;
        break;
      }
    if (bad_col >= 0) break;
    if (qw >= 0) {
      const double n = std::sqrt(r[qw] * r[qw] + r[qw + 1] * r[qw + 1] + r[qw + 2] * r[qw + 2] +
                                 r[qw + 3] * r[qw + 3]);
      if (!(n > 1e-6))
        throw InputError(t.Where(i, qw) + ": the quaternion is zero (not an attitude)");
    } else {
      Eigen::Matrix3d R;
      for (int c = 0; c < 9; ++c) R(c % 3, c / 3) = r[r00_wb + c];
      if (const std::string why = NotARotation(R); !why.empty())
        throw InputError(t.Where(i, r00_wb) + ": R_WB " + why);
    }
  }
  if (bad_col >= 0) {
    const std::string value = t.Value(end, bad_col);
    if (end == 0)
      throw InputError(t.Where(0, bad_col) + ": " + value +
                       ": the run has no sample with a finite position and attitude to show");
    spdlog::warn(
        "{}: {}: the page shows the run up to t = {} s (its last finite position and "
        "attitude; {} later samples left out)",
        t.Where(end, bad_col), value, t.Text(end - 1, time), t.rows.size() - end);
    t.rows.resize(end);
    t.lines.resize(end);
  }
  // A logged rotation R_WB (columns R00, R10, ..., column-major) as a
  // quaternion, when the log has no quaternion.
  if (qw < 0) {
    qw = static_cast<int>(t.header.size());
    for (const char* c : {"qw", "qx", "qy", "qz"}) t.header.push_back(c);
    for (auto& row : t.rows) {
      Eigen::Matrix3d R;
      for (int c = 0; c < 9; ++c) R(c % 3, c / 3) = row[r00_wb + c];
      const Eigen::Quaterniond q(R);
      row.insert(row.end(), {q.w(), q.x(), q.y(), q.z()});
    }
  }
  const int ex = t.Col({"eR_x", "e_R.x", "e_R_B.x"});
  const int thrust = t.Col({"thrust_N"});
  const int dw = t.Col({"qdes_w"}), r00 = t.Col({"R_WD.R00"});
  if (ex >= 0) entries(ex, "x", {"y", "z"});
  // The position reference: the column the diagram names, else one named
  // as the position controller's input or p_ref_W.
  int ref = run.reference_columns.empty() ? -1 : t.Col(run.reference_columns[0]);
  if (ref >= 0) {
    need(ref, {run.reference_columns[1], run.reference_columns[2]});
  } else {
    ref = t.Col({"p_des_W.x", "p_ref_W.x"});
    if (ref >= 0) entries(ref, "x", {"y", "z"});
  }
  if (dw >= 0) entries(dw, "w", {"x", "y", "z"});
  if (r00 >= 0) entries(r00, "R00", kR);
  // Every k-th sample for rate_hz, and the last one.
  const double dt = t.rows.size() > 1 ? t.rows[1][time] - t.rows[0][time] : 1.0;
  const double every = 1.0 / (rate_hz * dt);
  const size_t k = every >= static_cast<double>(t.rows.size())
                       ? t.rows.size()
                       : std::max<size_t>(1, static_cast<size_t>(std::llround(every)));
  std::vector<size_t> picked;
  for (size_t i = 0; i < t.rows.size(); i += k) picked.push_back(i);
  if (picked.back() != t.rows.size() - 1) picked.push_back(t.rows.size() - 1);
  std::string s = "{\"experiment\":" + Quote(run.experiment) + ",\"label\":" + Quote(run.label) +
                  ",\"file\":" + Quote(run.file) + ",\"color\":" + Quote(color);
  if (run.goal.size() == 3) {
    s += ",\"goal\":[";
    for (int c = 0; c < 3; ++c) {
      if (c) s += ',';
      AppendNumber(s, run.goal[c]);
    }
    s += ']';
  }
  // Time as float64 (the page compares it with set times), the rest as
  // float32 (7 digits), each base64-encoded; non-finite values stay NaN.
  std::vector<double> values(picked.size());
  for (size_t j = 0; j < picked.size(); ++j) values[j] = t.rows[picked[j]][time];
  s += ",\"t64\":\"" + EncodeSeries<double, uint64_t>(values) + "\",\"f32\":{";
  bool first_series = true;
  auto series = [&](const char* name, auto value) {
    for (size_t j = 0; j < picked.size(); ++j) values[j] = value(t.rows[picked[j]]);
    s += std::string(first_series ? "\"" : ",\"") + name + "\":\"" +
         EncodeSeries<float, uint32_t>(values) + "\"";
    first_series = false;
  };
  for (int c = 0; c < 3; ++c) {
    const char* n[] = {"x", "y", "z"};
    series(n[c], [&](const auto& r) { return r[x + c]; });
  }
  for (int c = 0; c < 4; ++c) {
    const char* n[] = {"qw", "qx", "qy", "qz"};
    series(n[c], [&](const auto& r) { return r[qw + c]; });
  }
  if (ref >= 0) {
    // A reference sample the page cannot hold is a gap in the path.
    for (int c = 0; c < 3; ++c) {
      const char* n[] = {"rx", "ry", "rz"};
      series(n[c], [&](const auto& r) {
        return Showable(r[ref + c]) ? r[ref + c] : std::numeric_limits<double>::quiet_NaN();
      });
    }
    series("ep", [&](const auto& r) {
      const Eigen::Vector3d e(r[x] - r[ref], r[x + 1] - r[ref + 1], r[x + 2] - r[ref + 2]);
      return Showable(e.norm()) ? e.norm() : std::numeric_limits<double>::quiet_NaN();
    });
  }
  if (ex >= 0)
    series("eR", [&](const auto& r) {
      return std::sqrt(r[ex] * r[ex] + r[ex + 1] * r[ex + 1] + r[ex + 2] * r[ex + 2]);
    });
  if (thrust >= 0) series("thrust", [&](const auto& r) { return r[thrust]; });
  // Tilt and yaw error against the desired attitude, when logged.
  if (dw >= 0 || r00 >= 0) {
    auto R = [&](const std::vector<double>& r) {
      Eigen::Matrix3d R_WB = Eigen::Quaterniond(r[qw], r[qw + 1], r[qw + 2], r[qw + 3])
                                 .normalized()
                                 .toRotationMatrix();
      Eigen::Matrix3d R_WD;
      if (dw >= 0) {
        R_WD = Eigen::Quaterniond(r[dw], r[dw + 1], r[dw + 2], r[dw + 3])
                   .normalized()
                   .toRotationMatrix();
      } else {
        for (int c = 0; c < 9; ++c) R_WD(c % 3, c / 3) = r[r00 + c];  // column-major
      }
      return std::make_pair(R_WB, R_WD);
    };
    series("tilt_deg", [&](const auto& r) {
      const auto [B, D] = R(r);
      const double c = std::clamp(B.col(2).dot(D.col(2)), -1.0, 1.0);
      return std::acos(c) * 180.0 / M_PI;
    });
    series("yaw_err_deg", [&](const auto& r) {
      const auto [B, D] = R(r);
      const double yb = std::atan2(B(1, 0), B(0, 0)), yd = std::atan2(D(1, 0), D(0, 0));
      return std::remainder(yb - yd, 2 * M_PI) * 180.0 / M_PI;
    });
  }
  return s + "}}";
}

void CopyFile(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::copy_file(from, to, fs::copy_options::overwrite_existing, ec);
  if (ec) throw std::runtime_error("cannot copy " + from.string() + " to " + to.string());
}

// A folder being written, removed unless Keep() is called: a failure
// leaves no half-built page behind.
class TemporaryFolder {
 public:
  explicit TemporaryFolder(fs::path path) : path_(std::move(path)) {
    std::error_code ec;
    fs::remove_all(path_, ec);
    if (!fs::create_directory(path_, ec) || ec)
      throw InputError("cannot write '" + path_.string() + "': " +
                       (ec ? ec.message() : std::string("it exists")));
  }
  ~TemporaryFolder() {
    std::error_code ec;
    if (!kept_) fs::remove_all(path_, ec);
  }
  TemporaryFolder(const TemporaryFolder&) = delete;
  TemporaryFolder& operator=(const TemporaryFolder&) = delete;
  const fs::path& path() const { return path_; }
  void Keep() { kept_ = true; }

 private:
  fs::path path_;
  bool kept_ = false;
};

// Puts the finished folder `from` in place of `to` (absent or a folder):
// swapped in one step where the file system can (renameat2), else `to`
// moved aside first; the old page is removed.
void ReplaceFolder(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(to, ec))) {
    if (std::rename(from.c_str(), to.c_str()) != 0)
      throw InputError("cannot write '" + to.string() + "': " + std::strerror(errno));
    return;
  }
  if (renameat2(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(), RENAME_EXCHANGE) == 0) {
    fs::remove_all(from, ec);  // the old page, now at `from`
    return;
  }
  const fs::path old = from.string() + ".old";
  fs::remove_all(old, ec);
  if (std::rename(to.c_str(), old.c_str()) != 0 || std::rename(from.c_str(), to.c_str()) != 0)
    throw InputError("cannot write '" + to.string() + "': " + std::strerror(errno));
  fs::remove_all(old, ec);
}

}  // namespace

std::string WriteView(const std::string& dir_name, double rate_hz) {
  if (!std::isfinite(rate_hz) || rate_hz <= 0)
    throw InputError("--rate " + Shortest(rate_hz) + ": must be a positive number of samples "
                     "per second");
  const fs::path dir(dir_name);
  std::error_code ec;
  if (!fs::exists(dir, ec)) throw InputError(dir_name + ": no such folder");
  if (!fs::is_directory(dir, ec)) throw InputError(dir_name + ": not a folder");
  // A folder its command did not finish holds INCOMPLETE (OutputFolder).
  if (fs::exists(dir / "INCOMPLETE", ec)) {
    std::ifstream in(dir / "INCOMPLETE");
    std::string who;
    std::getline(in, who);
    throw InputError(dir_name + ": holds INCOMPLETE (" + (who.empty() ? "no text" : who) +
                     "): the command writing it did not finish; run it again");
  }
  const fs::path out = dir / "view";
  if (fs::exists(fs::symlink_status(out, ec)) && !fs::is_directory(out, ec))
    throw InputError(out.string() + ": exists and is not a folder; move it away (roterr view "
                                    "writes its page there)");
  const std::vector<Run> runs = FindRuns(dir);
  if (runs.empty())
    throw InputError(dir_name + ": no runs to view (runs/*.csv of roterr reproduce, log.csv of "
                                "roterr run, or runs/*/log.csv of roterr sweep)");
  // Every run is read and checked before anything is written.
  std::string data = "window.ROTERR_DATA = {\"source\":" + Quote(fs::absolute(dir).string()) +
                     ",\"rate_hz\":";
  AppendNumber(data, rate_hz);
  data += ",\"runs\":[";
  size_t extra = 0;
  for (size_t i = 0; i < runs.size(); ++i) {
    const Table t = ReadCsv(dir / runs[i].file);
    const auto c = kColors.find(runs[i].label);
    const std::string color =
        c != kColors.end() ? c->second : kExtraColors[extra++ % kExtraColors.size()];
    if (i) data += ",\n";
    data += RunData(runs[i], t, rate_hz, color);
  }
  data += "]};\n";
  // The page and its libraries: tools/viewer/ in the source tree (npm's
  // node_modules there, from scripts/install-deps.sh), or the installed
  // share/roterr/viewer/.
  const fs::path page = fs::path(FindToolScript("viewer/index.html")).parent_path();
  const std::vector<std::pair<std::string, std::vector<std::string>>> vendor = {
      {"three.min.js", {"vendor/three.min.js", "node_modules/three/build/three.min.js"}},
      {"OrbitControls.js",
       {"vendor/OrbitControls.js", "node_modules/three/examples/js/controls/OrbitControls.js"}},
      {"uPlot.iife.min.js",
       {"vendor/uPlot.iife.min.js", "node_modules/uplot/dist/uPlot.iife.min.js"}},
      {"uPlot.min.css", {"vendor/uPlot.min.css", "node_modules/uplot/dist/uPlot.min.css"}}};
  // Written into a sibling folder, put in place of view/ when complete.
  TemporaryFolder tmp(dir / (".view.tmp." + std::to_string(getpid())));
  for (const auto& [name, places] : vendor) {
    bool found = false;
    for (const std::string& p : places)
      if (fs::is_regular_file(page / p, ec)) {
        CopyFile(page / p, tmp.path() / name);
        found = true;
        break;
      }
    if (!found)
      throw std::runtime_error("roterr view needs " + name + " (three.js and uPlot from npm), "
                               "not found in " + page.string() + "/node_modules; run "
                               "scripts/install-deps.sh (it runs npm ci in tools/viewer)");
  }
  for (const char* f : {"viewer.js", "viewer.css", "index.html"})
    CopyFile(page / f, tmp.path() / f);
  WriteFileAtomically((tmp.path() / "data.js").string(), data);
  ReplaceFolder(tmp.path(), out);
  tmp.Keep();
  return (out / "index.html").string();
}

}  // namespace roterr::cli
