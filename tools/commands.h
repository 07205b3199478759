#pragma once

#include <string>

namespace CLI {
class App;
}

namespace roterr::cli {

/// Each subcommand of `roterr` registers itself on the app.
void AddExampleCommand(CLI::App& app);
void AddReproduceCommand(CLI::App& app);
/// `roterr metrics eval` and `roterr metrics curve` (tools/cmd_metrics.cc).
void AddMetricsCommand(CLI::App& app);
/// `roterr run`, `roterr validate` and `roterr graph` (tools/cmd_run.cc).
void AddDiagramCommands(CLI::App& app);
/// `roterr blocks` (tools/cmd_blocks.cc).
void AddBlocksCommand(CLI::App& app);
/// `roterr sweep` and `roterr sweep merge` (tools/cmd_sweep.cc).
void AddSweepCommand(CLI::App& app);
/// `roterr view` (tools/cmd_view.cc).
void AddViewCommand(CLI::App& app);
/// `roterr linearize` (tools/cmd_linearize.cc).
void AddLinearizeCommand(CLI::App& app);
/// Says where the view page is and, with `open`, opens it.
void ReportView(const std::string& page, bool open);

}  // namespace roterr::cli
