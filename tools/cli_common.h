#pragma once

#include <string>

namespace roterr::cli {

/// Creates `dir` (and parents); throws InputError naming it if it cannot.
void EnsureDirectory(const std::string& dir);

/// The number of hardware threads (at least 1).
int CoreCount();

}  // namespace roterr::cli
