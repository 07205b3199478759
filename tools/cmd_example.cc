#include <chrono>
#include <cmath>
#include <string>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "roterr/diagrams/diagram_loader.h"
#include "roterr/diagrams/mass_spring_damper.h"
#include "roterr/framework/csv_writer.h"
#include "roterr/framework/dot_export.h"
#include "roterr/framework/simulator.h"
#include "roterr/tools/cli_common.h"
#include "roterr/tools/commands.h"

namespace roterr::cli {

void AddExampleCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "example",
      "Simulate a mass-spring-damper built from primitive blocks and write "
      "its log (CSV) and diagram (DOT)");
  static std::string out = "out/example";
  static std::string t_end_text = "10";
  cmd->add_option("--out", out, "output folder")->capture_default_str();
  cmd->add_option("--t-end", t_end_text, "simulated time [s]")->capture_default_str();
  cmd->callback([]() {
    // --t-end is checked like a file's simulation.duration_s, and the run
    // within the limits of `roterr run` (steps, logged numbers).
    const SimulationSettings settings = SimulationSettingsFrom(
        {{kSimulationName, "duration_s", t_end_text, "--t-end " + t_end_text},
         {kSimulationName, "step_s", "0.001", "the example's step"}},
        "roterr example");
    const double t_end = settings.duration_s;
    MassSpringDamperParams p;
    const double steps = t_end / settings.step_s;
    const double logged = t_end / p.log_period_s * 3;
    if (!(steps <= kMaxRunSteps) || !(logged <= kMaxLogValues))
      throw InputError("--t-end " + t_end_text + ": the run would take " +
                       FormatParamValue(steps) + " steps and log " + FormatParamValue(logged) +
                       " numbers; at most " + FormatParamValue(kMaxRunSteps) + " and " +
                       FormatParamValue(kMaxLogValues));
    // The simulator stops at max_steps, which `example` has no option for:
    // say so now, not after the steps.
    if (settings.max_steps > 0 && steps > static_cast<double>(settings.max_steps) * (1 + 1e-12))
      throw InputError("--t-end " + t_end_text + ": the run would take " +
                       FormatParamValue(steps) + " steps of " + FormatParamValue(settings.step_s) +
                       " s, more than the simulator's max_steps (" +
                       std::to_string(settings.max_steps) + "); give --t-end at most " +
                       FormatParamValue(static_cast<double>(settings.max_steps) *
                                        settings.step_s));
    MassSpringDamper msd = BuildMassSpringDamper(p);
    Simulator sim(*msd.diagram, nullptr, settings.options());
    const auto t0 = std::chrono::steady_clock::now();
    sim.AdvanceTo(t_end);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
            .count();
    const LogData& log = msd.logger->log(sim.context());
    double max_err = 0;
    for (int i = 0; i < log.num_samples(); ++i)
      max_err = std::max(max_err,
                         std::abs(log.at(i, 0) - p.ExactPosition(log.times[i])));
    EnsureDirectory(out);
    const std::string csv = out + "/mass_spring_damper.csv";
    const std::string dot = out + "/mass_spring_damper.dot";
    WriteLogCsv(csv, *msd.logger, log);
    WriteFileAtomically(dot, ToDot(*msd.diagram));
    spdlog::info("simulated {} s in {} steps ({:.3f} ms wall); largest error "
                 "against the analytic solution {:.3g} m",
                 t_end, sim.num_steps(), wall * 1e3, max_err);
    spdlog::info("wrote {} ({} samples) and {}", csv, log.num_samples(), dot);
  });
}

}  // namespace roterr::cli
