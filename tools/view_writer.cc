// `roterr view`: the browser replay of a folder's runs (tools/viewer/).

#include "roterr/tools/view_writer.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "roterr/framework/csv_writer.h"
#include "roterr/tools/csv_read.h"
#include "roterr/framework/errors.h"
#include "roterr/tools/plot_runner.h"

namespace roterr::cli {
namespace {

namespace fs = std::filesystem;

// The static figures' colours (tools/plot_paper.py).
const std::map<std::string, std::string> kColors = {
    {"A", "#d62728"}, {"B", "#1f77b4"}, {"C", "#2ca02c"}, {"D", "#8c564b"},
    {"E", "#ff7f0e"}, {"F", "#9467bd"}, {"G", "#17becf"}, {"ZYX", "#7f7f7f"}};
const std::vector<std::string> kExtraColors = {"#e377c2", "#bcbd22", "#393b79", "#637939",
                                               "#8c6d31", "#843c39", "#7b4173", "#3182bd"};

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  int Col(std::initializer_list<const char*> names) const {
    for (const char* n : names)
      for (size_t i = 0; i < header.size(); ++i)
        if (header[i] == n) return static_cast<int>(i);
    return -1;
  }
};

Table ReadCsv(const fs::path& p) {
  std::ifstream in(p);
  if (!in) throw InputError(p.string() + ": cannot read");
  Table t;
  std::string line;
  if (!std::getline(in, line)) throw InputError(p.string() + ": empty");
  t.header = SplitCsvLine(line);
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty() || line == "\r") continue;
    const std::vector<std::string> cells = SplitCsvLine(line);
    const std::string where = p.string() + ":" + std::to_string(number);
    if (cells.size() != t.header.size())
      throw InputError(where + ": " + std::to_string(cells.size()) + " cells; the header has " +
                       std::to_string(t.header.size()));
    std::vector<double> r(cells.size());
    // An empty cell is no value (NaN, drawn as a gap), never a zero.
    for (size_t i = 0; i < cells.size(); ++i)
      r[i] = CsvNumber(cells[i], where + ", column " + t.header[i]);
    t.rows.push_back(std::move(r));
  }
  return t;
}

struct Run {
  std::string experiment, label, file;
  std::vector<double> goal;  // the set-point reference's p_W, when known
};

// The set-point goal of a resolved diagram (run.json's "diagram").
std::vector<double> GoalOf(const nlohmann::json& diagram) {
  if (!diagram.is_object() || !diagram.contains("blocks") || !diagram["blocks"].is_array())
    return {};
  for (const auto& b : diagram["blocks"])
    if (b.value("type", "") == "setpoint_reference" && b.contains("params") &&
        b["params"].contains("p_W") && b["params"]["p_W"].is_array() &&
        b["params"]["p_W"].size() == 3)
      return b["params"]["p_W"].get<std::vector<double>>();
  return {};
}

std::vector<Run> FindRuns(const fs::path& dir) {
  std::vector<Run> runs;
  std::error_code ec;
  // roterr reproduce's run.json names each run's CSV and experiment.
  if (std::ifstream in(dir / "run.json"); in) {
    try {
      const nlohmann::json j = nlohmann::json::parse(in);
      if (j.contains("runs") && j["runs"].is_array()) {
        for (const auto& r : j["runs"]) {
          if (!r.contains("csv") || !r.contains("experiment")) continue;
          const std::string csv = r["csv"], experiment = r["experiment"];
          const std::string stem = fs::path(csv).stem().string();
          const std::string label = stem.rfind(experiment + "_", 0) == 0
                                        ? stem.substr(experiment.size() + 1)
                                        : stem;
          runs.push_back({experiment, label, csv,
                          r.contains("diagram") ? GoalOf(r["diagram"]) : std::vector<double>{}});
        }
        if (!runs.empty()) return runs;
      }
    } catch (const nlohmann::json::exception&) {
      // Not reproduce's: look at the files.
    }
  }
  if (fs::is_regular_file(dir / "log.csv", ec)) {
    std::vector<double> goal;
    if (std::ifstream in(dir / "run.json"); in) {
      try {
        const nlohmann::json j = nlohmann::json::parse(in);
        if (j.contains("diagram")) goal = GoalOf(j["diagram"]);
      } catch (const nlohmann::json::exception&) {
      }
    }
    runs.push_back({"run", "run", "log.csv", goal});
  }
  if (fs::is_directory(dir / "runs", ec)) {
    std::vector<fs::path> entries;
    for (const auto& e : fs::directory_iterator(dir / "runs")) entries.push_back(e.path());
    std::sort(entries.begin(), entries.end());
    for (const fs::path& e : entries) {
      if (e.extension() == ".csv") {
        // reproduce: <experiment key>_<metric label>.csv; the label is the
        // part after the last underscore.
        const std::string stem = e.stem().string();
        const size_t u = stem.rfind('_');
        runs.push_back({u == std::string::npos ? "runs" : stem.substr(0, u),
                        u == std::string::npos ? stem : stem.substr(u + 1),
                        "runs/" + e.filename().string(), {}});
      } else if (fs::is_regular_file(e / "log.csv", ec)) {
        runs.push_back({"worst runs", e.filename().string(),
                        "runs/" + e.filename().string() + "/log.csv", {}});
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

// One run as a JSON object: decimated time, position, quaternion and the
// plotted signals.
std::string RunJson(const Run& run, Table t, double rate_hz, const std::string& color) {
  // A logged rotation R_WB (columns R00, R10, ..., column-major) as a
  // quaternion, when the log has no quaternion.
  if (t.Col({"qw", "state.qw"}) < 0) {
    const int r00 = t.Col({"R_WB.R00"});
    if (r00 >= 0) {
      for (const char* c : {"qw", "qx", "qy", "qz"}) t.header.push_back(c);
      for (auto& row : t.rows) {
        Eigen::Matrix3d R;
        for (int c = 0; c < 9; ++c) R(c % 3, c / 3) = row[r00 + c];
        const Eigen::Quaterniond q(R);
        row.insert(row.end(), {q.w(), q.x(), q.y(), q.z()});
      }
    }
  }
  const int time = t.Col({"time_s", "time"});
  const int x = t.Col({"x_m", "state.px", "position_W.x"}), qw = t.Col({"qw", "state.qw"});
  const int ex = t.Col({"eR_x", "e_R.x", "e_R_B.x"});
  const int thrust = t.Col({"thrust_N"});
  const int dw = t.Col({"qdes_w"}), r00 = t.Col({"R_WD.R00"});
  if (time < 0 || x < 0 || qw < 0)
    throw InputError(run.file + ": needs the columns time, position (x_m, state.px or "
                                "position_W.x) and attitude (qw, state.qw or R_WB.R00...): log "
                                "the plant's state or its position_W and R_WB");
  // Every k-th sample for rate_hz, and the last one.
  const double dt = t.rows.size() > 1 ? t.rows[1][time] - t.rows[0][time] : 1.0;
  const size_t k = std::max<size_t>(1, static_cast<size_t>(std::llround(1.0 / (rate_hz * dt))));
  std::vector<size_t> picked;
  for (size_t i = 0; i < t.rows.size(); i += k) picked.push_back(i);
  if (!t.rows.empty() && picked.back() != t.rows.size() - 1) picked.push_back(t.rows.size() - 1);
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

}  // namespace

std::string WriteView(const std::string& dir_name, double rate_hz) {
  const fs::path dir(dir_name);
  const std::vector<Run> runs = FindRuns(dir);
  if (runs.empty())
    throw InputError(dir_name + ": no runs to view (runs/*.csv of roterr reproduce, log.csv of "
                                "roterr run, or runs/*/log.csv of roterr sweep)");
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
  const fs::path out = dir / "view";
  fs::create_directories(out);
  std::error_code ec;
  for (const auto& [name, places] : vendor) {
    bool found = false;
    for (const std::string& p : places)
      if (fs::is_regular_file(page / p, ec)) {
        CopyFile(page / p, out / name);
        found = true;
        break;
      }
    if (!found)
      throw std::runtime_error("roterr view needs " + name + " (three.js and uPlot from npm), "
                               "not found in " + page.string() + "/node_modules; run "
                               "scripts/install-deps.sh (it runs npm ci in tools/viewer)");
  }
  for (const char* f : {"viewer.js", "viewer.css"}) CopyFile(page / f, out / f);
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
    data += RunJson(runs[i], t, rate_hz, color);
  }
  data += "]};\n";
  WriteFileAtomically((out / "data.js").string(), data);
  CopyFile(page / "index.html", out / "index.html");
  return (out / "index.html").string();
}

}  // namespace roterr::cli
