#pragma once

#include <string>
#include <vector>

#include "roterr/diagrams/diagram_spec.h"
#include "roterr/framework/block_registry.h"
#include "roterr/framework/parameters.h"

namespace roterr {

/// The diagram file format this roterr reads and writes: the value of
/// "format" and the highest "version" (docs/diagrams.md).
inline constexpr const char* kDiagramFormat = "roterr-diagram";
inline constexpr int kDiagramFormatVersion = 1;

/// Limits on what a file may hold; beyond them the loader stops with a
/// DiagramError instead of using unbounded time or memory.
inline constexpr size_t kMaxDiagramFileBytes = 16u << 20;
inline constexpr int kMaxJsonDepth = 64;
inline constexpr size_t kMaxBlocks = 10000;
/// Connections, and exported ports (the builder checks each against all
/// before it, so the count is kept where that stays fast).
inline constexpr size_t kMaxConnections = 10000;
/// At most this many signals in a file's log section.
inline constexpr size_t kMaxLogSignals = 10000;
inline constexpr size_t kMaxArrayElements = 1000000;

/// A change applied while loading, as `--set block.param=value` gives it:
/// a block's parameter, a block's "type", `simulation.<key>` or
/// `log.period_s`. The value is JSON (`[0, -5, 0]`, `"G"`); text that is
/// not valid JSON is taken as a string (`G`).
struct DiagramOverride {
  std::string block;  ///< block name, "simulation" or "log"
  std::string key;    ///< parameter name or "type"
  std::string value;  ///< the value's text
  /// How messages name it; "" for "--set block.key=value" (e.g. "--t-end 2"
  /// for the option that sets simulation.duration_s).
  std::string source = {};
  /// Parses "block.key=value"; throws InputError when it is not of that
  /// form.
  static DiagramOverride Parse(const std::string& assignment);
  /// "--set block.key=value", how messages name it.
  std::string origin() const;
};

struct LoadOptions {
  std::vector<DiagramOverride> overrides;
  const BlockRegistry* registry = nullptr;  ///< nullptr: ProjectBlocks()
};

/// Reads a diagram file (docs/diagrams.md) strictly: unknown keys,
/// duplicate keys, missing required keys, values of the wrong type or size,
/// invalid parameter values, unknown block types and duplicate names are
/// errors. Every error is a DiagramError naming the file and the JSON path
/// (line and column for syntax errors). Overrides are applied before any
/// value is checked. Wiring is checked when the spec is built
/// (BuildDiagram), which `roterr validate` also does. `path` "-" reads
/// standard input; pipes and devices are read like files.
DiagramSpec LoadDiagramFile(const std::string& path, const LoadOptions& options = {});
/// The same for text; `file_name` is used in messages.
DiagramSpec LoadDiagramString(const std::string& text, const std::string& file_name,
                              const LoadOptions& options = {});

/// Sets `overrides` (each of block `block_name`, of type `type`) on
/// `params` exactly as loading a file with them as --set would: the same
/// reading of each value (JSON text, a bare word as a string, the rotation
/// forms), the kind, size and field checks, the type's resolve step and the
/// struct's rules. Throws DiagramError naming `file_name` and the override.
/// For programs that vary a block's parameters without loading the file
/// again (a sweep's runs); `params` holds the block's loaded parameters.
void ApplyParamOverrides(const std::vector<DiagramOverride>& overrides,
                         const std::string& block_name, const BlockType& type,
                         BlockParams* params, const std::string& file_name);

/// The "simulation" settings a program takes from its own options rather
/// than a file: each override (block "simulation") is read and checked
/// exactly as the same key of a file or a --set is, and errors name it by
/// its source (e.g. "--t-end 1e999") with `what` as the file name. Throws
/// DiagramError.
SimulationSettings SimulationSettingsFrom(const std::vector<DiagramOverride>& overrides,
                                         const std::string& what);

/// The spec as a diagram file: every parameter written out (defaults
/// included) at full precision, so that loading it gives the same spec and
/// the same trajectories bit for bit; what a block takes from the vehicle
/// is written once, in the "vehicle" section. Ends with a newline.
std::string SaveDiagramJson(const DiagramSpec& spec);
/// Writes SaveDiagramJson(spec) to `path` atomically.
void SaveDiagramFile(const DiagramSpec& spec, const std::string& path);

/// A parameter value as the JSON text the loader reads and the saver
/// writes (number, bool, string, array, array of rows).
std::string ParamValueJson(const ParamValue& value);

}  // namespace roterr
