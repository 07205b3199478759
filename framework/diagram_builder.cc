#include "roterr/framework/diagram_builder.h"

#include <algorithm>
#include <functional>

#include "roterr/framework/errors.h"
#include "roterr/framework/flat_system.h"
#include "roterr/framework/leaf_system.h"

namespace roterr {

DiagramBuilder::DiagramBuilder() : diagram_(new Diagram()) {}
DiagramBuilder::~DiagramBuilder() = default;

void DiagramBuilder::CheckNotBuilt(const char* what) const {
  if (built_)
    throw InputError(std::string("DiagramBuilder: ") + what +
                     " called after Build");
}

void DiagramBuilder::AddSystemImpl(std::string name,
                                   std::unique_ptr<System> system) {
  CheckNotBuilt("AddSystem");
  if (!system) throw InputError("DiagramBuilder: AddSystem('" + name +
                                "') was given no system");
  if (const std::string problem = NameProblem(name); !problem.empty())
    throw InputError("DiagramBuilder: block name '" + Printable(name) + "' " + problem);
  if (HasSystem(name))
    throw InputError("DiagramBuilder: a block named '" + name +
                     "' already exists");
  if (system->parent_ != nullptr)
    throw InputError("DiagramBuilder: block '" + name +
                     "' already belongs to a diagram");
  system->name_ = std::move(name);
  diagram_->systems_.push_back(std::move(system));
}

bool DiagramBuilder::HasSystem(std::string_view name) const {
  return diagram_->HasSubsystem(name);
}

std::vector<std::string> DiagramBuilder::system_names() const {
  return diagram_->subsystem_names();
}

System& DiagramBuilder::GetSystem(std::string_view name) const {
  for (auto& s : diagram_->systems_)
    if (s->name() == name) return *s;
  throw InputError("DiagramBuilder: no block named '" + std::string(name) +
                   "'; blocks are: " + JoinNames(system_names()));
}

std::pair<std::string, std::string> DiagramBuilder::SplitPath(
    std::string_view path) const {
  const size_t dot = path.find('.');
  if (dot == std::string_view::npos || dot == 0 || dot + 1 == path.size())
    throw InputError("DiagramBuilder: '" + std::string(path) +
                     "' is not of the form block.port");
  return {std::string(path.substr(0, dot)), std::string(path.substr(dot + 1))};
}

const OutputPort& DiagramBuilder::FindOutput(std::string_view path) const {
  auto [block, port] = SplitPath(path);
  return GetSystem(block).GetOutputPort(port);
}

const InputPort& DiagramBuilder::FindInput(std::string_view path) const {
  auto [block, port] = SplitPath(path);
  return GetSystem(block).GetInputPort(port);
}

void DiagramBuilder::CheckOwned(const System& s, const std::string& what) const {
  for (const auto& own : diagram_->systems_)
    if (own.get() == &s) return;
  throw InputError("DiagramBuilder: " + what + ": block '" + s.PathName() +
                   "' is not in this builder");
}

void DiagramBuilder::Connect(const OutputPort& source,
                             const InputPort& destination) {
  const std::string what = "cannot connect '" + source.FullName() + "' to '" +
                           destination.FullName() + "'";
  if (built_)
    throw InputError("DiagramBuilder: Connect('" + source.FullName() +
                     "', '" + destination.FullName() + "') called after Build");
  CheckOwned(source.system(), what);
  CheckOwned(destination.system(), what);
  for (const auto& c : diagram_->connections_)
    if (c.destination == &destination)
      throw InputError("DiagramBuilder: " + what + ": input '" +
                       destination.FullName() +
                       "' is already connected (from '" +
                       c.source->FullName() + "'); an input takes one source");
  for (const auto& e : diagram_->exported_inputs_)
    for (const InputPort* d : e.destinations)
      if (d == &destination)
        throw InputError("DiagramBuilder: " + what + ": input '" +
                         destination.FullName() +
                         "' is already exported as diagram input '" + e.name +
                         "'");
  // A scalar and a vector of size 1 carry the same one number.
  auto one_number = [](const PortBase& p) {
    return p.type() == PortType::kScalar ||
           (p.type() == PortType::kVector && p.size() == 1);
  };
  const bool same_type =
      (source.type() == destination.type() &&
       (source.type() != PortType::kAbstract ||
        source.abstract_type() == destination.abstract_type())) ||
      (one_number(source) && one_number(destination));
  if (!same_type)
    throw InputError("DiagramBuilder: cannot connect '" + source.FullName() +
                     "' (" + source.TypeDescription() + ") to '" +
                     destination.FullName() + "' (" +
                     destination.TypeDescription() + "): the types differ");
  if (source.size() != destination.size())
    throw InputError("DiagramBuilder: cannot connect '" + source.FullName() +
                     "' (" + source.TypeDescription() + ") to '" +
                     destination.FullName() + "' (" +
                     destination.TypeDescription() + "): the sizes differ (" +
                     std::to_string(source.size()) + " vs " +
                     std::to_string(destination.size()) + ")");
  // Numbers of one quantity must not become another: rotor speeds (rad/s)
  // are not thrusts (N). A port without a unit connects to any port.
  if (!source.unit().empty() && !destination.unit().empty() &&
      source.unit() != destination.unit())
    throw InputError("DiagramBuilder: cannot connect '" + source.FullName() +
                     "' (" + source.TypeDescription() + ", " + source.unit() +
                     ") to '" + destination.FullName() + "' (" +
                     destination.TypeDescription() + ", " + destination.unit() +
                     "): the units differ (" + source.unit() + " vs " +
                     destination.unit() + ")");
  diagram_->connections_.push_back({&source, &destination});
}

void DiagramBuilder::Connect(std::string_view source,
                             std::string_view destination) {
  if (built_)
    throw InputError("DiagramBuilder: Connect('" + std::string(source) +
                     "', '" + std::string(destination) +
                     "') called after Build");
  Connect(FindOutput(source), FindInput(destination));
}

void DiagramBuilder::ExportInput(const InputPort& input, std::string name) {
  CheckNotBuilt("ExportInput");
  CheckOwned(input.system(), "cannot export '" + input.FullName() + "'");
  for (const auto& c : diagram_->connections_)
    if (c.destination == &input)
      throw InputError("DiagramBuilder: cannot export '" + input.FullName() +
                       "': it is already connected (from '" +
                       c.source->FullName() + "')");
  for (auto& e : diagram_->exported_inputs_) {
    for (const InputPort* d : e.destinations)
      if (d == &input)
        throw InputError("DiagramBuilder: input '" + input.FullName() +
                         "' is already exported as '" + e.name + "'");
    if (e.name == name) {
      const InputPort& first = *e.destinations.front();
      if (first.type() != input.type() || first.size() != input.size())
        throw InputError("DiagramBuilder: diagram input '" + name +
                         "' feeds '" + first.FullName() + "' (" +
                         first.TypeDescription() + "); cannot also feed '" +
                         input.FullName() + "' (" + input.TypeDescription() +
                         ")");
      // The diagram input has the unit of the inputs it feeds that have one.
      InputPort& exported = *diagram_->inputs_[&e - diagram_->exported_inputs_.data()];
      if (!exported.unit().empty() && !input.unit().empty() && exported.unit() != input.unit())
        throw InputError("DiagramBuilder: diagram input '" + name + "' (" +
                         exported.unit() + ") feeds '" + first.FullName() +
                         "'; cannot also feed '" + input.FullName() + "' (" +
                         input.TypeDescription() + ", " + input.unit() +
                         "): the units differ (" + exported.unit() + " vs " +
                         input.unit() + ")");
      if (exported.unit().empty()) exported.unit_ = input.unit();
      e.destinations.push_back(&input);
      return;
    }
  }
  if (const std::string problem = NameProblem(name); !problem.empty())
    throw InputError("DiagramBuilder: exported port name '" + Printable(name) + "' " + problem);
  diagram_->exported_inputs_.push_back({name, {&input}});
  diagram_->inputs_.push_back(std::make_unique<InputPort>(
      diagram_.get(), diagram_->num_input_ports(), name, input.type(),
      input.size(), input.component_names(), input.abstract_type()));
  diagram_->inputs_.back()->unit_ = input.unit();
}

void DiagramBuilder::ExportOutput(const OutputPort& output, std::string name) {
  CheckNotBuilt("ExportOutput");
  CheckOwned(output.system(), "cannot export '" + output.FullName() + "'");
  if (const std::string problem = NameProblem(name); !problem.empty())
    throw InputError("DiagramBuilder: exported port name '" + Printable(name) + "' " + problem);
  for (const auto& e : diagram_->exported_outputs_)
    if (e.name == name)
      throw InputError("DiagramBuilder: diagram output '" + name +
                       "' is already exported (from '" + e.source->FullName() +
                       "')");
  diagram_->exported_outputs_.push_back({name, &output});
  diagram_->outputs_.push_back(std::make_unique<OutputPort>(
      diagram_.get(), diagram_->num_output_ports(), name, output.type(),
      output.size(), output.component_names(), output.abstract_type(),
      PortDeps::All()));
  diagram_->outputs_.back()->unit_ = output.unit();
}

namespace {

// Finds a cycle among outputs linked by direct feedthrough and spells it as
// "a.y -> b.u -> b.y -> a.u -> a"; returns "" when there is none.
std::string FindAlgebraicLoop(const FlatSystem& f) {
  const int n = static_cast<int>(f.outputs.size());
  struct Edge {
    int to;
    int slot;
  };
  std::vector<std::vector<Edge>> adj(n);
  for (int g = 0; g < n; ++g) {
    const auto& o = f.outputs[g];
    const LeafSystem& s = *f.leaves[o.leaf].system;
    // The context's cache uses the same rule for what an output reads.
    for (int i = 0; i < s.num_input_ports(); ++i) {
      if (!s.OutputReadsInput(o.port, i)) continue;
      const int slot = f.leaves[o.leaf].first_slot + i;
      const int src = f.slots[slot].source_output;
      if (src >= 0) adj[src].push_back({g, slot});
    }
  }
  // Iterative-free recursive DFS is fine: depth is bounded by the number of
  // outputs, which is small for block diagrams.
  std::vector<int> color(n, 0);  // 0 new, 1 on stack, 2 done
  std::vector<int> stack_out;
  std::vector<int> stack_slot;
  std::string loop;
  std::function<bool(int)> dfs = [&](int g) {
    color[g] = 1;
    stack_out.push_back(g);
    for (const Edge& e : adj[g]) {
      if (color[e.to] == 1) {
        auto it = std::find(stack_out.begin(), stack_out.end(), e.to);
        const size_t start = it - stack_out.begin();
        for (size_t k = start; k < stack_out.size(); ++k) {
          loop += f.OutputName(stack_out[k]) + " -> ";
          const int slot = k + 1 < stack_out.size() ? stack_slot[k] : e.slot;
          loop += f.SlotName(slot) + " -> ";
        }
        loop += f.leaves[f.outputs[e.to].leaf].path;
        return true;
      }
      if (color[e.to] == 0) {
        stack_slot.push_back(e.slot);
        if (dfs(e.to)) return true;
        stack_slot.pop_back();
      }
    }
    stack_out.pop_back();
    color[g] = 2;
    return false;
  };
  for (int g = 0; g < n; ++g)
    if (color[g] == 0 && dfs(g)) return loop;
  return "";
}

}  // namespace

std::unique_ptr<Diagram> DiagramBuilder::Build(std::string name) {
  CheckNotBuilt("Build");
  Diagram& d = *diagram_;
  std::vector<std::string> unconnected;
  for (const auto& s : d.systems_) {
    for (int i = 0; i < s->num_input_ports(); ++i) {
      const InputPort& in = s->get_input_port(i);
      bool ok = false;
      for (const auto& c : d.connections_) ok = ok || c.destination == &in;
      for (const auto& e : d.exported_inputs_)
        for (const InputPort* p : e.destinations) ok = ok || p == &in;
      if (!ok) {
        // Optional inputs (with a default) may stay unconnected; for a
        // nested diagram every input it feeds must have one.
        const FlatSystem& cf = s->flat();
        ok = true;
        for (int slot : cf.root_input_slots[i]) {
          const auto& sl = cf.slots[slot];
          ok = ok && cf.leaves[sl.leaf].system->get_input_port(sl.port)
                         .has_default();
        }
      }
      if (!ok) unconnected.push_back(in.FullName() + " (" +
                                     in.TypeDescription() + ")");
    }
  }
  if (!unconnected.empty())
    throw InputError(
        "DiagramBuilder: input" + std::string(unconnected.size() > 1 ? "s " : " ") +
        JoinNames(unconnected) + (unconnected.size() > 1 ? " are" : " is") +
        " not connected; connect, export or give a default to each");
  for (auto& s : d.systems_) s->parent_ = &d;
  d.name_ = std::move(name);
  const FlatSystem& flat = d.flat();
  const std::string loop = FindAlgebraicLoop(flat);
  if (!loop.empty()) {
    for (auto& s : d.systems_) s->parent_ = nullptr;
    throw AlgebraicLoopError("DiagramBuilder: algebraic loop: " + loop);
  }
  built_ = true;
  return std::move(diagram_);
}

}  // namespace roterr
