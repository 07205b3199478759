#include "roterr/framework/diagram.h"

#include "roterr/framework/errors.h"
#include "roterr/framework/flat_system.h"
#include "roterr/framework/leaf_system.h"

namespace roterr {

bool Diagram::HasSubsystem(std::string_view name) const {
  for (const auto& s : systems_)
    if (s->name() == name) return true;
  return false;
}

std::vector<std::string> Diagram::subsystem_names() const {
  std::vector<std::string> names;
  for (const auto& s : systems_) names.push_back(s->name());
  return names;
}

const System& Diagram::GetSubsystem(std::string_view name) const {
  for (const auto& s : systems_)
    if (s->name() == name) return *s;
  throw InputError("diagram '" + PathName() + "' has no block '" +
                   std::string(name) +
                   "'; blocks are: " + JoinNames(subsystem_names()));
}

const System& Diagram::GetSubsystemByPath(std::string_view path) const {
  const size_t slash = path.find('/');
  const System& first = GetSubsystem(path.substr(0, slash));
  if (slash == std::string_view::npos) return first;
  if (!first.is_diagram())
    throw InputError("block '" + first.PathName() +
                     "' is not a diagram, so '" + std::string(path) +
                     "' names nothing");
  return static_cast<const Diagram&>(first).GetSubsystemByPath(
      path.substr(slash + 1));
}

void Diagram::DoFlatten(FlatSystem* flat) const {
  for (const auto& child : systems_) {
    const FlatSystem& cf = child->flat();
    const int leaf_off = static_cast<int>(flat->leaves.size());
    const int slot_off = static_cast<int>(flat->slots.size());
    const int out_off = static_cast<int>(flat->outputs.size());
    for (const auto& l : cf.leaves) {
      std::string path =
          child->is_diagram() ? child->name() + "/" + l.path : child->name();
      flat->leaves.push_back({l.system, std::move(path),
                              l.first_slot + slot_off,
                              l.first_output + out_off});
    }
    for (const auto& s : cf.slots)
      flat->slots.push_back(
          {s.leaf + leaf_off, s.port,
           s.source_output >= 0 ? s.source_output + out_off : -1});
    for (const auto& o : cf.outputs)
      flat->outputs.push_back({o.leaf + leaf_off, o.port});
    for (const auto& [port, slots] : cf.input_slots) {
      std::vector<int> shifted;
      for (int s : slots) shifted.push_back(s + slot_off);
      flat->input_slots[port] = std::move(shifted);
    }
    for (const auto& [port, g] : cf.output_index)
      flat->output_index[port] = g + out_off;
    for (const auto& [sys, i] : cf.leaf_index)
      flat->leaf_index[sys] = i + leaf_off;
  }
  for (const auto& c : connections_) {
    const int g = flat->output_index.at(c.source);
    for (int s : flat->input_slots.at(c.destination))
      flat->slots[s].source_output = g;
  }
  for (size_t e = 0; e < exported_inputs_.size(); ++e) {
    std::vector<int> slots;
    for (const InputPort* d : exported_inputs_[e].destinations)
      for (int s : flat->input_slots.at(d)) slots.push_back(s);
    flat->input_slots[inputs_[e].get()] = slots;
    flat->root_input_slots.push_back(std::move(slots));
  }
  for (size_t e = 0; e < exported_outputs_.size(); ++e) {
    const int g = flat->output_index.at(exported_outputs_[e].source);
    flat->output_index[outputs_[e].get()] = g;
    flat->root_output.push_back(g);
  }
}

}  // namespace roterr
