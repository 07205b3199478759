#include "roterr/tools/plot_runner.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <system_error>

#include "roterr/framework/errors.h"

extern char** environ;

namespace roterr::cli {

std::string FindToolScript(const std::string& name) {
  std::vector<std::filesystem::path> candidates;
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec)
    candidates.push_back(exe.parent_path() / ROTERR_BIN_TO_DATA_DIR / name);
  candidates.push_back(std::filesystem::path(ROTERR_SOURCE_TOOLS_DIR) / name);
  std::vector<std::string> tried;
  for (const auto& p : candidates) {
    if (std::filesystem::is_regular_file(p, ec)) return p.lexically_normal();
    tried.push_back("'" + p.lexically_normal().string() + "'");
  }
  throw std::runtime_error("cannot find " + name + "; looked at " +
                           JoinNames(tried));
}

int RunProgram(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::fflush(stdout);
  std::fflush(stderr);
  pid_t pid = 0;
  const int err = posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ);
  if (err != 0)
    throw std::runtime_error("cannot run " + args[0] + ": " + std::strerror(err));
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR)
      throw std::runtime_error("waiting for " + args[0] + ": " + std::strerror(errno));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

namespace {
void RequirePython(const std::string& written) {
  if (access(kPython, X_OK) != 0)
    throw std::runtime_error(std::string("cannot draw the figures: ") + kPython +
                             " not found; install the Debian packages python3 "
                             "and python3-matplotlib (scripts/install-deps.sh "
                             "does). " + written);
}

[[noreturn]] void ThrowPlotFailure(int code, const std::string& script,
                                   const std::string& written) {
  if (code == kPlotExitNoMatplotlib)
    throw std::runtime_error(std::string("cannot draw the figures: the Python "
                                         "package matplotlib is missing for ") +
                             kPython +
                             "; install the Debian package python3-matplotlib "
                             "(scripts/install-deps.sh does). " + written);
  throw std::runtime_error("cannot draw the figures: " + script + " failed (exit code " +
                           std::to_string(code) + "). " + written);
}
}  // namespace

void RunPlotScript(const std::string& script_name,
                   const std::vector<std::string>& args,
                   const std::string& written) {
  RequirePython(written);
  const std::string script = FindToolScript(script_name);
  std::vector<std::string> argv = {kPython, script};
  argv.insert(argv.end(), args.begin(), args.end());
  const int code = RunProgram(argv);
  if (code != 0) ThrowPlotFailure(code, script, written);
}

PlotProcess::PlotProcess(const std::string& script_name, const std::vector<std::string>& args,
                         const std::string& written) {
  RequirePython(written);
  script_ = FindToolScript(script_name);
  std::vector<std::string> all = {kPython, script_};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (const auto& a : all) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  // Close-on-exec, so that no other program started meanwhile keeps the
  // write end open (the script would never see the end of its input); and
  // above 2, so that dup2 onto the child's stdin is never a no-op (roterr
  // may itself run with a standard stream closed).
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0)
    throw std::runtime_error(std::string("cannot start ") + script_name + ": " +
                             std::strerror(errno));
  for (int& fd : fds) {
    if (fd > STDERR_FILENO) continue;
    const int high = fcntl(fd, F_DUPFD_CLOEXEC, STDERR_FILENO + 1);
    ::close(fd);
    fd = high;
  }
  if (fds[0] < 0 || fds[1] < 0) {
    for (int fd : fds)
      if (fd >= 0) ::close(fd);
    throw std::runtime_error(std::string("cannot start ") + script_name + ": " +
                             std::strerror(errno));
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[0], STDIN_FILENO);
  // Its own process group: Ctrl-C at the terminal goes to roterr, which
  // cleans up and exits; the script then sees its input end (or roterr
  // gone) and stops without writing.
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attr, 0);
  std::fflush(stdout);
  std::fflush(stderr);
  pid_t pid = 0;
  const int err = posix_spawn(&pid, argv[0], &actions, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  ::close(fds[0]);
  if (err != 0) {
    ::close(fds[1]);
    throw std::runtime_error("cannot run " + all[0] + ": " + std::strerror(err));
  }
  pid_ = pid;
  input_fd_ = fds[1];
}

PlotProcess::~PlotProcess() {
  CloseInput();
  // Not waited for: the job failed, so the figures must not be drawn.
  if (pid_ > 0) ::kill(pid_, SIGTERM);
  try {
    if (pid_ > 0) Reap();
  } catch (const std::exception&) {
    // Already failing (this runs while an exception unwinds): nothing to add.
  }
}

void PlotProcess::Send(const std::string& bytes) {
  size_t done = 0;
  while (input_fd_ >= 0 && done < bytes.size()) {
    const ssize_t n = ::write(input_fd_, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {  // EPIPE: the script has exited; Wait says why
      CloseInput();
      return;
    }
    done += static_cast<size_t>(n);
  }
}

void PlotProcess::CloseInput() {
  if (input_fd_ < 0) return;
  ::close(input_fd_);
  input_fd_ = -1;
}

int PlotProcess::Reap() {
  int status = 0;
  while (waitpid(pid_, &status, 0) < 0) {
    if (errno != EINTR) {
      pid_ = -1;
      throw std::runtime_error("waiting for " + script_ + ": " + std::strerror(errno));
    }
  }
  pid_ = -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

void PlotProcess::Wait(const std::string& written) {
  CloseInput();
  if (pid_ <= 0) return;
  const int code = Reap();
  if (code != 0) ThrowPlotFailure(code, script_, written);
}

}  // namespace roterr::cli
