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

/// Reads sweep.csv or the partial file of an interrupted sweep (`partial`:
/// a last line without its newline, cut off by the interruption, is
/// dropped). Throws InputError naming the path and line of a row that is
/// not a sweep row or repeats a run.
SweepTable ReadSweepTable(const std::string& path, bool partial);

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
