// Tests of the cascade's blocks: references, position controller, attitude
// command, attitude controller and mixer. Golden values derived by hand in
// the comments.
#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "roterr/blocks/attitude_command.h"
#include "roterr/blocks/attitude_command_math.h"
#include "roterr/blocks/attitude_controller.h"
#include "roterr/blocks/mixer.h"
#include "roterr/blocks/position_controller.h"
#include "roterr/blocks/reference_sources.h"
#include "roterr/blocks/rotation_metrics.h"
#include "../plants/rk4.h"

namespace roterr {
namespace {

using ::testing::HasSubstr;
constexpr double kG = 9.81;

Eigen::VectorXd Vec(const Eigen::Matrix3d& R) {
  return Eigen::Map<const Eigen::VectorXd>(R.data(), 9);
}

Eigen::Matrix3d Rz(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }
Eigen::Matrix3d Rx(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix(); }

TEST(PositionControllerTest, PdWithFeedforward) {
  PositionController pc;
  EXPECT_EQ(pc.num_input_ports(), 5);
  EXPECT_EQ(pc.a_des_output().size(), 3);
  auto c = pc.CreateDefaultContext();
  c->FixInput(pc.position_input(), Eigen::Vector3d(1, 0, 0.5));
  c->FixInput(pc.velocity_input(), Eigen::Vector3d(0, 1, 0));
  c->FixInput(pc.p_des_input(), Eigen::Vector3d::Zero());
  // v_des and a_ff are optional (zero): a = -(7, 7, 6) .* (1, 0, 0.5)
  // - (4, 4, 4) .* (0, 1, 0) = (-7, -4, -3).
  EXPECT_TRUE(Eigen::Vector3d(pc.a_des_output().Eval(*c)).isApprox(Eigen::Vector3d(-7, -4, -3)));
  c->FixInput(pc.a_ff_input(), Eigen::Vector3d(1, 1, 1));
  EXPECT_TRUE(Eigen::Vector3d(pc.a_des_output().Eval(*c)).isApprox(Eigen::Vector3d(-6, -3, -2)));
}

TEST(PositionControllerTest, NegativeGainIsRejected) {
  PositionControllerParams p;
  p.kp_per_s2.y() = -1;
  try {
    PositionController pc(p);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "PositionControllerParams: kp_per_s2 ([7, -1, 6]) must be finite and >= 0");
  }
}

struct CommandFixture {
  AttitudeCommand cmd;
  std::unique_ptr<Context> c;
  explicit CommandFixture(const AttitudeCommandParams& p = {}) : cmd(p) {
    c = cmd.CreateDefaultContext();
    c->FixInput(cmd.attitude_input(), Vec(Eigen::Matrix3d::Identity()));
    c->FixInput(cmd.yaw_input(), Eigen::Vector3d::Zero());
    c->FixInput(cmd.a_des_input(), Eigen::Vector3d::Zero());
  }
  Eigen::Matrix3d R_WD() { return cmd.R_WD_output().EvalRotation(*c); }
  double thrust() { return cmd.thrust_output().Eval(*c)[0]; }
};

TEST(AttitudeCommandTest, HoverIsLevelWithWeightThrust) {
  CommandFixture f;
  EXPECT_TRUE(f.R_WD().isApprox(Eigen::Matrix3d::Identity(), 1e-15));
  EXPECT_NEAR(f.thrust(), 0.665 * kG, 1e-12);
  // Yaw 90 deg: R_WD = Rz(90 deg).
  f.c->FixInput(f.cmd.yaw_input(), Eigen::Vector3d(M_PI / 2, 0, 0));
  EXPECT_TRUE(f.R_WD().isApprox(Rz(M_PI / 2), 1e-15));
}

TEST(AttitudeCommandTest, ForwardAccelerationPitchesForward) {
  // a_des = (g, 0, 0): f = (g, 0, g), z_D = (1, 0, 1)/sqrt 2, a 45 deg
  // pitch about +y (nose down, thrust forward); x_D = y_c x z_D with
  // y_c = (0, 1, 0) gives (1, 0, -1)/sqrt 2.
  CommandFixture f;
  f.c->FixInput(f.cmd.a_des_input(), Eigen::Vector3d(kG, 0, 0));
  const Eigen::Matrix3d R = f.R_WD();
  EXPECT_TRUE(R.col(2).isApprox(Eigen::Vector3d(1, 0, 1) / std::sqrt(2.0), 1e-15));
  EXPECT_TRUE(R.col(0).isApprox(Eigen::Vector3d(1, 0, -1) / std::sqrt(2.0), 1e-15));
  // project_z: u = f . z_B = g with the vehicle still level; norm: sqrt 2 g.
  EXPECT_NEAR(f.thrust(), 0.665 * kG, 1e-12);
  AttitudeCommandParams p;
  p.thrust_mode = ThrustMode::kNorm;
  CommandFixture g(p);
  g.c->FixInput(g.cmd.a_des_input(), Eigen::Vector3d(kG, 0, 0));
  EXPECT_NEAR(g.thrust(), 0.665 * kG * std::sqrt(2.0), 1e-12);
}

TEST(AttitudeCommandTest, ThrustIsClippedToLimits) {
  CommandFixture f;
  // Upside down: f . z_B = -g: clipped to the minimum, 0.
  f.c->FixInput(f.cmd.attitude_input(), Vec(Rx(M_PI)));
  EXPECT_EQ(f.thrust(), 0.0);
  f.c->FixInput(f.cmd.attitude_input(), Vec(Eigen::Matrix3d::Identity()));
  f.c->FixInput(f.cmd.a_des_input(), Eigen::Vector3d(0, 0, 1000));
  EXPECT_EQ(f.thrust(), 200.0);
}

TEST(AttitudeCommandTest, SingularCommandsGiveNoNan) {
  CommandFixture f;
  // Free fall commanded: f = 0, z_D falls back to the current body z.
  f.c->FixInput(f.cmd.attitude_input(), Vec(Rx(0.3)));
  f.c->FixInput(f.cmd.a_des_input(), Eigen::Vector3d(0, 0, -kG));
  Eigen::Matrix3d R = f.R_WD();
  EXPECT_TRUE(R.allFinite());
  EXPECT_TRUE(R.col(2).isApprox(Rx(0.3).col(2), 1e-12));
  // Thrust direction along y_c (horizontal, yaw 0 -> y_c = +y): x_D = x_c.
  EXPECT_TRUE(DesiredAttitudeFromThrustAndYaw(Eigen::Vector3d::UnitY(), 0.0)
                  .isApprox((Eigen::Matrix3d() << 1, 0, 0, 0, 0, 1, 0, -1, 0).finished(), 1e-15));
  for (double yaw : {0.0, 0.7, -2.0, M_PI}) {
    const Eigen::Vector3d y_c(-std::sin(yaw), std::cos(yaw), 0);
    const Eigen::Matrix3d Rd = DesiredAttitudeFromThrustAndYaw(y_c, yaw);
    EXPECT_TRUE(Rd.allFinite());
    EXPECT_NEAR((Rd.transpose() * Rd - Eigen::Matrix3d::Identity()).norm(), 0, 1e-12);
    EXPECT_NEAR(Rd.determinant(), 1.0, 1e-12);
  }
}

TEST(AttitudeCommandTest, DesiredRatesFromYawRateAndTrajectory) {
  // Level hover turning at r rad/s: w_D = (0, 0, r), alpha = (0, 0, yaw accel).
  const DesiredRates r = DesiredRatesFromFlatOutputs(
      Eigen::Vector3d(0, 0, kG), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.3, 0.5, 0.2);
  EXPECT_TRUE(r.w_D.isApprox(Eigen::Vector3d(0, 0, 0.5), 1e-7));
  EXPECT_NEAR((r.alpha_D - Eigen::Vector3d(0, 0, 0.2)).norm(), 0, 1e-6);
  // Along a minimum-jerk segment, compare with differencing R_WD(t) built
  // from the trajectory itself (an independent route).
  MinimumJerkTrajectory traj({0, 2}, {Eigen::Vector3d::Zero(), Eigen::Vector3d(2, -1, 0.5)},
                             {0, 1.0});
  auto R_at = [&](double t) {
    const FlatReference f = traj.Evaluate(t);
    return DesiredAttitudeFromThrustAndYaw(
        (f.a_W + kG * Eigen::Vector3d::UnitZ()).normalized(), f.yaw_rad);
  };
  for (double t : {0.3, 0.9, 1.4}) {
    const FlatReference f = traj.Evaluate(t);
    const DesiredRates d = DesiredRatesFromFlatOutputs(f.a_W + kG * Eigen::Vector3d::UnitZ(),
                                                       f.j_W, f.s_W, f.yaw_rad,
                                                       f.yaw_rate_radps, f.yaw_accel_radps2);
    const double h = 1e-5;
    const Eigen::Vector3d w_fd = LogSO3(R_at(t).transpose() * R_at(t + h)) / h -
                                 LogSO3(R_at(t).transpose() * R_at(t - h)) / h;
    EXPECT_NEAR((d.w_D - 0.5 * w_fd).norm(), 0, 1e-5) << "t = " << t;
    EXPECT_GT(d.w_D.norm(), 0.1);
  }
}

TEST(AttitudeCommandTest, BadLimitsAreRejected) {
  AttitudeCommandParams p;
  p.thrust_min_N = 5;
  p.thrust_max_N = 1;
  try {
    AttitudeCommand cmd(p);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "AttitudeCommandParams: thrust_min_N (5) must be <= thrust_max_N (1)");
  }
}

TEST(AttitudeControllerTest, GoldenTorques) {
  AttitudeController ac;
  auto c = ac.CreateDefaultContext();
  // e_R = (0.1, 0, 0), w = 0: alpha = -120 * 0.1 = -12 about x,
  // tau = J alpha = 0.005 * -12 = -0.06 N m.
  c->FixInput(ac.e_R_input(), Eigen::Vector3d(0.1, 0, 0));
  c->FixInput(ac.w_input(), Eigen::Vector3d::Zero());
  EXPECT_TRUE(Eigen::Vector3d(ac.torque_output().Eval(*c)).isApprox(Eigen::Vector3d(-0.06, 0, 0)));
  // e_R = 0, w = (1, 2, 3): alpha = -(16, 32, 30); J alpha = (-0.08, -0.224,
  // -0.18); J w = (0.005, 0.014, 0.018); w x J w = (2*0.018 - 3*0.014,
  // 3*0.005 - 1*0.018, 1*0.014 - 2*0.005) = (-0.006, -0.003, 0.004).
  c->FixInput(ac.e_R_input(), Eigen::Vector3d::Zero());
  c->FixInput(ac.w_input(), Eigen::Vector3d(1, 2, 3));
  EXPECT_TRUE(Eigen::Vector3d(ac.torque_output().Eval(*c))
                  .isApprox(Eigen::Vector3d(-0.086, -0.227, -0.176), 1e-12));
  // With w_des = w the damping vanishes: only w x J w and alpha_des remain.
  c->FixInput(ac.w_des_input(), Eigen::Vector3d(1, 2, 3));
  c->FixInput(ac.alpha_des_input(), Eigen::Vector3d(10, 0, 0));
  EXPECT_TRUE(Eigen::Vector3d(ac.torque_output().Eval(*c))
                  .isApprox(Eigen::Vector3d(0.05 - 0.006, -0.003, 0.004), 1e-12));
}

TEST(AttitudeControllerTest, GoldenTrackingTorqueHasTheRotationTerm) {
  AttitudeControllerParams p;
  p.inertia_kgm2.setIdentity();
  AttitudeController ac(p);
  auto c = ac.CreateDefaultContext();
  // e_R = 0, w = (1, 0, 0), w_des = (0, 1, 0), alpha_des = 0, J = I:
  // alpha = -K_w (w - w_des) - w x w_des = -(16, -16, 0) - (0, 0, 1);
  // tau = J alpha + w x J w = (-16, 16, -1).
  c->FixInput(ac.e_R_input(), Eigen::Vector3d::Zero());
  c->FixInput(ac.w_input(), Eigen::Vector3d(1, 0, 0));
  c->FixInput(ac.w_des_input(), Eigen::Vector3d(0, 1, 0));
  EXPECT_TRUE(Eigen::Vector3d(ac.torque_output().Eval(*c))
                  .isApprox(Eigen::Vector3d(-16, 16, -1), 1e-14));
}

// Tracking R_WD(t) = Rz(a t) Rx(b t), whose rate w_D turns in D, with e_R
// held at 0: the geometric law makes the rate error obey e_w' = -K_w e_w,
// so e_w(t) = exp(-K_w t) e_w(0) component by component in B. Without the
// w x w_des term the error would also turn with w_des (by about
// |w_des| t, here radians within the first second).
TEST(AttitudeControllerTest, RateErrorDecaysExponentiallyWhileTracking) {
  const double a = 1.5, b = 2.0;  // rad/s
  auto R_WD = [&](double t) { return Eigen::Matrix3d(Rz(a * t) * Rx(b * t)); };
  // w_D = Rx(b t)^T (0, 0, a) + (b, 0, 0) and its derivative, by hand.
  auto w_D = [&](double t) {
    return Eigen::Vector3d(b, a * std::sin(b * t), a * std::cos(b * t));
  };
  auto alpha_D = [&](double t) {
    return Eigen::Vector3d(0, a * b * std::cos(b * t), -a * b * std::sin(b * t));
  };
  // The hand-derived rate against differencing R_WD itself.
  for (double t : {0.2, 0.7}) {
    const double h = 1e-6;
    const Eigen::Vector3d w_fd =
        (LogSO3(R_WD(t).transpose() * R_WD(t + h)) - LogSO3(R_WD(t).transpose() * R_WD(t - h))) /
        (2 * h);
    ASSERT_NEAR((w_fd - w_D(t)).norm(), 0, 1e-6);
  }

  AttitudeControllerParams p;  // the authors' gains and inertia
  AttitudeController ac(p);
  auto c = ac.CreateDefaultContext();
  c->FixInput(ac.e_R_input(), Eigen::Vector3d::Zero());
  const Eigen::Matrix3d J = p.inertia_kgm2;
  // x = [q_WB (w, x, y, z); w_B]; starts on R_WD(0) = I with a rate error.
  const Eigen::Vector3d e0(0.4, -0.3, 0.2);
  std::vector<double> x = {1, 0, 0, 0};
  for (int i = 0; i < 3; ++i) x.push_back(w_D(0)[i] + e0[i]);
  auto f = [&](double t, const double* y, double* ydot) {
    const Eigen::Matrix3d R_WB =
        Eigen::Quaterniond(y[0], y[1], y[2], y[3]).normalized().toRotationMatrix();
    const Eigen::Vector3d w_B(y[4], y[5], y[6]);
    const Eigen::Matrix3d R_BD = R_WB.transpose() * R_WD(t);
    c->FixInput(ac.w_input(), w_B);
    c->FixInput(ac.w_des_input(), Eigen::Vector3d(R_BD * w_D(t)));
    c->FixInput(ac.alpha_des_input(), Eigen::Vector3d(R_BD * alpha_D(t)));
    const Eigen::Vector3d tau = ac.torque_output().Eval(*c);
    const Eigen::Vector3d w_dot = J.ldlt().solve(tau - w_B.cross(J * w_B));
    const Eigen::Vector4d qv(y[0], y[1], y[2], y[3]);
    // q_dot = 0.5 q (x) (0, w_B)
    ydot[0] = 0.5 * (-qv[1] * w_B.x() - qv[2] * w_B.y() - qv[3] * w_B.z());
    ydot[1] = 0.5 * (qv[0] * w_B.x() + qv[2] * w_B.z() - qv[3] * w_B.y());
    ydot[2] = 0.5 * (qv[0] * w_B.y() + qv[3] * w_B.x() - qv[1] * w_B.z());
    ydot[3] = 0.5 * (qv[0] * w_B.z() + qv[1] * w_B.y() - qv[2] * w_B.x());
    for (int i = 0; i < 3; ++i) ydot[4 + i] = w_dot[i];
  };
  testing::Rk4 rk4(7);
  const double h = 1e-4;
  double worst = 0;
  for (int k = 0; k < 10000; ++k) {  // 1 s
    rk4.Step(f, k * h, h, x.data());
    const double t = (k + 1) * h;
    const Eigen::Matrix3d R_WB =
        Eigen::Quaterniond(x[0], x[1], x[2], x[3]).normalized().toRotationMatrix();
    const Eigen::Vector3d e_w =
        Eigen::Vector3d(x[4], x[5], x[6]) - R_WB.transpose() * R_WD(t) * w_D(t);
    const Eigen::Vector3d expected = (-p.kw_per_s * t).array().exp().matrix().cwiseProduct(e0);
    worst = std::max(worst, (e_w - expected).norm());
  }
  EXPECT_LT(worst, 1e-7);
}

TEST(AttitudeControllerTest, TorqueNormIsClipped) {
  AttitudeControllerParams p;
  p.max_torque_norm_Nm = 0.01;
  AttitudeController ac(p);
  auto c = ac.CreateDefaultContext();
  c->FixInput(ac.e_R_input(), Eigen::Vector3d(1, 1, 0));
  c->FixInput(ac.w_input(), Eigen::Vector3d::Zero());
  const Eigen::Vector3d tau = ac.torque_output().Eval(*c);
  EXPECT_NEAR(tau.norm(), 0.01, 1e-15);
  // The direction is kept: J alpha is along (-0.6, -0.84, 0).
  EXPECT_NEAR(tau.normalized().dot(Eigen::Vector3d(-0.6, -0.84, 0).normalized()), 1.0, 1e-12);
}

TEST(AttitudeControllerTest, BadInertiaIsRejected) {
  AttitudeControllerParams p;
  p.inertia_kgm2(0, 0) = -1;
  EXPECT_THROW(
      {
        try {
          AttitudeController ac(p);
        } catch (const InputError& e) {
          EXPECT_THAT(e.what(), HasSubstr("AttitudeControllerParams: inertia_kgm2 ("));
          EXPECT_THAT(e.what(), HasSubstr("must be symmetric positive definite"));
          throw;
        }
      },
      InputError);
}

TEST(MixerBlockTest, HoverAndAchievedWrench) {
  QuadrotorParams v;
  Mixer m(v, MixerParams::Mode::kIdeal);
  auto c = m.CreateDefaultContext();
  const double W = v.mass_kg * kG;
  c->FixInput(m.thrust_input(), W);
  c->FixInput(m.torque_input(), Eigen::Vector3d::Zero());
  EXPECT_TRUE(Eigen::Vector4d(m.rotor_thrust_output().Eval(*c))
                  .isApprox(Eigen::Vector4d::Constant(W / 4), 1e-14));
  c->FixInput(m.torque_input(), Eigen::Vector3d(0.01, -0.02, 0.003));
  EXPECT_TRUE(Eigen::Vector4d(m.achieved_wrench_output().Eval(*c))
                  .isApprox(Eigen::Vector4d(W, 0.01, -0.02, 0.003), 1e-12));
}

TEST(MixerBlockTest, SaturatedModeStaysInLimitsAndDropsYawFirst) {
  QuadrotorParams v;
  Mixer m(v, MixerParams::Mode::kSaturated);
  auto c = m.CreateDefaultContext();
  c->FixInput(m.thrust_input(), 15.0);  // near the 16 N maximum
  c->FixInput(m.torque_input(), Eigen::Vector3d(0.05, 0, 0.1));
  const Eigen::Vector4d T = m.rotor_thrust_output().Eval(*c);
  EXPECT_TRUE((T.array() >= v.rotor_thrust_min_N - 1e-12).all());
  EXPECT_TRUE((T.array() <= v.rotor_thrust_max_N + 1e-12).all());
  const Eigen::Vector4d w = m.achieved_wrench_output().Eval(*c);
  EXPECT_NEAR(w[1], 0.05, 1e-12);  // roll kept
  EXPECT_LT(std::abs(w[3]), 0.1);  // yaw given up (partly)
}

TEST(MixerBlockTest, ThrustToWeightLimitsEachRotorAndRollPitchComeFirst) {
  // thrust_to_weight 2: each rotor at most 2 m g / 4 = 3.262 N, 13.05 N in
  // all. Asking for 15 N with a roll torque: the roll torque is kept, the
  // total thrust gives way.
  QuadrotorParams v;
  v.thrust_to_weight = 2.0;
  const double t_max = 2.0 * v.mass_kg * v.gravity_mps2 / 4;
  Mixer m(v, MixerParams::Mode::kSaturated);
  auto c = m.CreateDefaultContext();
  c->FixInput(m.thrust_input(), 15.0);
  c->FixInput(m.torque_input(), Eigen::Vector3d(0.1, 0, 0));
  const Eigen::Vector4d T = m.rotor_thrust_output().Eval(*c);
  EXPECT_LE(T.maxCoeff(), t_max + 1e-12);
  EXPECT_LT(T.maxCoeff(), v.rotor_thrust_max_N);  // not the 4 N of rotor_thrust_max_N
  const Eigen::Vector4d w = m.achieved_wrench_output().Eval(*c);
  EXPECT_NEAR(w[1], 0.1, 1e-12);  // roll kept
  EXPECT_LT(w[0], 15.0);          // thrust given up
  EXPECT_GT(w[0], 4 * t_max - 1.5);
}

TEST(MixerBlockTest, RotorSpeedVehiclesGetSpeedCommands) {
  QuadrotorParams v;
  v.motor_model = MotorModel::kRotorSpeed;
  Mixer m(v, MixerParams::Mode::kIdeal);
  EXPECT_TRUE(m.rotor_speed_commands());
  EXPECT_EQ(m.rotor_thrust_output().name(), "rotor_speed_cmd_radps");
  auto c = m.CreateDefaultContext();
  const double W = v.mass_kg * v.gravity_mps2;
  c->FixInput(m.thrust_input(), W);
  c->FixInput(m.torque_input(), Eigen::Vector3d::Zero());
  const Eigen::Vector4d w = m.rotor_thrust_output().Eval(*c);
  // Hover: sqrt((m g / 4) / k) on every rotor.
  EXPECT_TRUE(w.isApprox(Eigen::Vector4d::Constant(std::sqrt(W / 4 / v.rotor_thrust_coefficient)),
                         1e-14));
  // A yaw torque larger than the rotors can give without pushing down: the
  // speeds stop at 0 (even for the ideal mixer: rotors cannot reverse), and
  // the achieved wrench says what is left.
  c->FixInput(m.torque_input(), Eigen::Vector3d(0, 0, 0.5));
  const Eigen::Vector4d w2 = m.rotor_thrust_output().Eval(*c);
  EXPECT_EQ(w2.minCoeff(), 0.0);
  const Eigen::Vector4d achieved = m.achieved_wrench_output().Eval(*c);
  EXPECT_LT(achieved[3], 0.5);
}

TEST(ReferenceSourceTest, SetpointStepAndMinimumJerk) {
  SetpointReference sp(Eigen::Vector3d(1, 2, 3), 0.5);
  auto c = sp.CreateDefaultContext();
  EXPECT_EQ(Eigen::Vector3d(sp.p_des_output().Eval(*c)), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(Eigen::Vector3d(sp.yaw_output().Eval(*c)), Eigen::Vector3d(0.5, 0, 0));

  StepReference st(Eigen::Vector3d::Zero(), 0, Eigen::Vector3d(0, 3, 0), 1.0, 2.0);
  EXPECT_EQ(st.Evaluate(1.999).p_W, Eigen::Vector3d::Zero());
  EXPECT_EQ(st.Evaluate(2.0).p_W, Eigen::Vector3d(0, 3, 0));
  EXPECT_EQ(st.Evaluate(2.0).yaw_rad, 1.0);

  MinimumJerkTrajectory mj({0, 2, 3}, {Eigen::Vector3d::Zero(), Eigen::Vector3d(2, 0, 0),
                                      Eigen::Vector3d(2, 1, 0)},
                           {0, 0, 1});
  // Midway through a segment the quintic is halfway, at its top speed
  // 15/8 * distance / T.
  EXPECT_TRUE(mj.Evaluate(1.0).p_W.isApprox(Eigen::Vector3d(1, 0, 0), 1e-15));
  EXPECT_TRUE(mj.Evaluate(1.0).v_W.isApprox(Eigen::Vector3d(15.0 / 8.0, 0, 0), 1e-14));
  EXPECT_TRUE(mj.Evaluate(2.0).v_W.isZero(1e-14));
  EXPECT_EQ(mj.Evaluate(5.0).p_W, Eigen::Vector3d(2, 1, 0));
  // Derivatives agree with central differences.
  for (double t : {0.4, 1.3, 2.6}) {
    const double h = 1e-5;
    const FlatReference a = mj.Evaluate(t - h), b = mj.Evaluate(t + h), m = mj.Evaluate(t);
    EXPECT_NEAR(((b.p_W - a.p_W) / (2 * h) - m.v_W).norm(), 0, 1e-8);
    EXPECT_NEAR(((b.v_W - a.v_W) / (2 * h) - m.a_W).norm(), 0, 1e-7);
    EXPECT_NEAR(((b.a_W - a.a_W) / (2 * h) - m.j_W).norm(), 0, 1e-6);
    EXPECT_NEAR(((b.j_W - a.j_W) / (2 * h) - m.s_W).norm(), 0, 1e-5);
    EXPECT_NEAR((b.yaw_rad - a.yaw_rad) / (2 * h) - m.yaw_rate_radps, 0, 1e-8);
  }
  try {
    MinimumJerkTrajectory bad({0, 0}, {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}, {0, 0});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "MinimumJerkTrajectory: times_s must increase strictly; "
                           "times_s[1] (0) <= times_s[0] (0)");
  }
}

}  // namespace
}  // namespace roterr
