#pragma once

#include <memory>
#include <string>
#include <vector>

#include "roterr/framework/system.h"

namespace roterr {

/// A system made of other systems connected port to port. Made by
/// DiagramBuilder::Build; its ports are the ones the builder exported, so
/// diagrams nest.
class Diagram final : public System {
 public:
  struct Connection {
    const OutputPort* source;
    const InputPort* destination;
  };
  struct ExportedInput {
    std::string name;
    std::vector<const InputPort*> destinations;
  };
  struct ExportedOutput {
    std::string name;
    const OutputPort* source;
  };

  std::string type_name() const override { return "Diagram"; }
  bool is_diagram() const override { return true; }

  int num_subsystems() const { return static_cast<int>(systems_.size()); }
  const System& subsystem(int i) const { return *systems_.at(i); }
  /// The direct subsystem called `name`; throws InputError listing names.
  const System& GetSubsystem(std::string_view name) const;
  bool HasSubsystem(std::string_view name) const;
  std::vector<std::string> subsystem_names() const;
  /// The leaf or diagram at "a/b/c"; throws InputError naming what's missing.
  const System& GetSubsystemByPath(std::string_view path) const;

  const std::vector<Connection>& connections() const { return connections_; }
  const std::vector<ExportedInput>& exported_inputs() const {
    return exported_inputs_;
  }
  const std::vector<ExportedOutput>& exported_outputs() const {
    return exported_outputs_;
  }

 protected:
  void DoFlatten(FlatSystem* flat) const override;

 private:
  friend class DiagramBuilder;
  Diagram() = default;

  std::vector<std::unique_ptr<System>> systems_;
  std::vector<Connection> connections_;
  std::vector<ExportedInput> exported_inputs_;
  std::vector<ExportedOutput> exported_outputs_;
};

}  // namespace roterr
