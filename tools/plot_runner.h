#pragma once

#include <string>
#include <vector>

namespace roterr::cli {

/// The interpreter of Debian's python3 and python3-matplotlib; the
/// `python3` on PATH may be another one without matplotlib.
inline constexpr const char* kPython = "/usr/bin/python3";
/// Exit code the plot scripts use when matplotlib cannot be imported.
inline constexpr int kPlotExitNoMatplotlib = 3;

/// A script shipped with the tool: <prefix>/share/roterr/<name> beside the
/// installed tool, else tools/<name> in the source tree it was built from.
/// Throws std::runtime_error listing where it looked.
std::string FindToolScript(const std::string& name);

/// Runs args[0] with args; returns its exit status (-1 if it did not exit).
int RunProgram(const std::vector<std::string>& args);

/// Runs `kPython <script> args...` to draw figures. Throws
/// std::runtime_error naming the missing Debian package or the failing
/// script; `written` says what was already written (for the message).
void RunPlotScript(const std::string& script_name,
                   const std::vector<std::string>& args,
                   const std::string& written);

}  // namespace roterr::cli
