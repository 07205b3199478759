#include "roterr/framework/simulator.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <limits>
#include <stdexcept>
#include <string>

#include "roterr/framework/errors.h"
#include "roterr/framework/flat_system.h"
#include "roterr/framework/simulator_text.h"

namespace roterr {
namespace {

// Dormand-Prince 5(4) coefficients (Dormand & Prince 1980; Hairer, Norsett,
// Wanner, Solving ODEs I, table 5.2).
constexpr double kC2 = 1.0 / 5, kC3 = 3.0 / 10, kC4 = 4.0 / 5, kC5 = 8.0 / 9;
constexpr double kA21 = 1.0 / 5;
constexpr double kA31 = 3.0 / 40, kA32 = 9.0 / 40;
constexpr double kA41 = 44.0 / 45, kA42 = -56.0 / 15, kA43 = 32.0 / 9;
constexpr double kA51 = 19372.0 / 6561, kA52 = -25360.0 / 2187,
                 kA53 = 64448.0 / 6561, kA54 = -212.0 / 729;
constexpr double kA61 = 9017.0 / 3168, kA62 = -355.0 / 33,
                 kA63 = 46732.0 / 5247, kA64 = 49.0 / 176,
                 kA65 = -5103.0 / 18656;
constexpr double kA71 = 35.0 / 384, kA73 = 500.0 / 1113, kA74 = 125.0 / 192,
                 kA75 = -2187.0 / 6784, kA76 = 11.0 / 84;
// Error weights: 5th-order minus embedded 4th-order solution.
constexpr double kE1 = 71.0 / 57600, kE3 = -71.0 / 16695, kE4 = 71.0 / 1920,
                 kE5 = -17253.0 / 339200, kE6 = 22.0 / 525, kE7 = -1.0 / 40;

// Times closer than this (relative) are the same event time.
double TimeTolerance(double t) { return 1e-12 * std::max(1.0, std::abs(t)); }

// A value's exponent bits plus one just above the mantissa: a NaN or an
// infinity has all exponent bits set, so the add carries into the sign bit
// exactly for those. ORed over many values, the sign bit says whether any
// is, with integer operations and no branch per value.
constexpr uint64_t kExponent = 0x7ff0000000000000ull;
constexpr uint64_t kExponentOne = 0x0010000000000000ull;
inline uint64_t NonFiniteBit(double v) {
  uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  return (bits & kExponent) + kExponentOne;
}

}  // namespace

namespace {

// An exception from inside a block that is not one of ours (Simbody's,
// the standard library's) gets the time and the block it came through;
// ours already say where they are from.
[[noreturn]] void Relocate(const std::exception& e, const Context& c, int leaf,
                           const char* doing) {
  // Outputs are computed lazily, inside the call of the block that reads
  // them: the failure is in this block or in an output it read.
  throw SimulationError("Simulator: at t = " + FormatTime(c.time()) + " s, " + doing +
                        " of block '" + c.flat().leaves[leaf].path +
                        "' (or of an output it reads) failed: " + e.what() +
                        "; the run was stopped");
}

// Runs f(); a foreign exception from it is relocated to the block.
template <typename F>
void Located(const Context& c, int leaf, const char* doing, F&& f) {
  try {
    f();
  } catch (const InputError&) {
    throw;
  } catch (const SimulationError&) {
    throw;
  } catch (const std::exception& e) {
    Relocate(e, c, leaf, doing);
  }
}

}  // namespace

__attribute__((always_inline)) inline void Simulator::EvalDerivativesAtContext(
    Eigen::VectorXd* xdot) {
  ++num_derivatives_;
  double* out = xdot->data();
  const LeafContext* current = nullptr;
  try {
    for (const LeafContext* lc : stateful_) {
      current = lc;
      lc->system().CalcTimeDerivatives(
          *lc, VectorOut(out + lc->continuous_state_start(),
                         lc->num_continuous_states()));
    }
  } catch (const InputError&) {
    throw;
  } catch (const SimulationError&) {
    throw;
  } catch (const std::exception& e) {
    int leaf = 0;
    for (int i = 0; i < context_->num_leaves(); ++i)
      if (&context_->leaf_at(i) == current) leaf = i;
    Relocate(e, *context_, leaf, "computing the time derivatives");
  }
}

void Simulator::EvalDerivatives(double t, const Eigen::VectorXd& x,
                                Eigen::VectorXd* xdot) {
  context_->SetTimeAndContinuousState(t, x);
  EvalDerivativesAtContext(xdot);
}

double Simulator::NextIndexOf(const PeriodicEvent& e, double t) {
  const double period = e.period_s;
  const double offset = e.offset_s;
  if (t < offset - TimeTolerance(offset)) return 0;
  const double k = std::ceil((t - offset) / period);
  return offset + k * period <= t + TimeTolerance(t) ? k + 1 : k;
}

void Simulator::FireEvents(double t, bool scheduled) {
  bool any_update = false;
  const double tol = TimeTolerance(t);
  auto due = [t, tol, scheduled](const Event& ev) {
    if (scheduled) return std::abs(ev.next_s - t) <= tol;
    const PeriodicEvent& e = *ev.event;
    if (t < e.offset_s - TimeTolerance(e.offset_s)) return false;
    const double k = std::round((t - e.offset_s) / e.period_s);
    return std::abs(e.offset_s + k * e.period_s - t) <= tol;
  };
  for (const Event& ev : events_) {
    if (ev.event->kind != PeriodicEvent::Kind::kDiscreteUpdate) continue;
    if (!due(ev)) continue;
    if (!any_update) {
      xd_next_ = context_->discrete_state();
      any_update = true;
    }
    const LeafContext& lc = context_->leaf_at(ev.leaf);
    Located(*context_, ev.leaf, "the periodic update", [&] {
      ev.event->update(lc, VectorOut(xd_next_.data() + lc.discrete_state_start(),
                                     lc.num_discrete_states()));
    });
  }
  if (any_update) {
    context_->SetDiscreteState(xd_next_);
    fsal_valid_ = false;
  }
  // A publish that changes what outputs read (abstract state of a block
  // with outputs) invalidates the cache: the FSAL derivative is stale then.
  if (num_publish_events_ > 0) {
    const uint64_t epoch_before = context_->epoch();
    for (const Event& ev : events_) {
      if (ev.event->kind != PeriodicEvent::Kind::kPublish) continue;
      if (!due(ev)) continue;
      Located(*context_, ev.leaf, "the periodic publish",
              [&] { ev.event->publish(context_->leaf_at(ev.leaf)); });
    }
    if (context_->epoch() != epoch_before) fsal_valid_ = false;
  }
  // A scheduled firing follows a step that checked the continuous state
  // (AdvanceTo checks it on entry too), and events change only the
  // discrete state.
  if (options_.check_finite)
    CheckFinite(scheduled ? kCheckDiscrete | kCheckOutputs : kCheckAll);
  outputs_unchecked_ = false;
}

void Simulator::Initialize() {
  initialized_ = true;
  stopped_ = false;
  stop_reason_.clear();
  reached_s_ = context_->time();
  monitored_steps_ = -1;
  h_next_ = 0.0;
  fsal_valid_ = false;
  FireEvents(context_->time(), /*scheduled=*/false);
}

void Simulator::AdvanceTo(double t_final) {
  const double t_now = context_->time();
  if (!std::isfinite(t_final) || t_final < t_now)
    throw InputError("Simulator::AdvanceTo: t (" + FormatTime(t_final) +
                     ") must be finite and >= the context's time (" +
                     FormatTime(t_now) + ")");
  // A context set back before where this simulator left it starts a new
  // run: its start-time events fire again (as Initialize() does when
  // called).
  if (!initialized_ || t_now < reached_s_) Initialize();
  if (stopped_) return;  // a witness ended the run; Initialize starts over
  fsal_valid_ = false;  // the user may have changed the context
  // The witnesses' values where the run goes on from (the user may have
  // changed the context too).
  if (!witnesses_.empty()) EvalWitnesses(&w_prev_);
  // So may the state be: checked once here, then after each change.
  if (options_.check_finite) CheckFinite(kCheckContinuous | kCheckDiscrete);
  for (int i = 0; i < context_->num_leaves(); ++i) {
    LeafContext& lc = context_->leaf_at(i);
    lc.system().Reserve(lc, t_final);
  }
  // Each event's next firing time, worked out once here (the context's
  // time may have been set since the last call) and then only for the
  // events that fire.
  for (Event& ev : events_) {
    ev.k_next = NextIndexOf(*ev.event, context_->time());
    ev.next_s = ev.event->offset_s + ev.k_next * ev.event->period_s;
  }
  double t_event = std::numeric_limits<double>::infinity();
  for (const Event& ev : events_) t_event = std::min(t_event, ev.next_s);
  const double t_final_tol = TimeTolerance(t_final);
  while (context_->time() < t_final) {
    const bool event_first = t_event <= t_final + t_final_tol;
    const double t_target = event_first ? t_event : t_final;
    IntegrateTo(t_target, event_first);
    if (stopped_) break;
    if (context_->time() < t_target) continue;  // a witness ended a step early
    if (!event_first) continue;
    FireEvents(t_target, /*scheduled=*/true);
    // A discrete update moves the witnesses by a jump, not a crossing.
    if (!witnesses_.empty()) EvalWitnesses(&w_prev_);
    // The events that fired move on by one period; the next firing is the
    // earliest of them all.
    const double tol = TimeTolerance(t_target);
    t_event = std::numeric_limits<double>::infinity();
    for (Event& ev : events_) {
      if (std::abs(ev.next_s - t_target) <= tol) {
        ev.k_next += 1;
        ev.next_s = ev.event->offset_s + ev.k_next * ev.event->period_s;
      }
      t_event = std::min(t_event, ev.next_s);
    }
  }
  // An event within rounding above t_final fired at its own time (so runs
  // in pieces and in one call fire it alike); the run still ends at the
  // time asked for, never past it, so the same AdvanceTo(t) again is a
  // no-op.
  if (!stopped_ && context_->time() > t_final) context_->SetTime(t_final);
  reached_s_ = context_->time();
}

void Simulator::IntegrateTo(double t_target, bool events_follow) {
  if (context_->continuous_state().size() == 0) {
    context_->SetTime(t_target);
    return;
  }
  if (options_.integrator == IntegratorType::kRk4) {
    while (context_->time() < t_target) {
      const double remaining = t_target - context_->time();
      if (remaining <= TimeTolerance(t_target)) {
        context_->SetTime(t_target);
        break;
      }
      const bool last = remaining <= options_.step_s * (1 + 1e-9);
      BeforeStep();
      const double t0 = context_->time(), h = last ? remaining : options_.step_s;
      StepRk4(h, !(last && events_follow));
      if (!witnesses_.empty() && HandleWitnesses(t0, h)) {
        if (stopped_) return;
        continue;
      }
      // Only when rounding left it off: setting the same time again would
      // throw away the outputs computed at this state (a witness's).
      if (last && context_->time() != t_target) context_->SetTime(t_target);
    }
    return;
  }
  while (context_->time() < t_target) {
    const double t = context_->time();
    const double remaining = t_target - t;
    if (remaining <= TimeTolerance(t_target)) {
      context_->SetTime(t_target);
      break;
    }
    if (h_next_ <= 0) h_next_ = InitialStep(t_target);
    double h = std::min(h_next_, options_.step_s);
    const bool last = h >= remaining * (1 - 1e-9);
    if (last) h = remaining;
    double err = 0;
    BeforeStep();
    if (StepDormandPrince(h, &err, !(last && events_follow))) {
      const double factor =
          err == 0 ? 5.0 : std::clamp(0.9 * std::pow(err, -0.2), 0.2, 5.0);
      // A step shortened to land on an event says nothing about the step
      // the dynamics allow: keep the larger proposal.
      h_next_ = last ? std::max(h_next_, h * factor) : h * factor;
      if (!witnesses_.empty() && HandleWitnesses(t, h)) {
        if (stopped_) return;
        continue;
      }
      // Only when rounding left it off: setting the same time again would
      // throw away the outputs computed at this state (a witness's).
      if (last && context_->time() != t_target) context_->SetTime(t_target);
    } else {
      ++num_rejected_;
      const bool finite_trial = std::isfinite(err);
      // A non-finite trial says nothing about the error's size: shrink hard.
      h_next_ = finite_trial ? h * std::clamp(0.9 * std::pow(err, -0.2), 0.2, 1.0)
                             : h * 0.25;
      const double h_min = 1e-14 * std::max(1.0, std::abs(t));
      if (!(h_next_ > h_min)) {
        if (!finite_trial) throw SimulationError(NonFiniteTrialMessage(t, h));
        throw SimulationError(
            "Simulator: at t = " + FormatTime(t) + " s, the adaptive step fell below " +
            FormatTime(h_min) + " s (last tried " + FormatTime(h) +
            " s): the dynamics are too stiff or not smooth for the tolerances (rtol " +
            FormatTime(options_.rtol) + ", atol " + FormatTime(options_.atol) +
            "); the largest error estimate is in " + StateName(LargestErrorIndex()) +
            "; the run was stopped");
      }
    }
  }
}

void Simulator::set_monitor(std::function<void(const Simulator&)> monitor,
                            int64_t every_steps) {
  if (every_steps < 1)
    throw InputError("Simulator::set_monitor: every_steps (" + std::to_string(every_steps) +
                     ") must be >= 1");
  monitor_ = std::move(monitor);
  monitor_every_ = every_steps;
  steps_since_monitor_ = 0;
  monitored_steps_ = -1;
}

void Simulator::BeforeStep() {
  // Once per accepted state: a Dormand-Prince trial that was rejected left
  // the context where the monitor already saw it.
  if (monitor_ && monitored_steps_ != num_steps_) {
    monitored_steps_ = num_steps_;
    if (++steps_since_monitor_ >= monitor_every_) {
      steps_since_monitor_ = 0;
      monitor_(*this);
    }
  }
  if (options_.max_steps == 0 || num_steps_ + num_rejected_ < options_.max_steps) return;
  throw SimulationError(
      "Simulator: at t = " + FormatTime(context_->time()) + " s, the run reached max_steps (" +
      std::to_string(options_.max_steps) + " steps, " + std::to_string(num_rejected_) +
      " of them rejected) with the step at " +
      FormatTime(current_step_s()) +
      " s" +
      (options_.integrator == IntegratorType::kDormandPrince && err_.size() > 0
           ? "; the largest error estimate is in " + StateName(LargestErrorIndex())
           : std::string()) +
      (options_.integrator == IntegratorType::kRk4
           ? "; the run was stopped (raise max_steps, or make step_s larger)"
           : "; the run was stopped (raise max_steps, or loosen rtol and atol; a step "
             "capped by step_s needs a larger step_s)"));
}

namespace {
// RK4's stage and final combinations over raw arrays, of N values (a
// compile-time size: the loops are unrolled with no run-time remainder; 0
// for the run-time size n). The state never overlaps the stage buffers,
// and saying so (restrict) spares the loops their run-time overlap tests.
template <int N>
void Rk4Stage(double* __restrict x, const double* __restrict x0, double a,
              const double* __restrict k, int n) {
  const int m = N > 0 ? N : n;
  for (int i = 0; i < m; ++i) x[i] = x0[i] + a * k[i];
}
// With kCheck, returns NonFiniteBit ORed over the new state (0 without).
template <int N, bool kCheck>
uint64_t Rk4Final(double* __restrict x, const double* __restrict x0, double h6,
                  const double* __restrict k1, const double* __restrict k2,
                  const double* __restrict k3, const double* __restrict k4, int n) {
  const int m = N > 0 ? N : n;
  uint64_t any = 0;
  for (int i = 0; i < m; ++i) {
    const double xi = x0[i] + h6 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    x[i] = xi;
    if constexpr (kCheck) any |= NonFiniteBit(xi);
  }
  return any;
}
template <int N>
void CopyState(const double* __restrict from, double* __restrict to, int n) {
  const int m = N > 0 ? N : n;
  for (int i = 0; i < m; ++i) to[i] = from[i];
}
}  // namespace

template <int N>
void Simulator::StepRk4Sized(double h, bool check_outputs) {
  const double t = context_->time();
  const int n = static_cast<int>(x0_.size());
  double* x0 = x0_.data();
  const double *k1 = k1_.data(), *k2 = k2_.data(), *k3 = k3_.data(), *k4 = k4_.data();
  CopyState<N>(context_->continuous_state().data(), x0, n);
  EvalDerivativesAtContext(&k1_);
  // The first stage computes the outputs at the state the step before
  // accepted: they are checked here, not the step before's fourth-stage
  // values, which no accepted state has.
  if (outputs_unchecked_) {
    outputs_unchecked_ = false;
    CheckFinite(kCheckOutputs);
  }
  Rk4Stage<N>(context_->SetTimeAndWriteContinuousState(t + 0.5 * h), x0, 0.5 * h, k1, n);
  EvalDerivativesAtContext(&k2_);
  Rk4Stage<N>(context_->SetTimeAndWriteContinuousState(t + 0.5 * h), x0, 0.5 * h, k2, n);
  EvalDerivativesAtContext(&k3_);
  Rk4Stage<N>(context_->SetTimeAndWriteContinuousState(t + h), x0, h, k3, n);
  EvalDerivativesAtContext(&k4_);
  // The new state's finite check is in the loop that writes it: the values
  // are in registers, not read back from memory in a second pass.
  double* x = context_->SetTimeAndWriteContinuousState(t + h);
  ++num_steps_;
  if (!options_.check_finite) {
    Rk4Final<N, false>(x, x0, h / 6.0, k1, k2, k3, k4, n);
    return;
  }
  if ((Rk4Final<N, true>(x, x0, h / 6.0, k1, k2, k3, k4, n) >> 63) != 0)
    ThrowNonFinite(kCheckContinuous);
  // Without events next (which check everything), the next step's first
  // stage checks the outputs at this new state.
  outputs_unchecked_ = check_outputs;
}

void Simulator::StepRk4(double h, bool check_outputs) {
  // Plain loops over raw arrays, stages written straight into the
  // context's state: for the state sizes of block diagrams this is
  // measurably cheaper than Eigen's dynamic-size expressions and copies.
  // States of up to 16 values get loops of their exact size.
  switch (x0_.size()) {
#define ROTERR_RK4_CASE(N)            \
  case N:                             \
    StepRk4Sized<N>(h, check_outputs); \
    return;
    ROTERR_RK4_CASE(1) ROTERR_RK4_CASE(2) ROTERR_RK4_CASE(3) ROTERR_RK4_CASE(4)
    ROTERR_RK4_CASE(5) ROTERR_RK4_CASE(6) ROTERR_RK4_CASE(7) ROTERR_RK4_CASE(8)
    ROTERR_RK4_CASE(9) ROTERR_RK4_CASE(10) ROTERR_RK4_CASE(11) ROTERR_RK4_CASE(12)
    ROTERR_RK4_CASE(13) ROTERR_RK4_CASE(14) ROTERR_RK4_CASE(15) ROTERR_RK4_CASE(16)
#undef ROTERR_RK4_CASE
    default:
      StepRk4Sized<0>(h, check_outputs);
  }
}

double Simulator::InitialStep(double t_target) {
  if (options_.initial_step_s > 0) return options_.initial_step_s;
  // Hairer, Norsett & Wanner's starting-step heuristic.
  const double t = context_->time();
  x0_ = context_->continuous_state();
  EvalDerivativesAtContext(&k1_);
  auto scaled_norm = [&](const Eigen::VectorXd& v) {
    double s = 0;
    for (int i = 0; i < v.size(); ++i) {
      const double sc = options_.atol + options_.rtol * std::abs(x0_[i]);
      s += (v[i] / sc) * (v[i] / sc);
    }
    return std::sqrt(s / std::max<Eigen::Index>(1, v.size()));
  };
  const double d0 = scaled_norm(x0_);
  const double d1 = scaled_norm(k1_);
  double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
  h0 = std::min(h0, t_target - t);
  xt_ = x0_ + h0 * k1_;
  EvalDerivatives(t + h0, xt_, &k2_);
  err_ = k2_ - k1_;
  const double d2 = scaled_norm(err_) / h0;
  const double dmax = std::max(d1, d2);
  const double h1 =
      dmax <= 1e-15 ? std::max(1e-6, h0 * 1e-3) : std::pow(0.01 / dmax, 0.2);
  context_->SetTimeAndContinuousState(t, x0_);
  return std::min({100 * h0, h1, options_.step_s});
}

bool Simulator::StepDormandPrince(double h, double* err_norm, bool check_outputs) {
  const double t = context_->time();
  x0_ = context_->continuous_state();
  if (fsal_valid_) {
    k1_ = k7_;
  } else {
    EvalDerivativesAtContext(&k1_);
  }
  xt_ = x0_ + h * (kA21 * k1_);
  EvalDerivatives(t + kC2 * h, xt_, &k2_);
  xt_ = x0_ + h * (kA31 * k1_ + kA32 * k2_);
  EvalDerivatives(t + kC3 * h, xt_, &k3_);
  xt_ = x0_ + h * (kA41 * k1_ + kA42 * k2_ + kA43 * k3_);
  EvalDerivatives(t + kC4 * h, xt_, &k4_);
  xt_ = x0_ + h * (kA51 * k1_ + kA52 * k2_ + kA53 * k3_ + kA54 * k4_);
  EvalDerivatives(t + kC5 * h, xt_, &k5_);
  xt_ = x0_ + h * (kA61 * k1_ + kA62 * k2_ + kA63 * k3_ + kA64 * k4_ +
                   kA65 * k5_);
  EvalDerivatives(t + h, xt_, &k6_);
  xnew_ = x0_ + h * (kA71 * k1_ + kA73 * k3_ + kA74 * k4_ + kA75 * k5_ +
                     kA76 * k6_);
  EvalDerivatives(t + h, xnew_, &k7_);
  err_ = h * (kE1 * k1_ + kE3 * k3_ + kE4 * k4_ + kE5 * k5_ + kE6 * k6_ +
              kE7 * k7_);
  double s = 0;
  for (int i = 0; i < err_.size(); ++i) {
    const double sc = options_.atol +
                      options_.rtol * std::max(std::abs(x0_[i]), std::abs(xnew_[i]));
    s += (err_[i] / sc) * (err_[i] / sc);
  }
  const double err = std::sqrt(s / static_cast<double>(err_.size()));
  *err_norm = err;
  if (!std::isfinite(err) || err > 1.0) {
    // A trial that leaves the dynamics' domain (NaN or inf in a stage or in
    // the error estimate) is rejected like any other; IntegrateTo shrinks
    // the step and reports only once it reaches the minimum step.
    context_->SetTimeAndContinuousState(t, x0_);
    fsal_valid_ = false;
    return false;
  }
  // The context already sits at (t + h, xnew) from the k7 evaluation.
  fsal_valid_ = true;
  ++num_steps_;
  if (options_.check_finite)
    CheckFinite(check_outputs ? kCheckContinuous | kCheckOutputs : kCheckContinuous);
  return true;
}

namespace {
// target_clones dispatches through an ifunc, which the sanitizer runtimes
// cannot serve before they start (ThreadSanitizer crashes at load):
// sanitized builds keep the default code only.
#if defined(__SANITIZE_THREAD__) || defined(__SANITIZE_ADDRESS__)
#define ROTERR_NO_SIMD_CLONES 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer) || __has_feature(address_sanitizer) || \
    __has_feature(memory_sanitizer)
#define ROTERR_NO_SIMD_CLONES 1
#endif
#endif
#ifdef ROTERR_NO_SIMD_CLONES
#define ROTERR_SIMD_CLONES
#else
#define ROTERR_SIMD_CLONES __attribute__((target_clones("avx2", "default")))
#endif
// NonFiniteBit ORed over v[0..n); the compiler turns the loop into SIMD
// code, 4 values per instruction in the AVX2 clone that CPUs with AVX2 run.
ROTERR_SIMD_CLONES
uint64_t NonFiniteSignBits(const double* v, size_t n) {
  uint64_t any = 0;
  if (n < 4) {
    for (size_t i = 0; i < n; ++i) {
      uint64_t bits;
      std::memcpy(&bits, v + i, sizeof bits);
      any |= (bits & kExponent) + kExponentOne;
    }
    return any;
  }
  // Blocks of four (one AVX2 instruction each, two SSE2 ones); the last
  // block ends at n and may overlap the one before, which OR allows.
  // Two blocks per iteration into two accumulators, so the loop's own
  // count and branch are paid once per eight values.
  using Block = uint64_t __attribute__((vector_size(32)));
  Block acc = {0, 0, 0, 0}, acc2 = {0, 0, 0, 0};
  auto add = [&](Block* a, size_t i) {
    Block bits;
    std::memcpy(&bits, v + i, sizeof bits);
    *a |= (bits & kExponent) + kExponentOne;
  };
  size_t i = 0;
  for (; i + 8 < n; i += 8) {
    add(&acc, i);
    add(&acc2, i + 4);
  }
  if (i + 4 < n) add(&acc2, i);
  add(&acc, n - 4);
  acc |= acc2;
  return acc[0] | acc[1] | acc[2] | acc[3];
}
bool AnyNonFinite(const double* v, size_t n) { return (NonFiniteSignBits(v, n) >> 63) != 0; }
}  // namespace

void Simulator::CheckFinite(unsigned what) const {
  // One branch-free pass over each buffer; the message is built elsewhere.
  const Context& c = *context_;
  const Eigen::VectorXd& xc = c.continuous_state();
  const Eigen::VectorXd& xd = c.discrete_state();
  const bool bad =
      ((what & kCheckContinuous) && AnyNonFinite(xc.data(), static_cast<size_t>(xc.size()))) ||
      ((what & kCheckDiscrete) && AnyNonFinite(xd.data(), static_cast<size_t>(xd.size()))) ||
      ((what & kCheckOutputs) &&
       AnyNonFinite(c.output_buffer().data(), static_cast<size_t>(c.checked_outputs_size())));
  if (bad) ThrowNonFinite(what);
}


// ------------------------------------------------------------- witnesses

void Simulator::AddWitness(std::string name, WitnessDirection direction,
                           std::function<double(const Context&)> value,
                           std::function<void(double, const Context&)> on_crossing) {
  if (!value || !on_crossing)
    throw InputError("Simulator::AddWitness '" + name + "': value and on_crossing must be set");
  Witness w;
  w.name = std::move(name);
  w.direction = direction;
  w.observe = std::move(value);
  w.on_crossing = std::move(on_crossing);
  witnesses_.push_back(std::move(w));
}

void Simulator::EvalWitnesses(std::vector<double>* values) {
  values->resize(witnesses_.size());
  for (size_t i = 0; i < witnesses_.size(); ++i) {
    const Witness& w = witnesses_[i];
    if (w.leaf < 0) {
      (*values)[i] = w.observe(*context_);
    } else {
      double v = 0;
      Located(*context_, w.leaf, "evaluating a witness function",
              [&] { v = w.function->value(context_->leaf_at(w.leaf)); });
      (*values)[i] = v;
    }
  }
}

void Simulator::TrialStep(double t0, double tau) {
  for (Eigen::VectorXd& k : w_k_) k.resize(w_x0_.size());
  auto f = [&](double t, const Eigen::VectorXd& x, Eigen::VectorXd* k) {
    EvalDerivatives(t, x, k);
  };
  Eigen::VectorXd* k = w_k_;
  f(t0, w_x0_, &k[0]);
  if (options_.integrator == IntegratorType::kRk4) {
    w_xt_ = w_x0_ + (0.5 * tau) * k[0];
    f(t0 + 0.5 * tau, w_xt_, &k[1]);
    w_xt_ = w_x0_ + (0.5 * tau) * k[1];
    f(t0 + 0.5 * tau, w_xt_, &k[2]);
    w_xt_ = w_x0_ + tau * k[2];
    f(t0 + tau, w_xt_, &k[3]);
    w_xt_ = w_x0_ + (tau / 6.0) * (k[0] + 2.0 * k[1] + 2.0 * k[2] + k[3]);
  } else {
    w_xt_ = w_x0_ + tau * (kA21 * k[0]);
    f(t0 + kC2 * tau, w_xt_, &k[1]);
    w_xt_ = w_x0_ + tau * (kA31 * k[0] + kA32 * k[1]);
    f(t0 + kC3 * tau, w_xt_, &k[2]);
    w_xt_ = w_x0_ + tau * (kA41 * k[0] + kA42 * k[1] + kA43 * k[2]);
    f(t0 + kC4 * tau, w_xt_, &k[3]);
    w_xt_ = w_x0_ + tau * (kA51 * k[0] + kA52 * k[1] + kA53 * k[2] + kA54 * k[3]);
    f(t0 + kC5 * tau, w_xt_, &k[4]);
    w_xt_ = w_x0_ + tau * (kA61 * k[0] + kA62 * k[1] + kA63 * k[2] + kA64 * k[3] +
                           kA65 * k[4]);
    f(t0 + tau, w_xt_, &k[5]);
    w_xt_ = w_x0_ + tau * (kA71 * k[0] + kA73 * k[2] + kA74 * k[3] + kA75 * k[4] +
                           kA76 * k[5]);
  }
  context_->SetTimeAndContinuousState(t0 + tau, w_xt_);
}

bool Simulator::HandleWitnesses(double t0, double h) {
  EvalWitnesses(&w_now_);
  bool any_leaf = false, any_observer = false;
  for (size_t i = 0; i < witnesses_.size(); ++i) {
    if (!Crossed(static_cast<int>(i), w_prev_[i], w_now_[i])) continue;
    (witnesses_[i].leaf >= 0 ? any_leaf : any_observer) = true;
  }
  if (!any_leaf && !any_observer) {
    w_prev_.swap(w_now_);
    return false;
  }
  w_x0_ = x0_;
  w_end_ = context_->continuous_state();
  const double tol = options_.witness_time_tolerance_s;
  // The first crossing among `which` witnesses in (0, hi], bisected from
  // the step's start; returns its time offset (the context is left there).
  auto first_crossing = [&](auto&& which, double hi) {
    double lo = 0.0;
    bool at_hi = false;
    while (hi - lo > tol) {
      const double mid = 0.5 * (lo + hi);
      if (!(mid > lo && mid < hi)) break;  // no double between: as close as time allows
      TrialStep(t0, mid);
      EvalWitnesses(&w_trial_);
      bool crossed = false;
      for (size_t i = 0; i < witnesses_.size(); ++i)
        crossed = crossed ||
                  (which(static_cast<int>(i)) && Crossed(static_cast<int>(i), w_prev_[i], w_trial_[i]));
      if (crossed) {
        hi = mid;
        at_hi = true;
      } else {
        lo = mid;
        at_hi = false;
      }
    }
    if (!at_hi) TrialStep(t0, hi);
    return hi;
  };
  // A leaf's witness ends the step at its first crossing; observers only
  // watch, so without one the step stands as the integrator took it.
  double t_end = h;
  if (any_leaf) {
    t_end = first_crossing([&](int i) { return witnesses_[i].leaf >= 0; }, h);
    EvalWitnesses(&w_now_);  // every witness's value at the leaf's crossing
  }
  if (any_observer) {
    // Each observer that crossed by t_end, at its own crossing, in time order.
    std::vector<std::pair<double, int>> times;
    const std::vector<double> at_end = w_now_;
    for (size_t i = 0; i < witnesses_.size(); ++i) {
      if (witnesses_[i].leaf >= 0 || !Crossed(static_cast<int>(i), w_prev_[i], at_end[i]))
        continue;
      const int k = static_cast<int>(i);
      times.push_back({first_crossing([k](int j) { return j == k; }, t_end), k});
    }
    std::sort(times.begin(), times.end());
    for (const auto& [tau, i] : times) {
      TrialStep(t0, tau);
      ++num_crossings_;
      witnesses_[i].on_crossing(t0 + tau, *context_);
    }
    w_now_ = at_end;
  }
  if (!any_leaf) {
    // Back to the step's own end, bit for bit (its FSAL derivative and
    // checks still hold).
    context_->SetTimeAndContinuousState(t0 + h, w_end_);
    w_prev_.swap(w_now_);
    return false;
  }
  TrialStep(t0, t_end);
  const double t_cross = t0 + t_end;
  fsal_valid_ = false;
  if (options_.check_finite) CheckFinite(kCheckContinuous | kCheckOutputs);
  // Fire the leaves' witnesses that crossed there, in block order.
  for (size_t i = 0; i < witnesses_.size(); ++i)
    if (witnesses_[i].leaf >= 0 && Crossed(static_cast<int>(i), w_prev_[i], w_now_[i]))
      FireWitness(static_cast<int>(i), t_cross);
  if (options_.check_finite) CheckFinite(kCheckAll);
  outputs_unchecked_ = false;
  fsal_valid_ = false;
  EvalWitnesses(&w_prev_);
  return true;
}

void Simulator::FireWitness(int i, double t) {
  ++num_crossings_;
  const Witness& w = witnesses_[i];
  if (w.leaf < 0) {
    w.on_crossing(t, *context_);
    return;
  }
  LeafContext& lc = context_->leaf_at(w.leaf);
  const char* what = "a witness function's action";
  auto stop = [&] {
    if (!stopped_)
      stop_reason_ = "witness '" + w.name + "' of block '" +
                     context_->flat().leaves[w.leaf].path + "' at t = " + FormatTime(t) + " s";
    stopped_ = true;
  };
  switch (w.function->action) {
    case WitnessFunction::Action::kStop:
      stop();
      return;
    case WitnessFunction::Action::kPublish:
      Located(*context_, w.leaf, what, [&] { w.function->publish(lc); });
      return;
    case WitnessFunction::Action::kDiscreteUpdate: {
      xd_next_ = context_->discrete_state();
      Located(*context_, w.leaf, what, [&] {
        w.function->discrete_update(
            lc, VectorOut(xd_next_.data() + lc.discrete_state_start(), lc.num_discrete_states()));
      });
      context_->SetDiscreteState(xd_next_);
      return;
    }
    case WitnessFunction::Action::kUnrestrictedUpdate: {
      bool ends = false;
      Located(*context_, w.leaf, what,
              [&] { ends = w.function->unrestricted_update(*context_, lc); });
      if (ends) stop();
      return;
    }
  }
}

}  // namespace roterr
