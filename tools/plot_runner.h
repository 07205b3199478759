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

/// A plot script started early and fed through its standard input, so
/// that Python's start (importing matplotlib takes about a second) and the
/// drawing overlap the work before and after the data is ready:
///
///   PlotProcess plot("plot_paper.py", {...});  // starts Python now
///   ... simulate ...
///   plot.Send(bytes); plot.CloseInput();       // the script draws now
///   ... write the other files ...
///   plot.Wait(written);                         // throws like RunPlotScript
///
/// Destroying it before Wait closes the input and reaps the script, which
/// exits without drawing when its input ends early.
class PlotProcess {
 public:
  /// Throws std::runtime_error if kPython or the script is missing.
  PlotProcess(const std::string& script_name, const std::vector<std::string>& args,
              const std::string& written);
  ~PlotProcess();
  PlotProcess(const PlotProcess&) = delete;
  PlotProcess& operator=(const PlotProcess&) = delete;

  /// Writes to the script's input. If the script is gone (it exits at once
  /// when matplotlib is missing) the data is dropped: Wait reports why.
  void Send(const std::string& bytes);
  void CloseInput();
  /// Waits for the script; throws as RunPlotScript does.
  void Wait(const std::string& written);

 private:
  int Reap();
  std::string script_;
  int input_fd_ = -1;
  int pid_ = -1;
};

}  // namespace roterr::cli
