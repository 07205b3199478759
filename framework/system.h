#pragma once

#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "roterr/framework/errors.h"
#include "roterr/framework/port.h"

namespace roterr {

class Context;
class LeafSystem;
struct FlatSystem;

/// The rule for the names of blocks, ports, exported ports and log
/// channels: 1 to 64 characters, each a letter, a digit, '_' or '-'.
/// Returns "" for a good name, else what is wrong ("must be 1 to 64 ...").
std::string NameProblem(const std::string& name);
/// `text` with every character outside printable ASCII written as \xNN,
/// for error messages that quote user input.
std::string Printable(const std::string& text);
/// EscapeControlCharacters and ControlCharacterProblem: errors.h.

/// A block with named, typed input and output ports. Either a LeafSystem
/// (computes things) or a Diagram (connects other systems).
class System {
 public:
  System() = default;
  System(const System&) = delete;
  System& operator=(const System&) = delete;
  virtual ~System();

  /// The name given when the system was added to a diagram ("" before).
  const std::string& name() const { return name_; }
  /// "parent/child" for a system inside nested diagrams.
  std::string PathName() const;
  /// The C++ (or registered) type of the block, e.g. "Gain".
  virtual std::string type_name() const = 0;
  virtual bool is_diagram() const { return false; }
  const System* parent() const { return parent_; }

  int num_input_ports() const { return static_cast<int>(inputs_.size()); }
  int num_output_ports() const { return static_cast<int>(outputs_.size()); }
  const InputPort& get_input_port(int i) const { return *inputs_.at(i); }
  const OutputPort& get_output_port(int i) const { return *outputs_.at(i); }
  /// Looks a port up by name; throws InputError listing the valid names.
  const InputPort& GetInputPort(std::string_view name) const;
  const OutputPort& GetOutputPort(std::string_view name) const;
  bool HasInputPort(std::string_view name) const;
  bool HasOutputPort(std::string_view name) const;
  std::vector<std::string> input_port_names() const;
  std::vector<std::string> output_port_names() const;

  /// A fresh context with every default (state, parameters) filled in.
  std::unique_ptr<Context> CreateDefaultContext() const;

  /// The flattened structure used by contexts and simulators: built once,
  /// on first use (a diagram's at Build), safely from several threads.
  const FlatSystem& flat() const;

 protected:
  /// Fills `flat` with the leaves below this system and their wiring.
  virtual void DoFlatten(FlatSystem* flat) const = 0;

  std::vector<std::unique_ptr<InputPort>> inputs_;
  std::vector<std::unique_ptr<OutputPort>> outputs_;
  void CheckNewPortName(const std::string& name, bool input) const;

 private:
  friend class DiagramBuilder;
  std::string name_;
  const System* parent_ = nullptr;
  mutable std::once_flag flat_once_;
  mutable std::shared_ptr<const FlatSystem> flat_;
};

}  // namespace roterr
