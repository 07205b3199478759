// Linearize, Poles and the LQR helpers against closed forms.
#include "roterr/framework/linearize.h"

#include <cmath>
#include <complex>
#include <memory>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "roterr/framework/diagram_builder.h"
#include "roterr/framework/errors.h"
#include "roterr/framework/leaf_system.h"
#include "roterr/framework/primitives/gain.h"
#include "roterr/framework/primitives/zero_order_hold.h"

namespace roterr {
namespace {

// m x'' + c x' + k x = u, output x (and the velocity).
class MassSpringDamper final : public LeafSystem {
 public:
  MassSpringDamper(double m, double c, double k) : m_(m), c_(c), k_(k) {
    DeclareContinuousState(Eigen::Vector2d::Zero(), {"x", "v"});
    DeclareVectorInputPort("u", 1, {"f"});
    DeclareVectorOutputPort("x", 1, &MassSpringDamper::CalcX, PortDeps::None(), {"x"});
    DeclareVectorOutputPort("xv", 2, &MassSpringDamper::CalcXv, PortDeps::All(), {"x", "a"});
  }
  std::string type_name() const override { return "MassSpringDamper"; }

 private:
  void CalcX(const LeafContext& c, VectorOut y) const { y[0] = c.continuous_state()[0]; }
  // x and the acceleration (which feeds through from u).
  void CalcXv(const LeafContext& c, VectorOut y) const {
    const auto x = c.continuous_state();
    y[0] = x[0];
    y[1] = (get_input_port(0).EvalScalar(c) - c_ * x[1] - k_ * x[0]) / m_;
  }
  void DoCalcTimeDerivatives(const LeafContext& c, VectorOut xdot) const override {
    const auto x = c.continuous_state();
    xdot[0] = x[1];
    xdot[1] = (get_input_port(0).EvalScalar(c) - c_ * x[1] - k_ * x[0]) / m_;
  }
  double m_, c_, k_;
};

TEST(LinearizeTest, MassSpringDamperIsItsClosedForm) {
  const double m = 2.0, c = 0.6, k = 8.0;
  MassSpringDamper msd(m, c, k);
  auto ctx = msd.CreateDefaultContext();
  ctx->FixInput(msd.get_input_port(0), 0.0);
  const LinearModel lin = Linearize(msd, *ctx, {&msd.get_input_port(0)},
                                    {&msd.get_output_port(0), &msd.get_output_port(1)});
  Eigen::Matrix2d A;
  A << 0, 1, -k / m, -c / m;
  EXPECT_LT((lin.A - A).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((lin.B - Eigen::Vector2d(0, 1 / m)).cwiseAbs().maxCoeff(), 1e-9);
  Eigen::Matrix<double, 3, 2> C;
  C << 1, 0, 1, 0, -k / m, -c / m;
  EXPECT_LT((lin.C - C).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((lin.D - Eigen::Vector3d(0, 0, 1 / m)).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT(lin.error_estimate, 1e-8);
  EXPECT_FALSE(lin.is_discrete());
  EXPECT_EQ(lin.state_names, (std::vector<std::string>{"x", "v"}));
  EXPECT_EQ(lin.input_names, (std::vector<std::string>{"u.f"}));
  ASSERT_EQ(lin.output_names.size(), 3u);
  EXPECT_EQ(lin.output_names[2], "xv.a");

  // Poles: s = -c/2m +- j sqrt(k/m - (c/2m)^2): wn = sqrt(k/m), zeta = c / (2 sqrt(km)).
  const std::vector<Pole> poles = Poles(lin);
  ASSERT_EQ(poles.size(), 2u);
  for (const Pole& p : poles) {
    EXPECT_NEAR(p.natural_frequency_radps, std::sqrt(k / m), 1e-9);
    EXPECT_NEAR(p.damping_ratio, c / (2 * std::sqrt(k * m)), 1e-9);
  }
  EXPECT_GT(poles[0].s.imag(), 0);  // sorted: conjugate with + first
}

TEST(LinearizeTest, NonEquilibriumNamesTheLargestDerivativeAndTaylorWorks) {
  MassSpringDamper msd(2.0, 0.6, 8.0);
  auto ctx = msd.CreateDefaultContext();
  ctx->FixInput(msd.get_input_port(0), 3.0);  // pushes at x = 0: v' = 1.5
  try {
    Linearize(msd, *ctx);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("not an equilibrium"), std::string::npos) << what;
    EXPECT_NE(what.find("d(v)/dt = 1.5"), std::string::npos) << what;
    EXPECT_NE(what.find("LinearizeOptions::taylor"), std::string::npos) << what;
  }
  LinearizeOptions taylor;
  taylor.taylor = true;
  const LinearModel lin = Linearize(msd, *ctx, {}, {}, taylor);
  EXPECT_NEAR(lin.f0[0], 0.0, 1e-12);
  EXPECT_NEAR(lin.f0[1], 1.5, 1e-12);
  EXPECT_NEAR(lin.A(1, 0), -4.0, 1e-9);
}

TEST(LinearizeTest, BadRequestsNameThePort) {
  MassSpringDamper msd(1, 1, 1);
  auto ctx = msd.CreateDefaultContext();
  // The input has no value: neither fixed nor defaulted.
  EXPECT_THROW(
      {
        try {
          Linearize(msd, *ctx, {&msd.get_input_port(0)});
        } catch (const InputError& e) {
          EXPECT_NE(std::string(e.what()).find("u' has no value"), std::string::npos)
              << e.what();
          throw;
        }
      },
      InputError);
  MassSpringDamper other(1, 1, 1);
  ctx->FixInput(msd.get_input_port(0), 0.0);
  EXPECT_THROW(Linearize(msd, *ctx, {&other.get_input_port(0)}), InputError);
  EXPECT_THROW(Linearize(msd, *ctx, {}, {&other.get_output_port(0)}), InputError);
  EXPECT_THROW(Linearize(other, *ctx), InputError);
  LinearizeOptions bad;
  bad.relative_step = 0;
  EXPECT_THROW(Linearize(msd, *ctx, {}, {}, bad), InputError);
}

// A rotating body: q' = q (0, w) / 2 with w = input (body rate).
class Spinner final : public LeafSystem {
 public:
  explicit Spinner(const Eigen::Quaterniond& q0) {
    DeclareContinuousState(Eigen::Vector4d(q0.w(), q0.x(), q0.y(), q0.z()),
                           {"q.w", "q.x", "q.y", "q.z"});
    DeclareQuaternionState(0);
    DeclareVectorInputPort("w_B", 3, {"x", "y", "z"});
    DeclareRotationOutputPort("R", &Spinner::CalcR, PortDeps::None());
  }
  std::string type_name() const override { return "Spinner"; }

 private:
  void CalcR(const LeafContext& c, Eigen::Map<Eigen::Matrix3d> R) const {
    const auto x = c.continuous_state();
    R = Eigen::Quaterniond(x[0], x[1], x[2], x[3]).normalized().toRotationMatrix();
  }
  void DoCalcTimeDerivatives(const LeafContext& c, VectorOut xdot) const override {
    const auto x = c.continuous_state();
    const Eigen::Quaterniond q(x[0], x[1], x[2], x[3]);
    const Eigen::Vector3d w = get_input_port(0).EvalFixed<3>(c);
    const Eigen::Quaterniond qd = q * Eigen::Quaterniond(0, w.x(), w.y(), w.z());
    xdot << qd.w() / 2, qd.x() / 2, qd.y() / 2, qd.z() / 2;
  }
};

TEST(LinearizeTest, QuaternionStateHasThreeRotationVectorCoordinates) {
  const Eigen::Quaterniond q0(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, -1).normalized()));
  Spinner s(q0);
  auto ctx = s.CreateDefaultContext();
  ctx->FixInput(s.get_input_port(0), Eigen::Vector3d::Zero());
  const LinearModel lin = Linearize(s, *ctx, {&s.get_input_port(0)}, {&s.get_output_port(0)});
  ASSERT_EQ(lin.num_states(), 3);
  EXPECT_EQ(lin.state_names[0], "q.dtheta_x");
  EXPECT_EQ(lin.state_names[2], "q.dtheta_z");
  // d(dtheta)/dt = w_B: A = 0, B = I; the output R = R0 Exp(dtheta): C = I.
  EXPECT_LT(lin.A.cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((lin.B - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((lin.C - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(lin.output_names[1], "R.dtheta_y");
  EXPECT_EQ(lin.input_names[0], "w_B.x");
}

// Spinning at a constant rate w0 is no equilibrium; the Taylor model's f0
// is the rate itself, in the same rotation-vector coordinates, and A =
// -[w0]x / 2: d(dtheta)/dt = Jr^-1(dtheta) w0 = w0 + dtheta x w0 / 2 + ...
TEST(LinearizeTest, QuaternionTaylorModelAwayFromRest) {
  Spinner s(Eigen::Quaterniond::Identity());
  auto ctx = s.CreateDefaultContext();
  const Eigen::Vector3d w0(0.3, -0.2, 0.5);
  ctx->FixInput(s.get_input_port(0), w0);
  LinearizeOptions o;
  o.taylor = true;
  const LinearModel lin = Linearize(s, *ctx, {}, {}, o);
  EXPECT_LT((lin.f0 - w0).cwiseAbs().maxCoeff(), 1e-12);
  Eigen::Matrix3d W;
  W << 0, -w0.z(), w0.y(), w0.z(), 0, -w0.x(), -w0.y(), w0.x(), 0;
  EXPECT_LT((lin.A + 0.5 * W).cwiseAbs().maxCoeff(), 1e-8);
}

// A double integrator x'' = u with state feedback u = -k1 x - k2 v through
// a zero-order hold of period T.
class DoubleIntegrator final : public LeafSystem {
 public:
  DoubleIntegrator() {
    DeclareContinuousState(Eigen::Vector2d::Zero(), {"x", "v"});
    DeclareVectorInputPort("u", 1);
    DeclareStateOutputPort("state", 0, 2, {"x", "v"});
  }
  std::string type_name() const override { return "DoubleIntegrator"; }

 private:
  void DoCalcTimeDerivatives(const LeafContext& c, VectorOut xdot) const override {
    xdot[0] = c.continuous_state()[1];
    xdot[1] = get_input_port(0).EvalScalar(c);
  }
};

class StateFeedback final : public LeafSystem {
 public:
  StateFeedback(double k1, double k2) : k1_(k1), k2_(k2) {
    DeclareVectorInputPort("x", 2);
    DeclareVectorOutputPort("u", 1, &StateFeedback::Calc);
  }
  std::string type_name() const override { return "StateFeedback"; }

 private:
  void Calc(const LeafContext& c, VectorOut u) const {
    const auto x = get_input_port(0).EvalFixed<2>(c);
    u[0] = -k1_ * x[0] - k2_ * x[1];
  }
  double k1_, k2_;
};

std::unique_ptr<Diagram> SampledLoop(double k1, double k2, double T) {
  DiagramBuilder b;
  b.AddSystem("plant", std::make_unique<DoubleIntegrator>());
  b.AddSystem("control", std::make_unique<StateFeedback>(k1, k2));
  b.AddSystem("hold", std::make_unique<ZeroOrderHold>(1, T));
  b.Connect("plant.state", "control.x");
  b.Connect("control.u", "hold.u");
  b.Connect("hold.y", "plant.u");
  return b.Build("loop");
}

TEST(LinearizeTest, SampledLoopIsTheZeroOrderHoldDiscretization) {
  const double k1 = 6.0, k2 = 5.0, T = 0.05;
  auto loop = SampledLoop(k1, k2, T);
  auto ctx = loop->CreateDefaultContext();
  const LinearModel lin = Linearize(*loop, *ctx);
  ASSERT_TRUE(lin.is_discrete());
  EXPECT_DOUBLE_EQ(lin.period_s, T);
  ASSERT_EQ(lin.num_states(), 3);  // x, v and the held u
  EXPECT_EQ(lin.state_names[2], "hold.xd[0]");
  // By hand: x[k+1] = Ad x[k] + Bd u[k], u[k+1] = -K x[k+1]; with u a state,
  // the map is [Ad Bd; -K Ad  -K Bd].
  Eigen::Matrix2d Ad;
  Ad << 1, T, 0, 1;
  const Eigen::Vector2d Bd(T * T / 2, T);
  const Eigen::RowVector2d K(k1, k2);
  Eigen::Matrix3d Phi;
  Phi.topLeftCorner<2, 2>() = Ad;
  Phi.topRightCorner<2, 1>() = Bd;
  Phi.bottomLeftCorner<1, 2>() = -K * Ad;
  Phi(2, 2) = -K * Bd;
  EXPECT_LT((lin.A - Phi).cwiseAbs().maxCoeff(), 1e-8) << lin.A;

  // Its poles: those of Ad - Bd K, and one overwritten hold (z = 0).
  const Eigen::VectorXcd z = Eigen::EigenSolver<Eigen::Matrix2d>(Ad - Bd * K).eigenvalues();
  const std::vector<Pole> poles = Poles(lin);
  ASSERT_EQ(poles.size(), 3u);
  int overwritten = 0;
  for (const Pole& p : poles) {
    if (p.overwritten) {
      ++overwritten;
      continue;
    }
    const double d = std::min(std::abs(p.z - z[0]), std::abs(p.z - z[1]));
    EXPECT_LT(d, 1e-8);
    EXPECT_LT(std::abs(std::exp(p.s * T) - p.z), 1e-12);
  }
  EXPECT_EQ(overwritten, 1);
}

TEST(LinearizeTest, PassthroughHoldsGiveTheContinuousLoop) {
  const double k1 = 6.0, k2 = 5.0;
  auto loop = SampledLoop(k1, k2, 0.05);
  auto ctx = loop->CreateDefaultContext();
  LinearizeOptions o;
  o.holds = HoldsMode::kPassthrough;
  const LinearModel lin = Linearize(*loop, *ctx, {}, {}, o);
  ASSERT_FALSE(lin.is_discrete());
  Eigen::Matrix2d A;
  A << 0, 1, -k1, -k2;  // poles of s^2 + 5 s + 6: -2 and -3
  EXPECT_LT((lin.A - A).cwiseAbs().maxCoeff(), 1e-9);
  const std::vector<Pole> poles = Poles(lin);
  EXPECT_NEAR(poles[0].s.real(), -2.0, 1e-8);
  EXPECT_NEAR(poles[1].s.real(), -3.0, 1e-8);
  // Sampled at a short period, the same loop's s = ln(z) / T come near them.
  auto fast = SampledLoop(k1, k2, 1e-3);
  auto fast_ctx = fast->CreateDefaultContext();
  std::vector<Pole> sampled = Poles(Linearize(*fast, *fast_ctx));
  EXPECT_NEAR(sampled[0].s.real(), -2.0, 0.02);
  EXPECT_NEAR(sampled[1].s.real(), -3.0, 0.02);
}

// Holds with discrete state of another kind cannot be wires.
class Counter final : public LeafSystem {
 public:
  Counter() {
    DeclareDiscreteState(Eigen::VectorXd::Zero(1));
    DeclarePeriodicDiscreteUpdate(0.1, 0.0, &Counter::Tick);
  }
  std::string type_name() const override { return "Counter"; }

 private:
  void Tick(const LeafContext& c, VectorOut next) const { next[0] = c.discrete_state()[0]; }
};

TEST(LinearizeTest, PassthroughRefusesOtherDiscreteStateByName) {
  DiagramBuilder b;
  b.AddSystem("counter", std::make_unique<Counter>());
  auto d = b.Build();
  auto ctx = d->CreateDefaultContext();
  LinearizeOptions o;
  o.holds = HoldsMode::kPassthrough;
  try {
    Linearize(*d, *ctx, {}, {}, o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("block 'counter' (Counter)"), std::string::npos)
        << e.what();
  }
  // Sampled, it is a (neutral) discrete system of period 0.1.
  const LinearModel lin = Linearize(*d, *ctx);
  EXPECT_DOUBLE_EQ(lin.period_s, 0.1);
  EXPECT_NEAR(lin.A(0, 0), 1.0, 1e-9);
}

TEST(LqrTest, DoubleIntegratorClosedForm) {
  // x'' = u, Q = I, R = 1: S = [sqrt3 1; 1 sqrt3], K = [1 sqrt3].
  Eigen::Matrix2d A;
  A << 0, 1, 0, 0;
  const Eigen::Vector2d B(0, 1);
  const LqrResult r = Lqr(A, B, Eigen::Matrix2d::Identity(), Eigen::Matrix<double, 1, 1>(1.0));
  EXPECT_NEAR(r.K(0, 0), 1.0, 1e-10);
  EXPECT_NEAR(r.K(0, 1), std::sqrt(3.0), 1e-10);
  EXPECT_NEAR(r.S(0, 0), std::sqrt(3.0), 1e-10);
  EXPECT_NEAR(r.S(0, 1), 1.0, 1e-10);
  EXPECT_NEAR(r.S(1, 1), std::sqrt(3.0), 1e-10);
  // With weights q on position, r on effort: K = [sqrt(q/r), sqrt(2 sqrt(q/r))].
  const double q = 25, rr = 0.5;
  Eigen::Matrix2d Q = Eigen::Matrix2d::Zero();
  Q(0, 0) = q;
  const LqrResult r2 = Lqr(A, B, Q, Eigen::Matrix<double, 1, 1>(rr));
  EXPECT_NEAR(r2.K(0, 0), std::sqrt(q / rr), 1e-9);
  EXPECT_NEAR(r2.K(0, 1), std::sqrt(2 * std::sqrt(q / rr)), 1e-9);
}

TEST(LqrTest, DiscreteScalarClosedFormAndResidual) {
  // x[k+1] = 2 x[k] + u[k], q = r = 1: S = 2 + sqrt(5), K = 2 S / (1 + S).
  const LqrResult r = DiscreteLqr(Eigen::Matrix<double, 1, 1>(2.0),
                                  Eigen::Matrix<double, 1, 1>(1.0),
                                  Eigen::Matrix<double, 1, 1>(1.0),
                                  Eigen::Matrix<double, 1, 1>(1.0));
  const double S = 2 + std::sqrt(5.0);
  EXPECT_NEAR(r.S(0, 0), S, 1e-10);
  EXPECT_NEAR(r.K(0, 0), 2 * S / (1 + S), 1e-10);
  // The sampled double integrator: the Riccati residual vanishes.
  const double T = 0.1;
  Eigen::Matrix2d A;
  A << 1, T, 0, 1;
  const Eigen::Vector2d B(T * T / 2, T);
  const Eigen::Matrix2d Q = Eigen::Matrix2d::Identity();
  const Eigen::Matrix<double, 1, 1> R(0.1);
  const LqrResult d = DiscreteLqr(A, B, Q, R);
  const Eigen::Matrix2d residual =
      A.transpose() * d.S * A - d.S -
      A.transpose() * d.S * B * (R + B.transpose() * d.S * B).inverse() * B.transpose() * d.S * A +
      Q;
  EXPECT_LT(residual.cwiseAbs().maxCoeff(), 1e-9);
}

TEST(LqrTest, BadProblemsAreRefused) {
  const Eigen::Matrix2d I = Eigen::Matrix2d::Identity();
  const Eigen::Matrix<double, 1, 1> one(1.0);
  // Sizes.
  EXPECT_THROW(Lqr(I, Eigen::Vector3d(1, 0, 0), I, one), InputError);
  // R not positive definite.
  EXPECT_THROW(Lqr(I, Eigen::Vector2d(1, 0), I, Eigen::Matrix<double, 1, 1>(-1.0)), InputError);
  // An unstable mode the input cannot reach.
  EXPECT_THROW(Lqr(I, Eigen::Vector2d(1, 0), I, one), InputError);
  EXPECT_THROW(DiscreteLqr(2 * I, Eigen::Vector2d(1, 0), I, one), InputError);
}

}  // namespace
}  // namespace roterr
