#pragma once

// The result folder of `roterr sweep`: its sweep CSV read back as a table,
// and what follows the runs (the summary per group, the worst runs re-run
// with full logs, the figures).

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "roterr/sweep/sweep_runner.h"

namespace roterr::cli {

/// A sweep CSV: its path, header line and rows by run index, each kept as
/// its exact line (with its newline).
struct SweepTable {
  std::string path;
  std::string header;
  std::map<int64_t, std::string> lines;
};

/// What a row of a sweep's table must be: its index below `num_runs`, its
/// axis cells those `spec` gives that index, its measures as the sweep
/// writes them (flags 0 or 1, numbers finite or empty), as many cells as
/// the header. Without `spec` (a merge whose sweep file is gone) only the
/// indices are checked.
struct SweepRowCheck {
  const SweepSpec* spec = nullptr;
  int64_t num_runs = 0;
};

/// Why the row `line` (run `index`) is not one the sweep `spec` could have
/// written, or "" when it is.
std::string SweepRowProblem(const SweepSpec& spec, int64_t num_runs, int64_t index,
                            const std::string& line);

/// Reads sweep.csv or the partial file of an interrupted sweep (`partial`:
/// a last line without its newline, cut off by the interruption, is
/// dropped). Throws InputError naming the path and line of a row that is
/// not a sweep row or repeats a run, of a line over 1 MiB, and (with
/// `check`) of a row the sweep could not have written (so there are never
/// more rows than runs, and an endless stream is refused early).
SweepTable ReadSweepTable(const std::string& path, bool partial,
                          const SweepRowCheck* check = nullptr);

/// Removes what a finished sweep leaves in `dir` besides its table: the
/// worst runs (runs/), the summary and the figures (sweep_*.png, .svg), so
/// that a new sweep into the folder shows none of an earlier one's.
void ClearSweepOutputs(const std::string& dir);

/// Writes the folder's summary (summary.csv, summary.md, grouped by the
/// axis `group_by`, else metric.type when swept), the `worst` worst runs of
/// each group with full logs, and the figures (`plot`), from its table;
/// adds what it wrote to `written`. `runner` is null when the sweep cannot
/// be re-run (merge without the sweep file): then no worst runs.
void FinalizeSweepFolder(const std::string& dir, const SweepTable& table,
                         const SweepRunner* runner, const std::string& group_by, int worst,
                         bool plot, const std::string& sweep_file, int64_t num_runs,
                         std::vector<std::string>* written);

}  // namespace roterr::cli
