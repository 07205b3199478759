#pragma once

#include <string>

namespace roterr::cli {

/// Writes DIR/view/: index.html, the page's scripts, three.js and uPlot,
/// and data.js, the runs of DIR decimated to `rate_hz`: a `roterr
/// reproduce` folder (runs/*.csv), a `roterr run` folder (log.csv) or a
/// `roterr sweep` folder (the worst runs, runs/*/log.csv). The page works
/// opened from disk. Throws InputError when DIR has no runs, and
/// std::runtime_error naming the missing files when the page's libraries
/// are not installed. Returns the page's path.
std::string WriteView(const std::string& dir, double rate_hz = 100.0);

}  // namespace roterr::cli
