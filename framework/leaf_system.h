#pragma once

#include <cstring>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <typeindex>
#include <vector>

#include <Eigen/Core>

#include "roterr/framework/abstract_value.h"
#include "roterr/framework/output_calc.h"
#include "roterr/framework/parameters.h"
#include "roterr/framework/system.h"

namespace roterr {

class LeafContext;


/// A periodic event: fires at t = offset + k * period, k = 0, 1, 2, ...
struct PeriodicEvent {
  enum class Kind { kDiscreteUpdate, kPublish };
  Kind kind;
  double period_s;
  double offset_s;
  // Discrete update: writes the next discrete state from the current one.
  std::function<void(const LeafContext&, VectorOut)> update;
  // Publish: may change the leaf's abstract state only (e.g. record a log).
  std::function<void(LeafContext&)> publish;
};

class Context;

/// Which sign changes of a witness function fire it.
enum class WitnessDirection {
  kRising,   ///< from below zero to zero or above
  kFalling,  ///< from above zero to zero or below
  kBoth,
};

/// A witness function (DeclareWitnessFunction): a scalar of the context
/// whose zero crossing the simulator locates within
/// SimulatorOptions::witness_time_tolerance_s, ending the step there and
/// then taking the action.
struct WitnessFunction {
  enum class Action {
    kPublish,             ///< `publish`: may change the leaf's abstract state only
    kDiscreteUpdate,      ///< `discrete_update`: the leaf's next discrete state
    kUnrestrictedUpdate,  ///< `unrestricted_update`: any state of the whole context
    kStop,                ///< ends the run: AdvanceTo returns at the crossing
  };
  std::string name;
  WitnessDirection direction = WitnessDirection::kBoth;
  Action action = Action::kStop;
  std::function<double(const LeafContext&)> value;
  std::function<void(LeafContext&)> publish;
  std::function<void(const LeafContext&, VectorOut)> discrete_update;
  /// The root context and this leaf's view of it; a change of state made
  /// through them (mutable_continuous_state of any leaf) is what the run
  /// continues from, e.g. a velocity reversed at a bounce. Returns true to
  /// end the run there (as kStop does), e.g. once the bounces die out.
  std::function<bool(Context&, LeafContext&)> unrestricted_update;
};

/// A system that computes: it declares its ports, state, parameters and
/// events in its constructor, and implements calc methods that read inputs,
/// state and parameters from a LeafContext. It keeps no mutable data of its
/// own: everything that changes during a run lives in the context, so
/// contexts can be cloned and run in parallel.
class LeafSystem : public System {
 public:
  ~LeafSystem() override;

  std::string type_name() const override;

  int num_continuous_states() const { return static_cast<int>(xc0_.size()); }
  int num_discrete_states() const { return static_cast<int>(xd0_.size()); }
  const Eigen::VectorXd& default_continuous_state() const { return xc0_; }
  const Eigen::VectorXd& default_discrete_state() const { return xd0_; }
  const std::vector<std::string>& continuous_state_names() const {
    return xc_names_;
  }
  const std::vector<std::string>& discrete_state_names() const {
    return xd_names_;
  }
  const std::vector<PeriodicEvent>& periodic_events() const { return events_; }
  const std::vector<WitnessFunction>& witness_functions() const { return witnesses_; }
  /// Where unit quaternions (w, x, y, z) start in the continuous state
  /// (DeclareQuaternionState): Linearize perturbs them by rotation vectors.
  const std::vector<int>& quaternion_state_offsets() const { return quaternion_offsets_; }

  /// The parameter schema (nullptr for blocks without parameters).
  const ParamSchema* param_schema() const { return param_schema_; }
  const AbstractValue* default_params() const { return params0_.get(); }
  /// Checks parameters a context is about to hold against what the block
  /// was built with: every structural field keeps its value from
  /// DeclareParameters, and the block's own rule holds. Throws InputError
  /// naming the struct, the field and the value.
  void CheckContextParams(const void* params) const;
  const AbstractValue* default_abstract_state() const {
    return abstract0_.get();
  }

  /// Whether the block declared that nothing it computes reads time
  /// (DeclareTimeIndependent).
  bool time_independent() const { return time_independent_; }

  /// The type of the block's scratch (DeclareScratch), or nullptr.
  const std::type_info* scratch_type() const { return scratch_type_; }
  /// A new scratch object for a new context (nullptr without scratch).
  std::shared_ptr<void> MakeScratch() const {
    return scratch_make_ ? scratch_make_() : nullptr;
  }

  /// Whether the calc of output `output` may read input `input`: the input
  /// is in the output's PortDeps, or the output depends on all inputs, or
  /// the block has cache entries (an output may read them, and they may read
  /// any input). The one rule that the builder's algebraic-loop search, the
  /// context's cache and the checked builds' read check all use.
  bool OutputReadsInput(int output, int input) const;

  const OutputCalc& output_calc(int port) const { return calcs_[port]; }
  /// Cache entries (DeclareCacheEntry): how many, and how each is computed.
  int num_cache_entries() const { return static_cast<int>(cache_calcs_.size()); }
  const OutputCalc& cache_calc(int index) const { return cache_calcs_[index]; }
  /// Computes abstract output port `port` into `out`.
  void CalcAbstractOutput(int port, const LeafContext& context,
                          AbstractValue* out) const;
  /// A fresh value of abstract output `port`, to allocate the cache.
  std::unique_ptr<AbstractValue> AllocateAbstractOutput(int port) const;

  /// Time derivatives of the continuous state.
  void CalcTimeDerivatives(const LeafContext& context, VectorOut xdot) const {
    DoCalcTimeDerivatives(context, xdot);
  }

  /// Called once at the start of Simulator::AdvanceTo with the final time,
  /// so blocks that record can reserve memory before stepping.
  virtual void Reserve(LeafContext& context, double t_final) const;

 protected:
  LeafSystem() = default;

  /// Declares an input. `default_value`, when given, is used while the
  /// input is unconnected (optional inputs such as an external force).
  InputPort& DeclareVectorInputPort(std::string name, int size,
                                    std::vector<std::string> components = {});
  InputPort& DeclareScalarInputPort(std::string name);
  InputPort& DeclareRotationInputPort(std::string name);
  template <typename T>
  InputPort& DeclareAbstractInputPort(std::string name) {
    return AddInput(std::move(name), PortType::kAbstract, 0, {}, typeid(T));
  }
  /// Makes an input optional: while unconnected it reads `value`.
  void SetInputDefault(const InputPort& port, const Eigen::VectorXd& value);
  /// Gives a port of this block its physical unit (PortBase::unit), which
  /// DiagramBuilder::Connect compares: "N", "N*m", "rad/s", "m/s^2". Ports
  /// of rotations and dimensionless values, and of generic blocks, keep
  /// none. Throws InputError for a port of another block, an abstract port
  /// or a unit with characters outside [A-Za-z0-9*/^ ,()-].
  void SetUnit(const InputPort& port, std::string unit);
  void SetUnit(const OutputPort& port, std::string unit);

  /// Declares a numeric output computed by `calc(context, out)`.
  template <typename S>
  OutputPort& DeclareVectorOutputPort(
      std::string name, int size,
      void (S::*calc)(const LeafContext&, VectorOut) const,
      PortDeps deps = PortDeps::All(),
      std::vector<std::string> components = {}) {
    return AddOutput(std::move(name), PortType::kVector, size,
                     std::move(components), typeid(void), std::move(deps),
                     MakeCalc(calc, &VectorTrampoline<S>, size));
  }
  /// The same, with the calc method as a template argument:
  /// `DeclareVectorOutputPort<&MyBlock::CalcY>("y", 3)`. The compiler can
  /// then inline the method into the call the context makes, which saves
  /// an indirect call per evaluation: use it for cheap, hot blocks.
  template <auto Calc>
  OutputPort& DeclareVectorOutputPort(std::string name, int size,
                                      PortDeps deps = PortDeps::All(),
                                      std::vector<std::string> components = {}) {
    OutputCalc c;
    c.fn = &DirectVectorTrampoline<Calc>;
    c.self = this;
    c.size = size;
    return AddOutput(std::move(name), PortType::kVector, size,
                     std::move(components), typeid(void), std::move(deps), c);
  }
  /// Declares a numeric output computed by any callable `calc(context,
  /// out)`, `out` holding the port's `size` numbers (a rotation: 9,
  /// column-major); `type` is PortType::kVector or kRotation (size 9).
  /// For blocks whose outputs are known only at run time, such as the
  /// Python module's roterr.LeafSystem; a calc method is one indirect call
  /// cheaper. Throws std::logic_error for another type or a rotation of
  /// another size.
  OutputPort& DeclareOutputPortFunction(
      std::string name, PortType type, int size,
      std::function<void(const LeafContext&, double*)> calc,
      PortDeps deps = PortDeps::All(), std::vector<std::string> components = {});
  /// An output that is `size` entries of this block's continuous (or
  /// discrete) state starting at `offset`: read in place, no calc method.
  /// It depends on the state only. The state must be declared by the time
  /// a context is made; the slice is checked then.
  OutputPort& DeclareStateOutputPort(std::string name, int offset, int size,
                                     std::vector<std::string> components = {});
  OutputPort& DeclareDiscreteStateOutputPort(std::string name, int offset, int size,
                                             std::vector<std::string> components = {});
  template <typename S>
  OutputPort& DeclareScalarOutputPort(
      std::string name, double (S::*calc)(const LeafContext&) const,
      PortDeps deps = PortDeps::All()) {
    return AddOutput(std::move(name), PortType::kScalar, 1, {}, typeid(void),
                     std::move(deps),
                     MakeCalc(calc, &ScalarTrampoline<S>, 1));
  }
  template <typename S>
  OutputPort& DeclareRotationOutputPort(
      std::string name,
      void (S::*calc)(const LeafContext&, Eigen::Map<Eigen::Matrix3d>) const,
      PortDeps deps = PortDeps::All()) {
    return AddOutput(std::move(name), PortType::kRotation, 9, {}, typeid(void),
                     std::move(deps),
                     MakeCalc(calc, &RotationTrampoline<S>, 9));
  }
  template <typename S, typename T>
  OutputPort& DeclareAbstractOutputPort(
      std::string name, const T& model,
      void (S::*calc)(const LeafContext&, T*) const,
      PortDeps deps = PortDeps::All()) {
    const S* self = static_cast<const S*>(this);
    OutputPort& port = AddOutput(std::move(name), PortType::kAbstract, 0, {},
                                 typeid(T), std::move(deps), OutputCalc{});
    abstract_calcs_.resize(outputs_.size());
    abstract_calcs_.back() = [self, calc](const LeafContext& c,
                                          AbstractValue* out) {
      (self->*calc)(c, &out->get_mutable<T>());
    };
    abstract_models_.resize(outputs_.size());
    abstract_models_.back() = std::make_unique<Value<T>>(model);
    return port;
  }

  /// Declares a cache entry: `size` numbers computed by `calc` from the
  /// context, kept until the context changes like an output's value, and
  /// read with LeafContext::EvalCache(index). For work several outputs of
  /// the block share (a desired attitude that the attitude, rate and
  /// acceleration outputs all need): each output reads the entry instead
  /// of repeating the work. Not a port: nothing outside the block sees it.
  /// Returns the entry's index.
  template <typename S>
  int DeclareCacheEntry(int size, void (S::*calc)(const LeafContext&, VectorOut) const) {
    cache_calcs_.push_back(MakeCalc(calc, &VectorTrampoline<S>, size));
    return static_cast<int>(cache_calcs_.size()) - 1;
  }

  /// An output that is `size` numbers of cache entry `cache` (the index
  /// DeclareCacheEntry returned) from `offset`: read in place, with no calc
  /// method and no copy. Several outputs computed together (an attitude, a
  /// rate and a thrust from one solve) become one entry and views of it.
  /// `type` is kVector, kScalar (size 1) or kRotation (size 9, column-major).
  /// Like every output of a block with cache entries, it depends on all the
  /// block's inputs. Throws InputError for an entry not declared yet or a
  /// slice outside it.
  OutputPort& DeclareCacheOutputPort(std::string name, int cache, int offset, int size,
                                     PortType type = PortType::kVector,
                                     std::vector<std::string> components = {});

  /// Declares that none of the block's calc methods, updates or cache
  /// entries reads the context's time: its outputs change only with its
  /// inputs, state and parameters. A context then keeps them across a
  /// change of time or continuous state that none of its inputs sees: a
  /// mixer behind zero-order holds is computed once per hold update, not
  /// at every integrator stage. Blocks that declare nothing are taken to
  /// read time. A block that declares this and then reads time gets
  /// std::logic_error from LeafContext::time().
  void DeclareTimeIndependent() { time_independent_ = true; }

  /// Declares the continuous state (once per block): its size, the name of
  /// each component (for errors and logs) and its default value.
  void DeclareContinuousState(const Eigen::VectorXd& initial,
                              std::vector<std::string> names = {});
  void DeclareDiscreteState(const Eigen::VectorXd& initial,
                            std::vector<std::string> names = {});
  /// Declares that continuous states offset .. offset + 3 are a unit
  /// quaternion (w, x, y, z) of the block's attitude, R = R(q), whose time
  /// derivative is q_dot = q * (0, w_B) / 2 for a body rate w_B (any
  /// q_dot of a rotation with that rate: the convention of the rate does not
  /// matter). Linearize then uses three rotation-vector coordinates for
  /// them: q = q0 * Exp(dtheta) about the operating quaternion q0, so a
  /// rigid body's linear model has 12 states, not 13. Call after
  /// DeclareContinuousState; throws std::logic_error for a slice outside it.
  void DeclareQuaternionState(int offset);

  /// Periodic update of the discrete state at t = offset + k * period.
  template <typename S>
  void DeclarePeriodicDiscreteUpdate(
      double period_s, double offset_s,
      void (S::*update)(const LeafContext&, VectorOut) const) {
    const S* self = static_cast<const S*>(this);
    PeriodicEvent e;
    e.kind = PeriodicEvent::Kind::kDiscreteUpdate;
    e.period_s = period_s;
    e.offset_s = offset_s;
    e.update = [self, update](const LeafContext& c, VectorOut next) {
      (self->*update)(c, next);
    };
    AddEvent(std::move(e));
  }
  /// Periodic publish at t = offset + k * period; may change abstract state.
  template <typename S>
  void DeclarePeriodicPublish(double period_s, double offset_s,
                              void (S::*publish)(LeafContext&) const) {
    const S* self = static_cast<const S*>(this);
    PeriodicEvent e;
    e.kind = PeriodicEvent::Kind::kPublish;
    e.period_s = period_s;
    e.offset_s = offset_s;
    e.publish = [self, publish](LeafContext& c) { (self->*publish)(c); };
    AddEvent(std::move(e));
  }

  /// Declares a witness function `value(context)` and what its crossing
  /// does: stop the run (WitnessFunction::Action::kStop), or call the
  /// method given, which is a publish (LeafContext&), a discrete update
  /// (const LeafContext&, VectorOut next) or an unrestricted update
  /// (bool (Context& root, LeafContext& self): true ends the run). The simulator evaluates every
  /// witness after each step; when one changes sign in `direction`, it
  /// finds the first such time within witness_time_tolerance_s by
  /// bisecting the step (re-taking it from its start with the same
  /// integrator), ends the step just past the crossing, and fires the
  /// witnesses that crossed there, in block order. Two crossings in one
  /// step fire in time order.
  template <typename S>
  void DeclareWitnessFunction(std::string name, WitnessDirection direction,
                              double (S::*value)(const LeafContext&) const,
                              WitnessFunction::Action stop) {
    if (stop != WitnessFunction::Action::kStop)
      throw std::logic_error("DeclareWitnessFunction '" + name +
                             "': an action other than kStop needs its method");
    AddWitness(MakeWitness(std::move(name), direction, value, stop));
  }
  template <typename S>
  void DeclareWitnessFunction(std::string name, WitnessDirection direction,
                              double (S::*value)(const LeafContext&) const,
                              void (S::*publish)(LeafContext&) const) {
    WitnessFunction w =
        MakeWitness(std::move(name), direction, value, WitnessFunction::Action::kPublish);
    const S* self = static_cast<const S*>(this);
    w.publish = [self, publish](LeafContext& c) { (self->*publish)(c); };
    AddWitness(std::move(w));
  }
  template <typename S>
  void DeclareWitnessFunction(std::string name, WitnessDirection direction,
                              double (S::*value)(const LeafContext&) const,
                              void (S::*update)(const LeafContext&, VectorOut) const) {
    WitnessFunction w = MakeWitness(std::move(name), direction, value,
                                    WitnessFunction::Action::kDiscreteUpdate);
    const S* self = static_cast<const S*>(this);
    w.discrete_update = [self, update](const LeafContext& c, VectorOut n) {
      (self->*update)(c, n);
    };
    AddWitness(std::move(w));
  }
  template <typename S>
  void DeclareWitnessFunction(std::string name, WitnessDirection direction,
                              double (S::*value)(const LeafContext&) const,
                              bool (S::*update)(Context&, LeafContext&) const) {
    WitnessFunction w = MakeWitness(std::move(name), direction, value,
                                    WitnessFunction::Action::kUnrestrictedUpdate);
    const S* self = static_cast<const S*>(this);
    w.unrestricted_update = [self, update](Context& root, LeafContext& c) {
      return (self->*update)(root, c);
    };
    AddWitness(std::move(w));
  }

  /// Declares the block's parameters: a `...Params` struct with a static
  /// `Schema()`. The values given here are the defaults of new contexts;
  /// they are validated now. Fields the schema marks structural are fixed
  /// from here on: contexts refuse to change them.
  template <typename P>
  void DeclareParameters(const P& defaults) {
    param_schema_ = &P::Schema();
    param_schema_->Validate(&defaults);
    params0_ = std::make_unique<Value<P>>(defaults);
  }
  /// The same, with a rule every value a context is given must also keep,
  /// for what this block was built with beyond the structural fields (a
  /// Constant's value keeps the output's size). `rule` throws InputError
  /// naming the struct, the field and the value (ParamErrorMessage).
  template <typename P>
  void DeclareParameters(const P& defaults, std::function<void(const P&)> rule) {
    DeclareParameters(defaults);
    rule(defaults);
    param_rule_ = [rule = std::move(rule)](const void* p) {
      rule(*static_cast<const P*>(p));
    };
  }

  /// DeclareParameters with a schema made at run time rather than
  /// P::Schema(), for blocks whose parameters are known only at run time
  /// (the Python module's blocks); `schema` describes a P and outlives the
  /// block.
  template <typename P>
  void DeclareParametersWithSchema(const P& defaults, const ParamSchema* schema) {
    param_schema_ = schema;
    param_schema_->Validate(&defaults);
    params0_ = std::make_unique<Value<P>>(defaults);
  }

  /// Declares abstract state (any copyable type), e.g. a logger's record.
  template <typename T>
  void DeclareAbstractState(const T& initial) {
    abstract0_ = std::make_unique<Value<T>>(initial);
  }

  /// Declares per-context work memory: `make()` builds one T for every new
  /// context (a clone gets a new one, never a copy), and calc methods reach
  /// it through LeafContext::scratch<T>(), writable even from const
  /// methods. For an engine's working data that must not be shared between
  /// runs, such as a Simbody System and its State: two contexts of one
  /// diagram can then run in two threads. Scratch is not state: every use
  /// must first set whatever it reads from the context, so outputs and
  /// derivatives stay functions of the context alone.
  template <typename T>
  void DeclareScratch(std::function<std::unique_ptr<T>()> make) {
    scratch_make_ = [make = std::move(make)]() -> std::shared_ptr<void> {
      return std::shared_ptr<T>(make());
    };
    scratch_type_ = &typeid(T);
  }

  virtual void DoCalcTimeDerivatives(const LeafContext& context,
                                     VectorOut xdot) const;

  void DoFlatten(FlatSystem* flat) const override;

 private:
  void SetPortUnit(const PortBase& port, bool input, std::string unit);
  InputPort& AddInput(std::string name, PortType type, int size,
                      std::vector<std::string> components,
                      std::type_index abstract_type);
  OutputPort& AddOutput(std::string name, PortType type, int size,
                        std::vector<std::string> components,
                        std::type_index abstract_type, PortDeps deps,
                        OutputCalc calc);
  template <typename M>
  OutputCalc MakeCalc(M method, OutputCalc::Fn fn, int size) const {
    static_assert(sizeof(M) <= sizeof(OutputCalc::method),
                  "member function pointer too large");
    OutputCalc c;
    c.fn = fn;
    c.self = this;
    c.size = size;
    std::memcpy(c.method, &method, sizeof(M));
    return c;
  }
  template <typename S>
  static void VectorTrampoline(const OutputCalc& c, const LeafContext& ctx,
                               double* out) {
    using M = void (S::*)(const LeafContext&, VectorOut) const;
    M m;
    std::memcpy(&m, c.method, sizeof(M));
    (static_cast<const S*>(c.self)->*m)(ctx, VectorOut(out, c.size));
  }
  template <typename M>
  struct MemberClass;
  template <typename S>
  struct MemberClass<void (S::*)(const LeafContext&, VectorOut) const> {
    using type = S;
  };
  template <auto Calc>
  static void DirectVectorTrampoline(const OutputCalc& c, const LeafContext& ctx,
                                     double* out) {
    using S = typename MemberClass<decltype(Calc)>::type;
    (static_cast<const S*>(c.self)->*Calc)(ctx, VectorOut(out, c.size));
  }
  template <typename S>
  static void ScalarTrampoline(const OutputCalc& c, const LeafContext& ctx,
                               double* out) {
    using M = double (S::*)(const LeafContext&) const;
    M m;
    std::memcpy(&m, c.method, sizeof(M));
    *out = (static_cast<const S*>(c.self)->*m)(ctx);
  }
  template <typename S>
  static void RotationTrampoline(const OutputCalc& c, const LeafContext& ctx,
                                 double* out) {
    using M = void (S::*)(const LeafContext&, Eigen::Map<Eigen::Matrix3d>) const;
    M m;
    std::memcpy(&m, c.method, sizeof(M));
    (static_cast<const S*>(c.self)->*m)(ctx, Eigen::Map<Eigen::Matrix3d>(out));
  }
  // A DeclareOutputPortFunction calc: the callable's address is kept in
  // `method`.
  static void FunctionTrampoline(const OutputCalc& c, const LeafContext& ctx, double* out);
  // A cache view's calc: brings the entry up to date (the output's values
  // are the entry's own); the entry's index is kept in `method`.
  static void CacheViewTrampoline(const OutputCalc& c, const LeafContext& ctx, double*);
  void AddEvent(PeriodicEvent e);
  void AddWitness(WitnessFunction w);
  template <typename S>
  WitnessFunction MakeWitness(std::string name, WitnessDirection direction,
                              double (S::*value)(const LeafContext&) const,
                              WitnessFunction::Action action) const {
    WitnessFunction w;
    w.name = std::move(name);
    w.direction = direction;
    w.action = action;
    const S* self = static_cast<const S*>(this);
    w.value = [self, value](const LeafContext& c) { return (self->*value)(c); };
    return w;
  }

  std::vector<OutputCalc> calcs_;
  std::vector<OutputCalc> cache_calcs_;
  std::vector<std::unique_ptr<std::function<void(const LeafContext&, double*)>>>
      function_calcs_;
  std::vector<std::function<void(const LeafContext&, AbstractValue*)>>
      abstract_calcs_;
  std::vector<std::unique_ptr<AbstractValue>> abstract_models_;
  Eigen::VectorXd xc0_, xd0_;
  std::vector<std::string> xc_names_, xd_names_;
  std::vector<PeriodicEvent> events_;
  std::vector<WitnessFunction> witnesses_;
  std::vector<int> quaternion_offsets_;
  const ParamSchema* param_schema_ = nullptr;
  std::unique_ptr<AbstractValue> params0_;
  std::function<void(const void*)> param_rule_;
  std::unique_ptr<AbstractValue> abstract0_;
  std::function<std::shared_ptr<void>()> scratch_make_;
  const std::type_info* scratch_type_ = nullptr;
  bool time_independent_ = false;
};

}  // namespace roterr
#include "roterr/framework/context.h"
