#include "roterr/framework/context.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "roterr/framework/errors.h"
#include "roterr/framework/leaf_system.h"
#include "roterr/framework/system.h"
#include "roterr/framework/type_name.h"

namespace roterr {

// ---------------------------------------------------------------- LeafContext


void LeafContext::InvalidateRoot() { root_->Invalidate(); }

void LeafContext::ThrowNoAbstractState() const {
  throw InputError("block '" + root_->flat().leaves[leaf_].path +
                   "' has no abstract state");
}

void LeafContext::ThrowReadsTime() const {
  throw ContractError("block '" + root_->flat().leaves[leaf_].path + "' (" +
                         system_->type_name() +
                         ") declared itself independent of time "
                         "(DeclareTimeIndependent) but reads the context's time");
}

void LeafContext::ThrowWrongType(const char* what, const std::type_info& asked) const {
  const std::type_info* held = nullptr;
  const std::string w = what;
  if (w == "params") held = params_type_;
  else if (w == "scratch") held = scratch_type_;
  else held = abstract_type_;
  const std::string block = "block '" + root_->flat().leaves[leaf_].path + "' (" +
                            system_->type_name() + ")";
  if (held == nullptr)
    throw ContractError(block + ": " + w + "<" + TypeName(asked) + ">() but the block declared no " +
                        (w == "params" ? "parameters (DeclareParameters)" : w));
  throw ContractError(block + ": " + w + "<" + TypeName(asked) + ">() but the block declared " +
                      (w == "params" ? "its parameters" : "it") + " as " + TypeName(*held));
}

void LeafContext::ThrowNoScratch() const {
  throw InputError("block '" + root_->flat().leaves[leaf_].path +
                   "' declared no scratch");
}

VectorOut LeafContext::mutable_continuous_state() {
  root_->InvalidateContinuous();
  return VectorOut(root_->xc_.data() + xc_start_, xc_size_);
}


VectorOut LeafContext::mutable_discrete_state() {
  root_->InvalidateDiscrete();
  return VectorOut(root_->xd_.data() + xd_start_, xd_size_);
}

VectorIn LeafContext::cache_values(int index) const {
  return VectorIn(cache_[index].data, cache_[index].calc->size);
}

const AbstractValue& LeafContext::EvalAbstractInput(int i) const {
#ifdef ROTERR_CHECKED
  Context::CheckRead(*this, i);
#endif
  return root_->EvalAbstractSlot(first_slot_ + i);
}

void LeafContext::SetParamsUnchecked(const void* p) {
  const ParamSchema* schema = system_->param_schema();
  if (schema == nullptr)
    throw InputError("block '" + root_->flat().leaves[leaf_].path +
                     "' has no parameters");
  try {
    system_->CheckContextParams(p);
  } catch (const InputError& e) {
    throw InputError("block '" + root_->flat().leaves[leaf_].path + "': " + e.what());
  }
  // Copy field by field through the schema so the concrete type stays the
  // one DeclareParameters gave.
  void* dst = root_->params_[leaf_]->mutable_data();
  for (const auto& f : schema->fields()) f.set(dst, f.get(p));
  root_->Invalidate();
}

void LeafContext::SetParam(const std::string& name, const ParamValue& value) {
  const ParamSchema* schema = system_->param_schema();
  const std::string& path = root_->flat().leaves[leaf_].path;
  if (schema == nullptr)
    throw InputError("block '" + path + "' has no parameters (no '" + name +
                     "')");
  void* dst = root_->params_[leaf_]->mutable_data();
  if (!schema->has_field(name))
    throw InputError("block '" + path + "': " + schema->struct_name() +
                     ": no parameter '" + name + "'; valid parameters are: " +
                     JoinNames(schema->field_names()));
  ParamValue old = schema->Get(dst, name);
  try {
    schema->Set(dst, name, value);
    schema->Validate(dst);
    system_->CheckContextParams(dst);
  } catch (const InputError& e) {
    schema->field(name).set(dst, old);
    throw InputError("block '" + path + "': " + e.what());
  }
  root_->Invalidate();
}

ParamValue LeafContext::GetParam(const std::string& name) const {
  const ParamSchema* schema = system_->param_schema();
  if (schema == nullptr)
    throw InputError("block '" + root_->flat().leaves[leaf_].path +
                     "' has no parameters");
  return schema->Get(params_, name);
}

// -------------------------------------------------------------------- Context

Context::Context(const System& system) : system_(&system) {
  system.flat();  // builds it if needed
  flat_ = std::shared_ptr<const FlatSystem>(std::shared_ptr<void>(),
                                            &system.flat());
  Init();
}

Context::~Context() = default;

void Context::Init() {
  const FlatSystem& f = *flat_;
  const int n_leaves = static_cast<int>(f.leaves.size());
  int nxc = 0, nxd = 0;
  for (const auto& l : f.leaves) {
    nxc += l.system->num_continuous_states();
    nxd += l.system->num_discrete_states();
  }
  xc_.resize(nxc);
  xd_.resize(nxd);
  leaves_.resize(n_leaves);
  params_.resize(n_leaves);
  abstract_.resize(n_leaves);
  scratch_.resize(n_leaves);
  int ic = 0, id = 0;
  for (int i = 0; i < n_leaves; ++i) {
    const LeafSystem& s = *f.leaves[i].system;
    LeafContext& lc = leaves_[i];
    lc.system_ = &s;
    lc.leaf_ = i;
    lc.xc_start_ = ic;
    lc.xc_size_ = s.num_continuous_states();
    lc.xd_start_ = id;
    lc.xd_size_ = s.num_discrete_states();
    lc.first_slot_ = f.leaves[i].first_slot;
    if (lc.xc_size_) xc_.segment(ic, lc.xc_size_) = s.default_continuous_state();
    if (lc.xd_size_) xd_.segment(id, lc.xd_size_) = s.default_discrete_state();
    ic += lc.xc_size_;
    id += lc.xd_size_;
    if (s.default_params()) params_[i] = s.default_params()->Clone();
    if (s.default_abstract_state())
      abstract_[i] = s.default_abstract_state()->Clone();
    lc.abstract_feeds_outputs_ = s.num_output_ports() > 0 || s.num_cache_entries() > 0;
    lc.time_independent_ = s.time_independent();
    scratch_[i] = s.MakeScratch();
  }
  // Output cache.
  const int n_out = static_cast<int>(f.outputs.size());
  out_offset_.resize(n_out);
  outs_.resize(n_out);
  out_abstract_.resize(n_out);
  // Cache entries.
  first_cache_.resize(n_leaves);
  int n_cache = 0, cache_size = 0;
  for (int i = 0; i < n_leaves; ++i) {
    const LeafSystem& s = *f.leaves[i].system;
    first_cache_[i] = n_cache;
    n_cache += s.num_cache_entries();
    for (int k = 0; k < s.num_cache_entries(); ++k) cache_size += s.cache_calc(k).size;
  }
  cache_entries_.resize(n_cache);
  // One buffer holds the outputs' values and the cache entries'. Outputs
  // something reads (a block's input, an exported output) come first, then
  // the cache entries (outputs may view them), so the simulator's finite
  // check covers both as one prefix; then the outputs evaluated only when
  // looked up (OutputIndex extends the prefix to them); then the outputs
  // that view state or a cache entry in place, which take no values of
  // their own here.
  std::vector<bool> consumed(n_out, false);
  for (const auto& slot : f.slots)
    if (slot.source_output >= 0) consumed[slot.source_output] = true;
  for (int g : f.root_output)
    if (g >= 0) consumed[g] = true;
  // Which part of the buffer output g goes to: 0 read by an input or
  // exported, 1 read only when looked up, 2 a view of state or a cache
  // entry (no values of its own).
  auto buffer_part = [&](int g) {
    const auto& o = f.outputs[g];
    const OutputPort& port = f.leaves[o.leaf].system->get_output_port(o.port);
    if (port.state_view() != OutputPort::StateView::kNone || port.cache_entry() >= 0) return 2;
    return consumed[g] ? 0 : 1;
  };
  int off = 0;
  for (int group = 0; group < 3; ++group) {
    for (int g = 0; g < n_out; ++g) {
      if (buffer_part(g) != group) continue;
      const auto& o = f.outputs[g];
      const LeafSystem& s = *f.leaves[o.leaf].system;
      const OutputPort& port = s.get_output_port(o.port);
      out_offset_[g] = off;
      if (group < 2) off += port.size();
      if (port.type() == PortType::kAbstract)
        out_abstract_[g] = s.AllocateAbstractOutput(o.port);
    }
    if (group == 0) {
      cache_start_ = off;
      off += cache_size;
      checked_outputs_size_ = off;
    }
  }
  out_values_.assign(off, 0.0);

  // What each value can depend on, through feedthrough: bit 0 time or
  // continuous state, bit 1 discrete state. A block's own calcs may read
  // its continuous state, the time (unless it declared otherwise) and its
  // discrete state; a state view reads exactly its state.
  constexpr uint8_t kContinuous = 1, kDiscrete = 2;
  auto own = [&](int leaf) {
    const LeafSystem& s = *f.leaves[leaf].system;
    uint8_t d = 0;
    if (s.num_continuous_states() > 0 || !s.time_independent()) d |= kContinuous;
    if (s.num_discrete_states() > 0) d |= kDiscrete;
    return d;
  };
  auto port_of = [&](int g) -> const OutputPort& {
    return f.leaves[f.outputs[g].leaf].system->get_output_port(f.outputs[g].port);
  };
  out_deps_.assign(n_out, 0);
  for (int g = 0; g < n_out; ++g) {
    const OutputPort& port = port_of(g);
    switch (port.state_view()) {
      case OutputPort::StateView::kContinuous: out_deps_[g] = kContinuous; break;
      case OutputPort::StateView::kDiscrete: out_deps_[g] = kDiscrete; break;
      case OutputPort::StateView::kNone: out_deps_[g] = own(f.outputs[g].leaf); break;
    }
  }
  auto input_deps = [&](int leaf, int input) -> uint8_t {
    const int src = f.slots[f.leaves[leaf].first_slot + input].source_output;
    return src >= 0 ? out_deps_[src] : 0;
  };
  // Propagate along feedthrough until nothing changes (at most one pass
  // per output in a chain; the passes are cheap).
  for (bool changed = true; changed;) {
    changed = false;
    for (int g = 0; g < n_out; ++g) {
      const OutputPort& port = port_of(g);
      if (port.state_view() != OutputPort::StateView::kNone) continue;
      const int leaf = f.outputs[g].leaf;
      const LeafSystem& s = *f.leaves[leaf].system;
      uint8_t d = out_deps_[g];
      // The builder's loop search uses the same rule (OutputReadsInput).
      for (int i = 0; i < s.num_input_ports(); ++i)
        if (s.OutputReadsInput(f.outputs[g].port, i)) d |= input_deps(leaf, i);
      if (d != out_deps_[g]) {
        out_deps_[g] = d;
        changed = true;
      }
    }
  }
  // A cache entry may read any input of its block.
  cache_deps_.assign(n_cache, 0);
  for (int i = 0; i < n_leaves; ++i) {
    uint8_t d = own(i);
    for (int k = 0; k < f.leaves[i].system->num_input_ports(); ++k) d |= input_deps(i, k);
    for (int k = 0; k < f.leaves[i].system->num_cache_entries(); ++k)
      cache_deps_[first_cache_[i] + k] = d;
  }
  in_progress_.assign(n_out + n_cache, 0);
  const int n_slots = static_cast<int>(f.slots.size());
  slots_.resize(n_slots);
  fixed_.resize(n_slots);
  is_fixed_.assign(n_slots, false);
  fixed_abstract_.resize(n_slots);
  RebindLeaves();
}

void Context::RebindLeaves() {
  const FlatSystem& f = *flat_;
  for (int i = 0; i < static_cast<int>(leaves_.size()); ++i) {
    leaves_[i].root_ = this;
    leaves_[i].params_ = params_[i] ? params_[i]->data() : nullptr;
    leaves_[i].params_type_ = params_[i] ? &params_[i]->type_info() : nullptr;
    leaves_[i].abstract_ = abstract_[i] ? abstract_[i]->mutable_data() : nullptr;
    leaves_[i].abstract_type_ = abstract_[i] ? &abstract_[i]->type_info() : nullptr;
    leaves_[i].scratch_ = scratch_[i].get();
    leaves_[i].scratch_type_ = scratch_[i] ? f.leaves[i].system->scratch_type() : nullptr;
  }
  for (size_t i = 0; i < leaves_.size(); ++i)
    leaves_[i].slots_ = slots_.data() + leaves_[i].first_slot_;
  int cache_offset = 0;
  for (size_t i = 0; i < leaves_.size(); ++i) {
    const LeafSystem& sys = *f.leaves[i].system;
    leaves_[i].cache_ = cache_entries_.data() + first_cache_[i];
    for (int k = 0; k < sys.num_cache_entries(); ++k) {
      OutEntry& e = cache_entries_[first_cache_[i] + k];
      e.epoch = 0;
      e.stamp = StampFor(cache_deps_[first_cache_[i] + k]);
      e.data = out_values_.data() + cache_start_ + cache_offset;
      e.leaf = &leaves_[i];
      e.calc = &sys.cache_calc(k);
      cache_offset += e.calc->size;
    }
  }
  for (size_t g = 0; g < outs_.size(); ++g) {
    const auto& o = f.outputs[g];
    const LeafSystem& sys = *f.leaves[o.leaf].system;
    const OutputPort& port = sys.get_output_port(o.port);
    const LeafContext& lc = leaves_[o.leaf];
    outs_[g].epoch = 0;
    outs_[g].stamp = StampFor(out_deps_[g]);
    outs_[g].data = out_values_.data() + out_offset_[g];
    outs_[g].leaf = &lc;
    outs_[g].calc = &sys.output_calc(o.port);
    if (port.state_view() != OutputPort::StateView::kNone) {
      const bool cont = port.state_view() == OutputPort::StateView::kContinuous;
      const int n = cont ? lc.xc_size_ : lc.xd_size_;
      if (port.state_offset() < 0 || port.state_offset() + port.size() > n)
        throw InputError("block '" + f.leaves[o.leaf].path + "': output '" +
                         port.name() + "' views " + (cont ? "continuous" : "discrete") +
                         " state [" + std::to_string(port.state_offset()) + ", " +
                         std::to_string(port.state_offset() + port.size()) +
                         "), but the block has " + std::to_string(n) + " such states");
      double* base = cont ? xc_.data() + lc.xc_start_ : xd_.data() + lc.xd_start_;
      outs_[g].data = base + port.state_offset();
      outs_[g].epoch = UINT64_MAX;
    }
    if (port.cache_entry() >= 0) {
      // Its calc brings the entry up to date; the values are the entry's.
      const OutEntry& e = cache_entries_[first_cache_[o.leaf] + port.cache_entry()];
      outs_[g].stamp = e.stamp;
      outs_[g].data = e.data + port.cache_offset();
    }
  }
  for (size_t s = 0; s < slots_.size(); ++s) {
    const auto& slot = f.slots[s];
    const InputPort& port =
        f.leaves[slot.leaf].system->get_input_port(slot.port);
    SlotEntry& e = slots_[s];
    e = SlotEntry{};
    if (is_fixed_[s]) {
      e.value = fixed_[s].data();  // null for abstract fixed values
    } else if (slot.source_output >= 0) {
      const int g = slot.source_output;
      const auto& o = f.outputs[g];
      const int cache = f.leaves[o.leaf].system->get_output_port(o.port).cache_entry();
      // An input reading a view of a cache entry brings the entry itself up
      // to date: no call of the view's calc in between.
      e.out = cache >= 0 ? &cache_entries_[first_cache_[o.leaf] + cache] : &outs_[g];
      e.value = outs_[g].data;
    } else if (port.has_default()) {
      e.value = port.default_value().data();
    }
  }
}

const uint64_t* Context::StampFor(uint8_t deps) const {
  if (caching_disabled_) return &epoch_;
  switch (deps) {
    case 0:  // parameters and fixed inputs only (a set point)
      return &rare_epoch_;
    case 2:
      return &xd_epoch_;
    case 1:
      return &xc_epoch_;
    default:
      return &epoch_;
  }
}

std::unique_ptr<Context> Context::Clone() const {
  auto c = std::unique_ptr<Context>(new Context(*system_));
  c->time_ = time_;
  c->xc_ = xc_;
  c->xd_ = xd_;
  for (size_t i = 0; i < params_.size(); ++i) {
    c->params_[i] = params_[i] ? params_[i]->Clone() : nullptr;
    c->abstract_[i] = abstract_[i] ? abstract_[i]->Clone() : nullptr;
  }
  c->fixed_ = fixed_;
  c->is_fixed_ = is_fixed_;
  for (size_t s = 0; s < fixed_abstract_.size(); ++s)
    c->fixed_abstract_[s] =
        fixed_abstract_[s] ? fixed_abstract_[s]->Clone() : nullptr;
  // Outputs looked up in this context stay covered by the finite check.
  c->checked_outputs_size_ = checked_outputs_size_;
  c->caching_disabled_ = caching_disabled_;
  c->RebindLeaves();
  return c;
}

void Context::SetTime(double t) {
  time_ = t;
  InvalidateContinuous();
}

void Context::SetContinuousState(const Eigen::VectorXd& x) {
  if (x.size() != xc_.size())
    throw InputError("Context::SetContinuousState: size " +
                     std::to_string(x.size()) + ", the system has " +
                     std::to_string(xc_.size()) + " continuous states");
  xc_ = x;
  InvalidateContinuous();
}

void Context::SetDiscreteState(const Eigen::VectorXd& x) {
  if (x.size() != xd_.size())
    throw InputError("Context::SetDiscreteState: size " +
                     std::to_string(x.size()) + ", the system has " +
                     std::to_string(xd_.size()) + " discrete states");
  detail::CopyScalars(x.data(), x.size(), xd_.data());
  InvalidateDiscrete();
}

LeafContext& Context::leaf(const System& leaf) {
  auto it = flat_->leaf_index.find(&leaf);
  if (it == flat_->leaf_index.end())
    throw InputError("block '" + leaf.PathName() +
                     "' is not a leaf of the system of this context ('" +
                     system_->PathName() + "')");
  return leaves_[it->second];
}

const LeafContext& Context::leaf(const System& leaf) const {
  return const_cast<Context*>(this)->leaf(leaf);
}

std::vector<int> Context::SlotsOf(const InputPort& port) const {
  auto it = flat_->input_slots.find(&port);
  if (it == flat_->input_slots.end())
    throw InputError("input port '" + port.FullName() +
                     "' does not belong to the system of this context");
  return it->second;
}

void Context::FixInput(const InputPort& port, const Eigen::VectorXd& value) {
  if (port.type() == PortType::kAbstract)
    throw InputError("input port '" + port.FullName() +
                     "' is abstract; use FixAbstractInput");
  if (value.size() != port.size())
    throw InputError("input port '" + port.FullName() + "' has size " +
                     std::to_string(port.size()) +
                     ", the fixed value has size " +
                     std::to_string(value.size()));
  for (int s : SlotsOf(port)) {
    fixed_[s] = value;
    is_fixed_[s] = true;
  }
  RebindLeaves();
  Invalidate();
}

Eigen::VectorXd Context::InputValue(const InputPort& port) const {
  if (port.type() == PortType::kAbstract)
    throw InputError("input port '" + port.FullName() + "' is abstract: it has no numeric value");
  for (int s : SlotsOf(port)) {
    if (slots_[s].out == nullptr && slots_[s].value != nullptr)
      return Eigen::Map<const Eigen::VectorXd>(slots_[s].value, port.size());
  }
  throw InputError("input port '" + port.FullName() +
                   "' has no value: fix it (Context::FixInput) or give it a default");
}

void Context::FixInput(const InputPort& port, double value) {
  FixInput(port, Eigen::VectorXd::Constant(1, value));
}

void Context::FixAbstractInput(const InputPort& port,
                               const AbstractValue& value) {
  if (port.type() != PortType::kAbstract || value.type() != port.abstract_type())
    throw InputError("input port '" + port.FullName() + "' (" +
                     port.TypeDescription() +
                     ") cannot take a fixed value of type " +
                     value.type().name());
  for (int s : SlotsOf(port)) {
    fixed_abstract_[s] = value.Clone();
    is_fixed_[s] = true;
  }
  RebindLeaves();
  Invalidate();
}

namespace {

// Checked builds: the calcs running in this thread, innermost last. A frame
// is an output (or cache entry) of a leaf: `output` is the leaf's output
// port, or -1 for a cache entry, which may read anything.
struct CalcFrame {
  const Context* context;
  int id;  // index into the context's outputs, then its cache entries
  const LeafContext* leaf;
  int output;
};
thread_local std::vector<CalcFrame> calc_stack;

// Pushes a frame for the length of a calc and marks the entry in progress;
// an exception from the calc pops it too.
class CalcScope {
 public:
  CalcScope(CalcFrame frame, uint8_t* in_progress) : in_progress_(in_progress) {
    calc_stack.push_back(frame);
    *in_progress_ = 1;
  }
  ~CalcScope() {
    *in_progress_ = 0;
    calc_stack.pop_back();
  }
  CalcScope(const CalcScope&) = delete;
  CalcScope& operator=(const CalcScope&) = delete;

 private:
  uint8_t* in_progress_;
};

}  // namespace

std::string Context::EntryName(const OutEntry& o) const {
  if (&o >= outs_.data() && &o < outs_.data() + outs_.size())
    return flat_->OutputName(static_cast<int>(&o - outs_.data()));
  const int k = static_cast<int>(&o - cache_entries_.data());
  const int leaf = o.leaf->leaf_;
  return "'" + flat_->leaves[leaf].path + "' cache entry " + std::to_string(k - first_cache_[leaf]);
}

void Context::CheckedCalc(OutEntry& o) {
  const Context& c = *o.leaf->root_;
  const bool is_output = &o >= c.outs_.data() && &o < c.outs_.data() + c.outs_.size();
  const int id = is_output ? static_cast<int>(&o - c.outs_.data())
                           : static_cast<int>(c.outs_.size() + (&o - c.cache_entries_.data()));
  if (c.in_progress_[id]) {
    // The entry is being computed and its own calc, through others, asks
    // for it again: spell the chain from its first frame.
    std::string loop;
    bool on = false;
    for (const CalcFrame& f : calc_stack) {
      if (f.context == &c && f.id == id) on = true;
      if (!on || f.context != &c) continue;
      const OutEntry& e = f.id < static_cast<int>(c.outs_.size())
                              ? c.outs_[f.id]
                              : c.cache_entries_[f.id - c.outs_.size()];
      loop += c.EntryName(e) + " -> ";
    }
    loop += c.EntryName(o);
    throw ContractError("algebraic loop found while computing: " + loop +
                        " (a value that reads itself; the diagram's PortDeps do not show it)");
  }
  const int port = is_output ? c.flat_->outputs[id].port : -1;
  CalcScope scope({&c, id, o.leaf, port}, &c.in_progress_[id]);
  o.calc->fn(*o.calc, *o.leaf, o.data);
}

void Context::CheckRead(const LeafContext& leaf, int input) {
  if (calc_stack.empty()) return;
  const CalcFrame& f = calc_stack.back();
  if (f.leaf != &leaf || f.output < 0) return;
  const LeafSystem& s = *leaf.system_;
  if (s.OutputReadsInput(f.output, input)) return;
  const OutputPort& out = s.get_output_port(f.output);
  const InputPort& in = s.get_input_port(input);
  throw ContractError("block '" + leaf.root_->flat().leaves[leaf.leaf_].path + "' (" +
                      s.type_name() + "): the calc of output '" + out.name() + "' reads input '" +
                      in.name() + "' (input " + std::to_string(input) +
                      "), which the output's PortDeps do not name; name it in PortDeps::On({...}) "
                      "or use PortDeps::All(), or the context keeps a stale '" + out.name() +
                      "' when '" + in.name() + "' changes");
}

void Context::DisableCaching() {
  caching_disabled_ = true;
  RebindLeaves();
  Invalidate();
}

const AbstractValue& Context::EvalGlobalAbstractOutput(int g) const {
  OutEntry& e = outs_[g];
  if (e.epoch < epoch_) {
    const auto& o = flat_->outputs[g];
    const LeafContext& lc = leaves_[o.leaf];
#ifdef ROTERR_CHECKED
    if (in_progress_[g])
      throw ContractError("algebraic loop found while computing abstract output " +
                          flat_->OutputName(g) + ": its calc reads it again");
    CalcScope scope({this, static_cast<int>(g), &lc, o.port}, &in_progress_[g]);
#endif
    lc.system_->CalcAbstractOutput(o.port, lc, out_abstract_[g].get());
    e.epoch = epoch_;
  }
  return *out_abstract_[g];
}

void Context::ThrowNoValue(int slot) const {
  throw InputError("input port '" + flat_->SlotName(slot) +
                   "' has no value: connect it, or fix it in the context");
}

const AbstractValue& Context::EvalAbstractSlot(int slot) const {
  if (is_fixed_[slot] && fixed_abstract_[slot]) return *fixed_abstract_[slot];
  const int g = flat_->slots[slot].source_output;
  if (!is_fixed_[slot] && g >= 0) return EvalGlobalAbstractOutput(g);
  ThrowNoValue(slot);
}

int Context::OutputIndex(const OutputPort& port) const {
  auto it = flat_->output_index.find(&port);
  if (it == flat_->output_index.end())
    throw InputError("output port '" + port.FullName() +
                     "' does not belong to the system of this context");
  if (port.type() == PortType::kAbstract)
    throw InputError("output port '" + port.FullName() +
                     "' is abstract; use EvalAbstractOutput");
  // Whoever looks an output up reads it: the finite check covers it from
  // now. A view of the state or of a cache entry is covered already (by the
  // state's check, or as part of the checked prefix); `port` may be a
  // diagram's export, so what it views is read from the leaf's port.
  const int g = it->second;
  const auto& o = flat_->outputs[g];
  const OutputPort& leaf_port = flat_->leaves[o.leaf].system->get_output_port(o.port);
  const int end = out_offset_[g] + leaf_port.size();
  if (leaf_port.state_view() == OutputPort::StateView::kNone && leaf_port.cache_entry() < 0 &&
      end > checked_outputs_size_)
    checked_outputs_size_ = end;
  return g;
}

const double* Context::EvalOutput(const OutputPort& port) const {
  return EvalGlobalOutput(OutputIndex(port));
}

const AbstractValue& Context::EvalAbstractOutput(const OutputPort& port) const {
  auto it = flat_->output_index.find(&port);
  if (it == flat_->output_index.end() || port.type() != PortType::kAbstract)
    throw InputError("output port '" + port.FullName() +
                     "' is not an abstract output of this context's system");
  return EvalGlobalAbstractOutput(it->second);
}

}  // namespace roterr
