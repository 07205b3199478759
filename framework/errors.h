#pragma once

#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

namespace roterr {

/// `text` with its control characters (below 0x20 but newline and tab, and
/// 0x7F) written as \xNN and everything else as it is (UTF-8 stays
/// readable). The errors below store their message so: input quoted in a
/// message can neither move the terminal's cursor or clear it (ESC) nor
/// cut the message short (a NUL ends what()).
std::string EscapeControlCharacters(std::string_view text);
/// Empty when `text` holds no control character (newline and tab
/// included), else what is wrong, naming the first one: for names and
/// labels that end up in files' headers.
std::string ControlCharacterProblem(std::string_view text);

/// Thrown for bad user input: a wrong name, a bad parameter value, a bad
/// connection, a malformed file. Tools map it to exit code 2.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& what)
      : std::runtime_error(EscapeControlCharacters(what)) {}
};

/// Bad input about one parameter field: carries the field's name, so a
/// loader points at it (a JSON path) without reading the message. The
/// message names the struct, the field and the value, as every InputError
/// about a parameter does.
class ParamError : public InputError {
 public:
  ParamError(std::string field, const std::string& what)
      : InputError(what), field_(std::move(field)) {}
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

/// Thrown by DiagramBuilder::Build when outputs that read their inputs
/// directly close a loop (the message names the ports around it).
class AlgebraicLoopError : public InputError {
 public:
  explicit AlgebraicLoopError(const std::string& what) : InputError(what) {}
};

/// Thrown when a simulation cannot go on (for example a state became NaN).
/// Tools map it to exit code 1 unless the cause is the input.
class SimulationError : public std::runtime_error {
 public:
  explicit SimulationError(const std::string& what)
      : std::runtime_error(EscapeControlCharacters(what)) {}
};

/// Thrown when a block breaks one of the framework's rules: a calc that reads
/// an input its output did not declare, a typed access with the wrong type, a
/// value computed again while it is being computed (a loop through a cache
/// entry). A bug in the block, not in the user's input: tools map it to exit
/// code 1. The undeclared-read and re-entry checks run in checked builds
/// (ROTERR_CHECKED: the debug and sanitizer presets); type checks always run
/// except for LeafContext::params, which is on every calc's path.
class ContractError : public std::logic_error {
 public:
  explicit ContractError(const std::string& what) : std::logic_error(what) {}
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
