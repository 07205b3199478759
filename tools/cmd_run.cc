// `roterr run`, `roterr validate` and `roterr graph`: diagram files.

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "roterr/diagrams/diagram_loader.h"
#include "roterr/diagrams/diagram_spec.h"
#include "roterr/framework/csv_writer.h"
#include "roterr/framework/dot_export.h"
#include "roterr/framework/simulator.h"
#include "roterr/sweep/cascade_probe.h"
#include "roterr/version.h"
#include "roterr/tools/cli_common.h"
#include "roterr/tools/commands.h"
#include "roterr/tools/plot_runner.h"
#include "roterr/tools/view_writer.h"

namespace roterr::cli {
namespace {

struct DiagramOptions {
  std::string file;
  std::vector<std::string> sets;
};

void AddDiagramOptions(CLI::App* cmd, DiagramOptions* o) {
  cmd->add_option("file", o->file, "diagram file (JSON, see docs/diagrams.md)")->required();
  cmd->add_option("--set", o->sets,
                  "override before checking: block.param=value (value in JSON; "
                  "bare text is a string), block.type=TYPE, vehicle.KEY=value, simulation.KEY=value, "
                  "log.period_s=value, controller.type=px4|mellinger|brescianini|lee "
                  "(docs/controllers.md); repeatable")
      ->type_name("BLOCK.PARAM=VALUE");
}

// `extra`: overrides of options such as --t-end, applied after the --sets
// and checked like them.
DiagramSpec Load(const DiagramOptions& o, const std::vector<DiagramOverride>& extra = {}) {
  LoadOptions options;
  for (const auto& s : o.sets) options.overrides.push_back(DiagramOverride::Parse(s));
  for (const auto& e : extra) options.overrides.push_back(e);
  DiagramSpec spec = LoadDiagramFile(o.file, options);
  ReportLeftOutParams(spec);
  return spec;
}

// A bar on standard error, drawn only once the run has taken a second and
// then at most ten times a second.
class ProgressBar {
 public:
  explicit ProgressBar(double t_end) : t_end_(t_end), start_(Clock::now()) {}
  void Update(double t) {
    const auto now = Clock::now();
    if (now - start_ < std::chrono::seconds(1)) return;
    if (drawn_ && now - last_ < std::chrono::milliseconds(100)) return;
    Draw(t, now);
  }
  void Finish() {
    if (!drawn_) return;
    Draw(t_end_, Clock::now());
    std::fputc('\n', stderr);
  }

 private:
  using Clock = std::chrono::steady_clock;
  void Draw(double t, Clock::time_point now) {
    constexpr int kWidth = 40;
    const double f = std::clamp(t / t_end_, 0.0, 1.0);
    const int full = static_cast<int>(f * kWidth);
    std::string bar(full, '=');
    if (full < kWidth) bar += '>' + std::string(kWidth - full - 1, ' ');
    std::fprintf(stderr, "\r[%s] %3d%%  t = %.3g / %.3g s  %.1f s wall", bar.c_str(),
                 static_cast<int>(f * 100), t, t_end_,
                 std::chrono::duration<double>(now - start_).count());
    std::fflush(stderr);
    drawn_ = true;
    last_ = now;
  }
  double t_end_;
  Clock::time_point start_, last_;
  bool drawn_ = false;
};

// Everything `run` refuses before simulating, which `validate` checks too.
void CheckRunnable(const DiagramSpec& spec, const BuiltDiagram& built, double t_end) {
  if (built.diagram->num_input_ports() > 0)
    spec.Fail("/exports/inputs",
              "a diagram with exported inputs cannot run on its own: feed them "
              "from a block (exports are for nesting the diagram in C++)");
  CheckRunSize(spec, *built.diagram, t_end);
  if (const std::string note = StepCapNote(spec, *built.diagram); !note.empty())
    spdlog::info("{}: {}", spec.file, note);
}

// Non-finite numbers in a log (possible only with check_finite off).
int64_t NonFiniteValues(const LogData& log) {
  int64_t n = 0;
  for (double v : log.values) n += !std::isfinite(v);
  return n;
}

struct RunOptions {
  DiagramOptions diagram;
  std::string out;
  std::string t_end;  // "": the file's duration_s
  std::string progress = "auto";
  bool view = false;
  std::string startup_s = "0", tube_m = "0.02";
};

// A measure setting given as an option: a finite number, >= 0 or > 0.
double MeasureOption(const std::string& name, const std::string& text, bool zero_ok) {
  double v = NAN;
  size_t used = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
  }
  if (used != text.size() || !std::isfinite(v) || (zero_ok ? v < 0 : v <= 0))
    throw InputError(name + " " + EscapeControlCharacters(text) + ": must be a finite number " +
                     (zero_ok ? ">= 0" : "> 0") + " (seconds for --startup-s, metres for --tube-m)");
  return v;
}

// "1.2 um", "3.4 mm", "0.56 m": a length for the summary line.
std::string Length(double m) {
  char b[32];
  if (!std::isfinite(m)) return "-";
  if (m < 1e-3) std::snprintf(b, sizeof b, "%.3g um", m * 1e6);
  else if (m < 1) std::snprintf(b, sizeof b, "%.3g mm", m * 1e3);
  else std::snprintf(b, sizeof b, "%.3g m", m);
  return b;
}

void Run(const RunOptions& o) {
  // --t-end is simulation.duration_s, checked (and named in errors) like
  // any --set of it.
  std::vector<DiagramOverride> extra;
  if (!o.t_end.empty())
    extra.push_back({kSimulationName, "duration_s", o.t_end, "--t-end " + o.t_end});
  DiagramSpec spec = Load(o.diagram, extra);
  const double t_end = spec.simulation.duration_s;
  if (o.progress != "auto" && o.progress != "always" && o.progress != "never")
    throw InputError("--progress: '" + o.progress + "' is not one of: auto, always, never");
  const bool show = o.progress == "always" ||
                    (o.progress == "auto" && isatty(STDERR_FILENO) &&
                     spdlog::get_level() <= spdlog::level::info);
  MeasureSettings measure_settings;
  measure_settings.startup_s = MeasureOption("--startup-s", o.startup_s, true);
  measure_settings.tube_m = MeasureOption("--tube-m", o.tube_m, false);
  ProgressBar bar(t_end);
  BuiltDiagram built = BuildDiagram(spec);
  CheckRunnable(spec, built, t_end);
  // The folder is written after the run: find out now that it can be.
  CheckWritableFolder(o.out);

  const auto t0 = std::chrono::steady_clock::now();
  Simulator sim(*built.diagram, nullptr, spec.simulation.options());
  // A cascade (a plant, the controllers, a mixer, a wired reference) is
  // measured as a sweep's runs are, at every step; other diagrams are not.
  std::unique_ptr<CascadeProbe> probe;
  try {
    probe = std::make_unique<CascadeProbe>(spec, *built.diagram, sim.context());
  } catch (const InputError& e) {
    spdlog::debug("no run measures: {}", e.what());
  }
  std::unique_ptr<MeasureAccumulator> acc;
  CascadeProbe::Limits limits;
  MeasureSample sample;
  if (probe) {
    limits = probe->LimitsIn(sim.context(), t_end);
    acc = std::make_unique<MeasureAccumulator>(measure_settings, limits.goal_W, limits.goal_yaw);
    // A sample at each crossing of a band the measures time: exact times.
    probe->AddBandWitnesses(&sim, limits, measure_settings,
                            [&acc](const MeasureSample& c) { acc->Add(c); });
  }
  // Progress from the simulator's step monitor, which sees every step (also
  // the steps of an adaptive run that crawls between two events) and does
  // not change the run: a bar on a terminal, else a log line every 10 s.
  auto last_report = t0;
  int64_t monitored = 0;
  sim.set_monitor([&](const Simulator& s) {
    if (acc) {
      probe->Read(s.context(), limits, &sample);
      acc->Add(sample);  // after a divergence it keeps the measures as they were
    }
    if (monitored++ % 256 != 0) return;
    if (show) {
      bar.Update(s.context().time());
      return;
    }
    const auto now = std::chrono::steady_clock::now();
    if (now - last_report < std::chrono::seconds(10)) return;
    last_report = now;
    spdlog::info("at t = {:.6g} of {:.6g} s after {:.0f} s wall: {} steps ({} rejected), "
                 "step {:.3g} s",
                 s.context().time(), t_end, std::chrono::duration<double>(now - t0).count(),
                 s.num_steps(), s.num_rejected_steps(), s.current_step_s());
  }, 1);
  sim.AdvanceTo(t_end);
  // A witness function (a ground block) may end the run before t_end.
  const double t_reached = sim.context().time();
  if (sim.stopped())
    spdlog::info("{}: the run ended at t = {:.9g} s of {:.6g} s: {}", spec.file, t_reached,
                 t_end, sim.stop_reason());
  std::optional<RunMeasures> measures;
  if (acc) {
    probe->Read(sim.context(), limits, &sample);  // the state at the end
    acc->Add(sample);
    measures = acc->Finish();
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  bar.Finish();

  // Everything is written once the run has succeeded, each file through a
  // temporary and a rename; run.json last, so its presence means complete.
  OutputFolder folder(o.out, "roterr run " + o.diagram.file);
  nlohmann::ordered_json outputs = nlohmann::ordered_json::object();
  std::vector<std::string> written;
  if (built.log != nullptr) {
    const LogData& log = built.log->log(sim.context());
    WriteLogCsv(o.out + "/log.csv", *built.log, log);
    outputs["log"] = "log.csv";
    written.push_back("log.csv (" + std::to_string(log.num_samples()) + " samples)");
  }
  for (const auto& [name, logger] : built.logger_blocks) {
    WriteLogCsv(o.out + "/" + name + ".csv", *logger, logger->log(sim.context()));
    outputs[name] = name + ".csv";
    written.push_back(name + ".csv");
  }
  int64_t non_finite = 0;
  if (built.log != nullptr) non_finite += NonFiniteValues(built.log->log(sim.context()));
  for (const auto& [name, logger] : built.logger_blocks)
    non_finite += NonFiniteValues(logger->log(sim.context()));
  if (non_finite > 0)
    spdlog::warn("the logs hold {} NaN or infinite values: simulation.check_finite is off, "
                 "so the run went on after a value stopped being finite",
                 non_finite);
  nlohmann::ordered_json j;
  j["roterr_version"] = ROTERR_VERSION;
  j["git_revision"] = ROTERR_GIT_REVISION;
  j["file"] = o.diagram.file;
  j["overrides"] = o.diagram.sets;
  j["plugins"] = nlohmann::ordered_json::parse(PluginsJsonText());
  j["simulated_time_s"] = t_reached;
  j["stopped_by"] = sim.stopped() ? nlohmann::ordered_json(sim.stop_reason())
                                  : nlohmann::ordered_json();
  j["steps"] = sim.num_steps();
  j["rejected_steps"] = sim.num_rejected_steps();
  j["witness_crossings"] = sim.num_witness_crossings();
  j["derivative_evaluations"] = sim.num_derivative_evaluations();
  j["wall_time_s"] = wall;
  j["non_finite_values"] = non_finite;
  j["outputs"] = outputs;
  if (measures) {
    // The sweep's measures (docs/sweeps.md#measures) of this run.
    j["measure_settings"] = {{"position_tolerance_m", measure_settings.position_tolerance_m},
                             {"tilt_tolerance_deg", measure_settings.tilt_tolerance_deg},
                             {"bound_m", measure_settings.bound_m},
                             {"startup_s", measure_settings.startup_s},
                             {"tube_m", measure_settings.tube_m}};
    nlohmann::ordered_json m = nlohmann::ordered_json::object();
    for (const RunMeasures::Field& f : RunMeasures::Fields()) {
      if (f.flag != nullptr) {
        m[f.name] = (*measures).*f.flag;
      } else if (f.number != nullptr) {
        const double v = (*measures).*f.number;
        m[f.name] = std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json();
      } else {
        m[f.name] = (*measures).*f.text;
      }
    }
    j["measures"] = m;
  }
  // The resolved diagram last, as SaveDiagramJson lays it out.
  std::string text = j.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
  std::string diagram = SaveDiagramJson(spec);
  diagram.pop_back();  // its final newline
  std::string indented;
  for (char c : diagram) indented += c == '\n' ? std::string("\n  ") : std::string(1, c);
  text.insert(text.size() - 2, ",\n  \"diagram\": " + indented);
  WriteFileAtomically(o.out + "/run.json", text + "\n");
  folder.MarkComplete();
  written.push_back("run.json");
  spdlog::info("simulated {} s in {} steps ({:.3f} s wall)", t_reached, sim.num_steps(), wall);
  if (measures) {
    const RunMeasures& m = *measures;
    const std::string from =
        measure_settings.startup_s > 0 ? " from t = " + FormatNumber(measure_settings.startup_s) + " s" : "";
    if (m.diverged)
      spdlog::warn("diverged at t = {} s: {}", FormatNumber(m.diverged_time_s), m.diverged_reason);
    spdlog::info("against the reference{}: position error RMS {}, largest {}; attitude error "
                 "mean {:.3g} deg, largest {:.3g} deg (whole run); thrust mean {:.3g} N, "
                 "saturated {:.1f} % of the time",
                 from, Length(m.rms_position_error_m), Length(m.max_position_error_m),
                 m.mean_attitude_error_deg, m.max_attitude_error_deg, m.mean_thrust_N,
                 100 * m.saturated_fraction);
    auto seconds = [](double t) {
      char b[32];
      std::snprintf(b, sizeof b, "%.4g s", t);
      return std::string(b);
    };
    std::string line = "within " + Length(measure_settings.tube_m) + " of the reference " +
                       (std::isfinite(m.tube_time_s) ? "from t = " + seconds(m.tube_time_s)
                                                     : std::string("not at the end"));
    // A set point's goal: when the vehicle settled there.
    if (probe->constant_reference())
      line += m.converged ? "; settled at the goal from t = " + seconds(m.settling_time_s)
                          : "; not settled at the goal (" + Length(m.final_position_error_m) +
                                " from it at the end)";
    spdlog::info("{}", line);
  }
  spdlog::info("wrote {} in {}", JoinNames(written), o.out);
  if (o.view) ReportView(WriteView(o.out), false);
}

void Validate(const DiagramOptions& o) {
  const DiagramSpec spec = Load(o);
  BuiltDiagram built = BuildDiagram(spec);
  CheckRunnable(spec, built, spec.simulation.duration_s);
  spdlog::info("{}: valid ({} blocks, {} connections, {} logged signals)", o.file,
               spec.blocks.size(), spec.connections.size(), spec.log_signals.size());
}

// The `dot` program on PATH, or "".
std::string FindDot() {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/bin:/bin";
  size_t start = 0;
  while (start <= dirs.size()) {
    const size_t end = std::min(dirs.find(':', start), dirs.size());
    const std::string dir = dirs.substr(start, end - start);
    const std::string candidate = (dir.empty() ? "." : dir) + "/dot";
    if (access(candidate.c_str(), X_OK) == 0) return candidate;
    start = end + 1;
  }
  return "";
}

struct GraphOptions {
  DiagramOptions diagram;
  std::string out;
  bool svg = false;
};

void Graph(const GraphOptions& o) {
  const DiagramSpec spec = Load(o.diagram);
  const BuiltDiagram built = BuildDiagram(spec);
  const std::string dot_text = ToDot(*built.diagram);
  std::string dot_exe;
  if (o.svg) {
    dot_exe = FindDot();
    if (dot_exe.empty())
      throw std::runtime_error(
          "--svg needs Graphviz's `dot`, which is not on PATH; install the Debian "
          "package graphviz (scripts/install-deps.sh does), or drop --svg for DOT");
  }
  if (o.out.empty() && !o.svg) {
    WriteStdout(dot_text);
    return;
  }
  std::string dot_file = o.out;
  bool temporary = false;
  if (dot_file.empty()) {
    char tmpl[] = "/tmp/roterr-graph-XXXXXX";
    const int fd = mkstemp(tmpl);
    if (fd < 0) throw std::runtime_error("cannot create a temporary file in /tmp");
    close(fd);
    dot_file = tmpl;
    temporary = true;
  }
  WriteFileAtomically(dot_file, dot_text);
  if (!o.svg) {
    spdlog::info("wrote {}", dot_file);
    return;
  }
  std::vector<std::string> args = {dot_exe, "-Tsvg", dot_file};
  std::string svg_file;
  if (!temporary) {
    svg_file = std::filesystem::path(dot_file).replace_extension(".svg").string();
    args.push_back("-o");
    args.push_back(svg_file);
  }
  const int code = RunProgram(args);
  if (temporary) std::filesystem::remove(dot_file);
  if (code != 0)
    throw std::runtime_error(dot_exe + " failed (exit code " + std::to_string(code) + ")");
  if (!temporary) spdlog::info("wrote {} and {}", dot_file, svg_file);
}

}  // namespace

void AddDiagramCommands(CLI::App& app) {
  static RunOptions run;
  auto* r = app.add_subcommand(
      "run",
      "Simulate a diagram file headless; write its logs as CSV and run.json (the "
      "resolved diagram, versions, wall time) into --out");
  AddDiagramOptions(r, &run.diagram);
  r->add_option("--out", run.out, "output folder")->required();
  r->add_option("--t-end", run.t_end,
                "simulated time [s], the same as --set simulation.duration_s=T "
                "(default: the file's)")
      ->type_name("T");
  r->add_option("--progress", run.progress,
                "progress bar on standard error: auto (on a terminal, runs over 1 s), "
                "always, never")
      ->capture_default_str();
  r->add_flag("--view", run.view, "also write the browser replay, OUT/view/index.html");
  r->add_option("--startup-s", run.startup_s,
                "the run measures' tracking errors leave out the first S seconds")
      ->type_name("S")
      ->capture_default_str();
  r->add_option("--tube-m", run.tube_m,
                "the measures give the time from which the position error stays within M")
      ->type_name("M")
      ->capture_default_str();
  r->callback([]() { Run(run); });

  static DiagramOptions validate;
  auto* v = app.add_subcommand(
      "validate", "Check a diagram file completely without running it (exit 0 or 2)");
  AddDiagramOptions(v, &validate);
  v->callback([]() { Validate(validate); });

  static GraphOptions graph;
  auto* g = app.add_subcommand(
      "graph", "Write a diagram file as Graphviz DOT (standard output or --out)");
  AddDiagramOptions(g, &graph.diagram);
  g->add_option("--out", graph.out, "DOT file to write (default: standard output)");
  g->add_flag("--svg", graph.svg,
              "also render SVG with Graphviz's dot: beside --out (name.svg), or to "
              "standard output");
  g->callback([]() { Graph(graph); });
}

}  // namespace roterr::cli
