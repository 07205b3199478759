// What a Simulator says when it refuses options or stops a run: the
// checks of SimulatorOptions and the messages that name the state, output
// or stage at fault. Kept apart from simulator.cc, which holds the run
// itself (events, integrators, the finite scan).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

#include "roterr/framework/errors.h"
#include "roterr/framework/flat_system.h"
#include "roterr/framework/parameters.h"
#include "roterr/framework/simulator.h"
#include "roterr/framework/simulator_text.h"

namespace roterr {

std::string FormatTime(double t) {
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%.9g", t);
  return buf;
}

void SimulatorOptions::Validate() const {
  auto bad = [](const char* field, double v, const char* rule) {
    return ParamErrorOf("SimulatorOptions", field, v, rule);
  };
  if (!(std::isfinite(step_s) && step_s > 0))
    throw bad("step_s", step_s, "must be finite and > 0");
  if (!(std::isfinite(rtol) && rtol > 0))
    throw bad("rtol", rtol, "must be finite and > 0");
  if (!(std::isfinite(atol) && atol > 0))
    throw bad("atol", atol, "must be finite and > 0");
  if (!(std::isfinite(initial_step_s) && initial_step_s >= 0))
    throw bad("initial_step_s", initial_step_s, "must be finite and >= 0");
  if (max_steps < 0)
    throw bad("max_steps", static_cast<double>(max_steps), "must be >= 0 (0: no limit)");
  if (!(std::isfinite(witness_time_tolerance_s) && witness_time_tolerance_s > 0))
    throw bad("witness_time_tolerance_s", witness_time_tolerance_s, "must be finite and > 0");
}

Simulator::Simulator(const System& system, std::unique_ptr<Context> context,
                     SimulatorOptions options)
    : system_(system),
      context_(context ? std::move(context) : system.CreateDefaultContext()),
      options_(options) {
  options_.Validate();
  if (&context_->system() != &system)
    throw InputError("Simulator: the context given belongs to system '" +
                     context_->system().PathName() + "', not to '" +
                     system.PathName() + "'");
  for (int i = 0; i < context_->num_leaves(); ++i) {
    const LeafContext& lc = context_->leaf_at(i);
    for (const auto& e : lc.system().periodic_events()) {
      events_.push_back({i, &e});
      if (e.kind == PeriodicEvent::Kind::kPublish) ++num_publish_events_;
    }
    if (lc.num_continuous_states() > 0) stateful_.push_back(&lc);
    for (const WitnessFunction& w : lc.system().witness_functions()) {
      Witness entry;
      entry.leaf = i;
      entry.function = &w;
      entry.name = w.name;
      entry.direction = w.direction;
      witnesses_.push_back(std::move(entry));
    }
  }
  const int n = static_cast<int>(context_->continuous_state().size());
  for (Eigen::VectorXd* v :
       {&x0_, &xt_, &k1_, &k2_, &k3_, &k4_, &k5_, &k6_, &k7_, &xnew_, &err_})
    v->setZero(n);
  xd_next_.setZero(context_->discrete_state().size());
}

Simulator::~Simulator() = default;

std::string Simulator::StateName(int index) const {
  const Context& c = *context_;
  for (int i = 0; i < c.num_leaves(); ++i) {
    const LeafContext& lc = c.leaf_at(i);
    const int start = lc.continuous_state_start();
    if (index < start || index >= start + lc.num_continuous_states()) continue;
    return "continuous state '" + lc.system().continuous_state_names()[index - start] +
           "' (index " + std::to_string(index - start) + ") of block '" +
           c.flat().leaves[i].path + "'";
  }
  return "continuous state " + std::to_string(index);
}

int Simulator::LargestErrorIndex() const {
  int worst = 0;
  double worst_ratio = -1;
  for (int i = 0; i < err_.size(); ++i) {
    const double sc = options_.atol +
                      options_.rtol * std::max(std::abs(x0_[i]), std::abs(xnew_[i]));
    const double ratio = std::abs(err_[i]) / sc;
    if (!(ratio <= worst_ratio)) {  // NaN counts as the largest
      worst = i;
      worst_ratio = std::isnan(ratio) ? std::numeric_limits<double>::infinity() : ratio;
    }
  }
  return worst;
}

std::string Simulator::NonFiniteTrialMessage(double t, double h) const {
  // The first stage whose derivative is not finite names the culprit: the
  // later stages and the solution only inherit its NaN or inf.
  const Eigen::VectorXd* stages[] = {&k1_, &k2_, &k3_, &k4_, &k5_, &k6_, &k7_};
  std::string what = "a non-finite error estimate";
  for (int s = 0; s < 7; ++s) {
    const Eigen::VectorXd& k = *stages[s];
    for (int i = 0; i < k.size(); ++i) {
      if (std::isfinite(k[i])) continue;
      char v[32];
      std::snprintf(v, sizeof(v), "%g", k[i]);
      what = std::string("a time derivative of ") + v + " for " + StateName(i) +
             " (stage " + std::to_string(s + 1) + " of 7)";
      s = 7;
      break;
    }
  }
  return "Simulator: at t = " + FormatTime(t) + " s, every Dormand-Prince trial step down to " +
         FormatTime(h) + " s gives " + what +
         ": the dynamics leave their domain there; the run was stopped";
}

void Simulator::ThrowNonFinite(unsigned what) const {
  const Context& c = *context_;
  const FlatSystem& f = c.flat();
  auto state_error = [&](bool continuous, int index, double value) {
    for (int i = 0; i < c.num_leaves(); ++i) {
      const LeafContext& lc = c.leaf_at(i);
      const int start = continuous ? lc.continuous_state_start()
                                   : lc.discrete_state_start();
      const int n = continuous ? lc.num_continuous_states()
                               : lc.num_discrete_states();
      if (index < start || index >= start + n) continue;
      const auto& names = continuous ? lc.system().continuous_state_names()
                                     : lc.system().discrete_state_names();
      char v[32];
      std::snprintf(v, sizeof(v), "%g", value);
      throw SimulationError(
          "Simulator: at t = " + FormatTime(c.time()) + " s, " +
          (continuous ? "continuous" : "discrete") + " state '" +
          names[index - start] + "' (index " + std::to_string(index - start) +
          ") of block '" + f.leaves[i].path + "' became " + v +
          "; the run was stopped");
    }
  };
  const Eigen::VectorXd& xc = c.continuous_state();
  const bool outputs = (what & kCheckOutputs) != 0;
  if (!xc.allFinite())
    for (int i = 0; i < xc.size(); ++i)
      if (!std::isfinite(xc[i])) state_error(true, i, xc[i]);
  const Eigen::VectorXd& xd = c.discrete_state();
  if (!xd.allFinite())
    for (int i = 0; i < xd.size(); ++i)
      if (!std::isfinite(xd[i])) state_error(false, i, xd[i]);
  for (int g = 0; outputs && g < static_cast<int>(f.outputs.size()); ++g) {
    const auto& o = f.outputs[g];
    const OutputPort& port = f.leaves[o.leaf].system->get_output_port(o.port);
    // The outputs someone reads (they come first in the buffer), and the
    // views of cache entries (checked with the entries).
    const bool cache_view = port.cache_entry() >= 0;
    if (!cache_view && c.output_offset(g) >= c.checked_outputs_size()) continue;
    const double* values = c.output_data(g);
    for (int k = 0; k < port.size(); ++k) {
      const double v = values[k];
      if (std::isfinite(v)) continue;
      char vs[32];
      std::snprintf(vs, sizeof(vs), "%g", v);
      const std::string comp = port.component_names().empty()
                                   ? std::to_string(k)
                                   : port.component_names()[k];
      throw SimulationError("Simulator: at t = " + FormatTime(c.time()) +
                            " s, output '" + f.OutputName(g) +
                            "' component " + comp + " became " + vs +
                            "; the run was stopped");
    }
  }
  // A part of a cache entry that no output views.
  for (int i = 0; outputs && i < c.num_leaves(); ++i) {
    const LeafContext& lc = c.leaf_at(i);
    for (int e = 0; e < lc.system().num_cache_entries(); ++e) {
      const VectorIn values = lc.cache_values(e);
      for (int k = 0; k < values.size(); ++k) {
        if (std::isfinite(values[k])) continue;
        char vs[32];
        std::snprintf(vs, sizeof(vs), "%g", values[k]);
        throw SimulationError("Simulator: at t = " + FormatTime(c.time()) +
                              " s, cache entry " + std::to_string(e) + " of block '" +
                              f.leaves[i].path + "' value " + std::to_string(k) +
                              " became " + vs + "; the run was stopped");
      }
    }
  }
  throw std::logic_error("Simulator: a non-finite value was found but not located");
}

}  // namespace roterr
