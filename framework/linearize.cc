#include "roterr/framework/linearize.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <memory>
#include <cstdio>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "roterr/framework/errors.h"
#include "roterr/framework/leaf_system.h"
#include "roterr/framework/parameters.h"
#include "roterr/framework/primitives/zero_order_hold.h"
#include "roterr/framework/simulator_text.h"

namespace roterr {
namespace {

// Exp of a rotation vector as a unit quaternion.
Eigen::Quaterniond QuatExp(const Eigen::Vector3d& v) {
  const double angle = v.norm();
  if (angle < 1e-12) return Eigen::Quaterniond(1.0, v.x() / 2, v.y() / 2, v.z() / 2).normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, v / angle));
}

// The rotation vector of a unit quaternion (the short way round).
Eigen::Vector3d QuatLog(Eigen::Quaterniond q) {
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1;
  const double s = q.vec().norm();
  if (s < 1e-12) return 2.0 * q.vec();
  return 2.0 * std::atan2(s, q.w()) * q.vec() / s;
}

Eigen::Matrix3d Hat(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// The inverse of the right Jacobian of SO(3) at v: d(v)/dt = JrInv(v) w
// for R = R0 Exp(v) turning at body rate w.
Eigen::Matrix3d RightJacobianInverse(const Eigen::Vector3d& v) {
  const double a = v.norm();
  const Eigen::Matrix3d V = Hat(v);
  if (a < 1e-6) return Eigen::Matrix3d::Identity() + 0.5 * V + V * V / 12.0;
  const double c = 1.0 / (a * a) - (1.0 + std::cos(a)) / (2.0 * a * std::sin(a));
  return Eigen::Matrix3d::Identity() + 0.5 * V + c * V * V;
}

Eigen::Vector3d RotationLog(const Eigen::Matrix3d& R) {
  return QuatLog(Eigen::Quaterniond(R));
}

std::string Num(double v) { return FormatParamValue(v); }
std::string Short(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

// One stretch of the state: `size` entries from `start` of the context's
// continuous (or discrete) state, plain or a quaternion (4 entries, 3
// coordinates).
struct Segment {
  bool discrete = false;
  bool quaternion = false;
  int start = 0;
  int coord = 0;  // first coordinate
};

class Linearizer {
 public:
  Linearizer(const System& system, const Context& context,
             const std::vector<const InputPort*>& inputs,
             const std::vector<const OutputPort*>& outputs, const LinearizeOptions& options)
      : system_(system), context_(&context), inputs_(inputs), outputs_(outputs),
        options_(options) {}

  LinearModel Run();

 private:
  void Layout();
  void CheckPorts();
  // The state coordinates' rates (continuous) or changes over a period
  // (sampled), and the outputs, at coordinates xi and input offsets mu.
  void Evaluate(const Eigen::VectorXd& xi, const Eigen::VectorXd& mu, Eigen::VectorXd* f,
                Eigen::VectorXd* y);
  void SetOperatingState(Context* c, const Eigen::VectorXd& xi) const;
  void PassHolds(Context* c) const;
  Eigen::VectorXd StateCoordsOf(const Context& c) const;  // sampled: after the period
  Eigen::VectorXd Rates(Context* c, const Eigen::VectorXd& xi) const;
  Eigen::VectorXd Outputs(const Context& c) const;
  void FixInputs(Context* c, const Eigen::VectorXd& mu) const;

  const System& system_;
  // The operating point: the caller's context, or for the sampled loop a
  // copy of it after the events due at its time (op_).
  const Context* context_;
  std::unique_ptr<Context> op_;
  const std::vector<const InputPort*>& inputs_;
  const std::vector<const OutputPort*>& outputs_;
  LinearizeOptions options_;

  bool sampled_ = false;
  double period_s_ = 0.0;
  std::vector<Segment> segments_;
  std::vector<std::string> state_names_, input_names_, output_names_;
  std::vector<int> input_offset_, output_offset_;
  int nx_ = 0, nu_ = 0, ny_ = 0;
  std::vector<Eigen::VectorXd> u0_;          // operating input values
  std::vector<Eigen::Matrix3d> y0_rotation_;  // operating values of rotation outputs
  std::vector<int> holds_;                    // leaves that are ZeroOrderHolds
  std::unique_ptr<Context> work_;
};

void Linearizer::CheckPorts() {
  for (const InputPort* port : inputs_) {
    if (port == nullptr) throw InputError("Linearize: an input port is null");
    bool own = false;
    for (int i = 0; i < system_.num_input_ports(); ++i)
      own = own || &system_.get_input_port(i) == port;
    if (!own)
      throw InputError("Linearize: input port '" + port->FullName() + "' is not an input of '" +
                       (system_.name().empty() ? system_.type_name() : system_.name()) +
                       "' itself (inputs: the system's own ports, fixed in the context)");
    if (port->type() == PortType::kAbstract)
      throw InputError("Linearize: input port '" + port->FullName() +
                       "' is abstract: only numeric inputs have a linearization");
    u0_.push_back(context_->InputValue(*port));  // throws naming the port if it has none
  }
  for (const OutputPort* port : outputs_) {
    if (port == nullptr) throw InputError("Linearize: an output port is null");
    if (port->type() == PortType::kAbstract)
      throw InputError("Linearize: output port '" + port->FullName() +
                       "' is abstract: only numeric outputs have a linearization");
    context_->OutputIndex(*port);  // throws naming the port if it is not below the system
  }
}

void Linearizer::Layout() {
  const Context& c = *context_;
  // The discrete part: which periods, and whether every discrete leaf is a
  // hold (for passthrough).
  double longest = 0.0;
  for (int i = 0; i < c.num_leaves(); ++i) {
    const LeafSystem& leaf = c.leaf_at(i).system();
    const bool hold = dynamic_cast<const ZeroOrderHold*>(&leaf) != nullptr;
    if (hold) holds_.push_back(i);
    if (leaf.num_discrete_states() == 0) continue;
    if (options_.holds == HoldsMode::kPassthrough && !hold)
      throw InputError("Linearize with the holds as wires (passthrough): block '" +
                       c.flat().leaves[i].path + "' (" + leaf.type_name() +
                       ") has discrete state and is not a zero-order hold; linearize the "
                       "sampled loop instead");
    for (const PeriodicEvent& e : leaf.periodic_events())
      if (e.kind == PeriodicEvent::Kind::kDiscreteUpdate) longest = std::max(longest, e.period_s);
  }
  sampled_ = options_.holds == HoldsMode::kSampled && c.discrete_state().size() > 0;
  if (sampled_) {
    if (longest <= 0)
      throw InputError("Linearize: the system has discrete state but no periodic update");
    for (int i = 0; i < c.num_leaves(); ++i)
      for (const PeriodicEvent& e : c.leaf_at(i).system().periodic_events()) {
        if (e.kind != PeriodicEvent::Kind::kDiscreteUpdate) continue;
        const double ratio = longest / e.period_s;
        if (std::abs(ratio - std::round(ratio)) > 1e-9 * ratio)
          throw InputError("Linearize: block '" + c.flat().leaves[i].path + "' updates every " +
                           Num(e.period_s) + " s, which does not divide the longest period (" +
                           Num(longest) +
                           " s): the sampled loop needs one common period");
      }
    period_s_ = longest;
  }
  // State coordinates, leaf by leaf: continuous, then (sampled) discrete.
  int coord = 0;
  for (int i = 0; i < c.num_leaves(); ++i) {
    const LeafContext& lc = c.leaf_at(i);
    const LeafSystem& leaf = lc.system();
    // A leaf linearized on its own names its states without a prefix.
    const std::string path = &leaf == &system_ ? "" : c.flat().leaves[i].path;
    const std::string prefix = path.empty() ? "" : path + ".";
    const auto& names = leaf.continuous_state_names();
    const auto& quats = leaf.quaternion_state_offsets();
    auto name_of = [&](int k) {
      return prefix + (k < static_cast<int>(names.size()) ? names[k] : "x" + std::to_string(k));
    };
    for (int k = 0; k < leaf.num_continuous_states();) {
      Segment s;
      s.start = lc.continuous_state_start() + k;
      s.coord = coord;
      if (std::find(quats.begin(), quats.end(), k) != quats.end()) {
        s.quaternion = true;
        std::string base = name_of(k);
        const auto dot = base.rfind('.');
        if (dot != std::string::npos && dot + 1 > prefix.size()) base = base.substr(0, dot);
        for (const char* axis : {"dtheta_x", "dtheta_y", "dtheta_z"})
          state_names_.push_back(base + "." + axis);
        coord += 3;
        k += 4;
      } else {
        state_names_.push_back(name_of(k));
        coord += 1;
        k += 1;
      }
      segments_.push_back(s);
    }
  }
  if (sampled_) {
    for (int i = 0; i < c.num_leaves(); ++i) {
      const LeafContext& lc = c.leaf_at(i);
      const auto& names = lc.system().discrete_state_names();
      for (int k = 0; k < lc.num_discrete_states(); ++k) {
        Segment s;
        s.discrete = true;
        s.start = lc.discrete_state_start() + k;
        s.coord = coord++;
        segments_.push_back(s);
        const bool own = &lc.system() == &system_;
        state_names_.push_back((own ? "" : c.flat().leaves[i].path + ".") +
                               (k < static_cast<int>(names.size()) ? names[k]
                                                                   : "xd" + std::to_string(k)));
      }
    }
  }
  nx_ = coord;
  for (size_t j = 0; j < inputs_.size(); ++j) {
    const InputPort& port = *inputs_[j];
    input_offset_.push_back(nu_);
    if (port.type() == PortType::kRotation) {
      for (const char* a : {"dtheta_x", "dtheta_y", "dtheta_z"})
        input_names_.push_back(port.name() + "." + a);
      nu_ += 3;
    } else {
      const auto& comps = port.component_names();
      for (int k = 0; k < port.size(); ++k)
        input_names_.push_back(port.name() + "." +
                               (k < static_cast<int>(comps.size()) ? comps[k] : std::to_string(k)));
      nu_ += port.size();
    }
  }
  for (const OutputPort* port : outputs_) {
    output_offset_.push_back(ny_);
    const std::string base = &port->system() == &system_ ? port->name() : port->FullName();
    if (port->type() == PortType::kRotation) {
      for (const char* a : {"dtheta_x", "dtheta_y", "dtheta_z"})
        output_names_.push_back(base + "." + a);
      ny_ += 3;
      y0_rotation_.push_back(
          Eigen::Map<const Eigen::Matrix3d>(context_->EvalOutput(*port)));
    } else {
      const auto& comps = port->component_names();
      for (int k = 0; k < port->size(); ++k)
        output_names_.push_back(base + "." +
                                (k < static_cast<int>(comps.size()) ? comps[k] : std::to_string(k)));
      ny_ += port->size();
      y0_rotation_.push_back(Eigen::Matrix3d::Identity());
    }
  }
}

void Linearizer::SetOperatingState(Context* c, const Eigen::VectorXd& xi) const {
  Eigen::VectorXd xc = context_->continuous_state();
  Eigen::VectorXd xd = context_->discrete_state();
  for (const Segment& s : segments_) {
    if (s.discrete) {
      xd[s.start] += xi[s.coord];
    } else if (s.quaternion) {
      const Eigen::Quaterniond q0(xc[s.start], xc[s.start + 1], xc[s.start + 2], xc[s.start + 3]);
      const Eigen::Quaterniond q = q0 * QuatExp(xi.segment<3>(s.coord));
      xc[s.start] = q.w();
      xc[s.start + 1] = q.x();
      xc[s.start + 2] = q.y();
      xc[s.start + 3] = q.z();
    } else {
      xc[s.start] += xi[s.coord];
    }
  }
  c->SetTime(context_->time());
  c->SetContinuousState(xc);
  c->SetDiscreteState(xd);
}

void Linearizer::FixInputs(Context* c, const Eigen::VectorXd& mu) const {
  for (size_t j = 0; j < inputs_.size(); ++j) {
    const InputPort& port = *inputs_[j];
    Eigen::VectorXd u = u0_[j];
    if (port.type() == PortType::kRotation) {
      const Eigen::Matrix3d R0 = Eigen::Map<const Eigen::Matrix3d>(u0_[j].data());
      const Eigen::Matrix3d R =
          R0 * QuatExp(mu.segment<3>(input_offset_[j])).toRotationMatrix();
      u = Eigen::Map<const Eigen::VectorXd>(R.data(), 9);
    } else {
      u += mu.segment(input_offset_[j], port.size());
    }
    c->FixInput(port, u);
  }
}

// Sets each hold's value to its input until nothing changes: a chain of n
// holds settles in n passes; one pass more finds a loop through holds alone.
void Linearizer::PassHolds(Context* c) const {
  if (holds_.empty()) return;
  for (size_t pass = 0; pass <= holds_.size() + 1; ++pass) {
    Eigen::VectorXd xd = c->discrete_state();
    bool changed = false;
    for (int i : holds_) {
      const LeafContext& lc = c->leaf_at(i);
      const double* u = lc.EvalInput(0);
      for (int k = 0; k < lc.num_discrete_states(); ++k) {
        double& v = xd[lc.discrete_state_start() + k];
        if (v != u[k]) changed = true;
        v = u[k];
      }
    }
    if (!changed) return;
    c->SetDiscreteState(xd);
  }
  throw InputError("Linearize with the holds as wires: the holds form a loop through holds "
                   "alone (an algebraic loop once they are wires)");
}

Eigen::VectorXd Linearizer::Rates(Context* c, const Eigen::VectorXd& xi) const {
  Eigen::VectorXd xdot = Eigen::VectorXd::Zero(c->continuous_state().size());
  for (int i = 0; i < c->num_leaves(); ++i) {
    const LeafContext& lc = c->leaf_at(i);
    if (lc.num_continuous_states() == 0) continue;
    lc.system().CalcTimeDerivatives(
        lc, VectorOut(xdot.data() + lc.continuous_state_start(), lc.num_continuous_states()));
  }
  Eigen::VectorXd f(nx_);
  const Eigen::VectorXd& x = c->continuous_state();
  for (const Segment& s : segments_) {
    if (s.quaternion) {
      const Eigen::Quaterniond q(x[s.start], x[s.start + 1], x[s.start + 2], x[s.start + 3]);
      const Eigen::Quaterniond qdot(xdot[s.start], xdot[s.start + 1], xdot[s.start + 2],
                                    xdot[s.start + 3]);
      // q_dot = q (0, w) / 2: w = 2 Im(q^-1 q_dot).
      const Eigen::Vector3d w_B = 2.0 * (q.conjugate() * qdot).vec() / q.squaredNorm();
      f.segment<3>(s.coord) = RightJacobianInverse(xi.segment<3>(s.coord)) * w_B;
    } else {
      f[s.coord] = xdot[s.start];
    }
  }
  return f;
}

Eigen::VectorXd Linearizer::StateCoordsOf(const Context& c) const {
  Eigen::VectorXd xi(nx_);
  const Eigen::VectorXd& xc0 = context_->continuous_state();
  const Eigen::VectorXd& xd0 = context_->discrete_state();
  for (const Segment& s : segments_) {
    if (s.discrete) {
      xi[s.coord] = c.discrete_state()[s.start] - xd0[s.start];
    } else if (s.quaternion) {
      const Eigen::VectorXd& x = c.continuous_state();
      const Eigen::Quaterniond q0(xc0[s.start], xc0[s.start + 1], xc0[s.start + 2],
                                  xc0[s.start + 3]);
      const Eigen::Quaterniond q(x[s.start], x[s.start + 1], x[s.start + 2], x[s.start + 3]);
      xi.segment<3>(s.coord) = QuatLog(q0.conjugate() * q);
    } else {
      xi[s.coord] = c.continuous_state()[s.start] - xc0[s.start];
    }
  }
  return xi;
}

Eigen::VectorXd Linearizer::Outputs(const Context& c) const {
  Eigen::VectorXd y(ny_);
  for (size_t j = 0; j < outputs_.size(); ++j) {
    const OutputPort& port = *outputs_[j];
    const double* v = c.EvalOutput(port);
    if (port.type() == PortType::kRotation) {
      const Eigen::Matrix3d R = Eigen::Map<const Eigen::Matrix3d>(v);
      y.segment<3>(output_offset_[j]) = RotationLog(y0_rotation_[j].transpose() * R);
    } else {
      y.segment(output_offset_[j], port.size()) = Eigen::Map<const Eigen::VectorXd>(v, port.size());
    }
  }
  return y;
}

void Linearizer::Evaluate(const Eigen::VectorXd& xi, const Eigen::VectorXd& mu,
                          Eigen::VectorXd* f, Eigen::VectorXd* y) {
  Context* c = work_.get();
  FixInputs(c, mu);
  SetOperatingState(c, xi);
  if (options_.holds == HoldsMode::kPassthrough) PassHolds(c);
  *y = Outputs(*c);
  if (!sampled_) {
    *f = Rates(c, xi);
    return;
  }
  // The sampled loop: from just after the samples at t0 to just after those
  // at t0 + T. Initialize fires the events due at t0 (from the operating
  // state); the perturbed state is then put back, and the run goes on.
  SimulatorOptions so = options_.simulator;
  so.step_s = std::min(so.step_s, period_s_ / 10.0);
  so.max_steps = 0;
  Simulator sim(system_, c->Clone(), so);
  sim.Initialize();
  sim.context().SetContinuousState(c->continuous_state());
  sim.context().SetDiscreteState(c->discrete_state());
  sim.AdvanceTo(context_->time() + period_s_);
  *f = (StateCoordsOf(sim.context()) - xi) / period_s_;
  // A discrete model's A maps x[k] to x[k+1]: f/T + identity is added by
  // the caller from these rates.
}

LinearModel Linearizer::Run() {
  CheckPorts();
  Layout();
  if (sampled_) {
    // Just after the samples at t0: the events due then fire first.
    Simulator sim(system_, context_->Clone(), options_.simulator);
    sim.Initialize();
    op_ = sim.context().Clone();
    context_ = op_.get();
  }
  work_ = context_->Clone();

  LinearModel m;
  m.period_s = sampled_ ? period_s_ : 0.0;
  m.time_s = context_->time();
  m.state_names = state_names_;
  m.input_names = input_names_;
  m.output_names = output_names_;
  const Eigen::VectorXd xi0 = Eigen::VectorXd::Zero(nx_), mu0 = Eigen::VectorXd::Zero(nu_);
  Eigen::VectorXd f0, y0;
  Evaluate(xi0, mu0, &f0, &y0);
  m.f0 = f0;
  m.y0 = y0;
  for (size_t j = 0; j < outputs_.size(); ++j)
    if (outputs_[j]->type() == PortType::kRotation)  // about R0 itself: 0
      m.y0.segment<3>(output_offset_[j]) =
          Eigen::Map<const Eigen::Vector3d>(y0_rotation_[j].data());
  if (!options_.taylor && nx_ > 0) {
    Eigen::Index worst = 0;
    const double largest = f0.cwiseAbs().maxCoeff(&worst);
    if (!(largest <= options_.equilibrium_tolerance))
      throw InputError(
          "Linearize: the operating point at t = " + FormatTime(context_->time()) +
          " s is not an equilibrium: " +
          (sampled_ ? "the change over one period " + Num(period_s_) + " s of '" +
                          state_names_[worst] + "', divided by the period, is "
                    : "d(" + state_names_[worst] + ")/dt = ") +
          Short(f0[worst]) + " (tolerance " + Num(options_.equilibrium_tolerance) +
          "); linearize at an equilibrium, or ask for a first-order Taylor model "
          "(LinearizeOptions::taylor)");
  }

  // Central differences in each state coordinate and input component, at
  // the step h and at 2h for the error estimate.
  const int n = nx_ + nu_;
  Eigen::MatrixXd J(nx_ + ny_, n), J2(nx_ + ny_, n);
  Eigen::VectorXd operating(n);
  operating.setOnes();
  {
    Eigen::VectorXd plain = Eigen::VectorXd::Zero(nx_);
    for (const Segment& s : segments_) {
      if (s.quaternion) continue;
      plain[s.coord] = s.discrete ? context_->discrete_state()[s.start]
                                  : context_->continuous_state()[s.start];
    }
    for (int i = 0; i < nx_; ++i) operating[i] = std::max(1.0, std::abs(plain[i]));
    for (size_t j = 0; j < inputs_.size(); ++j)
      if (inputs_[j]->type() != PortType::kRotation)
        for (int k = 0; k < inputs_[j]->size(); ++k)
          operating[nx_ + input_offset_[j] + k] = std::max(1.0, std::abs(u0_[j][k]));
  }
  Eigen::VectorXd fp, yp, fm, ym;
  for (int v = 0; v < n; ++v) {
    for (int scale = 1; scale <= 2; ++scale) {
      const double h = scale * options_.relative_step * operating[v];
      Eigen::VectorXd xi = xi0, mu = mu0;
      auto at = [&](double d) {
        xi = xi0;
        mu = mu0;
        if (v < nx_) xi[v] = d; else mu[v - nx_] = d;
      };
      at(+h);
      Evaluate(xi, mu, &fp, &yp);
      at(-h);
      Evaluate(xi, mu, &fm, &ym);
      Eigen::MatrixXd& target = scale == 1 ? J : J2;
      target.col(v).head(nx_) = (fp - fm) / (2 * h);
      target.col(v).tail(ny_) = (yp - ym) / (2 * h);
    }
  }
  m.error_estimate = n > 0 ? (J - J2).cwiseAbs().maxCoeff() : 0.0;
  m.A = J.topLeftCorner(nx_, nx_);
  m.B = J.topRightCorner(nx_, nu_);
  m.C = J.bottomLeftCorner(ny_, nx_);
  m.D = J.bottomRightCorner(ny_, nu_);
  if (sampled_) {
    // Evaluate gave (x[k+1] - x[k]) / T: A = I + T J, B = T J.
    m.A = Eigen::MatrixXd::Identity(nx_, nx_) + period_s_ * m.A;
    m.B *= period_s_;
  }
  return m;
}

}  // namespace

LinearModel Linearize(const System& system, const Context& context,
                      const std::vector<const InputPort*>& inputs,
                      const std::vector<const OutputPort*>& outputs,
                      const LinearizeOptions& options) {
  if (&context.system() != &system)
    throw InputError("Linearize: the context is not one of system '" + system.name() + "'");
  if (!(options.relative_step > 0 && options.relative_step < 1e-2))
    throw InputError("LinearizeOptions.relative_step = " + Num(options.relative_step) +
                     ": must be in (0, 0.01)");
  if (!(options.equilibrium_tolerance >= 0))
    throw InputError("LinearizeOptions.equilibrium_tolerance = " +
                     Num(options.equilibrium_tolerance) + ": must be >= 0");
  options.simulator.Validate();
  Linearizer l(system, context, inputs, outputs, options);
  return l.Run();
}

// Below this |z| an eigenvalue of the sampled loop is a value overwritten
// at each sample (a hold's): exactly 0 but for the differences' noise.
constexpr double kOverwrittenZ = 1e-8;

std::vector<Pole> Poles(const LinearModel& model) {
  std::vector<Pole> poles;
  if (model.A.rows() == 0) return poles;
  Eigen::EigenSolver<Eigen::MatrixXd> es(model.A, /*computeEigenvectors=*/false);
  if (es.info() != Eigen::Success)
    throw InputError("Poles: the eigenvalue iteration did not converge");
  for (Eigen::Index i = 0; i < es.eigenvalues().size(); ++i) {
    Pole p;
    const std::complex<double> e = es.eigenvalues()[i];
    if (model.is_discrete()) {
      p.z = e;
      if (std::abs(e) < kOverwrittenZ) {
        p.overwritten = true;
        p.s = {-std::numeric_limits<double>::infinity(), 0.0};
      } else {
        p.s = std::log(e) / model.period_s;
      }
    } else {
      p.s = p.z = e;
    }
    const double wn = std::abs(p.s);
    p.natural_frequency_radps = p.overwritten ? std::numeric_limits<double>::infinity() : wn;
    p.damping_ratio = p.overwritten ? 1.0 : (wn > 0 ? -p.s.real() / wn : 1.0);
    poles.push_back(p);
  }
  std::stable_sort(poles.begin(), poles.end(), [](const Pole& a, const Pole& b) {
    if (a.s.real() != b.s.real()) return a.s.real() > b.s.real();
    return a.s.imag() > b.s.imag();
  });
  return poles;
}

namespace {

void CheckLqrSizes(const char* who, const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                   const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R) {
  const auto n = A.rows(), m = B.cols();
  auto size = [](const Eigen::MatrixXd& M) {
    return std::to_string(M.rows()) + "x" + std::to_string(M.cols());
  };
  if (A.cols() != n || B.rows() != n || Q.rows() != n || Q.cols() != n || R.rows() != m ||
      R.cols() != m || n == 0 || m == 0)
    throw InputError(std::string(who) + ": sizes do not fit: A " + size(A) + ", B " + size(B) +
                     ", Q " + size(Q) + ", R " + size(R) +
                     " (A n x n, B n x m, Q n x n, R m x m, n and m >= 1)");
  if (!A.allFinite() || !B.allFinite() || !Q.allFinite() || !R.allFinite())
    throw InputError(std::string(who) + ": A, B, Q and R must be finite");
  if ((R - R.transpose()).cwiseAbs().maxCoeff() > 1e-12 * (1 + R.cwiseAbs().maxCoeff()) ||
      Eigen::LLT<Eigen::MatrixXd>(R).info() != Eigen::Success)
    throw InputError(std::string(who) + ": R must be symmetric positive definite");
  if ((Q - Q.transpose()).cwiseAbs().maxCoeff() > 1e-12 * (1 + Q.cwiseAbs().maxCoeff()))
    throw InputError(std::string(who) + ": Q must be symmetric");
}

}  // namespace

LqrResult Lqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
              const Eigen::MatrixXd& R) {
  CheckLqrSizes("Lqr", A, B, Q, R);
  const auto n = A.rows();
  const Eigen::MatrixXd G = B * R.llt().solve(B.transpose());
  Eigen::MatrixXd H(2 * n, 2 * n);
  H << A, -G, -Q, -A.transpose();
  // The matrix sign function by Newton's iteration with determinant
  // scaling; S then solves [W12; W22 + I] S = -[W11 + I; W21] in the least
  // squares sense, W = sign(H).
  Eigen::MatrixXd Z = H;
  bool converged = false;
  for (int it = 0; it < 100; ++it) {
    Eigen::PartialPivLU<Eigen::MatrixXd> lu(Z);
    const double det = std::abs(lu.determinant());
    if (!(det > 0) || !std::isfinite(det))
      throw InputError("Lqr: the Hamiltonian matrix has eigenvalues on the imaginary axis: "
                       "(A, B) is not stabilizable or (A, Q) has undetectable modes there");
    const double c = std::pow(det, -1.0 / (2.0 * n));
    const Eigen::MatrixXd next = 0.5 * (c * Z + lu.inverse() / c);
    const double change = (next - Z).norm() / std::max(1.0, Z.norm());
    Z = next;
    if (change < 1e-13) {
      converged = true;
      break;
    }
  }
  if (!converged)
    throw InputError("Lqr: the sign iteration did not converge (an eigenvalue of the "
                     "Hamiltonian matrix is on or near the imaginary axis)");
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd M(2 * n, n), N(2 * n, n);
  M << Z.topRightCorner(n, n), Z.bottomRightCorner(n, n) + I;
  N << Z.topLeftCorner(n, n) + I, Z.bottomLeftCorner(n, n);
  Eigen::MatrixXd S = M.colPivHouseholderQr().solve(-N);
  S = 0.5 * (S + S.transpose());
  if (!S.allFinite())
    throw InputError("Lqr: no stabilizing solution of the Riccati equation");
  LqrResult r;
  r.S = S;
  r.K = R.llt().solve(B.transpose() * S);
  const Eigen::VectorXcd closed = Eigen::EigenSolver<Eigen::MatrixXd>(A - B * r.K).eigenvalues();
  for (Eigen::Index i = 0; i < closed.size(); ++i)
    if (!(closed[i].real() < 0))
      throw InputError("Lqr: the solution does not stabilize the loop (closed-loop eigenvalue " +
                       Num(closed[i].real()) + " + " + Num(closed[i].imag()) +
                       "j): (A, B) is not stabilizable");
  return r;
}

LqrResult DiscreteLqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                      const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R) {
  CheckLqrSizes("DiscreteLqr", A, B, Q, R);
  const auto n = A.rows();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd Ak = A, Gk = B * R.llt().solve(B.transpose()), Hk = Q;
  bool converged = false;
  for (int it = 0; it < 100; ++it) {
    Eigen::PartialPivLU<Eigen::MatrixXd> W(I + Gk * Hk);
    const Eigen::MatrixXd WA = W.solve(Ak), WG = W.solve(Gk);
    const Eigen::MatrixXd H_next = Hk + Ak.transpose() * Hk * WA;
    Gk = Gk + Ak * WG * Ak.transpose();
    Ak = Ak * WA;
    const double change = (H_next - Hk).norm() / std::max(1.0, H_next.norm());
    Hk = H_next;
    if (!Hk.allFinite()) break;
    if (change < 1e-14) {
      converged = true;
      break;
    }
  }
  if (!converged)
    throw InputError("DiscreteLqr: the doubling iteration did not converge: (A, B) is not "
                     "stabilizable or (A, Q) has undetectable modes on the unit circle");
  LqrResult r;
  r.S = 0.5 * (Hk + Hk.transpose());
  r.K = (R + B.transpose() * r.S * B).ldlt().solve(B.transpose() * r.S * A);
  const Eigen::VectorXcd closed = Eigen::EigenSolver<Eigen::MatrixXd>(A - B * r.K).eigenvalues();
  for (Eigen::Index i = 0; i < closed.size(); ++i)
    if (!(std::abs(closed[i]) < 1))
      throw InputError("DiscreteLqr: the solution does not stabilize the loop (|z| = " +
                       Num(std::abs(closed[i])) + ")");
  return r;
}

}  // namespace roterr
