#include "roterr/diagrams/diagram_spec.h"

#include <stdexcept>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <set>

#include "roterr/framework/leaf_system.h"

namespace roterr {
namespace {

std::string Message(const std::string& file, const std::string& where,
                    const std::string& detail, int line, int column) {
  std::string m = file.empty() ? std::string("<diagram>") : file;
  if (line > 0) m += ":" + std::to_string(line) + ":" + std::to_string(column);
  if (!where.empty()) m += ": " + where;
  return m + ": " + detail;
}

// The builder's messages start with its name, which says nothing to someone
// reading a file.
std::string Detail(const std::exception& e) {
  std::string m = e.what();
  const std::string prefix = "DiagramBuilder: ";
  if (m.compare(0, prefix.size(), prefix) == 0) m.erase(0, prefix.size());
  return m;
}

}  // namespace

DiagramError::DiagramError(std::string file, std::string where, std::string detail,
                           int line, int column)
    : InputError(Message(file, where, detail, line, column)),
      file_(std::move(file)),
      where_(std::move(where)),
      detail_(std::move(detail)),
      line_(line),
      column_(column) {}

const ParamSchema& SimulationSettings::Schema() {
  using S = SimulationSettings;
  static const ParamSchema s =
      ParamSchemaBuilder<S>("simulation")
          .Real("duration_s", &S::duration_s, "s", "simulated time", Positive())
          .Choice("integrator", static_cast<IntegratorType S::*>(&S::integrator),
                  {{"rk4", IntegratorType::kRk4},
                   {"dormand_prince", IntegratorType::kDormandPrince}},
                  "rk4: fixed step step_s; dormand_prince: adaptive 5(4) with rtol, "
                  "atol, steps at most step_s")
          .Real("step_s", &S::step_s, "s", "RK4 step, or the largest adaptive step",
                Positive())
          .Real("rtol", &S::rtol, "-", "relative tolerance (dormand_prince)", Positive())
          .Real("atol", &S::atol, "-", "absolute tolerance (dormand_prince)", Positive())
          .Real("initial_step_s", &S::initial_step_s, "s",
                "first adaptive step; 0: chosen from the dynamics", NonNegative())
          .Bool("check_finite", &S::check_finite,
                "stop when a state or output becomes NaN or infinite")
          .Int64("max_steps", &S::max_steps, "-",
               "integration steps (accepted and rejected) before the run is stopped "
               "with an error naming the time and the step; 0: no limit",
               NonNegative())
          .Build();
  return s;
}

const ParamSchema& LogSettings::Schema() {
  static const ParamSchema s =
      ParamSchemaBuilder<LogSettings>("log")
          .Real("period_s", &LogSettings::period_s, "s", "recording period", Positive())
          .Build();
  return s;
}

std::string BlockSpec::WhereIs(const std::string& param) const {
  for (auto it = given.rbegin(); it != given.rend(); ++it)
    if (it->first == param) return it->second;
  for (size_t i = 0; i < from_vehicle.size() && i < from_vehicle_where.size(); ++i)
    if (from_vehicle[i] == param) return from_vehicle_where[i];
  return path + "/params";
}

std::vector<std::string> BlockSpec::given_names() const {
  std::vector<std::string> names;
  for (const auto& g : given) names.push_back(g.first);
  return names;
}

const BlockSpec* DiagramSpec::FindBlock(const std::string& name) const {
  for (const auto& b : blocks)
    if (b.name == name) return &b;
  return nullptr;
}

BlockSpec* DiagramSpec::FindBlock(const std::string& name) {
  for (auto& b : blocks)
    if (b.name == name) return &b;
  return nullptr;
}

const BlockSpec& DiagramSpec::GetBlock(const std::string& name) const {
  if (const BlockSpec* b = FindBlock(name)) return *b;
  Fail("", "no block named '" + name + "'; blocks are: " + JoinNames(block_names()));
}

std::vector<std::string> DiagramSpec::block_names() const {
  std::vector<std::string> names;
  for (const auto& b : blocks) names.push_back(b.name);
  return names;
}

void DiagramSpec::Fail(const std::string& where, const std::string& detail) const {
  throw DiagramError(file, where, detail);
}

std::string FieldOf(const InputError& error, const ParamSchema& schema) {
  const auto* param = dynamic_cast<const ParamError*>(&error);
  return param != nullptr && schema.has_field(param->field()) ? param->field() : std::string();
}

namespace {
int64_t PortNumbers(const System& s) {
  int64_t n = 0;
  for (int i = 0; i < s.num_input_ports(); ++i) n += s.get_input_port(i).size();
  for (int i = 0; i < s.num_output_ports(); ++i) n += s.get_output_port(i).size();
  return n;
}
}  // namespace

BuiltDiagram BuildDiagram(const DiagramSpec& spec, const BuildOptions& options) {
  DiagramBuilder b;
  BuiltDiagram out;
  int64_t port_numbers = 0;
  for (const BlockSpec& block : spec.blocks) {
    if (block.type == nullptr) spec.Fail(block.path, "block has no type");
    std::unique_ptr<LeafSystem> system;
    try {
      system = block.type->Make(block.params);
    } catch (const InputError& e) {
      const std::string field = FieldOf(e, block.type->schema());
      spec.Fail(field.empty() ? block.path : block.WhereIs(field),
                "block '" + block.name + "' (" + block.type->name + "): " + e.what());
    } catch (const std::exception& e) {
      // Not the file's fault (e.g. Simbody refusing a model): an internal
      // failure, but located.
      throw std::runtime_error(spec.file + ": " + block.path + ": block '" + block.name +
                               "' (" + block.type->name + ") could not be made: " + e.what());
    }
    // Bound what the ports carry, before anything allocates per number
    // (component names, contexts): see kMaxDiagramPortNumbers.
    port_numbers += PortNumbers(*system);
    if (port_numbers > kMaxDiagramPortNumbers)
      spec.Fail(block.path, "with block '" + block.name + "' the diagram's ports carry " +
                                std::to_string(port_numbers) + " numbers; at most " +
                                std::to_string(kMaxDiagramPortNumbers));
    const auto* logger = dynamic_cast<const Logger*>(system.get());
    try {
      b.AddSystem(block.name, std::move(system));
    } catch (const InputError& e) {
      spec.Fail(block.path + "/name", Detail(e));
    }
    if (logger != nullptr) out.logger_blocks.emplace_back(block.name, logger);
  }

  auto find_output = [&](const std::string& name, const std::string& where)
      -> const OutputPort& {
    try {
      return b.FindOutput(name);
    } catch (const InputError& e) {
      std::string hint;
      const size_t dot = name.find('.');
      if (dot != std::string::npos && b.HasSystem(name.substr(0, dot)) &&
          b.GetSystem(name.substr(0, dot)).HasInputPort(name.substr(dot + 1)))
        hint = "; '" + name + "' is an input: a connection goes from an output to an input";
      spec.Fail(where, Detail(e) + hint);
    }
  };
  auto find_input = [&](const std::string& name, const std::string& where)
      -> const InputPort& {
    try {
      return b.FindInput(name);
    } catch (const InputError& e) {
      std::string hint;
      const size_t dot = name.find('.');
      if (dot != std::string::npos && b.HasSystem(name.substr(0, dot)) &&
          b.GetSystem(name.substr(0, dot)).HasOutputPort(name.substr(dot + 1)))
        hint = "; '" + name + "' is an output: a connection goes from an output to an input";
      spec.Fail(where, Detail(e) + hint);
    }
  };

  for (const ConnectionSpec& c : spec.connections) {
    const OutputPort& from = find_output(c.from, c.from_path);
    const InputPort& to = find_input(c.to, c.to_path);
    try {
      b.Connect(from, to);
    } catch (const InputError& e) {
      spec.Fail(c.path, Detail(e));
    }
  }
  for (const ExportSpec& e : spec.exported_inputs) {
    for (size_t i = 0; i < e.ports.size(); ++i) {
      const std::string where = e.ports.size() > 1 ? e.path + "/" + std::to_string(i) : e.path;
      const InputPort& in = find_input(e.ports[i], where);
      try {
        b.ExportInput(in, e.name);
      } catch (const InputError& err) {
        spec.Fail(where, Detail(err));
      }
    }
  }
  for (const ExportSpec& e : spec.exported_outputs) {
    const OutputPort& port = find_output(e.ports.at(0), e.path);
    try {
      b.ExportOutput(port, e.name);
    } catch (const InputError& err) {
      spec.Fail(e.path, Detail(err));
    }
  }

  if (!spec.log_signals.empty()) {
    std::vector<LogChannel> channels;
    std::vector<const OutputPort*> sources;
    std::set<std::string> names;
    for (const LogSignalSpec& s : spec.log_signals) {
      const OutputPort& port = find_output(s.from, s.path);
      if (port.type() == PortType::kAbstract)
        spec.Fail(s.path, "'" + s.from + "' carries " + port.TypeDescription() +
                              "; only numeric ports can be logged");
      LogChannel c = LogChannel::Like(port, s.name);
      if (!s.components.empty()) {
        if (static_cast<int>(s.components.size()) != port.size())
          spec.Fail(s.path + "/components",
                    std::to_string(s.components.size()) + " component names for '" +
                        s.from + "' (" + port.TypeDescription() + ", " +
                        std::to_string(port.size()) + " numbers)");
        c.components = s.components;
      }
      if (!names.insert(c.name).second)
        spec.Fail(s.path, "log channel name '" + c.name +
                              "' is used twice; give one of them a \"name\"");
      channels.push_back(std::move(c));
      sources.push_back(&port);
    }
    int64_t logged = 0;
    for (const OutputPort* port : sources) logged += port->size();
    if (port_numbers + logged > kMaxDiagramPortNumbers)
      spec.Fail("/log/signals", "with the logged signals the diagram's ports carry " +
                                    std::to_string(port_numbers + logged) +
                                    " numbers; at most " +
                                    std::to_string(kMaxDiagramPortNumbers));
    const Logger* logger = nullptr;
    try {
      logger = b.AddSystem(kLogBlockName,
                           std::make_unique<Logger>(channels, spec.log.period_s));
    } catch (const InputError& e) {
      spec.Fail("/log", Detail(e));
    }
    for (size_t i = 0; i < sources.size(); ++i) {
      try {
        b.Connect(*sources[i], logger->get_input_port(static_cast<int>(i)));
      } catch (const InputError& e) {
        spec.Fail(spec.log_signals[i].path, Detail(e));
      }
    }
    out.log = logger;
  }
  if (options.add_extras) options.add_extras(b);

  // Which block has an input nothing feeds: the builder's message names
  // every such input; the path points at the first one's block.
  std::string unconnected_where = "/connections";
  std::set<std::string> fed;
  for (const auto& c : spec.connections) fed.insert(c.to);
  for (const auto& e : spec.exported_inputs) fed.insert(e.ports.begin(), e.ports.end());
  for (const BlockSpec& block : spec.blocks) {
    const System& s = b.GetSystem(block.name);
    bool missing = false;
    for (int i = 0; i < s.num_input_ports() && !missing; ++i) {
      const InputPort& in = s.get_input_port(i);
      if (in.has_default()) continue;
      missing = fed.count(block.name + "." + in.name()) == 0;
    }
    if (missing) {
      unconnected_where = block.path;
      break;
    }
  }
  try {
    out.diagram = b.Build(spec.file);
  } catch (const AlgebraicLoopError& e) {
    spec.Fail("/connections", Detail(e));
  } catch (const InputError& e) {
    spec.Fail(unconnected_where, Detail(e));
  }
  return out;
}

std::string DiagramSpec::SimulationWhere(const std::string& key) const {
  for (auto it = simulation_given.rbegin(); it != simulation_given.rend(); ++it)
    if (it->first == key) return it->second;
  return "/simulation";
}

namespace {
// Of several simulation keys behind one limit: the last one an option or
// --set gave, else the first of `keys` the file gave, else "/simulation".
std::string LastGiven(const DiagramSpec& spec, std::initializer_list<const char*> keys) {
  for (auto it = spec.simulation_given.rbegin(); it != spec.simulation_given.rend(); ++it)
    for (const char* k : keys)
      if (it->first == k && it->second.rfind("--", 0) == 0) return it->second;
  for (const char* k : keys)
    for (const auto& g : spec.simulation_given)
      if (g.first == k) return g.second;
  return "/simulation";
}
}  // namespace

void CheckRunSize(const DiagramSpec& spec, const Diagram& diagram, double duration_s) {
  auto fmt = [](double v) { return FormatParamValue(v); };
  const double steps = duration_s / spec.simulation.step_s;
  if (!(steps <= kMaxRunSteps))
    spec.Fail(LastGiven(spec, {"duration_s", "step_s"}),
              "duration_s (" + fmt(duration_s) + ") / step_s (" +
                  fmt(spec.simulation.step_s) + ") = " + fmt(steps) +
                  " steps; a run may take at most " + fmt(kMaxRunSteps));
  // A fixed-step run's step count is known now: one over max_steps would
  // fail only at its end.
  if (spec.simulation.integrator == IntegratorType::kRk4 && spec.simulation.max_steps > 0 &&
      steps > static_cast<double>(spec.simulation.max_steps) * (1 + 1e-12))
    spec.Fail(LastGiven(spec, {"max_steps", "duration_s", "step_s"}),
              "duration_s (" + fmt(duration_s) + ") / step_s (" +
                  fmt(spec.simulation.step_s) + ") = " + fmt(steps) +
                  " steps, more than max_steps (" +
                  std::to_string(spec.simulation.max_steps) + ")");
  // A first-order motor lag far shorter than RK4's step makes the motor
  // states unstable (RK4 is stable for h / tau <= 2.78): the run would blow
  // up at once and a finite-value check would name whichever block read the
  // values first. Named here, at the parameter.
  if (spec.simulation.integrator == IntegratorType::kRk4)
    for (const BlockSpec& b : spec.blocks) {
      if (!b.params.schema().has_field("motor_time_constant_s")) continue;
      const ParamValue v = b.params.Get("motor_time_constant_s");
      const double* tau = std::get_if<double>(&v);
      if (tau == nullptr || *tau <= 0) continue;
      if (spec.simulation.step_s / *tau > 2.78) {
        char limit[32];
        std::snprintf(limit, sizeof limit, "%.3g", spec.simulation.step_s / 2.78);
        spec.Fail(b.WhereIs("motor_time_constant_s"),
                  "block '" + b.name + "': motor_time_constant_s (" + fmt(*tau) +
                      " s) is below step_s / 2.78 (" + limit +
                      " s), where RK4 is unstable for the motors' lag; give 0 (ideal "
                      "motors), a longer time constant, or a smaller simulation.step_s");
      }
    }
  const FlatSystem& flat = diagram.flat();
  for (int i = 0; i < static_cast<int>(flat.leaves.size()); ++i) {
    const LeafSystem& leaf = *flat.leaves[i].system;
    for (const PeriodicEvent& e : leaf.periodic_events()) {
      const double n = duration_s / e.period_s;
      if (!(n <= kMaxRunSteps)) {
        const BlockSpec* block = spec.FindBlock(leaf.name());
        spec.Fail(block ? block->WhereIs("period_s") : std::string("/log/period_s"),
                  "block '" + leaf.name() + "' would run " + fmt(n) +
                      " times (duration_s " + fmt(duration_s) + " / period_s " +
                      fmt(e.period_s) + "); at most " + fmt(kMaxRunSteps));
      }
      const auto* logger = dynamic_cast<const Logger*>(&leaf);
      if (logger != nullptr) {
        const double values = (n + 2) * static_cast<double>(logger->column_names().size());
        if (!(values <= kMaxLogValues)) {
          const BlockSpec* block = spec.FindBlock(leaf.name());
          spec.Fail(block ? block->WhereIs("period_s") : std::string("/log/period_s"),
                    "logger '" + leaf.name() + "' would record " + fmt(values) +
                        " numbers; at most " + fmt(kMaxLogValues) +
                        ": log less often or fewer signals");
        }
      }
    }
  }
}

std::string StepCapNote(const DiagramSpec& spec, const Diagram& diagram) {
  if (spec.simulation.integrator != IntegratorType::kRk4) return "";
  const LeafSystem* fastest = nullptr;
  double period_s = 0;
  for (const auto& leaf : diagram.flat().leaves)
    for (const PeriodicEvent& e : leaf.system->periodic_events())
      if (e.period_s < spec.simulation.step_s && (fastest == nullptr || e.period_s < period_s)) {
        fastest = leaf.system;
        period_s = e.period_s;
      }
  if (fastest == nullptr) return "";
  return "simulation.step_s (" + FormatParamValue(spec.simulation.step_s) +
         " s) is longer than block '" + fastest->name() + "''s period_s (" +
         FormatParamValue(period_s) + " s): steps end at its events, so the run steps " +
         FormatParamValue(period_s) + " s at most";
}

}  // namespace roterr
