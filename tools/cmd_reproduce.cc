// `roterr reproduce`: the paper's three experiments for every metric.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <thread>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "roterr/blocks/firmware_controllers.h"
#include "roterr/diagrams/block_types.h"
#include "roterr/diagrams/diagram_loader.h"
#include "roterr/diagrams/paper_diagrams.h"
#include "roterr/diagrams/paper_experiments.h"
#include "roterr/diagrams/plugins.h"
#include "roterr/framework/csv_writer.h"
#include "roterr/framework/parallel_for.h"
#include "roterr/version.h"
#include "roterr/tools/cli_common.h"
#include "roterr/tools/commands.h"
#include "roterr/tools/diagram_dirs.h"
#include "roterr/tools/plot_runner.h"
#include "roterr/tools/view_writer.h"

namespace roterr::cli {
namespace {

struct ReproduceOptions {
  std::string out = "out/paper";
  std::string plant = "simbody";
  std::string diagrams;  // folder of the experiment files; "" finds it
  std::string report;    // Markdown tables for docs/results.md; "" none
  int jobs = 0;
  bool plot = true;
  bool view = false;  // also write OUT/view
  std::string controllers = "paper";  // --controllers: also fly these
  std::string metrics;                // --metrics: "" for Table I's eight
};

// One metric of --metrics: a catalogue metric (Table I) or a block type of
// a plugin or of one's own registry, flown in the metric block's place.
struct MetricChoice {
  std::optional<MetricId> id;  // a catalogue metric
  std::string type;            // the block type, for any other
  std::string label;           // the letter or the type name: files, tables
  std::string name;            // the catalogue's name, or the type's doc
};

// --metrics: comma-separated catalogue letters or names and registered
// block types, each once; "" gives Table I's eight in the paper's order.
std::vector<MetricChoice> ParseMetrics(const std::string& list) {
  std::vector<MetricChoice> out;
  if (list.empty()) {
    for (MetricId id : PaperMetrics())
      out.push_back({id, "", std::string(MetricLetter(id)), std::string(MetricName(id))});
    return out;
  }
  size_t start = 0;
  while (start <= list.size()) {
    const size_t comma = std::min(list.find(',', start), list.size());
    const std::string name = list.substr(start, comma - start);
    start = comma + 1;
    const PaperMetricChoice r = ResolvePaperMetric(name, "--metrics", "--plugin PATH");
    const MetricChoice c =
        r.id ? MetricChoice{r.id, "", std::string(MetricLetter(*r.id)),
                            std::string(MetricName(*r.id))}
             : MetricChoice{std::nullopt, r.type, r.type, ProjectBlocks().Get(r.type).doc};
    for (const MetricChoice& d : out)
      if (d.label == c.label) throw InputError("--metrics: '" + c.label + "' is listed twice");
    out.push_back(c);
  }
  return out;
}

// A run's metric as the tables show it: letter or type name.
std::string MetricLabel(const RunSummary& s) {
  return s.metric ? std::string(MetricLetter(*s.metric)) : s.metric_label;
}

// --controllers: a comma-separated list of controller.type names
// (docs/controllers.md), each once; "paper" (the paper's law with every
// metric) always runs.
std::vector<std::string> ParseControllers(const std::string& list) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= list.size()) {
    const size_t comma = std::min(list.find(',', start), list.size());
    const std::string name = list.substr(start, comma - start);
    const auto& names = ControllerNames();
    if (std::find(names.begin(), names.end(), name) == names.end() &&
        ProjectBlocks().Find(name) == nullptr)
      throw InputError("--controllers: '" + name + "' is not a controller; they are: " +
                       JoinNames(names) + " (comma-separated, e.g. paper,px4,lee), or a "
                       "plugin's block type with the paper controller's ports");
    if (std::find(out.begin(), out.end(), name) != out.end())
      throw InputError("--controllers: '" + name + "' is listed twice");
    if (name != "paper") out.push_back(name);
    start = comma + 1;
  }
  return out;
}

// What plot_paper.py --stdin reads: for each of the main runs a line
// "<experiment key> <metric letter> <n>\n" and n rows of the columns
// kPlotColumns as raw doubles, then "END\n". Every 5th sample (5 ms at
// the 1 ms log; the figures are some 1000 pixels wide) and the last one.
constexpr const char* kPlotColumns[] = {"time_s", "x_m",  "y_m",  "z_m",
                                        "roll_deg", "eR_x", "eR_y", "eR_z"};
std::string PlotData(const std::vector<CascadeRun>& runs,
                     const std::vector<std::vector<std::vector<double>>>& rows,
                     const std::vector<const ExperimentSpec*>& which,
                     const std::vector<std::string>& labels, size_t n_main) {
  const std::vector<std::string> header = RunCsvHeader();
  std::vector<size_t> cols;
  for (const char* name : kPlotColumns)
    cols.push_back(static_cast<size_t>(
        std::find(header.begin(), header.end(), name) - header.begin()));
  std::string out;
  for (size_t i = 0; i < n_main && i < runs.size(); ++i) {
    const auto& r = rows[i];
    std::vector<size_t> picked;
    for (size_t k = 0; k < r.size(); k += 5) picked.push_back(k);
    if (!r.empty() && picked.back() != r.size() - 1) picked.push_back(r.size() - 1);
    out += which[i]->key + " " + labels[i] + " " + std::to_string(picked.size()) + "\n";
    for (size_t k : picked)
      for (size_t c : cols) {
        const double v = r[k][c];
        out.append(reinterpret_cast<const char*>(&v), sizeof v);
      }
  }
  out += "END\n";
  return out;
}

// "" for a NaN (an event that did not happen), else %.6g.
std::string Cell(double v, const char* fmt = "%.4g") {
  if (!std::isfinite(v)) return "";
  char b[40];
  std::snprintf(b, sizeof(b), fmt, v);
  return b;
}

std::string MdCell(double v, const char* fmt = "%.3f") {
  return std::isfinite(v) ? Cell(v, fmt) : "not reached";
}

std::string MetricCell(const RunSummary& s) {
  return s.metric ? std::string(MetricLetter(*s.metric)) + " (" +
                        std::string(MetricName(*s.metric)) + ")"
                  : s.metric_label + " (" +
                        (PluginOfType(s.metric_label) ? "plugin " +
                                                            PluginOfType(s.metric_label)->name
                                                      : std::string("own type")) +
                        ")";
}

// One generated block of the report, between markers that
// scripts/update_results.py and the results_doc test look for.
std::string ReportBlock(const std::string& name, const std::string& body) {
  return "<!-- BEGIN roterr report: " + name + " -->\n" + body +
         "<!-- END roterr report: " + name + " -->\n";
}

// The tables of docs/results.md, from the same summaries as summary.csv.
// Nothing here depends on the machine or the run's timing, so a fresh run
// of the same commit gives the same blocks (the results_doc test).
std::string ReportMarkdown(const std::vector<RunSummary>& summaries,
                           const std::vector<RunSummary>& extras,
                           const std::vector<std::string>& extra_labels,
                           const std::string& plant, const std::string& command) {
  std::string md = "<!-- Generated by `" + command + "` (roterr " + ROTERR_VERSION +
                   ", commit " + ROTERR_GIT_REVISION + ", " + CpuModelName() +
                   "). Do not edit the blocks by hand: scripts/update_results.py copies "
                   "them into docs/results.md. -->\n\n";
  md += ReportBlock("plant", "Plant: `" + plant + "`.\n");
  auto of = [&](int experiment) {
    std::vector<const RunSummary*> v;
    for (const auto& s : summaries)
      if (s.experiment == experiment) v.push_back(&s);
    return v;
  };
  double a_settling = 0;
  for (const RunSummary* s : of(1))
    if (*s->metric == MetricId::kA) a_settling = s->roll_settling_s;
  std::string t = "| metric | roll settling time (s): \\|roll\\| stays < 5 deg | "
                  "ratio A / metric | largest tilt error (deg) |\n|---|---|---|---|\n";
  for (const RunSummary* s : of(1))
    t += "| " + MetricCell(*s) + " | " + MdCell(s->roll_settling_s) + " | " +
         MdCell(a_settling / s->roll_settling_s, "%.2f") + " | " +
         MdCell(s->max_tilt_error_deg, "%.1f") + " |\n";
  md += "\n" + ReportBlock("exp1", t);
  t = "| metric | largest \\|x\\| (m) | time to stay within 0.1 m (s) | final yaw error "
      "(deg) |\n|---|---|---|---|\n";
  for (const RunSummary* s : of(2))
    t += "| " + MetricCell(*s) + " | " + MdCell(s->max_abs_x_m) + " | " +
         MdCell(s->time_to_0p1m_s) + " | " + MdCell(s->final_yaw_error_deg, "%.3f") + " |\n";
  md += "\n" + ReportBlock("exp2", t);
  t = "| metric | largest horizontal distance from the diagonal (m) | time to stay within "
      "0.1 m (s) |\n|---|---|---|\n";
  for (const RunSummary* s : of(3))
    t += "| " + MetricCell(*s) + " | " + MdCell(s->max_line_deviation_m) + " | " +
         MdCell(s->time_to_0p1m_s) + " |\n";
  md += "\n" + ReportBlock("exp3", t);
  t = "| experiment | variant | path error (m): largest \\|x\\| in exp. 2, distance from "
      "the diagonal in exp. 3 | final yaw error (deg) |\n|---|---|---|---|\n";
  for (size_t i = 0; i < extras.size(); ++i) {
    const RunSummary& s = extras[i];
    t += "| " + std::to_string(s.experiment) + " | " + extra_labels[i] + " | " +
         MdCell(s.experiment == 2 ? s.max_abs_x_m : s.max_line_deviation_m) + " | " +
         MdCell(s.final_yaw_error_deg, "%.3f") + " |\n";
  }
  md += "\n" + ReportBlock("tilt_only", t);
  const RunSummary* worst = &summaries.front();
  for (const auto& s : summaries)
    if (s.final_position_error_m > worst->final_position_error_m) worst = &s;
  md += "\n" + ReportBlock("convergence",
                           "Every one of the " + std::to_string(summaries.size()) +
                               " runs ends within " +
                               Cell(worst->final_position_error_m, "%.2g") +
                               " m of its goal at 5 s (the largest: metric " +
                               std::string(MetricLetter(*worst->metric)) + " in experiment " +
                               std::to_string(worst->experiment) + ").\n");
  return md;
}

// controllers.csv and controllers.md: the paper's law with each metric and
// each other controller, per experiment, with the columns of its finding.
void WriteControllerTables(const std::string& out, const std::vector<RunSummary>& paper,
                           const std::vector<RunSummary>& others,
                           const std::vector<std::string>& labels, size_t n_paper,
                           const std::string& plant) {
  struct Row {
    std::string controller, metric;
    const RunSummary* s;
  };
  std::vector<Row> rows;
  for (const RunSummary& s : paper)
    rows.push_back({"paper", MetricLabel(s), &s});
  for (size_t i = 0; i < others.size(); ++i) rows.push_back({labels[n_paper + i], "", &others[i]});
  std::string csv =
      "experiment,controller,metric,roll_settling_s,max_tilt_error_deg,max_abs_x_m,"
      "max_line_deviation_m,time_to_0p1m_s,final_position_error_m,final_yaw_error_deg\n";
  std::vector<int> numbers;
  for (const Row& r : rows)
    if (std::find(numbers.begin(), numbers.end(), r.s->experiment) == numbers.end())
      numbers.push_back(r.s->experiment);
  std::sort(numbers.begin(), numbers.end());
  std::string md = "# roterr: the paper's experiments with other controllers\n\n"
                   "Plant: " + plant + ". The paper's law with each metric, then each other "
                   "controller tuned by the rule of docs/controllers.md. Generated by `roterr "
                   "reproduce --controllers`.\n";
  for (int n : numbers) {
    md += "\n## Experiment " + std::to_string(n) + "\n\n| controller | ";
    md += n == 1 ? "roll settling (s) | largest tilt error (deg)"
                 : n == 2 ? "largest \\|x\\| (m) | time to 0.1 m (s)"
                          : "largest distance from the diagonal (m) | time to 0.1 m (s)";
    md += " | final yaw error (deg) |\n|---|---|---|---|\n";
    for (const Row& r : rows) {
      const RunSummary& s = *r.s;
      if (s.experiment != n) continue;
      csv += std::to_string(n) + "," + r.controller + "," + r.metric + "," +
             Cell(s.roll_settling_s) + "," + Cell(s.max_tilt_error_deg) + "," +
             Cell(s.max_abs_x_m) + "," + Cell(s.max_line_deviation_m) + "," +
             Cell(s.time_to_0p1m_s) + "," + Cell(s.final_position_error_m, "%.3g") + "," +
             Cell(s.final_yaw_error_deg, "%.3g") + "\n";
      md += "| " + (r.metric.empty() ? r.controller : "paper, metric " + r.metric) + " | ";
      if (n == 1) {
        md += MdCell(s.roll_settling_s) + " | " + MdCell(s.max_tilt_error_deg, "%.1f");
      } else {
        md += MdCell(n == 2 ? s.max_abs_x_m : s.max_line_deviation_m) + " | " +
              MdCell(s.time_to_0p1m_s);
      }
      md += " | " + MdCell(s.final_yaw_error_deg, "%.3f") + " |\n";
    }
  }
  WriteFileAtomically(out + "/controllers.csv", csv);
  WriteFileAtomically(out + "/controllers.md", md);
}

void Reproduce(const ReproduceOptions& o) {
  const std::vector<std::string> controllers = ParseControllers(o.controllers);
  PlantType plant;
  if (o.plant == "simbody") {
    plant = PlantType::kSimbody;
  } else if (o.plant == "rigid_body") {
    plant = PlantType::kRigidBody;
  } else {
    throw InputError("--plant: '" + o.plant + "' is not one of: simbody, rigid_body");
  }
  int jobs = o.jobs > 0 ? o.jobs : CoreCount();
  // Everything is written after the runs: find out now that it can be.
  CheckWritableFolder(o.out);
  if (!o.report.empty()) {
    const std::string parent = std::filesystem::path(o.report).parent_path().string();
    CheckWritableFolder(parent.empty() ? "." : parent);
  }
  EnsureDirectory(o.out);
  EnsureDirectory(o.out + "/runs");

  // Every run is built from the experiment's diagram file with the metric
  // and plant set, so the files are what is run (tests check that they
  // match PaperConfig + BuildCascade bit for bit).
  const std::string dir = o.diagrams.empty() ? FindPaperDiagramDir() : o.diagrams;
  const auto experiments = PaperExperiments();
  const std::vector<MetricChoice> metrics = ParseMetrics(o.metrics);
  if (!o.metrics.empty() && !o.report.empty())
    throw InputError("--report writes docs/results.md's tables, which show every metric of "
                     "Table I: leave out --metrics");
  MetricParams paper_params;  // F: a_yaw 0.5; D: with the sin yaw term
  paper_params.a_yaw = 0.5;
  paper_params.d_yaw = DYawTerm::kSin;
  std::vector<DiagramSpec> specs;
  std::vector<const ExperimentSpec*> which;
  std::vector<std::string> labels;  // file and table label of each run
  auto chosen = [&](MetricId id) {
    for (const MetricChoice& m : metrics)
      if (m.id == id) return true;
    return false;
  };
  for (const auto& e : experiments)
    for (const MetricChoice& m : metrics) {
      specs.push_back(m.id ? LoadPaperDiagram(dir, e, *m.id, paper_params, plant)
                           : LoadPaperDiagram(dir, e, m.type, plant));
      which.push_back(&e);
      labels.push_back(m.label);
    }
  // Tilt-only variants (no yaw control at all), for exp. 2 and 3: what
  // staying on the line costs in yaw.
  const size_t n_main = specs.size();
  for (const auto& e : experiments) {
    if (e.number == 1) continue;
    if (chosen(MetricId::kD)) {
      MetricParams d = paper_params;
      d.d_yaw = DYawTerm::kNone;
      specs.push_back(LoadPaperDiagram(dir, e, MetricId::kD, d, plant));
      which.push_back(&e);
      labels.push_back("D_none");
    }
    if (chosen(MetricId::kF)) {
      MetricParams f = paper_params;
      f.a_yaw = 0.0;
      specs.push_back(LoadPaperDiagram(dir, e, MetricId::kF, f, plant));
      which.push_back(&e);
      labels.push_back("F_ayaw0");
    }
  }
  // Other controllers (--controllers): each experiment once per controller,
  // the file's metric observing.
  const size_t n_paper = specs.size();
  for (const std::string& c : controllers)
    for (const auto& e : experiments) {
      specs.push_back(LoadPaperDiagram(dir, e, MetricId::kE, paper_params, plant, c));
      which.push_back(&e);
      labels.push_back(c);
    }
  // No more threads than runs: the count reported is the count used.
  jobs = std::min<int>(jobs, static_cast<int>(specs.size()));
  spdlog::info("running {} simulations ({} experiments x {} metrics{}, {} plant) on {} thread{}",
               specs.size(), experiments.size(), metrics.size(),
               controllers.empty() ? std::string()
                                   : " and " + std::to_string(controllers.size()) +
                                         " other controller" +
                                         (controllers.size() > 1 ? "s" : ""),
               o.plant, jobs, jobs > 1 ? "s" : "");
  spdlog::debug("experiment files from {}", dir);
  const auto t0 = std::chrono::steady_clock::now();
  // The figures' Python starts now, so that its start-up (importing
  // matplotlib) overlaps the simulations; it draws once the data arrives.
  // If it cannot start (no python3), the runs and files are still
  // written and the error comes at the end, as for a missing matplotlib.
  const std::string written = "The CSV files are written in '" + o.out + "'.";
  std::optional<PlotProcess> plot;
  std::string plot_error;
  if (o.plot) {
    std::string names;
    for (const MetricChoice& m : metrics)
      names += (names.empty() ? "" : ",") + m.label + ":" +
               (m.id ? m.name
                     : PluginOfType(m.type) ? "plugin " + PluginOfType(m.type)->name
                                            : std::string("own type"));
    try {
      plot.emplace("plot_paper.py",
                   std::vector<std::string>{"--dir", o.out, "--names", names, "--stdin"},
                   written);
    } catch (const std::runtime_error& e) {
      plot_error = e.what();
    }
  }
  const std::vector<CascadeRun> runs = RunAllCascadeDiagrams(specs, jobs);
  const double sim_wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  OutputFolder folder(o.out, "roterr reproduce --plant " + o.plant);
  std::vector<RunSummary> summaries;
  const std::vector<std::string> header = RunCsvHeader();
  std::vector<RunSummary> extras;
  std::vector<RunSummary> controller_summaries;  // --controllers, in order
  for (size_t i = 0; i < runs.size(); ++i)
    (i < n_main ? summaries : i < n_paper ? extras : controller_summaries)
        .push_back(Summarize(*which[i], runs[i]));
  std::vector<std::vector<std::vector<double>>> rows(runs.size());
  ParallelFor(runs.size(), jobs, [&](size_t i) { rows[i] = RunCsvRows(runs[i]); });
  // The figures' data goes to the script from a thread of its own: the
  // pipe takes it only as fast as the script reads, which starts once
  // matplotlib is imported, and the CSV files are written meanwhile
  // instead of while the figures are drawn (both need the cores).
  std::thread sender;
  // Joined on every way out of this scope (a CSV that cannot be written
  // throws): the script reads all of its input, or has exited (EPIPE).
  struct Joiner {
    std::thread& t;
    ~Joiner() {
      if (t.joinable()) t.join();
    }
  } joiner{sender};
  if (plot) {
    sender = std::thread([&plot, data = PlotData(runs, rows, which, labels, n_main)] {
      plot->Send(data);
      plot->CloseInput();
    });
  }
  // The run CSVs are some 80 MB of text: format them on every thread but
  // the one the figures' script imports matplotlib on.
  ParallelFor(runs.size(), plot ? std::max(1, jobs - 1) : jobs, [&](size_t i) {
    WriteCsv(o.out + "/runs/" + which[i]->key + "_" + labels[i] + ".csv", header, rows[i]);
  });
  if (sender.joinable()) sender.join();

  // summary.csv: every number for every run.
  std::string csv =
      "experiment,metric,metric_name,roll_settling_s,max_tilt_error_deg,max_abs_x_m,"
      "max_line_deviation_m,time_to_0p1m_s,final_position_error_m,final_yaw_error_deg,"
      "wall_time_s\n";
  for (const auto& s : summaries) {
    csv += std::to_string(s.experiment) + "," + MetricLabel(s) + "," +
           (s.metric ? std::string(MetricName(*s.metric)) : s.metric_label) + "," +
           Cell(s.roll_settling_s) + "," +
           Cell(s.max_tilt_error_deg) + "," + Cell(s.max_abs_x_m) + "," +
           Cell(s.max_line_deviation_m) + "," + Cell(s.time_to_0p1m_s) + "," +
           Cell(s.final_position_error_m, "%.3g") + "," +
           Cell(s.final_yaw_error_deg, "%.3g") + "," + Cell(s.wall_time_s, "%.3f") + "\n";
  }
  WriteFileAtomically(o.out + "/summary.csv", csv);

  // summary.md: one table per experiment, the columns its finding uses.
  std::string md = "# roterr: the paper's experiments\n\n";
  md += "Plant: " + o.plant + ". 5 s per run, 1 kHz control, RK4 at 1 ms, ideal mixer "
        "and motors. Generated by `roterr reproduce`.\n";
  for (const auto& e : experiments) {
    md += "\n## " + e.title + "\n\n";
    if (e.number == 1) {
      md += "| metric | roll settling (s, \\|roll\\| < 5 deg) | largest tilt error (deg) | "
            "final position error (m) | final yaw error (deg) | wall (s) |\n"
            "|---|---|---|---|---|---|\n";
    } else if (e.number == 2) {
      md += "| metric | largest \\|x\\| (m) | time to 0.1 m (s) | final position error (m) | "
            "final yaw error (deg) | wall (s) |\n|---|---|---|---|---|---|\n";
    } else {
      md += "| metric | largest distance from the diagonal (m) | time to 0.1 m (s) | "
            "final position error (m) | final yaw error (deg) | wall (s) |\n"
            "|---|---|---|---|---|---|\n";
    }
    for (const auto& s : summaries) {
      if (s.experiment != e.number) continue;
      md += "| " + MetricCell(s) + " | ";
      if (e.number == 1) {
        md += MdCell(s.roll_settling_s) + " | " + MdCell(s.max_tilt_error_deg, "%.1f");
      } else if (e.number == 2) {
        md += MdCell(s.max_abs_x_m) + " | " + MdCell(s.time_to_0p1m_s);
      } else {
        md += MdCell(s.max_line_deviation_m) + " | " + MdCell(s.time_to_0p1m_s);
      }
      md += " | " + Cell(s.final_position_error_m, "%.2g") + " | " +
            Cell(s.final_yaw_error_deg, "%.2g") + " | " + Cell(s.wall_time_s, "%.3f") +
            " |\n";
    }
  }
  if (!extras.empty()) md += "\n## Tilt-only variants (no yaw control)\n\n"
        "D with d_yaw = none is exactly eq. 17; F with a_yaw = 0 is rho_tv n_tv. "
        "Neither turns the vehicle about its z axis.\n\n"
        "| experiment | variant | path error (m): largest \\|x\\| in exp. 2, largest "
        "distance from the diagonal in exp. 3 | time to 0.1 m (s) | final yaw error (deg) |\n"
        "|---|---|---|---|---|\n";
  for (size_t i = 0; i < extras.size(); ++i) {
    const RunSummary& s = extras[i];
    md += "| " + std::to_string(s.experiment) + " | " + labels[n_main + i] + " | " +
          MdCell(s.experiment == 2 ? s.max_abs_x_m : s.max_line_deviation_m) + " | " +
          MdCell(s.time_to_0p1m_s) + " | " + Cell(s.final_yaw_error_deg, "%.3g") + " |\n";
  }
  WriteFileAtomically(o.out + "/summary.md", md);
  if (!controllers.empty())
    WriteControllerTables(o.out, summaries, controller_summaries, labels, n_paper, o.plant);
  if (!o.report.empty()) {
    std::vector<std::string> extra_labels(labels.begin() + n_main, labels.begin() + n_paper);
    WriteFileAtomically(o.report,
                        ReportMarkdown(summaries, extras, extra_labels, o.plant,
                                       "roterr reproduce --plant " + o.plant +
                                           " --report FILE"));
  }

  nlohmann::json j;
  j["roterr_version"] = ROTERR_VERSION;
  j["git_revision"] = ROTERR_GIT_REVISION;
  j["cores"] = CoreCount();
  j["jobs"] = jobs;
  j["plant"] = o.plant;
  j["plugins"] = nlohmann::json::parse(PluginsJsonText());
  j["simulation_wall_time_s"] = sim_wall;
  nlohmann::json jr = nlohmann::json::array();
  for (size_t i = 0; i < runs.size(); ++i) {
    nlohmann::json r;
    r["experiment"] = which[i]->key;
    r["diagram_file"] = PaperDiagramPath(dir, *which[i]);
    r["csv"] = "runs/" + which[i]->key + "_" + labels[i] + ".csv";
    r["wall_time_s"] = runs[i].wall_time_s;
    r["steps"] = runs[i].steps;
    // What ran, as the loader resolved it: the file with the metric and
    // plant set, every default filled in (reference, vehicle, gains, ...).
    r["diagram"] = nlohmann::json::parse(SaveDiagramJson(specs[i]));
    jr.push_back(r);
  }
  j["runs"] = jr;

  if (!plot_error.empty()) throw std::runtime_error(plot_error);
  if (plot) plot->Wait(written);
  if (o.plot && !controllers.empty())
    RunPlotScript("plot_controllers.py", {"--dir", o.out, "--controllers", o.controllers},
                  written);
  j["total_wall_time_s"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  WriteFileAtomically(o.out + "/run.json", j.dump(2) + "\n");
  folder.MarkComplete();

  std::fputs(md.c_str(), stdout);
  std::printf("\nsimulated %zu runs in %.2f s wall (%d threads); total %.2f s\n",
              runs.size(), sim_wall, jobs, j["total_wall_time_s"].get<double>());
  std::printf("wrote %s/summary.md, summary.csv, %srun.json, runs/*.csv%s\n", o.out.c_str(),
              controllers.empty() ? "" : "controllers.csv, controllers.md, ",
              o.plot ? ", figures/*.png and *.svg" : "");
  if (o.view) ReportView(WriteView(o.out), false);
}

}  // namespace

void AddReproduceCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "reproduce",
      "Run the paper's three experiments for every metric (A-G, ZYX, or --metrics) and write "
      "per-run CSVs, summary.csv/.md, run.json and the figures");
  static ReproduceOptions o;
  cmd->add_option("--out", o.out, "output folder")->capture_default_str();
  cmd->add_option("--plant", o.plant, "simbody or rigid_body")->capture_default_str();
  cmd->add_option("--diagrams", o.diagrams,
                  "folder of the experiment files (default: the installed "
                  "share/roterr/paper, else diagrams/paper of the source tree)");
  AddWholeNumberOption(cmd, "--jobs", &o.jobs,
                       "parallel runs (default, or 0: one per core; never more than the runs)",
                       0, kMaxJobs);
  cmd->add_flag("!--no-plot", o.plot, "skip the figures");
  cmd->add_flag("--view", o.view, "also write the browser replay, OUT/view/index.html");
  cmd->add_option("--controllers", o.controllers,
                  "also fly the experiments with these controllers in place of the paper's "
                  "(comma-separated: paper, px4, mellinger, brescianini, lee; "
                  "docs/controllers.md); writes controllers.csv and controllers.md")
      ->capture_default_str();
  cmd->add_option("--metrics", o.metrics,
                  "fly only these metrics (comma-separated Table I letters or names, and "
                  "block types of plugins: --plugin; docs/plugins.md), in this order "
                  "(default: A,B,C,D,E,F,G,ZYX)")
      ->type_name("LIST");
  cmd->add_option("--report", o.report,
                  "also write the tables of docs/results.md to this Markdown file "
                  "(scripts/update_results.py copies them into the doc)");
  cmd->callback([]() { Reproduce(o); });
}

}  // namespace roterr::cli
