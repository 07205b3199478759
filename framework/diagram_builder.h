#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "roterr/framework/diagram.h"

namespace roterr {

/// Collects systems and connections, checks them, and builds a Diagram.
///
///     DiagramBuilder b;
///     auto* k = b.AddSystem("k", std::make_unique<Gain>(1, -2.0));
///     auto* x = b.AddSystem("x", std::make_unique<Integrator>(1));
///     b.Connect(x->get_output_port(0), k->get_input_port(0));
///     b.Connect("k.y", "x.u");
///     std::unique_ptr<Diagram> d = b.Build();
///
/// Every check throws InputError with the names involved; a misspelt block
/// or port name lists the valid ones.
class DiagramBuilder {
 public:
  DiagramBuilder();
  ~DiagramBuilder();

  /// Adds `system` under `name` (unique in this builder; no '.', '/').
  template <typename S>
  S* AddSystem(std::string name, std::unique_ptr<S> system) {
    S* raw = system.get();
    AddSystemImpl(std::move(name), std::unique_ptr<System>(std::move(system)));
    return raw;
  }

  bool HasSystem(std::string_view name) const;
  /// The system called `name`; throws InputError listing the valid names.
  System& GetSystem(std::string_view name) const;
  std::vector<std::string> system_names() const;

  /// Connects an output to an input. Checks, in order: not built yet, both
  /// systems belong to this builder, the input is not connected yet, the
  /// types are equal (a scalar and a vector of size 1 count as equal), the
  /// sizes are equal, and the units (PortBase::unit) are equal when both
  /// ports have one: a unit-less port connects to any port.
  void Connect(const OutputPort& source, const InputPort& destination);
  /// Connects "block.port" to "block.port".
  void Connect(std::string_view source, std::string_view destination);

  /// Makes an input of a subsystem an input of the diagram, named `name`.
  /// Exporting several inputs under one name feeds them all from it (their
  /// units must agree; the diagram input takes the unit they have). An
  /// exported output keeps its unit too.
  void ExportInput(const InputPort& input, std::string name);
  /// Makes an output of a subsystem an output of the diagram.
  void ExportOutput(const OutputPort& output, std::string name);

  /// Checks that every input is connected, exported or has a default, and
  /// that there is no algebraic loop (printed as `a.y -> b.u -> b.y -> a.u
  /// -> a`), then builds. The builder cannot be used afterwards.
  std::unique_ptr<Diagram> Build(std::string name = "");

  /// Looks up "block.port" (used by the name-based Connect and the loader).
  const OutputPort& FindOutput(std::string_view path) const;
  const InputPort& FindInput(std::string_view path) const;

 private:
  void AddSystemImpl(std::string name, std::unique_ptr<System> system);
  void CheckNotBuilt(const char* what) const;
  void CheckOwned(const System& s, const std::string& port) const;
  std::pair<std::string, std::string> SplitPath(std::string_view path) const;

  std::unique_ptr<Diagram> diagram_;
  bool built_ = false;
};

}  // namespace roterr
