#pragma once

#include <string>

namespace roterr::cli {

/// Creates `dir` (and parents); throws InputError naming it if it cannot.
void EnsureDirectory(const std::string& dir);

/// The number of hardware threads (at least 1).
int CoreCount();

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

/// The processor's model name as the kernel reports it (`lscpu`'s "Model
/// name", from /proc/cpuinfo), or "unknown processor".
std::string CpuModelName();

}  // namespace roterr::cli
