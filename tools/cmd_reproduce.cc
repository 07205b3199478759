// `roterr reproduce`: the paper's three experiments for every metric.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <thread>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "roterr/diagrams/diagram_loader.h"
#include "roterr/diagrams/paper_diagrams.h"
#include "roterr/diagrams/paper_experiments.h"
#include "roterr/framework/csv_writer.h"
#include "roterr/version.h"
#include "roterr/tools/cli_common.h"
#include "roterr/tools/commands.h"
#include "roterr/tools/diagram_dirs.h"
#include "roterr/tools/plot_runner.h"

namespace roterr::cli {
namespace {

struct ReproduceOptions {
  std::string out = "out/paper";
  std::string plant = "simbody";
  std::string diagrams;  // folder of the experiment files; "" finds it
  int jobs = 0;
  bool plot = true;
};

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

void Reproduce(const ReproduceOptions& o) {
  PlantType plant;
  if (o.plant == "simbody") {
    plant = PlantType::kSimbody;
  } else if (o.plant == "rigid_body") {
    plant = PlantType::kRigidBody;
  } else {
    throw InputError("--plant: '" + o.plant + "' is not one of: simbody, rigid_body");
  }
  const int jobs = o.jobs > 0 ? o.jobs : CoreCount();
  EnsureDirectory(o.out);
  EnsureDirectory(o.out + "/runs");

  // Every run is built from the experiment's diagram file with the metric
  // and plant set, so the files are what is run (tests check that they
  // match PaperConfig + BuildCascade bit for bit).
  const std::string dir = o.diagrams.empty() ? FindPaperDiagramDir() : o.diagrams;
  const auto experiments = PaperExperiments();
  const auto metrics = PaperMetrics();
  MetricParams paper_params;  // F: a_yaw 0.5; D: with the sin yaw term
  paper_params.a_yaw = 0.5;
  paper_params.d_yaw = DYawTerm::kSin;
  std::vector<DiagramSpec> specs;
  std::vector<const ExperimentSpec*> which;
  std::vector<std::string> labels;  // file and table label of each run
  for (const auto& e : experiments)
    for (MetricId m : metrics) {
      specs.push_back(LoadPaperDiagram(dir, e, m, paper_params, plant));
      which.push_back(&e);
      labels.push_back(std::string(MetricLetter(m)));
    }
  // Tilt-only variants (no yaw control at all), for exp. 2 and 3: what
  // staying on the line costs in yaw.
  const size_t n_main = specs.size();
  for (const auto& e : experiments) {
    if (e.number == 1) continue;
    MetricParams d = paper_params;
    d.d_yaw = DYawTerm::kNone;
    specs.push_back(LoadPaperDiagram(dir, e, MetricId::kD, d, plant));
    which.push_back(&e);
    labels.push_back("D_none");
    MetricParams f = paper_params;
    f.a_yaw = 0.0;
    specs.push_back(LoadPaperDiagram(dir, e, MetricId::kF, f, plant));
    which.push_back(&e);
    labels.push_back("F_ayaw0");
  }
  spdlog::info("running {} simulations ({} experiments x {} metrics, {} plant) on {} thread{}",
               specs.size(), experiments.size(), metrics.size(), o.plant, jobs,
               jobs > 1 ? "s" : "");
  spdlog::debug("experiment files from {}", dir);
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<CascadeRun> runs = RunAllCascadeDiagrams(specs, jobs);
  const double sim_wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::vector<RunSummary> summaries;
  const std::vector<std::string> header = RunCsvHeader();
  std::vector<RunSummary> extras;
  for (size_t i = 0; i < runs.size(); ++i)
    (i < n_main ? summaries : extras).push_back(Summarize(*which[i], runs[i]));
  // The run CSVs are some 80 MB of text: format them on every thread.
  ParallelFor(runs.size(), jobs, [&](size_t i) {
    WriteCsv(o.out + "/runs/" + which[i]->key + "_" + labels[i] + ".csv", header,
             RunCsvRows(runs[i]));
  });

  // summary.csv: every number for every run.
  std::string csv =
      "experiment,metric,metric_name,roll_settling_s,max_tilt_error_deg,max_abs_x_m,"
      "max_line_deviation_m,time_to_0p1m_s,final_position_error_m,final_yaw_error_deg,"
      "wall_time_s\n";
  for (const auto& s : summaries) {
    csv += std::to_string(s.experiment) + "," + std::string(MetricLetter(*s.metric)) + "," +
           std::string(MetricName(*s.metric)) + "," + Cell(s.roll_settling_s) + "," +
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
      md += "| " + std::string(MetricLetter(*s.metric)) + " (" +
            std::string(MetricName(*s.metric)) + ") | ";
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
  md += "\n## Tilt-only variants (no yaw control)\n\n"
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

  nlohmann::json j;
  j["roterr_version"] = ROTERR_VERSION;
  j["git_revision"] = ROTERR_GIT_REVISION;
  j["cores"] = CoreCount();
  j["jobs"] = jobs;
  j["plant"] = o.plant;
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

  if (o.plot) {
    std::string names;
    for (MetricId id : metrics)
      names += (names.empty() ? "" : ",") + std::string(MetricLetter(id)) + ":" +
               std::string(MetricName(id));
    RunPlotScript("plot_paper.py", {"--dir", o.out, "--names", names},
                  "The CSV files are written in '" + o.out + "'.");
  }
  j["total_wall_time_s"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  WriteFileAtomically(o.out + "/run.json", j.dump(2) + "\n");

  std::fputs(md.c_str(), stdout);
  std::printf("\nsimulated %zu runs in %.2f s wall (%d threads); total %.2f s\n",
              runs.size(), sim_wall, jobs, j["total_wall_time_s"].get<double>());
  std::printf("wrote %s/summary.md, summary.csv, run.json, runs/*.csv%s\n", o.out.c_str(),
              o.plot ? ", figures/*.png and *.svg" : "");
}

}  // namespace

void AddReproduceCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "reproduce",
      "Run the paper's three experiments for every metric (A-G, ZYX) and write "
      "per-run CSVs, summary.csv/.md, run.json and the figures");
  static ReproduceOptions o;
  cmd->add_option("--out", o.out, "output folder")->capture_default_str();
  cmd->add_option("--plant", o.plant, "simbody or rigid_body")->capture_default_str();
  cmd->add_option("--diagrams", o.diagrams,
                  "folder of the experiment files (default: the installed "
                  "share/roterr/paper, else diagrams/paper of the source tree)");
  cmd->add_option("--jobs", o.jobs, "parallel runs (0: one per core)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("!--no-plot", o.plot, "skip the figures");
  cmd->callback([]() { Reproduce(o); });
}

}  // namespace roterr::cli
