#include <chrono>
#include <cmath>
#include <string>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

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
  static double t_end = 10.0;
  cmd->add_option("--out", out, "output folder")->capture_default_str();
  cmd->add_option("--t-end", t_end, "simulated time [s]")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->callback([]() {
    MassSpringDamperParams p;
    MassSpringDamper msd = BuildMassSpringDamper(p);
    SimulatorOptions opt;
    opt.step_s = 1e-3;
    Simulator sim(*msd.diagram, nullptr, opt);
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
