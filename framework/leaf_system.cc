#include "roterr/framework/leaf_system.h"

#include <algorithm>

#include <cxxabi.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string_view>
#include <typeinfo>

#include "roterr/framework/context.h"
#include "roterr/framework/errors.h"
#include "roterr/framework/flat_system.h"

namespace roterr {

LeafSystem::~LeafSystem() = default;

std::string LeafSystem::type_name() const {
  // Blocks override this with their registered type name; the demangled
  // C++ name is the fallback.
  const char* mangled = typeid(*this).name();
  int status = 0;
  char* demangled = abi::__cxa_demangle(mangled, nullptr, nullptr, &status);
  std::string out = status == 0 && demangled ? demangled : mangled;
  std::free(demangled);
  const std::string ns = "roterr::";
  if (out.rfind(ns, 0) == 0) out = out.substr(ns.size());
  return out;
}

void LeafSystem::CheckContextParams(const void* params) const {
  if (param_schema_ == nullptr) return;
  for (const ParamField& f : param_schema_->fields()) {
    if (!f.structural) continue;
    const ParamValue built = f.get(params0_->data()), given = f.get(params);
    if (!SameParamValue(built, given))
      throw InputError(param_schema_->struct_name() + ": " + f.name + " is structural: it was " +
                       FormatParamValue(built) +
                       " when the block was built and is fixed from then on (it sizes the state "
                       "or sets an update period), so it cannot become " +
                       FormatParamValue(given) +
                       " on a context; set it where the block is made (the diagram file, "
                       "--set, or the block's constructor)");
  }
  if (param_rule_) param_rule_(params);
}

InputPort& LeafSystem::AddInput(std::string name, PortType type, int size,
                                std::vector<std::string> components,
                                std::type_index abstract_type) {
  CheckNewPortName(name, /*input=*/true);
  if (type != PortType::kAbstract && size <= 0)
    throw InputError("block '" + PathName() + "': input port '" + name +
                     "' must have size > 0, got " + std::to_string(size));
  inputs_.push_back(std::make_unique<InputPort>(
      this, num_input_ports(), std::move(name), type, size,
      std::move(components), abstract_type));
  return *inputs_.back();
}

InputPort& LeafSystem::DeclareVectorInputPort(
    std::string name, int size, std::vector<std::string> components) {
  return AddInput(std::move(name), PortType::kVector, size,
                  std::move(components), typeid(void));
}

InputPort& LeafSystem::DeclareScalarInputPort(std::string name) {
  return AddInput(std::move(name), PortType::kScalar, 1, {}, typeid(void));
}

InputPort& LeafSystem::DeclareRotationInputPort(std::string name) {
  return AddInput(std::move(name), PortType::kRotation, 9, {}, typeid(void));
}

void LeafSystem::SetInputDefault(const InputPort& declared,
                                 const Eigen::VectorXd& value) {
  if (&declared.system() != this)
    throw InputError("block '" + PathName() + "': SetInputDefault on port '" +
                     declared.FullName() + "' of another block");
  InputPort& port = *inputs_[declared.index()];
  if (value.size() != port.size())
    throw InputError("block '" + PathName() + "': default of input '" +
                     port.name() + "' has size " +
                     std::to_string(value.size()) + ", the port " +
                     std::to_string(port.size()));
  port.has_default_ = true;
  port.default_ = value;
}

namespace {

// Why `unit` cannot be a port's unit, or "" if it can.
std::string UnitProblem(const std::string& unit) {
  if (unit.empty()) return "is empty (leave the port unit-less instead)";
  for (char ch : unit) {
    const bool ok = (ch >= 'A' && ch <= 'Z') || (ch >= 'a' && ch <= 'z') ||
                    (ch >= '0' && ch <= '9') ||
                    std::string_view("*/^ ,()-").find(ch) != std::string_view::npos;
    if (!ok) return "has a character outside [A-Za-z0-9*/^ ,()-]";
  }
  return "";
}

}  // namespace

void LeafSystem::SetPortUnit(const PortBase& declared, bool input, std::string unit) {
  const std::string where = "block '" + PathName() + "': SetUnit on port '" + declared.FullName() + "'";
  if (&declared.system() != this) throw InputError(where + " of another block");
  if (declared.type() == PortType::kAbstract)
    throw InputError(where + ": an abstract port carries a C++ type, not a unit");
  if (const std::string problem = UnitProblem(unit); !problem.empty())
    throw InputError(where + ": unit '" + Printable(unit) + "' " + problem);
  PortBase& port = input ? static_cast<PortBase&>(*inputs_[declared.index()])
                         : static_cast<PortBase&>(*outputs_[declared.index()]);
  port.unit_ = std::move(unit);
}

void LeafSystem::SetUnit(const InputPort& declared, std::string unit) {
  SetPortUnit(declared, /*input=*/true, std::move(unit));
}

void LeafSystem::SetUnit(const OutputPort& declared, std::string unit) {
  SetPortUnit(declared, /*input=*/false, std::move(unit));
}

OutputPort& LeafSystem::AddOutput(
    std::string name, PortType type, int size,
    std::vector<std::string> components, std::type_index abstract_type,
    PortDeps deps, OutputCalc calc) {
  CheckNewPortName(name, /*input=*/false);
  if (type != PortType::kAbstract && size <= 0)
    throw InputError("block '" + PathName() + "': output port '" + name +
                     "' must have size > 0, got " + std::to_string(size));
  if (!components.empty() && static_cast<int>(components.size()) != size)
    throw InputError("block '" + PathName() + "': output port '" + name +
                     "' has " + std::to_string(components.size()) +
                     " component names for size " + std::to_string(size));
  for (int i : deps.inputs)
    if (i < 0 || i >= num_input_ports())
      throw InputError("block '" + PathName() + "': output port '" + name +
                       "' depends on input " + std::to_string(i) +
                       ", which is not declared (declare inputs first)");
  outputs_.push_back(std::make_unique<OutputPort>(
      this, num_output_ports(), std::move(name), type, size,
      std::move(components), abstract_type, std::move(deps)));
  calcs_.push_back(calc);
  return *outputs_.back();
}

bool LeafSystem::OutputReadsInput(int output, int input) const {
  const OutputPort& port = get_output_port(output);
  if (port.state_view() != OutputPort::StateView::kNone) return false;
  if (port.deps().all || num_cache_entries() > 0) return true;
  const auto& in = port.deps().inputs;
  return std::find(in.begin(), in.end(), input) != in.end();
}

OutputPort& LeafSystem::DeclareOutputPortFunction(
    std::string name, PortType type, int size,
    std::function<void(const LeafContext&, double*)> calc, PortDeps deps,
    std::vector<std::string> components) {
  if (type != PortType::kVector && type != PortType::kRotation)
    throw std::logic_error("DeclareOutputPortFunction: '" + name +
                           "' must be a vector or rotation output");
  if (type == PortType::kRotation && size != 9)
    throw std::logic_error("DeclareOutputPortFunction: rotation output '" + name +
                           "' has 9 numbers, not " + std::to_string(size));
  if (!calc) throw std::logic_error("DeclareOutputPortFunction: '" + name + "' has no calc");
  function_calcs_.push_back(
      std::make_unique<std::function<void(const LeafContext&, double*)>>(std::move(calc)));
  const std::function<void(const LeafContext&, double*)>* f = function_calcs_.back().get();
  OutputCalc c;
  c.fn = &FunctionTrampoline;
  c.self = this;
  c.size = size;
  std::memcpy(c.method, &f, sizeof(f));
  return AddOutput(std::move(name), type, size, std::move(components), typeid(void),
                   std::move(deps), c);
}

void LeafSystem::FunctionTrampoline(const OutputCalc& c, const LeafContext& ctx, double* out) {
  const std::function<void(const LeafContext&, double*)>* f;
  std::memcpy(&f, c.method, sizeof(f));
  (*f)(ctx, out);
}

OutputPort& LeafSystem::DeclareStateOutputPort(std::string name, int offset,
                                              int size,
                                              std::vector<std::string> components) {
  OutputPort& port = AddOutput(std::move(name), PortType::kVector, size,
                               std::move(components), typeid(void),
                               PortDeps::None(), OutputCalc{});
  port.state_view_ = OutputPort::StateView::kContinuous;
  port.state_offset_ = offset;
  return port;
}

OutputPort& LeafSystem::DeclareDiscreteStateOutputPort(
    std::string name, int offset, int size, std::vector<std::string> components) {
  OutputPort& port = AddOutput(std::move(name), PortType::kVector, size,
                               std::move(components), typeid(void),
                               PortDeps::None(), OutputCalc{});
  port.state_view_ = OutputPort::StateView::kDiscrete;
  port.state_offset_ = offset;
  return port;
}

OutputPort& LeafSystem::DeclareCacheOutputPort(std::string name, int cache, int offset,
                                               int size, PortType type,
                                               std::vector<std::string> components) {
  const std::string where = "block '" + PathName() + "': output port '" + name + "'";
  if (cache < 0 || cache >= num_cache_entries())
    throw InputError(where + " views cache entry " + std::to_string(cache) + ", but the block has " +
                     std::to_string(num_cache_entries()) +
                     " (declare the entry first, with DeclareCacheEntry)");
  const int entry_size = cache_calcs_[cache].size;
  if (offset < 0 || size <= 0 || offset + size > entry_size)
    throw InputError(where + " views [" + std::to_string(offset) + ", " +
                     std::to_string(offset + size) + ") of cache entry " + std::to_string(cache) +
                     ", which has " + std::to_string(entry_size) + " numbers");
  if (type == PortType::kAbstract || (type == PortType::kScalar && size != 1) ||
      (type == PortType::kRotation && size != 9))
    throw InputError(where + ": a cache view is a vector, a scalar (size 1) or a rotation "
                     "(size 9), not " + std::string(PortTypeName(type)) + " of size " +
                     std::to_string(size));
  OutputCalc calc;
  calc.fn = &LeafSystem::CacheViewTrampoline;
  calc.self = this;
  calc.size = size;
  std::memcpy(calc.method, &cache, sizeof cache);
  OutputPort& port = AddOutput(std::move(name), type, size, std::move(components),
                               typeid(void), PortDeps::All(), calc);
  port.cache_entry_ = cache;
  port.cache_offset_ = offset;
  return port;
}

void LeafSystem::CacheViewTrampoline(const OutputCalc& c, const LeafContext& ctx, double*) {
  int cache;
  std::memcpy(&cache, c.method, sizeof cache);
  ctx.EvalCache(cache);
}

void LeafSystem::DeclareContinuousState(const Eigen::VectorXd& initial,
                                        std::vector<std::string> names) {
  xc0_ = initial;
  if (names.empty())
    for (int i = 0; i < initial.size(); ++i)
      names.push_back("x[" + std::to_string(i) + "]");
  xc_names_ = std::move(names);
}

void LeafSystem::AddWitness(WitnessFunction w) {
  if (const std::string problem = NameProblem(w.name); !problem.empty())
    throw std::logic_error("block '" + PathName() + "': witness function name '" +
                           Printable(w.name) + "' " + problem);
  for (const WitnessFunction& other : witnesses_)
    if (other.name == w.name)
      throw std::logic_error("block '" + PathName() + "': two witness functions named '" +
                             w.name + "'");
  witnesses_.push_back(std::move(w));
}

void LeafSystem::DeclareQuaternionState(int offset) {
  if (offset < 0 || offset + 4 > num_continuous_states())
    throw std::logic_error("block '" + PathName() + "': DeclareQuaternionState(" +
                           std::to_string(offset) + ") is outside its " +
                           std::to_string(num_continuous_states()) + " continuous states");
  for (int o : quaternion_offsets_)
    if (offset < o + 4 && o < offset + 4)
      throw std::logic_error("block '" + PathName() + "': DeclareQuaternionState(" +
                             std::to_string(offset) + ") overlaps the quaternion at " +
                             std::to_string(o));
  quaternion_offsets_.push_back(offset);
}

void LeafSystem::DeclareDiscreteState(const Eigen::VectorXd& initial,
                                      std::vector<std::string> names) {
  xd0_ = initial;
  if (names.empty())
    for (int i = 0; i < initial.size(); ++i)
      names.push_back("xd[" + std::to_string(i) + "]");
  xd_names_ = std::move(names);
}

void LeafSystem::AddEvent(PeriodicEvent e) {
  if (!(std::isfinite(e.period_s) && e.period_s > 0))
    throw InputError("block '" + PathName() + "': period_s (" +
                     FormatParamValue(e.period_s) + ") must be finite and > 0");
  if (!(std::isfinite(e.offset_s) && e.offset_s >= 0))
    throw InputError("block '" + PathName() + "': offset_s (" +
                     FormatParamValue(e.offset_s) +
                     ") must be finite and >= 0");
  events_.push_back(std::move(e));
}

void LeafSystem::CalcAbstractOutput(int port, const LeafContext& context,
                                    AbstractValue* out) const {
  abstract_calcs_[port](context, out);
}

std::unique_ptr<AbstractValue> LeafSystem::AllocateAbstractOutput(
    int port) const {
  return abstract_models_.at(port)->Clone();
}

void LeafSystem::DoCalcTimeDerivatives(const LeafContext&, VectorOut xdot) const {
  // Blocks with continuous state override this; a block without has none.
  xdot.setZero();
}

void LeafSystem::Reserve(LeafContext&, double) const {}

void LeafSystem::DoFlatten(FlatSystem* flat) const {
  flat->leaves.push_back(
      {this, name().empty() ? "<" + type_name() + ">" : name(), 0, 0});
  flat->leaf_index[this] = 0;
  for (int i = 0; i < num_input_ports(); ++i) {
    flat->slots.push_back({0, i, -1});
    flat->root_input_slots.push_back({i});
    flat->input_slots[&get_input_port(i)] = {i};
  }
  for (int i = 0; i < num_output_ports(); ++i) {
    flat->outputs.push_back({0, i});
    flat->root_output.push_back(i);
    flat->output_index[&get_output_port(i)] = i;
  }
}

std::string FlatSystem::SlotName(int slot) const {
  const Slot& s = slots[slot];
  const Leaf& l = leaves[s.leaf];
  return l.path + "." + l.system->get_input_port(s.port).name();
}

std::string FlatSystem::OutputName(int output) const {
  const Output& o = outputs[output];
  const Leaf& l = leaves[o.leaf];
  return l.path + "." + l.system->get_output_port(o.port).name();
}

}  // namespace roterr
