#pragma once

// Small blocks used only by the framework tests.

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "roterr/framework/leaf_system.h"

namespace roterr::test {

/// xdot = x^2: blows up at t = 1 / x0, so its state becomes infinite.
class BlowUp final : public LeafSystem {
 public:
  explicit BlowUp(double x0) {
    DeclareContinuousState(Eigen::VectorXd::Constant(1, x0), {"height"});
    DeclareVectorOutputPort("y", 1, &BlowUp::CalcY, PortDeps::None());
  }
  std::string type_name() const override { return "BlowUp"; }

 private:
  void CalcY(const LeafContext& c, VectorOut y) const {
    y = c.continuous_state();
  }
  void DoCalcTimeDerivatives(const LeafContext& c, VectorOut xdot) const override {
    xdot[0] = c.continuous_state()[0] * c.continuous_state()[0];
  }
};

/// n states, all 0 but state k, which starts at 1 and obeys x' = x^2: it
/// alone becomes infinite, at t = 1.
class BlowUpAt final : public LeafSystem {
 public:
  BlowUpAt(int n, int k) : k_(k) {
    std::vector<std::string> names;
    for (int i = 0; i < n; ++i) names.push_back("s" + std::to_string(i));
    Eigen::VectorXd x0 = Eigen::VectorXd::Zero(n);
    x0[k] = 1.0;
    DeclareContinuousState(x0, names);
  }
  std::string type_name() const override { return "BlowUpAt"; }

 private:
  void DoCalcTimeDerivatives(const LeafContext& c, VectorOut xdot) const override {
    xdot.setZero();
    xdot[k_] = c.continuous_state()[k_] * c.continuous_state()[k_];
  }
  int k_;
};

/// An output of n values, all 0 but value k, which becomes `bad` once
/// t > 0.5.
class BadValueAt final : public LeafSystem {
 public:
  BadValueAt(int n, int k, double bad) : k_(k), bad_(bad) {
    DeclareVectorOutputPort("y", n, &BadValueAt::CalcY, PortDeps::None());
  }
  std::string type_name() const override { return "BadValueAt"; }

 private:
  void CalcY(const LeafContext& c, VectorOut y) const {
    y.setZero();
    if (c.time() > 0.5) y[k_] = bad_;
  }
  int k_;
  double bad_;
};

/// Outputs NaN once t > t_bad (and 0 before), with no state of its own.
class NanAfter final : public LeafSystem {
 public:
  explicit NanAfter(double t_bad) : t_bad_(t_bad) {
    DeclareVectorOutputPort("signal", 2, &NanAfter::CalcY, PortDeps::None(),
                            {"a", "b"});
  }
  std::string type_name() const override { return "NanAfter"; }

 private:
  void CalcY(const LeafContext& c, VectorOut y) const {
    y[0] = 0.0;
    y[1] = c.time() > t_bad_ ? std::numeric_limits<double>::quiet_NaN() : 0.0;
  }
  double t_bad_;
};

/// Counts its periodic updates and keeps the time of the last one:
/// discrete state [count, last_time].
class TickCounter final : public LeafSystem {
 public:
  TickCounter(double period, double offset) {
    DeclareDiscreteState(Eigen::Vector2d(0, -1), {"count", "last_time"});
    DeclarePeriodicDiscreteUpdate(period, offset, &TickCounter::Tick);
    DeclareVectorOutputPort("ticks", 2, &TickCounter::CalcY, PortDeps::None());
  }
  std::string type_name() const override { return "TickCounter"; }

 private:
  void Tick(const LeafContext& c, VectorOut next) const {
    next[0] = c.discrete_state()[0] + 1;
    next[1] = c.time();
  }
  void CalcY(const LeafContext& c, VectorOut y) const { y = c.discrete_state(); }
};

/// x'' = -w^2 x as a two-state block: state [x, v].
class Oscillator final : public LeafSystem {
 public:
  Oscillator(double omega, double x0, double v0) : omega_(omega) {
    DeclareContinuousState(Eigen::Vector2d(x0, v0), {"x", "v"});
    DeclareVectorOutputPort("state", 2, &Oscillator::CalcY, PortDeps::None());
  }
  std::string type_name() const override { return "Oscillator"; }

 private:
  void CalcY(const LeafContext& c, VectorOut y) const { y = c.continuous_state(); }
  void DoCalcTimeDerivatives(const LeafContext& c, VectorOut xdot) const override {
    const auto x = c.continuous_state();
    xdot[0] = x[1];
    xdot[1] = -omega_ * omega_ * x[0];
  }
  double omega_;
};

/// A block with one rotation input and one abstract-free vector output,
/// used to test type checks.
class RotationSink final : public LeafSystem {
 public:
  RotationSink() {
    DeclareRotationInputPort("R_WB");
    DeclareVectorOutputPort("trace", 1, &RotationSink::CalcY);
  }
  std::string type_name() const override { return "RotationSink"; }

 private:
  void CalcY(const LeafContext& c, VectorOut y) const {
    y[0] = get_input_port(0).EvalRotation(c).trace();
  }
};

}  // namespace roterr::test

namespace roterr::test {

/// Carries a std::string through abstract ports: a source with the time in
/// text, and a sink that outputs the string's length.
class TextSource final : public LeafSystem {
 public:
  TextSource() {
    DeclareAbstractOutputPort("text", std::string(), &TextSource::CalcText,
                              PortDeps::None());
  }
  std::string type_name() const override { return "TextSource"; }

 private:
  void CalcText(const LeafContext& c, std::string* out) const {
    *out = "t=" + std::to_string(static_cast<int>(c.time()));
  }
};

class TextLength final : public LeafSystem {
 public:
  TextLength() {
    DeclareAbstractInputPort<std::string>("text");
    DeclareVectorOutputPort("length", 1, &TextLength::CalcLength);
  }
  std::string type_name() const override { return "TextLength"; }

 private:
  void CalcLength(const LeafContext& c, VectorOut y) const {
    y[0] = static_cast<double>(get_input_port(0).EvalAbstract<std::string>(c).size());
  }
};

}  // namespace roterr::test

namespace roterr::test {

/// x' = -sqrt(x): x(t) = (sqrt(x0) - t / 2)^2 until x reaches 0 at
/// t = 2 sqrt(x0). For x < 0 the derivative is NaN, so a trial step that
/// overshoots leaves the domain.
class SqrtDecay final : public LeafSystem {
 public:
  explicit SqrtDecay(double x0) {
    DeclareContinuousState(Eigen::VectorXd::Constant(1, x0), {"level"});
    DeclareStateOutputPort("y", 0, 1);
  }
  std::string type_name() const override { return "SqrtDecay"; }

 private:
  void DoCalcTimeDerivatives(const LeafContext& c, VectorOut xdot) const override {
    xdot[0] = -std::sqrt(c.continuous_state()[0]);
  }
};

/// x' = -x, and a NaN derivative once t > t_bad, whatever the step.
class NanDerivativeAfter final : public LeafSystem {
 public:
  explicit NanDerivativeAfter(double t_bad) : t_bad_(t_bad) {
    DeclareContinuousState(Eigen::VectorXd::Ones(1), {"x"});
  }
  std::string type_name() const override { return "NanDerivativeAfter"; }

 private:
  void DoCalcTimeDerivatives(const LeafContext& c, VectorOut xdot) const override {
    xdot[0] = c.time() > t_bad_ ? std::numeric_limits<double>::quiet_NaN()
                                : -c.continuous_state()[0];
  }
  double t_bad_;
};

/// x' = -lambda (x - cos t): stiff for large lambda, so an explicit
/// adaptive integrator needs steps of about 3 / lambda.
class StiffTracker final : public LeafSystem {
 public:
  explicit StiffTracker(double lambda) : lambda_(lambda) {
    DeclareContinuousState(Eigen::VectorXd::Zero(1), {"tracked"});
  }
  std::string type_name() const override { return "StiffTracker"; }

 private:
  void DoCalcTimeDerivatives(const LeafContext& c, VectorOut xdot) const override {
    xdot[0] = -lambda_ * (c.continuous_state()[0] - std::cos(c.time()));
  }
  double lambda_;
};

/// Abstract state `int`, and an output that reads it: `count`.
class AbstractCounter final : public LeafSystem {
 public:
  AbstractCounter() {
    DeclareAbstractState(0);
    DeclareVectorOutputPort("count", 1, &AbstractCounter::CalcCount, PortDeps::None());
  }
  std::string type_name() const override { return "AbstractCounter"; }

 private:
  void CalcCount(const LeafContext& c, VectorOut y) const {
    y[0] = c.abstract_state<int>();
  }
};

/// Outputs the time and counts how often it was computed (test
/// instrumentation only: real blocks keep nothing mutable).
class CountingClock final : public LeafSystem {
 public:
  CountingClock() {
    DeclareVectorOutputPort("t", 1, &CountingClock::CalcT, PortDeps::None());
  }
  std::string type_name() const override { return "CountingClock"; }
  mutable int calls = 0;

 private:
  void CalcT(const LeafContext& c, VectorOut y) const {
    ++calls;
    y[0] = c.time();
  }
};

}  // namespace roterr::test

namespace roterr::test {

/// x' = -x until t > t_bad, then its derivative throws a foreign exception
/// (std::runtime_error, as a library like Simbody would).
class ThrowsAfter final : public LeafSystem {
 public:
  explicit ThrowsAfter(double t_bad) : t_bad_(t_bad) {
    DeclareContinuousState(Eigen::VectorXd::Ones(1), {"x"});
  }
  std::string type_name() const override { return "ThrowsAfter"; }

 private:
  void DoCalcTimeDerivatives(const LeafContext& c, VectorOut xdot) const override {
    if (c.time() > t_bad_) throw std::runtime_error("the engine gave up");
    xdot[0] = -c.continuous_state()[0];
  }
  double t_bad_;
};

}  // namespace roterr::test
