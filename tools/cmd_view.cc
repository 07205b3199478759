// `roterr view DIR`: the browser replay of a folder's runs.

#include <fcntl.h>
#include <spawn.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "roterr/tools/commands.h"
#include "roterr/tools/view_writer.h"

extern char** environ;

namespace roterr::cli {
namespace {

// `program` found on PATH, or "".
std::string OnPath(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::string dirs = path != nullptr ? path : "/usr/bin:/bin";
  size_t start = 0;
  while (start <= dirs.size()) {
    size_t end = dirs.find(':', start);
    if (end == std::string::npos) end = dirs.size();
    const std::string candidate =
        (end > start ? dirs.substr(start, end - start) : std::string(".")) + "/" + program;
    if (access(candidate.c_str(), X_OK) == 0) return candidate;
    start = end + 1;
  }
  return "";
}

// Runs xdg-open on `page` with its output kept aside; "" when it opened
// the page, else why not, in a few words.
std::string RunOpener(const std::string& opener, const std::string& page) {
  char log_name[] = "/tmp/roterr-open-XXXXXX";
  const int log = mkstemp(log_name);
  if (log < 0) return std::string("cannot make a temporary file: ") + std::strerror(errno);
  unlink(log_name);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, log, STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, log, STDERR_FILENO);
  std::vector<char*> argv = {const_cast<char*>(opener.c_str()), const_cast<char*>(page.c_str()),
                             nullptr};
  pid_t pid = 0;
  const int err = posix_spawn(&pid, opener.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (err != 0) {
    close(log);
    return "cannot run " + opener + ": " + std::strerror(err);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  std::string said;
  char buf[512];
  lseek(log, 0, SEEK_SET);
  const ssize_t n = read(log, buf, sizeof buf);
  close(log);
  if (n > 0) said.assign(buf, static_cast<size_t>(n));
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return "";
  // Its first line says why.
  said = said.substr(0, said.find('\n'));
  const std::string how = WIFEXITED(status) ? "exited with " + std::to_string(WEXITSTATUS(status))
                                            : std::string("was killed");
  return opener + " " + how + (said.empty() ? "" : ": " + said);
}

}  // namespace

void ReportView(const std::string& page, bool open) {
  if (!open) {
    spdlog::info("wrote {} (open it in a browser; it needs no server)", page);
    return;
  }
  const std::string absolute = std::filesystem::absolute(page).string();
  // One line when the page cannot be opened here: it is written anyway.
  auto not_opened = [&](const std::string& why) {
    spdlog::warn("wrote {}; --open could not open it ({}): open it in a browser yourself", absolute,
                 why);
  };
  const char* x11 = std::getenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  if ((x11 == nullptr || *x11 == '\0') && (wayland == nullptr || *wayland == '\0'))
    return not_opened("no display: neither DISPLAY nor WAYLAND_DISPLAY is set");
  const std::string opener = OnPath("xdg-open");
  if (opener.empty())
    return not_opened("xdg-open is not on PATH; Debian's xdg-utils package has it");
  if (const std::string why = RunOpener(opener, absolute); !why.empty()) return not_opened(why);
  spdlog::info("wrote {} and opened it in a browser", absolute);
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
  cmd->add_flag("--open", open, "open the page in a browser (xdg-open)");
  // CLI::Range alone lets nan through (every comparison with it is false).
  const CLI::Validator finite(
      [](std::string& text) {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        return std::isfinite(v) ? std::string() : "'" + text + "' is not a finite number";
      },
      "FINITE");
  cmd->add_option("--rate", rate, "samples per second kept for the page")
      ->capture_default_str()
      ->check(finite)
      ->check(CLI::Range(1.0, 1000.0));
  cmd->callback([]() { ReportView(WriteView(dir, rate), open); });
}

}  // namespace roterr::cli
