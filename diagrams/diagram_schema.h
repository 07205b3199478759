#pragma once

#include <string>

#include "roterr/framework/block_registry.h"

namespace roterr {

/// The JSON Schema (draft 7) of diagram files, generated from what the
/// loader itself reads: the block types and aliases of `registry`, each
/// type's parameters (names, kinds, sizes, choices, units, documentation
/// and defaults) from its schema, the vehicle section's fields from
/// QuadrotorParams, and the simulation and log settings with the defaults
/// of their structs. `roterr blocks --schema` prints it;
/// docs/diagram.schema.json is its output (a test compares the two).
/// Editors complete and check files from it; `roterr validate` checks
/// everything it cannot (values' rules, wiring).
std::string DiagramJsonSchema(const BlockRegistry& registry);

}  // namespace roterr
