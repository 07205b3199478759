#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace roterr {
struct DiagramSpec;
}  // namespace roterr

namespace roterr::cli {

/// A whole number given to `option`: an optional '-' and digits, nothing
/// else (no sign '+', no spaces, no fraction, no exponent), from `min` to
/// `max`. Throws InputError naming the option, the text and the range: a
/// count that would silently mean something else (a saturated 20-digit
/// index, a negative count) never reaches the command.
int64_t ParseWholeNumber(const std::string& text, const std::string& option, int64_t min,
                         int64_t max = std::numeric_limits<int64_t>::max());

/// Adds an integer option read with ParseWholeNumber into *value; *given
/// (when not null) says whether it was on the command line.
CLI::Option* AddWholeNumberOption(CLI::App* cmd, const std::string& name, int64_t* value,
                                  const std::string& description, int64_t min,
                                  int64_t max = std::numeric_limits<int64_t>::max(),
                                  bool* given = nullptr);
CLI::Option* AddWholeNumberOption(CLI::App* cmd, const std::string& name, int* value,
                                  const std::string& description, int64_t min, int64_t max,
                                  bool* given = nullptr);

/// Loads the plugins of ROTERR_PLUGIN_PATH, then those of `paths` (the
/// --plugin options, in order), into ProjectBlocks(). Throws InputError
/// naming the plugin (diagrams/plugins.h).
void LoadCommandLinePlugins(const std::vector<std::string>& paths);

/// The loaded plugins as run.json and sweep.json record them: an array of
/// {"name", "version", "path", "content_hash", "types"} as JSON text.
std::string PluginsJsonText();

/// Says, at info level, which of the file's parameters a type override
/// left out (BlockSpec::left_out) for each block of `spec`.
void ReportLeftOutParams(const DiagramSpec& spec);

/// Creates `dir` (and parents); throws InputError naming it if it cannot.
void EnsureDirectory(const std::string& dir);

/// The number of hardware threads (at least 1).
int CoreCount();

/// Throws InputError naming `dir` unless it is a folder this process can
/// write in, or can be made (its nearest existing parent is writable).
/// Creates nothing: for commands that write only after a long run.
void CheckWritableFolder(const std::string& dir);

/// An output folder while a command writes it. The constructor removes the
/// folder's run.json (whose presence means "complete") and writes a file
/// INCOMPLETE that says which command is writing it; MarkComplete(), called
/// after run.json is written, removes INCOMPLETE. A run that is interrupted
/// or fails while writing leaves INCOMPLETE and no run.json, so neither a
/// person nor a later run mistakes the folder's leftovers for results; the
/// next run into the folder starts the same way. Also removes leftover
/// `*.tmp.<pid>` files of an earlier run that was killed outright.
class OutputFolder {
 public:
  OutputFolder(const std::string& dir, const std::string& command);
  void MarkComplete();

 private:
  std::string dir_;
};

/// Thrown when standard output's reader has gone (EPIPE, e.g. `| head -1`):
/// main() then ends quietly with exit 0, as the reader wanted no more.
struct OutputClosed {};

/// Thrown to end the program with `code` after the command has said why
/// (an interrupted sweep: 130, as for Ctrl-C).
struct ExitWith {
  int code;
};

/// Writes `text` to standard output and flushes it. Throws OutputClosed on
/// EPIPE and std::runtime_error naming the system's reason on any other
/// failure (a full disk), so that no command reports success for output it
/// lost.
void WriteStdout(const std::string& text);

/// Flushes standard output and checks that everything written to it
/// (printf and friends) arrived; throws like WriteStdout.
void FinishStdout();

/// The processor's model name as the kernel reports it (`lscpu`'s "Model
/// name", from /proc/cpuinfo), or "unknown processor".
std::string CpuModelName();

}  // namespace roterr::cli
