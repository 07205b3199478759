#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <typeinfo>
#include <vector>

#include <Eigen/Core>

#include "roterr/framework/abstract_value.h"
#include "roterr/framework/output_calc.h"
#include "roterr/framework/flat_system.h"
#include "roterr/framework/parameters.h"
#include "roterr/framework/port.h"

namespace roterr {

class Context;
class LeafSystem;
class System;

namespace detail {
// One per global output of a context: the cache entry and how to compute it.
// It is current when epoch >= *stamp, the context's counter of the changes
// the value can depend on (any change; time and continuous state; other
// changes such as discrete state). Outputs that view state in place have
// epoch = max and are never computed.
struct OutEntry {
  uint64_t epoch = 0;
  const uint64_t* stamp = nullptr;
  double* data = nullptr;
  const LeafContext* leaf = nullptr;
  const OutputCalc* calc = nullptr;
};
// One per leaf input: the entry to bring up to date before reading (the
// output it reads, or for a view of a cache entry that entry; null for a
// fixed or default value) and where the value is.
struct SlotEntry {
  OutEntry* out = nullptr;
  const double* value = nullptr;
};
// Brings entry `o` up to date: computes it when the changes it can depend
// on moved past its epoch. Checked builds (ROTERR_CHECKED) go through the
// context, which records what each calc reads and finds re-entry.
inline void Refresh(OutEntry& o);
// Copies n doubles one at a time, as 8-byte loads and stores. A value the
// step before has just written is then read back from the store buffer
// (store-to-load forwarding); a library memmove's wide loads spanning
// several narrower stores must wait for them to reach the cache instead,
// and the holds' copies are on the path from the controller to the next
// step's derivatives. The empty asm keeps the compiler from turning the
// loop back into memmove or into wide vector moves.
inline void CopyScalars(const double* from, Eigen::Index n, double* to) {
  for (Eigen::Index i = 0; i < n; ++i) {
    double v = from[i];
#if defined(__GNUC__) && defined(__x86_64__)
    asm("" : "+x"(v));
#endif
    to[i] = v;
  }
}
}  // namespace detail

/// One leaf's view of a Context: its time, state, parameters and inputs.
/// Leaf calc methods receive this; it is cheap and never allocates.
class LeafContext {
 public:
  /// The context's time. Throws ContractError for a block that declared
  /// itself independent of time (LeafSystem::DeclareTimeIndependent) and
  /// reads it anyway.
  inline double time() const;
  const LeafSystem& system() const { return *system_; }
  /// Where this leaf's states start in the whole context's state vectors.
  int continuous_state_start() const { return xc_start_; }
  int num_continuous_states() const { return xc_size_; }
  int discrete_state_start() const { return xd_start_; }
  int num_discrete_states() const { return xd_size_; }

  inline VectorIn continuous_state() const;
  VectorOut mutable_continuous_state();
  inline VectorIn discrete_state() const;
  VectorOut mutable_discrete_state();

  /// The leaf's parameters (the type its DeclareParameters used). Checked
  /// builds throw ContractError naming both types for another P, and for a
  /// block without parameters; release builds do not check (it is on the
  /// path of every calc).
  template <typename P>
  const P& params() const {
#ifdef ROTERR_CHECKED
    if (params_type_ == nullptr || typeid(P) != *params_type_) ThrowWrongType("params", typeid(P));
#endif
    return *static_cast<const P*>(params_);
  }
  /// Replaces the parameters after validating them; throws InputError.
  template <typename P>
  void SetParams(const P& p) {
    p.Validate();
    SetParamsUnchecked(&p);
  }
  /// Sets one parameter by name from its generic value, then validates the
  /// whole struct (and restores the old value if that fails).
  void SetParam(const std::string& name, const ParamValue& value);
  ParamValue GetParam(const std::string& name) const;

  /// The leaf's abstract state (the type its DeclareAbstractState used).
  /// Throws InputError if the leaf declared none, ContractError naming both
  /// types for another T.
  template <typename T>
  const T& abstract_state() const {
    if (abstract_ == nullptr) ThrowNoAbstractState();
    if (typeid(T) != *abstract_type_) ThrowWrongType("abstract_state", typeid(T));
    return *static_cast<const T*>(abstract_);
  }
  /// The same, for writing. Invalidates the context's cache of output
  /// values when this leaf has outputs or cache entries (they may read the
  /// abstract state); a leaf without either, such as a logger, invalidates
  /// nothing, since no cached value can depend on its abstract state.
  template <typename T>
  T& mutable_abstract_state() {
    if (abstract_ == nullptr) ThrowNoAbstractState();
    if (typeid(T) != *abstract_type_) ThrowWrongType("mutable_abstract_state", typeid(T));
    if (abstract_feeds_outputs_) InvalidateRoot();
    return *static_cast<T*>(abstract_);
  }

  /// The leaf's per-context work memory (LeafSystem::DeclareScratch), for
  /// writing from const calc methods. Throws InputError if it declared none,
  /// ContractError naming both types for another T.
  template <typename T>
  T& scratch() const {
    if (scratch_ == nullptr) ThrowNoScratch();
    if (typeid(T) != *scratch_type_) ThrowWrongType("scratch", typeid(T));
    return *static_cast<T*>(scratch_);
  }

  /// Cache entry `index` of this leaf (LeafSystem::DeclareCacheEntry),
  /// computed if the context changed since it last was.
  inline VectorIn EvalCache(int index) const;
  /// Cache entry `index`'s values as they are, without computing them.
  VectorIn cache_values(int index) const;

  /// Input port `i` of this leaf (the port's own Eval is the usual way).
  inline const double* EvalInput(int i) const;
  const AbstractValue& EvalAbstractInput(int i) const;

 private:
  friend class Context;
  void SetParamsUnchecked(const void* p);
  void InvalidateRoot();
  [[noreturn]] void ThrowNoAbstractState() const;
  [[noreturn]] void ThrowNoScratch() const;
  [[noreturn]] void ThrowReadsTime() const;
  [[noreturn]] void ThrowWrongType(const char* what, const std::type_info& asked) const;

  Context* root_ = nullptr;
  const LeafSystem* system_ = nullptr;
  int leaf_ = 0;
  int xc_start_ = 0, xc_size_ = 0;
  int xd_start_ = 0, xd_size_ = 0;
  int first_slot_ = 0;
  const detail::SlotEntry* slots_ = nullptr;  // this leaf's input slots
  detail::OutEntry* cache_ = nullptr;         // this leaf's cache entries
  const void* params_ = nullptr;
  const std::type_info* params_type_ = nullptr;
  void* abstract_ = nullptr;
  const std::type_info* abstract_type_ = nullptr;
  const std::type_info* scratch_type_ = nullptr;
  bool abstract_feeds_outputs_ = false;  // the leaf has output ports
  bool time_independent_ = false;        // LeafSystem::time_independent()
  void* scratch_ = nullptr;
};

/// All the data of one run of a system: time, continuous and discrete state,
/// parameters, abstract state, fixed input values, the cache of output
/// values and the blocks' scratch (work memory such as a Simbody State). A
/// system can have many contexts; each may run in its own thread. A change
/// of time, state, parameters or inputs invalidates the cached values that
/// can depend on it (see docs/architecture.md).
class Context {
 public:
  /// Use System::CreateDefaultContext.
  explicit Context(const System& system);
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;
  ~Context();

  /// A deep copy: state, parameters, fixed inputs and abstract state.
  std::unique_ptr<Context> Clone() const;

  const System& system() const { return *system_; }
  double time() const { return time_; }
  void SetTime(double t);

  /// All continuous state of the system (the leaves' states concatenated).
  const Eigen::VectorXd& continuous_state() const { return xc_; }
  void SetContinuousState(const Eigen::VectorXd& x);
  /// Sets time and state together (the simulator's stage evaluation);
  /// `x` must have the context's state size.
  void SetTimeAndContinuousState(double t, const Eigen::VectorXd& x) {
    time_ = t;
    const double* src = x.data();
    double* dst = xc_.data();
    for (Eigen::Index i = 0, n = xc_.size(); i < n; ++i) dst[i] = src[i];
    InvalidateContinuous();
  }
  /// For integrators: sets the time, invalidates the cache and returns the
  /// continuous state for writing in place (no copy).
  double* SetTimeAndWriteContinuousState(double t) {
    time_ = t;
    InvalidateContinuous();
    return xc_.data();
  }
  const Eigen::VectorXd& discrete_state() const { return xd_; }
  void SetDiscreteState(const Eigen::VectorXd& x);

  /// The view of one leaf below this context's system; throws InputError
  /// if `leaf` is not one of them.
  LeafContext& leaf(const System& leaf);
  const LeafContext& leaf(const System& leaf) const;
  int num_leaves() const { return static_cast<int>(leaves_.size()); }
  LeafContext& leaf_at(int i) { return leaves_[i]; }
  const LeafContext& leaf_at(int i) const { return leaves_[i]; }

  /// Gives an input a fixed value: an input of this context's system (for a
  /// diagram, an exported input) or any leaf's input below it. Throws
  /// InputError on a size or type mismatch.
  void FixInput(const InputPort& port, const Eigen::VectorXd& value);
  void FixInput(const InputPort& port, double value);
  void FixAbstractInput(const InputPort& port, const AbstractValue& value);
  /// The value a numeric input reads when nothing is connected to it: its
  /// fixed value, else the port's default. Throws InputError naming the
  /// port when it has neither (or is fed by a connection inside the
  /// system), since then no value of its own exists.
  Eigen::VectorXd InputValue(const InputPort& port) const;

  /// Evaluates any output port below this context's system.
  const double* EvalOutput(const OutputPort& port) const;
  /// The index of a numeric output port below this context's system, for
  /// EvalGlobalOutput: code that reads an output every step (a monitor)
  /// looks it up once. Throws InputError like EvalOutput.
  int OutputIndex(const OutputPort& port) const;
  const AbstractValue& EvalAbstractOutput(const OutputPort& port) const;

  /// Internal (used by LeafContext and the simulator).
  const double* EvalGlobalOutput(int g) const {
    OutEntry& o = outs_[g];
    detail::Refresh(o);
    return o.data;
  }
  const AbstractValue& EvalGlobalAbstractOutput(int g) const;
  const AbstractValue& EvalAbstractSlot(int slot) const;
  const FlatSystem& flat() const { return *flat_; }
  /// The numeric output cache, for the simulator's finite-value check.
  const std::vector<double>& output_buffer() const { return out_values_; }
  /// The leading part of output_buffer() that anything can read: the
  /// outputs feeding an input or exported, the blocks' cache entries, and
  /// the outputs looked up with OutputIndex (or EvalOutput). The rest is
  /// never evaluated. Outputs that view state or a cache entry in place
  /// have no values of their own in the buffer (output_data(g) is where
  /// they are).
  int checked_outputs_size() const { return checked_outputs_size_; }
  int output_offset(int g) const { return out_offset_[g]; }
  /// Where output g's values are, without evaluating it: in the buffer, or
  /// in the state or cache entry it views.
  const double* output_data(int g) const { return outs_[g].data; }
  /// Marks every cached value stale.
  void Invalidate() {
    ++epoch_;
    ++xc_epoch_;
    ++xd_epoch_;
    ++rare_epoch_;
  }
  /// Marks stale what can depend on time or continuous state: outputs of
  /// blocks that hold continuous state or read time, and everything
  /// downstream of them. Values that depend on discrete state and
  /// parameters only (a mixer behind zero-order holds) stay.
  void InvalidateContinuous() {
    ++epoch_;
    ++xc_epoch_;
  }
  /// Marks stale what can depend on discrete state; the controller outputs
  /// upstream of the holds, computed from the continuous state, stay.
  void InvalidateDiscrete() {
    ++epoch_;
    ++xd_epoch_;
  }
  /// Changes whenever anything in the cache is invalidated (for the
  /// simulator).
  uint64_t epoch() const { return epoch_; }
  /// Changes whenever time, continuous state, parameters, fixed inputs or
  /// abstract state change, but not with discrete state alone: a value
  /// computed from time and continuous state is current while it stays.
  uint64_t continuous_epoch() const { return xc_epoch_; }

  /// Switches the cache's lazy reuse off: every value is computed again
  /// after any change of the context, whatever it depends on (a value read
  /// twice with nothing changed in between is still computed once). A run
  /// must give the same numbers bit for bit either way; comparing the two
  /// is how tests find an output that reads something it did not declare.
  /// Clones keep the setting.
  void DisableCaching();
  bool caching_disabled() const { return caching_disabled_; }

  /// Checked builds (ROTERR_CHECKED): computes `o` (an output or cache
  /// entry of this context), recording which calc is running so that its
  /// reads are checked against its declaration, and throwing ContractError
  /// naming the loop when `o` is already being computed.
  static void CheckedCalc(detail::OutEntry& o);
  /// Checked builds: throws ContractError when the calc running now is an
  /// output of `leaf` whose declaration does not name input `input`.
  static void CheckRead(const LeafContext& leaf, int input);

 private:
  friend class LeafContext;
  void Init();
  void RebindLeaves();
  std::vector<int> SlotsOf(const InputPort& port) const;
  [[noreturn]] void ThrowNoValue(int slot) const;
  // "path.port" or "path cache entry k" of an output or cache entry.
  std::string EntryName(const detail::OutEntry& o) const;

  using OutEntry = detail::OutEntry;
  using SlotEntry = detail::SlotEntry;

  const System* system_;
  std::shared_ptr<const FlatSystem> flat_;
  double time_ = 0.0;
  // What moved since a value was computed: epoch_ any change; xc_epoch_
  // time or continuous state; xd_epoch_ discrete state; rare_epoch_ only
  // parameters, fixed inputs and abstract state, which Invalidate() marks
  // by moving all four.
  uint64_t epoch_ = 1, xc_epoch_ = 1, xd_epoch_ = 1, rare_epoch_ = 1;
  bool caching_disabled_ = false;
  // Checked builds: which outputs (then cache entries) are being computed.
  mutable std::vector<uint8_t> in_progress_;
  Eigen::VectorXd xc_, xd_;
  std::vector<LeafContext> leaves_;
  std::vector<std::unique_ptr<AbstractValue>> params_;
  std::vector<std::unique_ptr<AbstractValue>> abstract_;
  std::vector<std::shared_ptr<void>> scratch_;  // per leaf; never copied

  // Output cache, one entry per global output.
  mutable std::vector<double> out_values_;
  std::vector<int> out_offset_;
  mutable int checked_outputs_size_ = 0;
  mutable std::vector<OutEntry> outs_;
  mutable std::vector<std::unique_ptr<AbstractValue>> out_abstract_;

  // Cache entries of all leaves (DeclareCacheEntry), leaf by leaf; their
  // values are in out_values_ from cache_start_.
  int cache_start_ = 0;
  mutable std::vector<OutEntry> cache_entries_;
  std::vector<int> first_cache_;  // per leaf
  // What each global output and each cache entry can depend on: bit 0
  // time or continuous state, bit 1 discrete state (Init works it out
  // through the feedthrough of every block).
  std::vector<uint8_t> out_deps_, cache_deps_;
  const uint64_t* StampFor(uint8_t deps) const;

  // Where each slot reads from.
  std::vector<SlotEntry> slots_;
  std::vector<Eigen::VectorXd> fixed_;  // per slot; empty unless fixed
  std::vector<bool> is_fixed_;
  std::vector<std::unique_ptr<AbstractValue>> fixed_abstract_;  // per slot
};

}  // namespace roterr

namespace roterr {

inline double LeafContext::time() const {
  if (time_independent_) ThrowReadsTime();
  return root_->time_;
}

inline VectorIn LeafContext::continuous_state() const {
  return VectorIn(root_->xc_.data() + xc_start_, xc_size_);
}

inline VectorIn LeafContext::discrete_state() const {
  return VectorIn(root_->xd_.data() + xd_start_, xd_size_);
}

inline void detail::Refresh(OutEntry& o) {
  if (o.epoch < *o.stamp) {
#ifdef ROTERR_CHECKED
    Context::CheckedCalc(o);
#else
    o.calc->fn(*o.calc, *o.leaf, o.data);
#endif
    o.epoch = *o.stamp;
  }
}

inline VectorIn LeafContext::EvalCache(int index) const {
  detail::OutEntry& o = cache_[index];
  detail::Refresh(o);
  return VectorIn(o.data, o.calc->size);
}

inline const double* LeafContext::EvalInput(int i) const {
#ifdef ROTERR_CHECKED
  Context::CheckRead(*this, i);
#endif
  const detail::SlotEntry& s = slots_[i];
  if (s.out != nullptr) detail::Refresh(*s.out);
  if (s.value != nullptr) return s.value;
  root_->ThrowNoValue(first_slot_ + i);
}

inline Eigen::Map<const Eigen::VectorXd> InputPort::Eval(
    const LeafContext& context) const {
  return Eigen::Map<const Eigen::VectorXd>(context.EvalInput(index()), size());
}

template <int N>
inline Eigen::Map<const Eigen::Matrix<double, N, 1>> InputPort::EvalFixed(
    const LeafContext& context) const {
  if (size() != N) ThrowSizeIsNot(N);
  return Eigen::Map<const Eigen::Matrix<double, N, 1>>(context.EvalInput(index()));
}

inline double InputPort::EvalScalar(const LeafContext& context) const {
  return *context.EvalInput(index());
}

inline Eigen::Map<const Eigen::Matrix3d> InputPort::EvalRotation(
    const LeafContext& context) const {
  return Eigen::Map<const Eigen::Matrix3d>(context.EvalInput(index()));
}

template <typename T>
const T& InputPort::EvalAbstract(const LeafContext& context) const {
  return context.EvalAbstractInput(index()).get<T>();
}

template <typename T>
const T& OutputPort::EvalAbstract(const Context& context) const {
  return context.EvalAbstractOutput(*this).get<T>();
}

}  // namespace roterr
