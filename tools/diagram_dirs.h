#pragma once

#include <string>

namespace roterr::cli {

/// The folder of the paper's experiment files: <prefix>/share/roterr/paper
/// beside the installed tool, else diagrams/paper in the source tree it was
/// built from. Throws std::runtime_error listing where it looked.
std::string FindPaperDiagramDir();

}  // namespace roterr::cli
