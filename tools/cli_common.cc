#include "roterr/tools/cli_common.h"

#include <charconv>
#include <CLI/CLI.hpp>

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>

#include <cstdlib>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "roterr/diagrams/diagram_spec.h"
#include "roterr/diagrams/plugins.h"
#include "roterr/framework/csv_writer.h"
#include "roterr/framework/errors.h"

namespace roterr::cli {

void LoadCommandLinePlugins(const std::vector<std::string>& paths) {
  if (const char* env = std::getenv("ROTERR_PLUGIN_PATH"))
    LoadPluginPath(env, "ROTERR_PLUGIN_PATH");
  for (const std::string& p : paths) {
    try {
      LoadPlugin(p);
    } catch (const InputError& e) {
      throw InputError(std::string("--plugin: ") + e.what());
    }
  }
  for (const PluginInfo& p : LoadedPlugins()) {
    std::string types;
    for (const std::string& t : p.types) types += (types.empty() ? "" : ", ") + t;
    spdlog::debug("plugin {} {} from {} ({}): {}", p.name, p.version, p.path, p.content_hash,
                  types);
  }
}

std::string PluginsJsonText() {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (const PluginInfo& p : LoadedPlugins())
    a.push_back({{"name", p.name},
                 {"version", p.version},
                 {"path", p.path},
                 {"content_hash", p.content_hash},
                 {"types", p.types}});
  return a.dump();
}

void ReportLeftOutParams(const DiagramSpec& spec) {
  for (const BlockSpec& b : spec.blocks) {
    if (b.left_out.empty()) continue;
    std::string names;
    for (const std::string& n : b.left_out) names += (names.empty() ? "" : ", ") + n;
    spdlog::info("block '{}' ({}): the file's parameters {} are for the file's type and are left "
                 "out",
                 b.name, b.type->name, names);
  }
}

void EnsureDirectory(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw InputError("cannot create output folder '" + dir + "': " +
                     (ec ? ec.message() : "a file of that name exists"));
}

int64_t ParseWholeNumber(const std::string& text, const std::string& option, int64_t min,
                         int64_t max) {
  const std::string range =
      max == std::numeric_limits<int64_t>::max()
          ? "a whole number >= " + std::to_string(min)
          : "a whole number from " + std::to_string(min) + " to " + std::to_string(max);
  int64_t v = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (text.empty() || ptr != end || ec == std::errc::invalid_argument)
    throw InputError(option + ": '" + text + "' is not " + range);
  if (ec == std::errc::result_out_of_range || v < min || v > max)
    throw InputError(option + ": " + text + " is out of range; give " + range);
  return v;
}

namespace {
// The option's long name ("-j,--jobs" -> "--jobs"), for messages.
std::string LongName(const std::string& name) {
  const size_t comma = name.rfind(',');
  return comma == std::string::npos ? name : name.substr(comma + 1);
}

template <typename T>
CLI::Option* AddWholeNumber(CLI::App* cmd, const std::string& name, T* value,
                            const std::string& description, int64_t min, int64_t max,
                            bool* given) {
  const std::string option = LongName(name);
  return cmd
      ->add_option_function<std::string>(
          name,
          [=](const std::string& text) {
            *value = static_cast<T>(ParseWholeNumber(text, option, min, max));
            if (given != nullptr) *given = true;
          },
          description)
      ->type_name("N");
}
}  // namespace

CLI::Option* AddWholeNumberOption(CLI::App* cmd, const std::string& name, int64_t* value,
                                  const std::string& description, int64_t min, int64_t max,
                                  bool* given) {
  return AddWholeNumber(cmd, name, value, description, min, max, given);
}

CLI::Option* AddWholeNumberOption(CLI::App* cmd, const std::string& name, int* value,
                                  const std::string& description, int64_t min, int64_t max,
                                  bool* given) {
  return AddWholeNumber(cmd, name, value, description, min, max, given);
}

int CoreCount() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}

void CheckWritableFolder(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path p = fs::absolute(dir, ec);
  if (ec) throw InputError("--out '" + dir + "': " + ec.message());
  while (!p.empty() && !fs::exists(p, ec)) {
    if (p == p.parent_path()) break;
    p = p.parent_path();
  }
  if (!fs::is_directory(p, ec))
    throw InputError("cannot write output folder '" + dir + "': '" + p.string() +
                     "' is not a folder");
  if (::access(p.c_str(), W_OK | X_OK) != 0)
    throw InputError("cannot write output folder '" + dir + "': '" + p.string() +
                     "': " + std::strerror(errno));
}

OutputFolder::OutputFolder(const std::string& dir, const std::string& command) : dir_(dir) {
  EnsureDirectory(dir);
  namespace fs = std::filesystem;
  // The mark goes first, written in place rather than through a temporary
  // file: it is its presence that tells, so an interrupt at any later
  // point, even while it is being written, leaves the folder marked.
  {
    std::ofstream mark(dir + "/INCOMPLETE", std::ios::trunc);
    mark << "`" << command << "` is writing this folder (process " << ::getpid()
         << "). While this file is here the folder's files are partial: the command is "
            "still running, or it was interrupted or failed. run.json is written last, "
            "when everything is complete.\n";
    mark.close();
    if (!mark) throw InputError("cannot write '" + dir + "/INCOMPLETE'");
  }
  std::error_code ec;
  fs::remove(fs::path(dir) / "run.json", ec);
  // Leftovers of a killed run: "<name>.tmp.<pid>" in the folder and its
  // subfolders (one level: runs/).
  // Only files of processes that are gone: another roterr writing into
  // the same folder keeps its temporaries.
  auto is_leftover = [](const fs::path& p) {
    const std::string name = p.filename().string();
    const size_t at = name.rfind(".tmp.");
    if (at == std::string::npos || at + 5 >= name.size() || name.size() - at > 15 ||
        name.find_first_not_of("0123456789", at + 5) != std::string::npos)
      return false;
    const long pid = std::stol(name.substr(at + 5));
    return pid <= 0 || (::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH);
  };
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (entry.is_directory(ec)) {
      for (const auto& inner : fs::directory_iterator(entry.path(), ec))
        if (is_leftover(inner.path())) fs::remove(inner.path(), ec);
    } else if (is_leftover(entry.path())) {
      fs::remove(entry.path(), ec);
    }
  }
}

void OutputFolder::MarkComplete() {
  std::error_code ec;
  std::filesystem::remove(dir_ + "/INCOMPLETE", ec);
}

namespace {
[[noreturn]] void StdoutFailed(int error) {
  if (error == EPIPE) throw OutputClosed{};
  throw std::runtime_error(std::string("cannot write standard output: ") + std::strerror(error));
}
}  // namespace

void WriteStdout(const std::string& text) {
  errno = 0;
  if (std::fwrite(text.data(), 1, text.size(), stdout) != text.size() ||
      std::fflush(stdout) != 0)
    StdoutFailed(errno ? errno : EIO);
}

void FinishStdout() {
  errno = 0;
  if (std::fflush(stdout) != 0 || std::ferror(stdout)) StdoutFailed(errno ? errno : EIO);
}


std::string CpuModelName() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) != 0) continue;
    const size_t colon = line.find(':');
    if (colon == std::string::npos) break;
    const size_t start = line.find_first_not_of(" \t", colon + 1);
    return start == std::string::npos ? "unknown processor" : line.substr(start);
  }
  return "unknown processor";
}

}  // namespace roterr::cli
