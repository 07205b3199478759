#pragma once

#include <string>
#include <unordered_map>
#include <vector>

namespace roterr {

class System;
class LeafSystem;
class InputPort;
class OutputPort;

/// The leaves below a system and how their ports are wired, with every
/// nesting level removed. Contexts and simulators work on this; users never
/// need it. Built once per system (a diagram at Build, a leaf on first use).
struct FlatSystem {
  struct Leaf {
    const LeafSystem* system;
    std::string path;   // "outer/inner/leaf"
    int first_slot;     // index of the leaf's input port 0 in `slots`
    int first_output;   // index of the leaf's output port 0 in `outputs`
  };
  /// One per leaf input port.
  struct Slot {
    int leaf;
    int port;
    int source_output = -1;  // global output feeding it, or -1
  };
  struct Output {
    int leaf;
    int port;
  };

  std::vector<Leaf> leaves;
  std::vector<Slot> slots;
  std::vector<Output> outputs;
  /// For each input port of the flattened system: the leaf slots it feeds.
  std::vector<std::vector<int>> root_input_slots;
  /// For each output port of the flattened system: its global output.
  std::vector<int> root_output;

  /// Every port at every level of nesting, mapped to slots or an output.
  std::unordered_map<const InputPort*, std::vector<int>> input_slots;
  std::unordered_map<const OutputPort*, int> output_index;
  std::unordered_map<const System*, int> leaf_index;

  /// "path.port" of a slot or an output, for messages.
  std::string SlotName(int slot) const;
  std::string OutputName(int output) const;
};

}  // namespace roterr
