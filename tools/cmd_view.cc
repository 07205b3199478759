// `roterr view DIR`: the browser replay of a folder's runs.

#include <unistd.h>

#include <cstdlib>
#include <string>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "roterr/tools/commands.h"
#include "roterr/tools/plot_runner.h"
#include "roterr/tools/view_writer.h"

namespace roterr::cli {

void ReportView(const std::string& page, bool open) {
  spdlog::info("wrote {} (open it in a browser; it needs no server)", page);
  if (!open) return;
  for (const char* opener : {"/usr/bin/xdg-open", "/usr/bin/chromium", "/usr/bin/firefox"}) {
    if (access(opener, X_OK) != 0) continue;
    RunProgram({opener, page});
    return;
  }
  spdlog::warn("--open: no xdg-open, chromium or firefox found; open {} yourself", page);
}

void AddViewCommand(CLI::App& app) {
  static std::string dir;
  static bool open = false;
  static double rate = 100;
  auto* cmd = app.add_subcommand(
      "view",
      "Write DIR/view/index.html: a browser replay (3D scene, time slider, plots) of the runs "
      "of a reproduce, run or sweep output folder; works opened from disk");
  cmd->add_option("dir", dir, "output folder of roterr reproduce, run or sweep")->required();
  cmd->add_flag("--open", open, "open the page in a browser");
  cmd->add_option("--rate", rate, "samples per second kept for the page")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 1000.0));
  cmd->callback([]() { ReportView(WriteView(dir, rate), open); });
}

}  // namespace roterr::cli
