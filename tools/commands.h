#pragma once

namespace CLI {
class App;
}

namespace roterr::cli {

/// Each subcommand of `roterr` registers itself on the app.
void AddExampleCommand(CLI::App& app);

}  // namespace roterr::cli
