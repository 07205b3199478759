#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "roterr/blocks/quadrotor_params.h"
#include "roterr/framework/block_registry.h"
#include "roterr/framework/diagram.h"
#include "roterr/framework/diagram_builder.h"
#include "roterr/framework/errors.h"
#include "roterr/framework/parameters.h"
#include "roterr/framework/primitives/logger.h"
#include "roterr/framework/simulator.h"

namespace roterr {

/// An error in a diagram description, located: the file and the JSON path
/// (`/blocks/3/params/mass_kg`) or the `--set` it came from, and for syntax
/// errors the line and column. what() is
/// `file: /path: detail` or `file:line:column: detail`.
class DiagramError : public InputError {
 public:
  DiagramError(std::string file, std::string where, std::string detail,
               int line = 0, int column = 0);
  const std::string& file() const { return file_; }
  /// The JSON path or `--set block.param=value`; "" for the whole file.
  const std::string& where() const { return where_; }
  const std::string& detail() const { return detail_; }
  int line() const { return line_; }
  int column() const { return column_; }

 private:
  std::string file_, where_, detail_;
  int line_, column_;
};

/// The simulation settings of a diagram file ("simulation"): the
/// simulator's own options (the same fields, not a copy of them) and the
/// duration.
struct SimulationSettings : SimulatorOptions {
  double duration_s = 10.0;

  const SimulatorOptions& options() const { return *this; }
  static const ParamSchema& Schema();
};

/// The "log" section's settings (its signals are listed separately).
struct LogSettings {
  double period_s = 0.001;
  static const ParamSchema& Schema();
};

/// One block of a diagram: its name, registered type and parameters.
struct BlockSpec {
  std::string name;
  const BlockType* type = nullptr;
  /// The type's parameter struct, every default filled in, validated.
  BlockParams params;
  /// The parameters the file (or a --set) gave, in that order, each with
  /// where it was given (its JSON path or the --set).
  std::vector<std::pair<std::string, std::string>> given;
  /// The parameters taken from the diagram's "vehicle" section (those of
  /// its fields that the block has and does not give itself).
  std::vector<std::string> from_vehicle;
  /// Where each of them was given: the vehicle section's key, its --set,
  /// or "/vehicle" for a default (parallel to from_vehicle).
  std::vector<std::string> from_vehicle_where;
  /// The file's parameters left out because an override (--set
  /// NAME.type=...) gave the block a type with another parameter struct
  /// that does not have them: they were written for the file's type.
  std::vector<std::string> left_out;
  /// Where parameter `param` was given: the block's own key or --set, the
  /// vehicle's for a parameter taken from there, else the block's
  /// "/params" path (a default).
  std::string WhereIs(const std::string& param) const;
  std::vector<std::string> given_names() const;
  std::string description;
  std::string path;  ///< where it was read, e.g. "/blocks/3"
};

/// "block.port" to "block.port".
struct ConnectionSpec {
  std::string from, to;
  std::string path, from_path, to_path;
};

/// A port made a port of the diagram (for nesting it in C++).
struct ExportSpec {
  std::string name;
  /// "block.port": one source for an output; one or more inputs fed by
  /// the same diagram input.
  std::vector<std::string> ports;
  std::string path;
};

/// One logged signal: an output port, the channel name (CSV column prefix)
/// and optional component names.
struct LogSignalSpec {
  std::string from;
  std::string name;
  std::vector<std::string> components;
  std::string path;
};

/// A diagram as data: what a file says, resolved. Built with BuildDiagram;
/// read from JSON and written back by diagram_loader.h.
struct DiagramSpec {
  std::string file;  ///< for messages
  std::string description;
  std::string schema_ref;  ///< the file's "$schema", kept when saving
  std::vector<BlockSpec> blocks;
  std::vector<ConnectionSpec> connections;
  std::vector<ExportSpec> exported_inputs, exported_outputs;
  /// The "vehicle" section, every default filled in: the one description
  /// of the vehicle. Every block with a parameter of the same name (mass_kg,
  /// inertia_kgm2, arm_length_m, ...) takes the vehicle's value unless the
  /// block gives that parameter itself.
  QuadrotorParams vehicle;
  /// The vehicle fields the file (or a --set vehicle.KEY) gave, with where.
  std::vector<std::pair<std::string, std::string>> vehicle_given;
  SimulationSettings simulation;
  /// The simulation keys the file (or an option) gave, with where.
  std::vector<std::pair<std::string, std::string>> simulation_given;
  LogSettings log;
  std::vector<LogSignalSpec> log_signals;

  /// Where simulation setting `key` was given: the --set or option, its
  /// JSON path, or "/simulation" when it has its default.
  std::string SimulationWhere(const std::string& key) const;

  /// The block called `name`; nullptr if none.
  const BlockSpec* FindBlock(const std::string& name) const;
  BlockSpec* FindBlock(const std::string& name);
  /// The same; throws DiagramError listing the block names.
  const BlockSpec& GetBlock(const std::string& name) const;
  std::vector<std::string> block_names() const;
  /// Throws DiagramError at `where` with `detail`.
  [[noreturn]] void Fail(const std::string& where, const std::string& detail) const;
};

/// The name under which the "log" section's logger is added; no block may
/// use it, nor "simulation" or "vehicle" (the targets of --set
/// simulation.KEY and vehicle.KEY).
inline constexpr const char* kLogBlockName = "log";
inline constexpr const char* kSimulationName = "simulation";
inline constexpr const char* kVehicleName = "vehicle";
/// --set controller.type=NAME swaps the paper controller (docs/controllers.md).
inline constexpr const char* kControllerName = "controller";

struct BuildOptions {
  /// Called after the file's blocks, connections and logger are added and
  /// before Build(), to add blocks of the caller's own (a progress meter).
  std::function<void(DiagramBuilder&)> add_extras;
};

/// A built diagram and its loggers.
struct BuiltDiagram {
  std::unique_ptr<Diagram> diagram;
  /// The "log" section's logger; nullptr when nothing is logged.
  const Logger* log = nullptr;
  /// Logger blocks of the file, by block name, in file order.
  std::vector<std::pair<std::string, const Logger*>> logger_blocks;
};

/// Makes every block and wires the diagram through DiagramBuilder, so its
/// checks and messages apply; each error is rethrown as a DiagramError at
/// the JSON path of the block, connection, export or log signal behind it
/// (an unconnected input: its block; an algebraic loop: /connections).
BuiltDiagram BuildDiagram(const DiagramSpec& spec, const BuildOptions& options = {});

/// The field of `schema` an error is about, or "": how an error of a
/// field check, a struct-level rule or a block's constructor is traced back
/// to the parameter at fault. Only a ParamError names its field (by type,
/// not by its message); any other InputError is the block's as a whole.
std::string FieldOf(const InputError& error, const ParamSchema& schema);

/// Limits for `roterr run`, so that no file can make a run that does not
/// end: at most kMaxRunSteps integration steps (duration / step_s) and
/// events of any periodic block, and at most kMaxLogValues logged numbers.
inline constexpr double kMaxRunSteps = 1e8;
/// At most this many numbers in all the ports of a diagram (inputs and
/// outputs, the "log" section's logger included): 1e6, some 8 MB of
/// values, so that a file cannot make the loader allocate gigabytes.
inline constexpr int64_t kMaxDiagramPortNumbers = 1000000;
inline constexpr double kMaxLogValues = 1e8;
/// Throws DiagramError naming the setting and the count when a run of
/// `diagram` for `duration_s` would exceed the limits.
void CheckRunSize(const DiagramSpec& spec, const Diagram& diagram, double duration_s);

/// When RK4's step_s is longer than a block's period (a hold, a logger),
/// the steps are cut at its events: a note saying so, naming the block and
/// the step the run takes, for the tools to print; "" otherwise.
std::string StepCapNote(const DiagramSpec& spec, const Diagram& diagram);

}  // namespace roterr
