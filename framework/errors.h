#pragma once

#include <stdexcept>
#include <string>

namespace roterr {

/// Thrown for bad user input: a wrong name, a bad parameter value, a bad
/// connection, a malformed file. Tools map it to exit code 2.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& what) : std::runtime_error(what) {}
};

/// Thrown when a simulation cannot go on (for example a state became NaN).
/// Tools map it to exit code 1 unless the cause is the input.
class SimulationError : public std::runtime_error {
 public:
  explicit SimulationError(const std::string& what)
      : std::runtime_error(what) {}
};

/// Joins names as "a, b, c" for "valid names are: ..." messages.
template <typename Container>
std::string JoinNames(const Container& names) {
  std::string out;
  for (const auto& n : names) {
    if (!out.empty()) out += ", ";
    out += n;
  }
  return out.empty() ? std::string("(none)") : out;
}

}  // namespace roterr
