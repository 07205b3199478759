// roterr: the command-line tool. Exit codes: 0 success, 2 bad input (file,
// value, usage), 1 internal failure.

#include <signal.h>

#include <csignal>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <exception>
#include <memory>
#include <string_view>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/pattern_formatter.h>
#include <spdlog/spdlog.h>

#include "roterr/framework/csv_writer.h"
#include "roterr/framework/errors.h"
#include "roterr/framework/system.h"
#include "roterr/version.h"
#include "roterr/tools/cli_common.h"
#include "roterr/tools/commands.h"

namespace {

// Every message's text with its control characters escaped (an ESC from a
// file name or a --set value would otherwise reach the terminal, a NUL cut
// the message short); the pattern around it is the program's own.
class EscapingFormatter final : public spdlog::formatter {
 public:
  explicit EscapingFormatter(std::unique_ptr<spdlog::formatter> inner)
      : inner_(std::move(inner)) {}
  void format(const spdlog::details::log_msg& msg, spdlog::memory_buf_t& dest) override {
    const std::string text =
        roterr::EscapeControlCharacters(std::string_view(msg.payload.data(), msg.payload.size()));
    spdlog::details::log_msg escaped = msg;
    escaped.payload = spdlog::string_view_t(text.data(), text.size());
    inner_->format(escaped, dest);
  }
  std::unique_ptr<spdlog::formatter> clone() const override {
    return std::make_unique<EscapingFormatter>(inner_->clone());
  }

 private:
  std::unique_ptr<spdlog::formatter> inner_;
};

// Ctrl-C or a kill: remove the temporary files of writes under way (an
// output folder then still holds INCOMPLETE and no run.json), and die of
// the same signal, so the shell sees how the program ended.
extern "C" void OnTerminate(int sig) {
  roterr::RemoveTemporaryFiles();
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

}  // namespace

int main(int argc, char** argv) {
  // A closed pipe is an error of a write (EPIPE), handled where written,
  // not a signal that kills the program with exit 141.
  std::signal(SIGPIPE, SIG_IGN);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    // A signal the caller ignores (nohup, `cmd &` in a script) stays ignored.
    struct sigaction old = {};
    if (sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) continue;
    struct sigaction action = {};
    action.sa_handler = OnTerminate;
    sigemptyset(&action.sa_mask);
    sigaction(sig, &action, nullptr);
  }

  // Messages go to standard error so standard output stays for data.
  auto logger = spdlog::stderr_color_mt("roterr");
  spdlog::set_default_logger(logger);
  spdlog::set_formatter(std::make_unique<EscapingFormatter>(
      std::make_unique<spdlog::pattern_formatter>("%^%l%$: %v")));

  CLI::App app{"roterr: rotational error metrics for quadrotor control"};
  app.require_subcommand(1);
  // Options of the program (--plugin, -v, -q) may also follow the
  // subcommand: `roterr run file.json --plugin mine.so`.
  app.fallthrough();
  // CLI11's own messages quote the command line: escaped like the rest.
  app.failure_message([](const CLI::App* a, const CLI::Error& e) {
    return roterr::EscapeControlCharacters(CLI::FailureMessage::simple(a, e));
  });
  bool verbose = false, quiet = false;
  app.add_flag("-v,--verbose", verbose, "more messages");
  app.add_flag("-q,--quiet", quiet, "errors only");
  app.set_version_flag("--version", std::string("roterr ") + ROTERR_VERSION +
                                        " (" + ROTERR_GIT_REVISION + ")");
  std::vector<std::string> plugins;
  app.add_option("--plugin", plugins,
                 "load block types from this plugin (a shared library; docs/plugins.md) "
                 "before the command runs; repeatable. ROTERR_PLUGIN_PATH (colon-separated "
                 "files or folders of *.so) is loaded first")
      ->type_name("PATH");
  app.parse_complete_callback([&]() {
    spdlog::set_level(quiet     ? spdlog::level::err
                      : verbose ? spdlog::level::debug
                                : spdlog::level::info);
    // Before any subcommand's callback: every command sees the types.
    roterr::cli::LoadCommandLinePlugins(plugins);
  });
  roterr::cli::AddExampleCommand(app);
  roterr::cli::AddReproduceCommand(app);
  roterr::cli::AddMetricsCommand(app);
  roterr::cli::AddDiagramCommands(app);
  roterr::cli::AddBlocksCommand(app);
  roterr::cli::AddSweepCommand(app);
  roterr::cli::AddViewCommand(app);
  roterr::cli::AddLinearizeCommand(app);

  try {
    app.parse(argc, argv);
    roterr::cli::FinishStdout();
  } catch (const roterr::cli::OutputClosed&) {
    return 0;
  } catch (const roterr::cli::ExitWith& e) {
    return e.code;
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    // --help and --version print to standard output: a failed write is an
    // error there too.
    std::cout.flush();
    if (!std::cout || std::fflush(stdout) != 0 || std::ferror(stdout)) {
      spdlog::error("cannot write standard output: {}", std::strerror(errno ? errno : EIO));
      return 1;
    }
    return code == 0 ? 0 : 2;
  } catch (const roterr::InputError& e) {
    spdlog::error("{}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
  return 0;
}
