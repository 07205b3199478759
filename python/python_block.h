// Blocks written in Python (python/roterr/leaf_system.py): the C++ block
// that runs a roterr.LeafSystem subclass's calc methods inside the
// framework, and the registration that makes such a class a block type of
// ProjectBlocks(), usable wherever a built-in type is.
#pragma once

#include <pybind11/pybind11.h>

#include <memory>
#include <string>
#include <vector>

#include "roterr/framework/leaf_system.h"
#include "roterr/framework/parameters.h"

namespace roterr {

/// A Python block's parameters: one value per declared parameter, in the
/// order of its schema (made at registration, one per Python type).
struct PythonBlockParams {
  std::vector<ParamValue> values;
};

/// A registered Python block type.
struct PythonType {
  std::string name;        ///< the block type's name
  std::string class_name;  ///< the Python class's __qualname__
  pybind11::object cls;
  std::unique_ptr<ParamSchema> schema;  ///< nullptr: no parameters
  PythonBlockParams defaults;
};

/// KeyboardInterrupt inside Python code the simulator called: a
/// SimulationError so that the simulator passes it on untouched, turned
/// back into KeyboardInterrupt at the module's edge.
struct PythonKeyboardInterrupt : SimulationError {
  PythonKeyboardInterrupt() : SimulationError("KeyboardInterrupt") {}
};

/// Registers (or, for a name a Python class already holds, replaces) the
/// block type `name` made from the roterr.LeafSystem subclass `cls`, in
/// ProjectBlocks(). Instantiates `cls()` once to read its declarations.
/// Throws InputError for a name a built-in or plugin type has, a class
/// that is not a LeafSystem subclass or cannot be made without arguments,
/// and bad declarations. Returns the type's name.
std::string RegisterPythonBlock(const std::string& name, pybind11::object cls,
                                const std::string& doc);

/// Whether `type` (a name of ProjectBlocks()) is a registered Python block.
bool IsPythonBlockType(const std::string& type);

/// Binds the context view the calc methods receive (roterr.BlockContext).
void BindPythonBlocks(pybind11::module_& m);

}  // namespace roterr
