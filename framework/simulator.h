#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "roterr/framework/context.h"
#include "roterr/framework/leaf_system.h"
#include "roterr/framework/system.h"

namespace roterr {

enum class IntegratorType {
  kRk4,            ///< classic fixed-step Runge-Kutta 4
  kDormandPrince,  ///< adaptive embedded Runge-Kutta 5(4), error control
};

struct SimulatorOptions {
  IntegratorType integrator = IntegratorType::kRk4;
  /// RK4: the step. Dormand-Prince: the largest step allowed.
  double step_s = 1e-3;
  /// Dormand-Prince tolerances: a step is accepted when every component's
  /// error is below atol + rtol * |x| (RMS over components).
  double rtol = 1e-6;
  double atol = 1e-9;
  /// Dormand-Prince: the first step tried (0: chosen from the dynamics).
  double initial_step_s = 0.0;
  /// Stop with SimulationError when a state or an output becomes NaN or
  /// infinite, naming the time, the block and the state or port.
  bool check_finite = true;
  /// Stop with SimulationError, naming the time reached, the step size and
  /// (Dormand-Prince) the state that limits the step, once the simulator has
  /// taken this many integration steps, accepted and rejected together, so
  /// a stiff run cannot crawl unattended for hours. 0: no limit. The default
  /// allows 1e4 s of simulated time at RK4's default 1 ms step.
  int64_t max_steps = 10'000'000;
  /// Witness functions (LeafSystem::DeclareWitnessFunction,
  /// Simulator::AddWitness): a crossing is located to within this time,
  /// by bisection of the step in which it happened.
  double witness_time_tolerance_s = 1e-10;

  /// Throws InputError naming the field and value.
  void Validate() const;
};

/// Advances a system's context in time. Continuous state is integrated by
/// the chosen integrator; steps end exactly on periodic event times
/// (offset + k * period), where discrete updates happen first (all computed
/// from the state before the update), then publishes. No heap allocation
/// happens inside AdvanceTo once the run has started.
class Simulator {
 public:
  explicit Simulator(const System& system,
                     std::unique_ptr<Context> context = nullptr,
                     SimulatorOptions options = {});
  // Out of line: the scratch vectors are freed by the library that made them.
  ~Simulator();

  const System& system() const { return system_; }
  Context& context() { return *context_; }
  const Context& context() const { return *context_; }
  const SimulatorOptions& options() const { return options_; }

  /// Fires the events due at the context's current time (the start of a
  /// run: a hold samples, a logger records). AdvanceTo calls it on first
  /// use and whenever the context's time was set back before where the
  /// simulator left it (a context reset to t = 0 for a new run); call it
  /// yourself to see the state after them, or to start over at the same
  /// time.
  void Initialize();
  /// Advances to time `t` (>= the context's time). The context ends at `t`
  /// exactly, also when an event falls within rounding above `t` (it fires
  /// at its own time, then the context's time is set to `t`).
  void AdvanceTo(double t);

  /// Calls `monitor(*this)` before integration steps, for samples and
  /// progress reports: before every `every_steps`-th step, counting the
  /// states steps start from (every_steps = 1: the run's start and the end
  /// of every accepted step), each time after the events at the context's
  /// time have fired. A rejected Dormand-Prince trial is not a
  /// step here (the state it started from was seen already), and the
  /// short steps that land on events are steps, so samples are not evenly
  /// spaced in time: weigh by time where time matters. The context at the
  /// end of AdvanceTo(t) is not seen (the next AdvanceTo's first call sees
  /// it); the monitor must not change the context. An empty function
  /// removes the monitor.
  void set_monitor(std::function<void(const Simulator&)> monitor,
                   int64_t every_steps = 1000);
  /// The step the integrator takes next (RK4: step_s; Dormand-Prince: its
  /// current proposal, 0 before the first step).
  double current_step_s() const {
    return options_.integrator == IntegratorType::kRk4 ? options_.step_s : h_next_;
  }

  /// Watches `value(context)`, a scalar of the context: at each crossing in
  /// `direction`, located within witness_time_tolerance_s like a leaf's
  /// witness function's, `on_crossing(t, context)` is called with the
  /// context at the crossing, which it must not change. Observers do not
  /// end the step: the run goes on from the step's own end, bit for bit
  /// the run without them. For measures that need exact times, such as
  /// when an error enters a band. Add before AdvanceTo.
  void AddWitness(std::string name, WitnessDirection direction,
                  std::function<double(const Context&)> value,
                  std::function<void(double, const Context&)> on_crossing);
  /// Whether a witness function with Action::kStop ended the run, and
  /// which ("witness 'contact' of block 'ground' at t = 1.234 s"). Later
  /// AdvanceTo calls return at once until Initialize starts over.
  bool stopped() const { return stopped_; }
  const std::string& stop_reason() const { return stop_reason_; }
  /// Witness crossings fired so far (each witness of a crossing counts).
  int64_t num_witness_crossings() const { return num_crossings_; }

  /// Integration steps taken (accepted) and rejected so far.
  int64_t num_steps() const { return num_steps_; }
  int64_t num_rejected_steps() const { return num_rejected_; }
  int64_t num_derivative_evaluations() const { return num_derivatives_; }

 private:
  struct Event {
    int leaf;
    const PeriodicEvent* event;
    // Its next firing, offset + k_next * period (kept by AdvanceTo).
    double k_next = 0;
    double next_s = 0;
  };
  struct Witness {
    int leaf = -1;  // -1: an observer added with AddWitness
    const WitnessFunction* function = nullptr;
    std::string name;
    WitnessDirection direction = WitnessDirection::kBoth;
    std::function<double(const Context&)> observe;
    std::function<void(double, const Context&)> on_crossing;
  };
  void EvalDerivatives(double t, const Eigen::VectorXd& x,
                       Eigen::VectorXd* xdot);
  // Witness values at the context now, into *values.
  void EvalWitnesses(std::vector<double>* values);
  bool Crossed(int i, double before, double after) const {
    const bool rising = before < 0 && after >= 0;
    const bool falling = before > 0 && after <= 0;
    switch (witnesses_[i].direction) {
      case WitnessDirection::kRising: return rising;
      case WitnessDirection::kFalling: return falling;
      case WitnessDirection::kBoth: return rising || falling;
    }
    return false;
  }
  // After a step of h from (t0, x0_): when a witness crossed, ends the step
  // just past the first crossing, fires it and returns true.
  bool HandleWitnesses(double t0, double h);
  // The state at t0 + tau from (t0, w_x0_) by one step of the integrator,
  // written into the context.
  void TrialStep(double t0, double tau);
  void FireWitness(int i, double t);
  // Defined in simulator.cc, inlined into the integrators' stages.
  inline void EvalDerivativesAtContext(Eigen::VectorXd* xdot);
  // The index k of the first firing of e after t (beyond its tolerance).
  static double NextIndexOf(const PeriodicEvent& e, double t);
  // Fires the events due at t: with `scheduled`, those whose next_s is t
  // (AdvanceTo's loop); otherwise those with any firing at t.
  void FireEvents(double t, bool scheduled);
  // Steps to t_target. With events_follow, FireEvents runs at t_target
  // next and checks everything there, so the last step checks only the
  // state.
  void IntegrateTo(double t_target, bool events_follow);
  void StepRk4(double h, bool check_outputs);
  template <int N>
  void StepRk4Sized(double h, bool check_outputs);
  bool StepDormandPrince(double h, double* err_norm, bool check_outputs);
  double InitialStep(double t_target);
  // What a finite check covers. Integration changes only the continuous
  // state and events only the discrete state, so each checks what it
  // changed (and the outputs, which can read both).
  enum CheckSet : unsigned {
    kCheckContinuous = 1,
    kCheckDiscrete = 2,
    kCheckOutputs = 4,
    kCheckAll = 7,
  };
  // Throws naming the first non-finite value in `what` (continuous state,
  // then discrete state, then outputs).
  void CheckFinite(unsigned what) const;
  [[noreturn, gnu::cold]] void ThrowNonFinite(unsigned what) const;
  void BeforeStep();
  std::string StateName(int continuous_index) const;
  int LargestErrorIndex() const;
  std::string NonFiniteTrialMessage(double t, double h) const;

  const System& system_;
  std::unique_ptr<Context> context_;
  SimulatorOptions options_;
  bool initialized_ = false;
  // Where the last AdvanceTo (or Initialize) left the context's time.
  double reached_s_ = -std::numeric_limits<double>::infinity();
  std::vector<Event> events_;
  int num_publish_events_ = 0;
  std::vector<const LeafContext*> stateful_;  // leaves with continuous state
  int64_t num_steps_ = 0;
  int64_t num_rejected_ = 0;
  int64_t num_derivatives_ = 0;
  double h_next_ = 0.0;  // Dormand-Prince's proposed next step
  std::function<void(const Simulator&)> monitor_;
  int64_t monitor_every_ = 1000;
  int64_t steps_since_monitor_ = 0;
  int64_t monitored_steps_ = -1;  // num_steps_ when the monitor last looked
  bool fsal_valid_ = false;
  // RK4: the step before ended at a state whose outputs no event checked;
  // the next step's first stage computes them and checks them.
  bool outputs_unchecked_ = false;
  std::vector<Witness> witnesses_;
  std::vector<double> w_prev_, w_now_, w_trial_;
  bool stopped_ = false;
  std::string stop_reason_;
  int64_t num_crossings_ = 0;
  Eigen::VectorXd w_x0_, w_xt_, w_end_;
  Eigen::VectorXd w_k_[7];
  // Scratch, allocated once.
  Eigen::VectorXd x0_, xt_, k1_, k2_, k3_, k4_, k5_, k6_, k7_, xnew_, err_;
  Eigen::VectorXd xd_next_;
};

}  // namespace roterr
