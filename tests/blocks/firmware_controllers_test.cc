// Tests of the firmware and literature attitude controllers
// (blocks/firmware_controllers.h) against values derived by hand in the
// comments, and of the tuning rule on the linear closed loop.
#include "roterr/blocks/firmware_controllers.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <memory>

#include "roterr/blocks/attitude_controller.h"
#include "roterr/blocks/metric_block.h"
#include "roterr/blocks/rotation_metrics.h"
#include "roterr/framework/diagram_builder.h"
#include "roterr/framework/primitives/constant.h"
#include "roterr/framework/simulator.h"

namespace roterr {
namespace {

using ::testing::HasSubstr;

Eigen::Matrix3d Rot(const Eigen::Vector3d& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}
Eigen::VectorXd Vec(const Eigen::Matrix3d& R) {
  return Eigen::Map<const Eigen::VectorXd>(R.data(), 9);
}
// A generic, tilted current attitude.
const Eigen::Matrix3d kR_WB = Rot(Eigen::Vector3d(0.3, -0.5, 0.8), 0.9);

// ------------------------------------------------------------------ PX4

Eigen::Vector3d Px4Rate(const Px4AttitudeControllerParams& p, const Eigen::Matrix3d& R_WB,
                        const Eigen::Matrix3d& R_WD, Eigen::Vector3d* e = nullptr,
                        const Eigen::Vector3d& w_des = Eigen::Vector3d::Zero()) {
  Eigen::Vector3d w_sp, err;
  Px4AttitudeController::Compute(p, R_WB, R_WD, w_des, &w_sp, &err);
  if (e) *e = err;
  return w_sp;
}

TEST(Px4AttitudeTest, NoErrorGivesNoRate) {
  Eigen::Vector3d e;
  EXPECT_LT(Px4Rate({}, kR_WB, kR_WB, &e).norm(), 1e-15);
  EXPECT_LT(e.norm(), 1e-15);
}

TEST(Px4AttitudeTest, PureTiltGivesTwoSinHalfTheAngleTimesTheGain) {
  // R_WD = R_WB Rx(theta): the body z axis must turn by theta about body x.
  // e_z x e_zd = R_WB (e3 x Rx(theta) e3) = sin(theta) R_WB e1, so the
  // reduced attitude is R_WB Rx(theta) = R_WD itself, no yaw is left, and
  // q_e = Rx(theta): e = 2 sin(theta/2) e1, w_sp = 7.5 e.
  const double theta = 0.4;
  Eigen::Vector3d e;
  const Eigen::Vector3d w_sp = Px4Rate({}, kR_WB, kR_WB * Rot(Eigen::Vector3d::UnitX(), theta), &e);
  EXPECT_NEAR(e.x(), 2 * std::sin(theta / 2), 1e-12);
  EXPECT_NEAR(e.tail<2>().norm(), 0, 1e-12);
  EXPECT_NEAR(w_sp.x(), 7.5 * 2 * std::sin(theta / 2), 1e-12);
  // About a horizontal body axis (0.6, 0.8, 0) the same, per-axis gains.
  const Eigen::Vector3d n(0.6, 0.8, 0);
  Px4AttitudeControllerParams p;
  p.gain_per_s = Eigen::Vector3d(5, 2, 3);
  const Eigen::Vector3d w2 = Px4Rate(p, kR_WB, kR_WB * Rot(n, theta), &e);
  EXPECT_TRUE(e.isApprox(2 * std::sin(theta / 2) * n, 1e-12)) << e.transpose();
  EXPECT_TRUE(w2.isApprox(Eigen::Vector3d(5 * 0.6, 2 * 0.8, 0) * 2 * std::sin(theta / 2), 1e-12));
}

TEST(Px4AttitudeTest, PureYawGivesTheYawWeightsShare) {
  // R_WD = R_WB Rz(psi): no tilt, so q_mix = Rz(psi), of which w psi is
  // kept: e = 2 sin(w psi / 2) e3, and the yaw gain is divided by w, so
  // w_sp,z = (3 / 0.4) 2 sin(0.4 psi / 2).
  const double psi = 1.0;
  Eigen::Vector3d e;
  const Eigen::Vector3d w_sp = Px4Rate({}, kR_WB, kR_WB * Rot(Eigen::Vector3d::UnitZ(), psi), &e);
  EXPECT_NEAR(e.z(), 2 * std::sin(0.4 * psi / 2), 1e-12);
  EXPECT_NEAR(e.head<2>().norm(), 0, 1e-12);
  EXPECT_NEAR(w_sp.z(), 3.0 / 0.4 * 2 * std::sin(0.4 * psi / 2), 1e-12);
  // Weight 1 is the full quaternion error; weight 0 no yaw at all.
  Px4AttitudeControllerParams full;
  full.yaw_weight = 1;
  Px4Rate(full, kR_WB, kR_WB * Rot(Eigen::Vector3d::UnitZ(), psi), &e);
  EXPECT_NEAR(e.z(), 2 * std::sin(psi / 2), 1e-12);
  Px4AttitudeControllerParams none;
  none.yaw_weight = 0;
  EXPECT_LT(Px4Rate(none, kR_WB, kR_WB * Rot(Eigen::Vector3d::UnitZ(), psi)).norm(), 1e-12);
  // The small-angle yaw response does not depend on the weight: the rate
  // per radian of yaw error is the gain, 3 1/s, for every weight.
  for (double w : {0.2, 0.4, 1.0}) {
    Px4AttitudeControllerParams p;
    p.yaw_weight = w;
    EXPECT_NEAR(Px4Rate(p, kR_WB, kR_WB * Rot(Eigen::Vector3d::UnitZ(), 1e-6)).z() / 1e-6, 3.0,
                1e-5);
  }
}

TEST(Px4AttitudeTest, NearTheAntipodeTheErrorTakesTheShortWay) {
  // A tilt of pi - 0.01 and of pi + 0.01 about body x: the second is
  // pi - 0.01 about -x, so the errors are +-2 cos(0.005) e1.
  Px4AttitudeControllerParams p;
  p.rate_limit_radps = Eigen::Vector3d::Constant(100);
  Eigen::Vector3d e;
  Px4Rate(p, kR_WB, kR_WB * Rot(Eigen::Vector3d::UnitX(), M_PI - 0.01), &e);
  EXPECT_NEAR(e.x(), 2 * std::cos(0.005), 1e-9);
  Px4Rate(p, kR_WB, kR_WB * Rot(Eigen::Vector3d::UnitX(), M_PI + 0.01), &e);
  EXPECT_NEAR(e.x(), -2 * std::cos(0.005), 1e-9);
  EXPECT_NEAR(e.tail<2>().norm(), 0, 1e-9);
  // Exactly upside down the tilt has no axis: the full error, whose w is
  // zero up to rounding, so either sign: |e| = 2 about x, finite.
  Px4Rate(p, kR_WB, kR_WB * Rot(Eigen::Vector3d::UnitX(), M_PI), &e);
  EXPECT_TRUE(e.allFinite());
  EXPECT_NEAR(std::abs(e.x()), 2.0, 1e-9);
  EXPECT_NEAR(e.tail<2>().norm(), 0, 1e-9);
  // The canonical sign itself, at w = 0 exactly: the first non-zero of
  // x, y, z positive.
  const Eigen::Quaterniond c = Canonical(Eigen::Quaterniond(0, 0, -1, 0));
  EXPECT_EQ(c.y(), 1.0);
  EXPECT_EQ(Canonical(Eigen::Quaterniond(-0.5, 0.5, 0.5, 0.5)).w(), 0.5);
}

TEST(Px4AttitudeTest, RateLimitsClipEachAxis) {
  Px4AttitudeControllerParams p;
  p.gain_per_s = Eigen::Vector3d::Constant(100);
  p.rate_limit_radps = Eigen::Vector3d(1, 2, 3);
  const Eigen::Vector3d w_sp = Px4Rate(p, kR_WB, kR_WB * Rot(Eigen::Vector3d(1, -1, 0.5), 0.6));
  EXPECT_EQ(w_sp, Eigen::Vector3d(1, -2, 3));
}

TEST(Px4AttitudeTest, FeedforwardIsTheYawRateAboutWorldZ) {
  // No error, w_des_B = (0.1, 0.2, 0.3): "yaw" adds (R_WB w_des)_z about
  // world z seen in B (R_WB^T e3); "body_rate" adds w_des_B.
  const Eigen::Vector3d w_des(0.1, 0.2, 0.3);
  Px4AttitudeControllerParams p;
  const double yaw_rate = (kR_WB * w_des).z();
  EXPECT_TRUE(Px4Rate(p, kR_WB, kR_WB, nullptr, w_des)
                  .isApprox(kR_WB.transpose() * Eigen::Vector3d::UnitZ() * yaw_rate, 1e-14));
  p.feedforward = Px4YawFeedforward::kBodyRate;
  EXPECT_TRUE(Px4Rate(p, kR_WB, kR_WB, nullptr, w_des).isApprox(w_des, 1e-14));
  p.feedforward = Px4YawFeedforward::kNone;
  EXPECT_EQ(Px4Rate(p, kR_WB, kR_WB, nullptr, w_des), Eigen::Vector3d::Zero());
}

TEST(Px4AttitudeTest, TheBlockHoldsItsSetPointBetweenSamples) {
  Px4AttitudeController block;  // 5 ms
  auto c = block.CreateDefaultContext();
  c->FixInput(block.GetInputPort("R_WB"), Vec(kR_WB));
  const Eigen::Matrix3d R_WD = kR_WB * Rot(Eigen::Vector3d::UnitX(), 0.2);
  c->FixInput(block.GetInputPort("R_WD"), Vec(R_WD));
  c->FixInput(block.GetInputPort("w_B"), Eigen::Vector3d::Zero());
  Simulator sim(block, std::move(c));
  sim.AdvanceTo(0.001);
  const Eigen::Vector3d at_0 = block.GetOutputPort("w_sp_B").Eval(sim.context());
  EXPECT_NEAR(at_0.x(), 7.5 * 2 * std::sin(0.1), 1e-12);
  // Its e_R_B has the paper's sign (current against desired): metric B's
  // 2 sin(theta/2) n of R_DB = Rx(-0.2).
  EXPECT_TRUE(Eigen::Vector3d(block.GetOutputPort("e_R_B").Eval(sim.context()))
                  .isApprox(MetricB(kR_WB, R_WD), 1e-12));
  // A new desired attitude is seen at the next sample, 5 ms.
  sim.context().FixInput(block.GetInputPort("R_WD"), Vec(kR_WB));
  sim.AdvanceTo(0.0049);
  EXPECT_EQ(Eigen::Vector3d(block.GetOutputPort("w_sp_B").Eval(sim.context())), at_0);
  sim.AdvanceTo(0.0051);
  EXPECT_LT(Eigen::Vector3d(block.GetOutputPort("w_sp_B").Eval(sim.context())).norm(), 1e-15);
}

// ------------------------------------------------------------ rate loop

struct RateRig {
  explicit RateRig(const RateControllerParams& p) : block(p) {
    auto c = block.CreateDefaultContext();
    c->FixInput(block.GetInputPort("w_sp_B"), Eigen::Vector3d::Zero());
    c->FixInput(block.GetInputPort("w_B"), Eigen::Vector3d::Zero());
    sim = std::make_unique<Simulator>(block, std::move(c));
  }
  void Set(const Eigen::Vector3d& w_sp, const Eigen::Vector3d& w) {
    sim->context().FixInput(block.GetInputPort("w_sp_B"), w_sp);
    sim->context().FixInput(block.GetInputPort("w_B"), w);
  }
  Eigen::Vector3d Torque() { return block.GetOutputPort("torque_Nm_B").Eval(sim->context()); }
  Eigen::Vector3d Integral() { return sim->context().discrete_state().head<3>(); }
  RateController block;
  std::unique_ptr<Simulator> sim;
};

TEST(RateControllerTest, ProportionalTorqueThroughTheInertiaHeldBetweenSamples) {
  RateControllerParams p;  // kp (16, 16, 10), J diag(0.005, 0.007, 0.006)
  RateRig r(p);
  r.Set(Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(1, 2, 3));
  r.sim->AdvanceTo(0.0005);
  EXPECT_EQ(r.Torque(), Eigen::Vector3d::Zero());  // no error, no torque
  r.Set(Eigen::Vector3d(1, 0, -1), Eigen::Vector3d::Zero());
  r.sim->AdvanceTo(0.0009);  // not sampled yet
  EXPECT_EQ(r.Torque(), Eigen::Vector3d::Zero());
  r.sim->AdvanceTo(0.0011);
  // tau = J kp e = (0.005 * 16, 0, -0.006 * 10).
  EXPECT_TRUE(r.Torque().isApprox(Eigen::Vector3d(0.08, 0, -0.06), 1e-14)) << r.Torque();
}

TEST(RateControllerTest, TheIntegratorStopsAtItsLimitAndUnwinds) {
  RateControllerParams p;
  p.ki_per_s2 = Eigen::Vector3d::Constant(100);
  p.integrator_limit_radps2 = Eigen::Vector3d::Constant(0.5);
  RateRig r(p);
  // e = 1 rad/s: f = 1 - (1 / 6.981)^2 = 0.97948, each 1 ms sample adds
  // 100 * 0.97948 * 1e-3 = 0.097948; after 5 samples 0.48974, then 0.5.
  const double f = 1 - std::pow(1.0 / (400 * M_PI / 180), 2);
  r.Set(Eigen::Vector3d(1, 0, 0), Eigen::Vector3d::Zero());
  r.sim->AdvanceTo(0.0045);  // samples at 0, 1, 2, 3, 4 ms
  EXPECT_NEAR(r.Integral().x(), 5 * 0.1 * f, 1e-14);
  r.sim->AdvanceTo(0.0200);
  EXPECT_EQ(r.Integral().x(), 0.5);  // held at the limit
  // Turned round it unwinds at once: one sample later 0.5 - 0.097948.
  r.Set(Eigen::Vector3d(-1, 0, 0), Eigen::Vector3d::Zero());
  r.sim->AdvanceTo(0.0215);  // the sample at 21 ms (20 ms's fired in the last call)
  EXPECT_NEAR(r.Integral().x(), 0.5 - 0.1 * f, 1e-14);
  // At 400 deg/s of error the factor is 0: nothing is integrated.
  r.Set(Eigen::Vector3d(0, 400 * M_PI / 180, 0), Eigen::Vector3d::Zero());
  r.sim->AdvanceTo(0.030);
  EXPECT_NEAR(r.Integral().y(), 0, 1e-15);
}

TEST(RateControllerTest, NoWindUpWhileTheTorqueIsClipped) {
  RateControllerParams p;
  p.ki_per_s2 = Eigen::Vector3d::Constant(100);
  p.max_torque_norm_Nm = 0.01;  // J kp e = 0.08 N m: clipped
  RateRig r(p);
  r.Set(Eigen::Vector3d(1, 0, 0), Eigen::Vector3d::Zero());
  r.sim->AdvanceTo(0.01);
  EXPECT_EQ(r.Integral().x(), 0.0);
  EXPECT_NEAR(r.Torque().norm(), 0.01, 1e-15);
}

TEST(RateControllerTest, DerivativeOfTheMeasuredRateThroughTheLowPass) {
  RateControllerParams p;
  p.kd = Eigen::Vector3d(0.5, 0, 0);
  p.kp_per_s = Eigen::Vector3d::Constant(1e-9);
  p.d_cutoff_hz = 20;
  RateRig r(p);
  r.sim->AdvanceTo(0.0005);  // first sample at 0: derivative 0
  // w steps to 0.01 rad/s before the sample at 1 ms: raw derivative
  // 0.01 / 1e-3 = 10 rad/s^2, filtered by k = 1 - exp(-2 pi 20 1e-3):
  // a = -0.5 * 10 k (and kp's 1e-9 * -0.01), tau = J a.
  r.Set(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.01, 0, 0));
  r.sim->AdvanceTo(0.0015);
  const double k = 1 - std::exp(-2 * M_PI * 20 * 1e-3);
  EXPECT_NEAR(r.Torque().x(), 0.005 * (-0.5 * 10 * k - 1e-11), 1e-15);
}

// A rigid body turning under a torque: state q_WB (w, x, y, z) and w_B,
// q' = q (0, w) / 2, J w' = tau - w x J w.
class RotatingBody final : public LeafSystem {
 public:
  RotatingBody(const Eigen::Matrix3d& J, const Eigen::Matrix3d& R0) : J_(J) {
    const Eigen::Quaterniond q(R0);
    Eigen::VectorXd x(7);
    x << q.w(), q.x(), q.y(), q.z(), 0, 0, 0;
    DeclareContinuousState(x);
    tau_ = &DeclareVectorInputPort("torque_Nm_B", 3);
    DeclareRotationOutputPort("R_WB", &RotatingBody::CalcR, PortDeps::None());
    DeclareStateOutputPort("w_B", 4, 3);
  }
  std::string type_name() const override { return "RotatingBody"; }

 private:
  void CalcR(const LeafContext& c, Eigen::Map<Eigen::Matrix3d> R) const {
    const auto x = c.continuous_state();
    R = Eigen::Quaterniond(x[0], x[1], x[2], x[3]).normalized().toRotationMatrix();
  }
  void DoCalcTimeDerivatives(const LeafContext& c, VectorOut xdot) const override {
    const auto x = c.continuous_state();
    const Eigen::Quaterniond q(x[0], x[1], x[2], x[3]);
    const Eigen::Vector3d w = x.segment<3>(4);
    const Eigen::Quaterniond qdot = q * Eigen::Quaterniond(0, w.x(), w.y(), w.z());
    xdot[0] = 0.5 * qdot.w();
    xdot[1] = 0.5 * qdot.x();
    xdot[2] = 0.5 * qdot.y();
    xdot[3] = 0.5 * qdot.z();
    const Eigen::Vector3d tau = tau_->EvalFixed<3>(c);
    xdot.segment(4, 3) = J_.inverse() * (tau - w.cross(J_ * w));
  }
  Eigen::Matrix3d J_;
  const InputPort* tau_;
};

// A constant attitude, as a rotation output.
class FixedAttitude final : public LeafSystem {
 public:
  explicit FixedAttitude(const Eigen::Matrix3d& R) : R_(R) {
    DeclareTimeIndependent();
    DeclareRotationOutputPort("R", &FixedAttitude::CalcR, PortDeps::None());
  }
  std::string type_name() const override { return "FixedAttitude"; }

 private:
  void CalcR(const LeafContext&, Eigen::Map<Eigen::Matrix3d> R) const { R = R_; }
  Eigen::Matrix3d R_;
};

TEST(RateControllerTest, RateStepFollowsTheLinearizedSecondOrderLoop) {
  // kp = 16, ki = 64 on w' = a: W / W_sp = (16 s + 64) / (s + 8)^2, so a
  // unit step gives w(t) = 1 - e^(-8t) + 8 t e^(-8t) (partial fractions).
  // The loop runs at 0.1 ms, the body integrates at 0.1 ms (RK4).
  RateControllerParams p;
  p.kp_per_s = Eigen::Vector3d::Constant(16);
  p.ki_per_s2 = Eigen::Vector3d::Constant(64);
  p.integrator_limit_radps2 = Eigen::Vector3d::Constant(1e3);
  p.period_s = 1e-4;
  p.d_cutoff_hz = 0;
  const double step = 0.2;  // rad/s, small beside 400 deg/s (i_factor 0.9992)
  DiagramBuilder b;
  auto* body = b.AddSystem(
      "body", std::make_unique<RotatingBody>(p.inertia_kgm2, Eigen::Matrix3d::Identity()));
  auto* rate = b.AddSystem("rate", std::make_unique<RateController>(p));
  auto* sp = b.AddSystem("sp", std::make_unique<Constant>(Eigen::Vector3d(step, 0, 0)));
  b.Connect(sp->get_output_port(0), rate->GetInputPort("w_sp_B"));
  b.Connect(body->GetOutputPort("w_B"), rate->GetInputPort("w_B"));
  b.Connect(rate->GetOutputPort("torque_Nm_B"), body->GetInputPort("torque_Nm_B"));
  auto d = b.Build("rate_step");
  SimulatorOptions o;
  o.step_s = 1e-4;
  Simulator sim(*d, nullptr, o);
  double worst = 0;
  for (int k = 1; k <= 100; ++k) {
    const double t = 0.01 * k;
    sim.AdvanceTo(t);
    const double w = body->GetOutputPort("w_B").Eval(sim.context())[0];
    const double expected = step * (1 - std::exp(-8 * t) + 8 * t * std::exp(-8 * t));
    worst = std::max(worst, std::abs(w - expected));
  }
  std::printf("rate step: largest difference from the analytic response %.3g of the step\n",
              worst / step);
  // One sample of delay (0.1 ms) against a response with rate 16/s at its
  // start: about 16 * 1e-4 = 0.16 % of the step; 0.5 % allowed.
  EXPECT_LT(worst / step, 5e-3);
}

// ------------------------------------------------------------ Mellinger

TEST(MellingerTest, ErrorIsTwiceMetricAAndTheLawHasNoFeedforward) {
  const Eigen::Matrix3d R_WD = Rot(Eigen::Vector3d(-0.2, 0.9, 0.1), 1.3);
  EXPECT_TRUE(
      MellingerAttitudeController::Error(kR_WB, R_WD).isApprox(2 * MetricA(kR_WB, R_WD), 1e-14));
  MellingerAttitudeController block;
  auto c = block.CreateDefaultContext();
  c->FixInput(block.GetInputPort("R_WB"), Vec(kR_WB));
  c->FixInput(block.GetInputPort("R_WD"), Vec(kR_WB));
  c->FixInput(block.GetInputPort("w_B"), Eigen::Vector3d::Zero());
  EXPECT_EQ(Eigen::Vector3d(block.GetOutputPort("torque_Nm_B").Eval(*c)), Eigen::Vector3d::Zero());
  c->FixInput(block.GetInputPort("R_WD"), Vec(R_WD));
  c->FixInput(block.GetInputPort("w_B"), Eigen::Vector3d(0.5, -1, 2));
  c->FixInput(block.GetInputPort("w_des_B"), Eigen::Vector3d(0.1, 0.2, 0.3));
  c->FixInput(block.GetInputPort("alpha_des_B"), Eigen::Vector3d(7, 8, 9));  // not used
  const Eigen::Vector3d e = MellingerAttitudeController::Error(kR_WB, R_WD);
  const Eigen::Vector3d alpha =
      -Eigen::Vector3d(60, 60, 15).cwiseProduct(e) -
      Eigen::Vector3d(16, 16, 10).cwiseProduct(Eigen::Vector3d(0.4, -1.2, 1.7));
  const Eigen::Vector3d expected = Eigen::Vector3d(0.005, 0.007, 0.006).cwiseProduct(alpha);
  EXPECT_TRUE(
      Eigen::Vector3d(block.GetOutputPort("torque_Nm_B").Eval(*c)).isApprox(expected, 1e-13));
}

TEST(MellingerTest, TheIntegralStopsAtItsLimitAndUnwinds) {
  MellingerAttitudeControllerParams p;
  p.ki_per_s3 = Eigen::Vector3d::Constant(10);
  p.integral_limit_s = Eigen::Vector3d::Constant(0.05);
  MellingerAttitudeController block(p);
  auto c = block.CreateDefaultContext();
  // e_R = 2 sin(0.3) e1 = 0.591 constant (nothing moves here).
  const Eigen::Matrix3d R_WB = Rot(Eigen::Vector3d::UnitX(), 0.3);
  c->FixInput(block.GetInputPort("R_WB"), Vec(R_WB));
  c->FixInput(block.GetInputPort("R_WD"), Vec(Eigen::Matrix3d::Identity()));
  c->FixInput(block.GetInputPort("w_B"), Eigen::Vector3d::Zero());
  Simulator sim(block, std::move(c));
  const double e = 2 * std::sin(0.3);
  sim.AdvanceTo(0.05);
  EXPECT_NEAR(sim.context().continuous_state()[0], 0.05 * e, 1e-12);  // 0.0296, below
  sim.AdvanceTo(0.5);
  EXPECT_NEAR(sim.context().continuous_state()[0], 0.05, e * 1e-3);  // at the limit (one step)
  const double held = sim.context().continuous_state()[0];
  // The integral term: tau_x = J_xx (-60 e - 10 * 0.05).
  EXPECT_NEAR(block.GetOutputPort("torque_Nm_B").Eval(sim.context())[0],
              0.005 * (-60 * e - 10 * 0.05), 1e-12);
  sim.context().FixInput(block.GetInputPort("R_WB"), Vec(Rot(Eigen::Vector3d::UnitX(), -0.3)));
  sim.AdvanceTo(0.51);
  EXPECT_NEAR(sim.context().continuous_state()[0], held - 0.01 * e, 1e-12);
}

// ---------------------------------------------------------- Brescianini

TEST(BrescianiniTest, TiltAndYawEachWithTheirTimeConstant) {
  BrescianiniAttitudeControllerParams p;  // tau_tilt 2/15, tau_yaw 1/3
  const double theta = 0.5, psi = 0.8;
  // Pure tilt about body x: q_e = (cos, sin, 0, 0) (theta/2): c = cos, the
  // command 2/tau_tilt sin(theta/2) e1.
  Eigen::Vector3d cmd = BrescianiniAttitudeController::RateCommand(
      p, kR_WB, kR_WB * Rot(Eigen::Vector3d::UnitX(), theta));
  EXPECT_TRUE(cmd.isApprox(Eigen::Vector3d(2 / p.tau_tilt_s * std::sin(theta / 2), 0, 0), 1e-13));
  // Pure yaw: q_e = (cos, 0, 0, sin): c = 1, 2/tau_yaw sin(psi/2) e3.
  cmd = BrescianiniAttitudeController::RateCommand(p, kR_WB,
                                                   kR_WB * Rot(Eigen::Vector3d::UnitZ(), psi));
  EXPECT_TRUE(cmd.isApprox(Eigen::Vector3d(0, 0, 2 / p.tau_yaw_s * std::sin(psi / 2)), 1e-13));
  // Tilt then yaw, R_WD = R_WB Rx(theta) Rz(psi): q_e = q_tilt q_yaw, so
  // each part comes back whole.
  cmd = BrescianiniAttitudeController::RateCommand(
      p, kR_WB, kR_WB * Rot(Eigen::Vector3d::UnitX(), theta) * Rot(Eigen::Vector3d::UnitZ(), psi));
  EXPECT_TRUE(cmd.isApprox(Eigen::Vector3d(2 / p.tau_tilt_s * std::sin(theta / 2), 0,
                                           2 / p.tau_yaw_s * std::sin(psi / 2)),
                           1e-13))
      << cmd.transpose();
}

TEST(BrescianiniTest, TheErrorIsMetricEs) {
  // Metric E is 2 sin(rho_tv/2) n_tv + 2 sin(rho_yaw/2) n_yaw, the same
  // split: the rate command times the time constants is -e_E.
  BrescianiniAttitudeControllerParams p;
  for (int k = 0; k < 50; ++k) {
    const Eigen::Matrix3d R_WD =
        Rot(Eigen::Vector3d(std::sin(k), std::cos(2.0 * k), 0.3 + std::sin(3.0 * k)), 0.06 * k);
    Eigen::Vector3d cmd = BrescianiniAttitudeController::RateCommand(p, kR_WB, R_WD);
    cmd.x() *= p.tau_tilt_s;
    cmd.y() *= p.tau_tilt_s;
    cmd.z() *= p.tau_yaw_s;
    EXPECT_TRUE(cmd.isApprox(-MetricE(kR_WB, R_WD), 1e-12))
        << k << ": " << cmd.transpose() << " vs " << -MetricE(kR_WB, R_WD).transpose();
  }
}

TEST(BrescianiniTest, NoErrorNoTorqueAndTheErrorOutputIsMetricE) {
  BrescianiniAttitudeController block;
  auto c = block.CreateDefaultContext();
  c->FixInput(block.GetInputPort("R_WB"), Vec(kR_WB));
  c->FixInput(block.GetInputPort("R_WD"), Vec(kR_WB));
  c->FixInput(block.GetInputPort("w_B"), Eigen::Vector3d::Zero());
  EXPECT_LT(Eigen::Vector3d(block.GetOutputPort("torque_Nm_B").Eval(*c)).norm(), 1e-15);
  const Eigen::Matrix3d R_WD = Rot(Eigen::Vector3d(0.2, -0.4, 1), 0.9);
  c->FixInput(block.GetInputPort("R_WD"), Vec(R_WD));
  EXPECT_TRUE(Eigen::Vector3d(block.GetOutputPort("e_R_B").Eval(*c))
                  .isApprox(MetricE(kR_WB, R_WD), 1e-12));
}

TEST(BrescianiniTest, RateScalingAndTheLargeRotationHeuristic) {
  BrescianiniAttitudeControllerParams p;
  p.feedforward = false;
  BrescianiniAttitudeController plain(p);
  p.large_rotation_heuristic = true;
  BrescianiniAttitudeController heuristic(p);
  for (const BrescianiniAttitudeController* b : {&plain, &heuristic}) {
    auto c = b->CreateDefaultContext();
    // A tilt of 2 rad about x: 2/tau sin(1) = 12.6 rad/s, within 30.
    c->FixInput(b->GetInputPort("R_WB"), Vec(Eigen::Matrix3d::Identity()));
    c->FixInput(b->GetInputPort("R_WD"), Vec(Rot(Eigen::Vector3d::UnitX(), 2.0)));
    // Spinning at -20 rad/s about x (the other way, faster than 12).
    c->FixInput(b->GetInputPort("w_B"), Eigen::Vector3d(-20, 0, 0));
    const double tau_x = b->GetOutputPort("torque_Nm_B").Eval(*c)[0];
    // alpha_x = (w_cmd - w) / tau_rate. Plain: w_cmd = 2/tau sin(1) = 12.6
    // (within 30, not scaled), so it brakes; the heuristic keeps turning
    // the way it goes, w_cmd = -30.
    const double cmd = b == &plain ? 2 / p.tau_tilt_s * std::sin(1.0) : -30.0;
    EXPECT_NEAR(tau_x, 0.005 * (cmd + 20) / p.tau_rate_tilt_s, 1e-12);
  }
  // A command beyond rate_max on one axis scales every axis by one factor,
  // so that the largest ratio to its limit is 1.
  p.tau_tilt_s = 0.01;
  p.large_rotation_heuristic = false;
  BrescianiniAttitudeController fast(p);
  auto c = fast.CreateDefaultContext();
  c->FixInput(fast.GetInputPort("R_WB"), Vec(Eigen::Matrix3d::Identity()));
  c->FixInput(fast.GetInputPort("R_WD"),
              Vec(Rot(Eigen::Vector3d::UnitX(), 1.0) * Rot(Eigen::Vector3d::UnitZ(), 0.5)));
  c->FixInput(fast.GetInputPort("w_B"), Eigen::Vector3d::Zero());
  // Unscaled: x = 200 sin(0.5) = 95.9, z = 6 sin(0.25) = 1.48; s = 95.9/30.
  const double s = 200 * std::sin(0.5) / 30;
  const Eigen::Vector3d tau = fast.GetOutputPort("torque_Nm_B").Eval(*c);
  EXPECT_NEAR(tau.x(), 0.005 * 30 * 16, 1e-10);
  EXPECT_NEAR(tau.z(), 0.006 * 6 * std::sin(0.25) / s * 10, 1e-10);
}

// ------------------------------------------------------------------ Lee

TEST(LeeTest, IsThePaperLawWithMetricA) {
  // With any inertia (non-diagonal too), w, w_des and alpha_des: Lee's
  // torque equals metric A + AttitudeController's to rounding.
  Eigen::Matrix3d J;
  J << 0.006, 0.0004, -0.0002, 0.0004, 0.008, 0.0003, -0.0002, 0.0003, 0.007;
  LeeAttitudeControllerParams lp;
  lp.inertia_kgm2 = J;
  LeeAttitudeController lee(lp);
  AttitudeControllerParams ap;
  ap.inertia_kgm2 = J;
  AttitudeController paper(ap);
  auto cl = lee.CreateDefaultContext();
  auto cp = paper.CreateDefaultContext();
  for (int k = 0; k < 30; ++k) {
    const Eigen::Matrix3d R_WD = Rot(Eigen::Vector3d(1, std::sin(k), std::cos(k)), 0.1 * k);
    const Eigen::Vector3d w(std::sin(0.3 * k), 2 * std::cos(k), -1.0 + 0.1 * k);
    const Eigen::Vector3d w_des(0.2, -0.1 * k, 0.5), alpha_des(1, 2, -0.3 * k);
    cl->FixInput(lee.GetInputPort("R_WB"), Vec(kR_WB));
    cl->FixInput(lee.GetInputPort("R_WD"), Vec(R_WD));
    cl->FixInput(lee.GetInputPort("w_B"), w);
    cl->FixInput(lee.GetInputPort("w_des_B"), w_des);
    cl->FixInput(lee.GetInputPort("alpha_des_B"), alpha_des);
    cp->FixInput(paper.e_R_input(), MetricA(kR_WB, R_WD));
    cp->FixInput(paper.w_input(), w);
    cp->FixInput(paper.w_des_input(), w_des);
    cp->FixInput(paper.alpha_des_input(), alpha_des);
    const Eigen::Vector3d t_lee = lee.GetOutputPort("torque_Nm_B").Eval(*cl);
    const Eigen::Vector3d t_paper = paper.torque_output().Eval(*cp);
    EXPECT_LT((t_lee - t_paper).norm(), 1e-15 + 1e-14 * t_paper.norm()) << k;
  }
}

// ---------------------------------------------------------- the rule

TEST(TuningRuleTest, EachBlocksDefaultsAreThePaperGainsByTheRule) {
  const PaperAttitudeGains g;
  const AttitudeControllerParams paper;
  EXPECT_EQ(g.kR_per_s2, paper.kR_per_s2);
  EXPECT_EQ(g.kw_per_s, paper.kw_per_s);
  EXPECT_TRUE(TunedPx4(g).gain_per_s.isApprox(Px4AttitudeControllerParams{}.gain_per_s, 1e-15));
  EXPECT_EQ(TunedRate(g).kp_per_s, RateControllerParams{}.kp_per_s);
  EXPECT_EQ(TunedMellinger(g).kR_per_s2, MellingerAttitudeControllerParams{}.kR_per_s2);
  EXPECT_EQ(TunedMellinger(g).kw_per_s, MellingerAttitudeControllerParams{}.kw_per_s);
  const BrescianiniAttitudeControllerParams b = TunedBrescianini(g), bd;
  EXPECT_DOUBLE_EQ(b.tau_tilt_s, bd.tau_tilt_s);
  EXPECT_DOUBLE_EQ(b.tau_yaw_s, bd.tau_yaw_s);
  EXPECT_DOUBLE_EQ(b.tau_rate_tilt_s, bd.tau_rate_tilt_s);
  EXPECT_DOUBLE_EQ(b.tau_rate_yaw_s, bd.tau_rate_yaw_s);
  EXPECT_EQ(TunedLee(g).kR_per_s2, LeeAttitudeControllerParams{}.kR_per_s2);
}

// The closed loop of `controller` (a torque-level block, or PX4's two
// stages) on a body started at a small error about `axis`, desired
// attitude I: the angle about the axis every 10 ms for 1.5 s.
std::vector<double> SmallAngleResponse(const std::string& controller, const Eigen::Vector3d& axis,
                                       double angle0) {
  const Eigen::Matrix3d J = Eigen::Vector3d(0.005, 0.007, 0.006).asDiagonal();
  DiagramBuilder b;
  auto* body = b.AddSystem("body", std::make_unique<RotatingBody>(J, Rot(axis, angle0)));
  auto* goal = b.AddSystem("goal", std::make_unique<FixedAttitude>(Eigen::Matrix3d::Identity()));
  const OutputPort* torque = nullptr;
  if (controller == "paper") {
    auto* m = b.AddSystem("metric", MakeMetricBlock("A"));
    auto* a = b.AddSystem("att", std::make_unique<AttitudeController>());
    b.Connect(body->GetOutputPort("R_WB"), m->R_WB_input());
    b.Connect(goal->get_output_port(0), m->R_WD_input());
    b.Connect(m->e_R_B_output(), a->e_R_input());
    b.Connect(body->GetOutputPort("w_B"), a->w_input());
    torque = &a->torque_output();
  } else {
    std::unique_ptr<LeafSystem> block;
    if (controller == "px4") block = std::make_unique<Px4AttitudeController>();
    if (controller == "mellinger") block = std::make_unique<MellingerAttitudeController>();
    if (controller == "brescianini") block = std::make_unique<BrescianiniAttitudeController>();
    if (controller == "lee") block = std::make_unique<LeeAttitudeController>();
    auto* a = b.AddSystem("att", std::move(block));
    b.Connect(body->GetOutputPort("R_WB"), a->GetInputPort("R_WB"));
    b.Connect(goal->get_output_port(0), a->GetInputPort("R_WD"));
    b.Connect(body->GetOutputPort("w_B"), a->GetInputPort("w_B"));
    if (controller == "px4") {
      auto* r = b.AddSystem("rate", std::make_unique<RateController>());
      b.Connect(a->GetOutputPort("w_sp_B"), r->GetInputPort("w_sp_B"));
      b.Connect(body->GetOutputPort("w_B"), r->GetInputPort("w_B"));
      torque = &r->GetOutputPort("torque_Nm_B");
    } else {
      torque = &a->GetOutputPort("torque_Nm_B");
    }
  }
  b.Connect(*torque, body->GetInputPort("torque_Nm_B"));
  auto d = b.Build("small_angle");
  Simulator sim(*d);
  std::vector<double> out;
  for (int k = 0; k <= 150; ++k) {
    sim.AdvanceTo(0.01 * k);
    const Eigen::Matrix3d R = body->GetOutputPort("R_WB").EvalRotation(sim.context());
    const Eigen::AngleAxisd aa(R);
    out.push_back(aa.angle() * (aa.axis().dot(axis) < 0 ? -1 : 1));
  }
  return out;
}

TEST(TuningRuleTest, EveryControllerHasThePapersSmallAngleResponse) {
  // The paper's gains on J alpha: theta'' = -K_R theta - K_w theta', roll
  // w_n = sqrt(120), zeta = 16 / (2 sqrt 120) = 0.73; yaw sqrt(30), 0.91.
  // theta(t) = theta0 e^(-zeta w_n t) (cos w_d t + zeta w_n / w_d sin w_d t).
  const double angle0 = 0.01;  // rad
  for (const auto& [axis, kR, kw] : {std::tuple{Eigen::Vector3d(1, 0, 0), 120.0, 16.0},
                                     std::tuple{Eigen::Vector3d(0, 0, 1), 30.0, 10.0}}) {
    const double wn = std::sqrt(kR), zeta = kw / (2 * wn), wd = wn * std::sqrt(1 - zeta * zeta);
    for (const std::string& c : ControllerNames()) {
      const std::vector<double> theta = SmallAngleResponse(c, axis, angle0);
      double worst = 0;
      for (size_t k = 0; k < theta.size(); ++k) {
        const double t = 0.01 * k;
        const double analytic = angle0 * std::exp(-zeta * wn * t) *
                                (std::cos(wd * t) + zeta * wn / wd * std::sin(wd * t));
        worst = std::max(worst, std::abs(theta[k] - analytic));
      }
      std::printf(
          "%-12s about %s: largest difference from the paper's linear response %.3g of "
          "the initial error\n",
          c.c_str(), axis.x() == 1 ? "x" : "z", worst / angle0);
      // Continuous controllers: the small-angle terms left (sin vs angle,
      // 1e-5 at 0.01 rad) and RK4 at 1 ms; measured 1.4e-6 to 5.7e-6. PX4:
      // its stages sample at 5 and 1 ms, which delays the loop; measured
      // 1.1 % in roll and 0.4 % in yaw.
      EXPECT_LT(worst / angle0, c == "px4" ? 0.03 : 1e-4) << c;
    }
  }
}

}  // namespace
}  // namespace roterr
