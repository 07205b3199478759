#pragma once

// Internal to the simulator's sources (not installed): how its messages
// write times.

#include <string>

namespace roterr {

/// A time (or a step, a tolerance) in a simulator message: 9 significant
/// digits, so that 0.1 + 0.2 reads 0.3 ("at t = 0.3 s").
std::string FormatTime(double t);

}  // namespace roterr
