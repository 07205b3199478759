#include "roterr/tools/sweep_results.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <tuple>

#include "roterr/framework/csv_writer.h"
#include "roterr/framework/errors.h"
#include "roterr/framework/parameters.h"
#include "roterr/tools/cli_common.h"
#include "roterr/tools/csv_read.h"
#include "roterr/tools/plot_runner.h"
#include "roterr/version.h"

namespace roterr::cli {

namespace fs = std::filesystem;

void ClearSweepOutputs(const std::string& dir) {
  std::error_code ec;
  fs::remove_all(dir + "/runs", ec);
  for (const char* f : {"summary.csv", "summary.md"}) fs::remove(dir + "/" + f, ec);
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const std::string ext = it->path().extension().string();
    if (name.rfind("sweep_", 0) == 0 && (ext == ".png" || ext == ".svg") &&
        it->is_regular_file(ec))
      fs::remove(it->path(), ec);
  }
}

std::string SweepRowProblem(const SweepSpec& spec, int64_t num_runs, int64_t index,
                            const std::string& line) {
  if (index >= num_runs)
    return "run " + std::to_string(index) + " is beyond the sweep (runs 0 to " +
           std::to_string(num_runs - 1) + ")";
  const std::vector<std::string> cells = SplitCsvLine(line);
  const std::vector<std::string> axes = spec.AxisColumns(), want = spec.AxisCells(index);
  const std::vector<RunMeasures::Field>& fields = RunMeasures::Fields();
  if (cells.size() != 1 + axes.size() + fields.size())
    return "run " + std::to_string(index) + " has " + std::to_string(cells.size()) +
           " cells; the sweep's rows have " + std::to_string(1 + axes.size() + fields.size());
  for (size_t a = 0; a < axes.size(); ++a)
    if (cells[1 + a] != want[a])
      return "run " + std::to_string(index) + ": " + axes[a] + " is '" + cells[1 + a] +
             "', but the sweep file gives run " + std::to_string(index) + " '" + want[a] + "'";
  for (size_t f = 0; f < fields.size(); ++f) {
    const std::string& c = cells[1 + axes.size() + f];
    const std::string name = fields[f].name;
    if (fields[f].flag != nullptr && c != "0" && c != "1")
      return "run " + std::to_string(index) + ": " + name + " is '" + c + "', not 0 or 1";
    if (fields[f].number != nullptr && !c.empty()) {
      // The sweep writes a measure without a value as an empty cell, never
      // as nan or inf.
      char* end = nullptr;
      const double v = std::strtod(c.c_str(), &end);
      if (end != c.c_str() + c.size() || !std::isfinite(v))
        return "run " + std::to_string(index) + ": " + name + " is '" + c +
               "', not a finite number (a measure without a value is an empty cell)";
    }
  }
  return "";
}

SweepTable ReadSweepTable(const std::string& path, bool partial, const SweepRowCheck* check) {
  // Lines of at most 1 MiB and (with `check`) no more rows than the sweep
  // has runs: an endless stream in the file's place (a pipe, /dev/zero) is
  // refused as soon as it passes either.
  constexpr size_t kMaxLineBytes = 1u << 20;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read: " + std::strerror(errno));
  SweepTable t;
  t.path = path;
  bool first = true;
  int64_t number = 0;
  std::string line;
  auto take = [&](bool complete) {
    ++number;
    if (!complete && partial) return;
    line += '\n';
    if (first) {
      t.header = line;
      first = false;
      return;
    }
    const size_t comma = line.find(',');
    int64_t index = -1;
    const std::string cell = line.substr(0, comma);
    const auto [ptr, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), index);
    if (cell.empty() || ptr != cell.data() + cell.size() || ec != std::errc() || index < 0)
      throw InputError(path + ":" + std::to_string(number) + ": not a sweep row (its first cell '" +
                       cell.substr(0, 40) + "' is not a run index)");
    if (t.lines.count(index))
      throw InputError(path + ":" + std::to_string(number) + ": run " + std::to_string(index) +
                       " appears twice");
    if (check != nullptr) {
      // Indices below num_runs, each once: never more rows than runs.
      std::string problem;
      if (check->spec != nullptr) {
        problem = SweepRowProblem(*check->spec, check->num_runs, index, line);
      } else if (index >= check->num_runs) {
        problem = "run " + std::to_string(index) + " is beyond the sweep (runs 0 to " +
                  std::to_string(check->num_runs - 1) + ")";
      }
      if (!problem.empty())
        throw InputError(path + ":" + std::to_string(number) + ": " + problem +
                         "; the file was changed or is another sweep's");
    }
    t.lines[index] = std::move(line);
  };
  char buffer[1 << 16];
  line.clear();
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    const char* p = buffer;
    const char* end = buffer + in.gcount();
    while (p < end) {
      const char* nl = static_cast<const char*>(std::memchr(p, '\n', static_cast<size_t>(end - p)));
      const char* stop = nl != nullptr ? nl : end;
      line.append(p, stop);
      if (line.size() > kMaxLineBytes)
        throw InputError(path + ":" + std::to_string(number + 1) +
                         ": a line longer than 1 MiB; not a sweep table");
      if (nl == nullptr) break;
      take(true);
      line.clear();
      p = nl + 1;
    }
  }
  if (in.bad()) throw InputError(path + ": cannot read: " + std::strerror(errno));
  if (!line.empty()) take(false);
  if (first) throw InputError(path + ": empty (no header line)");
  return t;
}

namespace {


struct Parsed {
  std::string path;
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;
  int Column(const std::string& name) const {
    for (size_t i = 0; i < columns.size(); ++i)
      if (columns[i] == name) return static_cast<int>(i);
    return -1;
  }
};

Parsed Parse(const SweepTable& t) {
  Parsed p;
  p.path = t.path;
  p.columns = SplitCsvLine(t.header);
  for (const auto& [i, line] : t.lines) {
    p.rows.push_back(SplitCsvLine(line));
    if (p.rows.back().size() != p.columns.size())
      throw InputError(t.path + ": run " + std::to_string(i) + " has " +
                       std::to_string(p.rows.back().size()) + " cells; the header has " +
                       std::to_string(p.columns.size()));
  }
  return p;
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const size_t rank = static_cast<size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::clamp<size_t>(rank, 1, v.size()) - 1];
}

std::string Cell(double v) { return std::isfinite(v) ? FormatNumber(v) : std::string(); }

// Rounded for the Markdown table (the CSV keeps every digit).
std::string Short(double v, int digits = 3) {
  if (!std::isfinite(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

struct GroupStats {
  std::string name;
  int64_t runs = 0, converged = 0, diverged = 0;
  std::vector<double> settling;
  // RMS position errors against the reference (runs that did not diverge).
  std::vector<double> rms_m;
  double worst_path_m = 0, worst_attitude_deg = 0;
  // Worst first: diverged, then not converged (largest final error), then
  // the slowest to settle.
  std::vector<std::pair<std::tuple<int, double>, int64_t>> ranking;
};

std::vector<GroupStats> Summarize(const Parsed& p, const std::vector<int>& group_columns) {
  const int conv = p.Column("converged"), settle = p.Column("settling_time_s"),
            path = p.Column("max_path_error_m"), div = p.Column("diverged"),
            fin = p.Column("final_position_error_m"), att = p.Column("max_attitude_error_deg"),
            dtime = p.Column("diverged_time_s"), rms = p.Column("rms_position_error_m");
  if (conv < 0 || settle < 0 || path < 0 || div < 0 || fin < 0 || att < 0 || dtime < 0 ||
      rms < 0)
    throw InputError("the sweep CSV lacks the measure columns");
  std::map<std::string, GroupStats> groups;
  std::vector<std::string> order;
  for (const auto& r : p.rows) {
    auto Num = [&](int c) {
      return CsvNumber(r[c], p.path + ": run " + r[0] + ", column " + p.columns[c]);
    };
    std::string name;
    for (int c : group_columns) name += (name.empty() ? "" : " ") + r[c];
    if (group_columns.empty()) name = "all";
    if (!groups.count(name)) order.push_back(name);
    GroupStats& g = groups[name];
    g.name = name;
    ++g.runs;
    const bool converged = r[conv] == "1", diverged = r[div] == "1";
    g.converged += converged;
    g.diverged += diverged;
    if (converged) g.settling.push_back(Num(settle));
    if (!diverged && !r[rms].empty()) g.rms_m.push_back(Num(rms));
    if (!r[path].empty()) g.worst_path_m = std::max(g.worst_path_m, Num(path));
    if (!r[att].empty()) g.worst_attitude_deg = std::max(g.worst_attitude_deg, Num(att));
    const int64_t index = std::stoll(r[0]);
    std::tuple<int, double> key =
        diverged ? std::make_tuple(0, Num(dtime))
        : !converged ? std::make_tuple(1, -Num(fin))
                     : std::make_tuple(2, -Num(settle));
    g.ranking.push_back({key, index});
  }
  std::vector<GroupStats> out;
  for (const std::string& n : order) {
    GroupStats g = groups[n];
    std::sort(g.ranking.begin(), g.ranking.end());
    out.push_back(std::move(g));
  }
  return out;
}

void WriteSummary(const std::string& dir, const std::string& group_label,
                  const std::vector<GroupStats>& groups, const std::string& sweep_file,
                  int64_t num_runs) {
  std::string csv = CsvLine({group_label, "runs", "converged", "failure_rate", "diverged",
                             "settling_median_s", "settling_p90_s", "settling_worst_s",
                             "worst_path_error_m", "worst_attitude_error_deg",
                             "rms_error_median_m", "rms_error_worst_m"});
  std::string md = "# Sweep summary\n\n`" + sweep_file + "`: " + std::to_string(num_runs) +
                   " runs; roterr " + ROTERR_VERSION + " (" + ROTERR_GIT_REVISION + ") on " +
                   CpuModelName() +
                   ".\n\nFailure: not converged by the end (diverged runs included). Settling "
                   "times over the converged runs. RMS error: the position error against the "
                   "reference (after measures.startup_s), over the runs that did not "
                   "diverge.\n\n| " + group_label +
                   " | runs | failure rate | diverged | settling median [s] | settling p90 [s] "
                   "| settling worst [s] | worst path error [m] | RMS error median [m] | RMS "
                   "error worst [m] |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const GroupStats& g : groups) {
    const double failure = 1.0 - static_cast<double>(g.converged) / static_cast<double>(g.runs);
    const double rms_med = Percentile(g.rms_m, 0.5),
                 rms_worst = g.rms_m.empty() ? NAN : *std::max_element(g.rms_m.begin(), g.rms_m.end());
    const double med = Percentile(g.settling, 0.5), p90 = Percentile(g.settling, 0.9),
                 worst = g.settling.empty() ? NAN
                                            : *std::max_element(g.settling.begin(),
                                                                g.settling.end());
    csv += CsvLine({g.name, std::to_string(g.runs), std::to_string(g.converged), Cell(failure),
                    std::to_string(g.diverged), Cell(med), Cell(p90), Cell(worst),
                    Cell(g.worst_path_m), Cell(g.worst_attitude_deg), Cell(rms_med),
                    Cell(rms_worst)});
    char rate[32];
    std::snprintf(rate, sizeof rate, "%.2f %%", 100 * failure);
    md += "| " + g.name + " | " + std::to_string(g.runs) + " | " + rate + " | " +
          std::to_string(g.diverged) + " | " + Short(med) + " | " + Short(p90) + " | " +
          Short(worst) + " | " + Short(g.worst_path_m) + " | " + Short(rms_med) + " | " +
          Short(rms_worst) + " |\n";
  }
  WriteFileAtomically(dir + "/summary.csv", csv);
  WriteFileAtomically(dir + "/summary.md", md);
}

std::string SafeName(const std::string& s) {
  std::string out;
  for (char c : s) out += std::isalnum(static_cast<unsigned char>(c)) || c == '-' ? c : '_';
  return out.empty() ? "all" : out;
}

// The columns a summary groups by: the named axis's, or metric.type's when
// swept, or none.
std::vector<int> GroupColumns(const Parsed& p, const std::string& group_by,
                              std::string* label) {
  std::vector<int> cols;
  auto add_prefix = [&](const std::string& name) {
    for (size_t i = 0; i < p.columns.size(); ++i)
      if (p.columns[i] == name || p.columns[i].rfind(name + ".", 0) == 0)
        cols.push_back(static_cast<int>(i));
  };
  if (!group_by.empty()) {
    add_prefix(group_by);
    if (cols.empty()) {
      std::vector<std::string> axes;
      const int first_measure = p.Column("converged");
      for (int i = 1; i < first_measure; ++i) axes.push_back(p.columns[i]);
      throw InputError("--group-by " + group_by + ": no such axis; the axes' columns are: " +
                       JoinNames(axes));
    }
    *label = group_by;
    return cols;
  }
  add_prefix("metric.type");
  *label = cols.empty() ? "group" : "metric.type";
  return cols;
}

}  // namespace

void FinalizeSweepFolder(const std::string& dir, const SweepTable& table,
                         const SweepRunner* runner,
              const std::string& group_by, int worst, bool plot, const std::string& sweep_file,
              int64_t num_runs, std::vector<std::string>* written) {
  const Parsed p = Parse(table);
  std::string label;
  const std::vector<int> cols = GroupColumns(p, group_by, &label);
  const std::vector<GroupStats> groups = Summarize(p, cols);
  WriteSummary(dir, label, groups, sweep_file, num_runs);
  written->push_back("summary.csv");
  written->push_back("summary.md");
  if (runner != nullptr && worst > 0) {
    std::error_code ec;
    fs::remove_all(dir + "/runs", ec);
    int64_t n = 0;
    for (const GroupStats& g : groups)
      for (size_t k = 0; k < g.ranking.size() && k < static_cast<size_t>(worst); ++k) {
        const int64_t index = g.ranking[k].second;
        runner->RunLogged(index, dir + "/runs/" + SafeName(g.name) + "-worst" +
                                     std::to_string(k + 1) + "-run" + std::to_string(index));
        ++n;
      }
    written->push_back("runs/ (" + std::to_string(n) + " worst runs with full logs)");
  }
  if (plot) {
    RunPlotScript("plot_sweep.py",
                  {dir + "/sweep.csv", "--out", dir, "--group", label},
                  JoinNames(*written) + " in " + dir);
    written->push_back("figures (PNG + SVG)");
  }
}


}  // namespace roterr::cli
