#include "roterr/framework/errors.h"
#include "roterr/plants/simbody_quadrotor.h"

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include "roterr/blocks/quadrotor_params.h"
#include "roterr/plants/rigid_body_dynamics.h"
#include "rk4.h"

namespace roterr {
namespace {

using RotorModel = SimbodyQuadrotorModel::RotorModel;
constexpr double kPi = 3.14159265358979323846;

static_assert(!std::is_copy_constructible_v<SimbodyQuadrotorModel>);
static_assert(!std::is_copy_assignable_v<SimbodyQuadrotorModel>);
static_assert(std::is_nothrow_move_constructible_v<SimbodyQuadrotorModel>);
static_assert(std::is_nothrow_move_assignable_v<SimbodyQuadrotorModel>);

// Angle of the rotation between two attitudes, accurate for tiny angles.
double AngleBetween(const Eigen::Matrix3d& R1, const Eigen::Matrix3d& R2) {
  const Eigen::Quaterniond q(R1.transpose() * R2);
  return 2.0 * std::atan2(q.vec().norm(), std::abs(q.w()));
}

Eigen::Vector4d HoverThrusts(const QuadrotorParams& p) {
  return AllocationMatrix(p).inverse() *
         Eigen::Vector4d(p.mass_kg * p.gravity_mps2, 0, 0, 0);
}

std::vector<double> Derivatives(SimbodyQuadrotorModel* model,
                                const std::vector<double>& x,
                                const Eigen::Vector4d& T,
                                const Eigen::Vector3d& f = Eigen::Vector3d::Zero()) {
  std::vector<double> xdot(model->num_states());
  model->CalcDerivatives(x.data(), T, f, xdot.data());
  return xdot;
}

// Frame angular acceleration expressed in B, from Simbody's udot (w_dot in
// W) at a state with R_WB.
Eigen::Vector3d AngularAccelerationB(const SimbodyQuadrotorModel& model,
                                     const std::vector<double>& x,
                                     const std::vector<double>& xdot) {
  Eigen::Matrix3d R;
  model.ReadOutputs(x.data(), nullptr, nullptr, &R, nullptr);
  return R.transpose() *
         Eigen::Map<const Eigen::Vector3d>(xdot.data() + model.num_q());
}

class SimbodyQuadrotorTest : public ::testing::TestWithParam<RotorModel> {};

INSTANTIATE_TEST_SUITE_P(BothRotorModels, SimbodyQuadrotorTest,
                         ::testing::Values(RotorModel::kForces,
                                           RotorModel::kBodies),
                         [](const auto& param_info) {
                           return param_info.param == RotorModel::kForces
                                      ? std::string("Forces")
                                      : std::string("Bodies");
                         });

TEST(SimbodyQuadrotorLayoutTest, StateSizes) {
  const QuadrotorParams p;
  const SimbodyQuadrotorModel forces(p, RotorModel::kForces);
  EXPECT_EQ(forces.num_q(), 7);
  EXPECT_EQ(forces.num_u(), 6);
  EXPECT_EQ(forces.num_states(), 13);
  const SimbodyQuadrotorModel bodies(p, RotorModel::kBodies);
  EXPECT_EQ(bodies.num_q(), 11);
  EXPECT_EQ(bodies.num_u(), 10);
  EXPECT_EQ(bodies.num_states(), 21);
}

TEST(SimbodyQuadrotorLayoutTest, RejectsBadConstruction) {
  QuadrotorParams p;
  p.mass_kg = -1;
  try {
    SimbodyQuadrotorModel model(p, RotorModel::kForces);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "QuadrotorParams: mass_kg (-1) must be finite and > 0");
  }
  try {
    SimbodyQuadrotorModel model(QuadrotorParams(), RotorModel::kBodies, 0.0);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "rotor_speed_tracking_rate_per_s (0) must be finite and > 0"),
              std::string::npos)
        << e.what();
  }
  // Rotors heavier than the whole vehicle's yaw inertia allows.
  p = QuadrotorParams();
  p.rotor_spin_inertia_kgm2 = 2e-3;
  EXPECT_NO_THROW(SimbodyQuadrotorModel(p, RotorModel::kForces));
  try {
    SimbodyQuadrotorModel model(p, RotorModel::kBodies);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("the frame inertia without the rotors"),
              std::string::npos)
        << e.what();
  }
}

TEST_P(SimbodyQuadrotorTest, InitialStateRoundTrip) {
  const QuadrotorParams p;
  const SimbodyQuadrotorModel model(p, GetParam());
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(2.0, Eigen::Vector3d(1, -2, 0.5).normalized())
          .toRotationMatrix();
  const Eigen::Vector4d T(1.0, 2.0, 0.5, 3.0);
  std::vector<double> x(model.num_states());
  model.SetInitialState(Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(4, 5, 6), R,
                        Eigen::Vector3d(0.1, 0.2, 0.3), T, x.data());
  Eigen::Vector3d p_W, v_W, w_B;
  Eigen::Matrix3d R_WB;
  model.ReadOutputs(x.data(), &p_W, &v_W, &R_WB, &w_B);
  EXPECT_EQ(p_W, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(v_W, Eigen::Vector3d(4, 5, 6));
  EXPECT_LT((R_WB - R).norm(), 1e-15);
  EXPECT_LT((w_B - Eigen::Vector3d(0.1, 0.2, 0.3)).norm(), 1e-15);
  // Simbody's own layout: w_W (not w_B) starts at x[nq].
  EXPECT_LT((Eigen::Map<const Eigen::Vector3d>(x.data() + model.num_q()) -
             R * Eigen::Vector3d(0.1, 0.2, 0.3))
                .norm(),
            1e-15);
  const Eigen::Vector4d rates = model.ReadRotorRates(x.data());
  if (GetParam() == RotorModel::kBodies) {
    for (int i = 0; i < 4; ++i) {
      EXPECT_NEAR(rates(i),
                  p.spin_directions(i) *
                      std::sqrt(T(i) / p.rotor_thrust_coefficient),
                  1e-9)
          << i;
    }
    EXPECT_LT(rates(0), 0);  // rotor 0 spins clockwise (-z_B)
  } else {
    EXPECT_EQ(rates, Eigen::Vector4d::Zero());
  }
  EXPECT_THROW(model.SetInitialState(Eigen::Vector3d::Zero(),
                                     Eigen::Vector3d::Zero(),
                                     2.0 * Eigen::Matrix3d::Identity(),
                                     Eigen::Vector3d::Zero(), T, x.data()),
               InputError);
}

TEST_P(SimbodyQuadrotorTest, HoverHasNoAcceleration) {
  const QuadrotorParams p;
  SimbodyQuadrotorModel model(p, GetParam());
  const Eigen::Vector4d T = HoverThrusts(p);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(T(i), p.mass_kg * p.gravity_mps2 / 4, 1e-12);
  }
  std::vector<double> x(model.num_states());
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  model.SetInitialState(Eigen::Vector3d(1, 2, 3), Eigen::Vector3d::Zero(), R,
                        Eigen::Vector3d::Zero(), T, x.data());
  const std::vector<double> xdot = Derivatives(&model, x, T);
  // Every udot (frame and rotors) vanishes; so does every qdot except the
  // rotor angles, which turn at their hover rates.
  for (int i = 0; i < model.num_u(); ++i) {
    EXPECT_LT(std::abs(xdot[model.num_q() + i]), 1e-9) << "udot " << i;
  }
  for (int i = 0; i < 7; ++i) EXPECT_EQ(xdot[i], 0.0) << "qdot " << i;
}

TEST_P(SimbodyQuadrotorTest, InputsAreReadFromTheStateEveryCall) {
  // Same x, different inputs: a cached force would give the same answer.
  const QuadrotorParams p;
  SimbodyQuadrotorModel model(p, GetParam());
  const Eigen::Vector4d T = HoverThrusts(p);
  std::vector<double> x(model.num_states());
  model.SetInitialState(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                        Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), T,
                        x.data());
  const int az = model.num_q() + 5;  // v_W z rate
  EXPECT_NEAR(Derivatives(&model, x, T)[az], 0.0, 1e-9);
  EXPECT_NEAR(Derivatives(&model, x, 2.0 * T)[az], p.gravity_mps2, 1e-9);
  EXPECT_NEAR(Derivatives(&model, x, T, Eigen::Vector3d(0, 0, 1.33))[az],
              1.33 / p.mass_kg, 1e-9);
  EXPECT_NEAR(Derivatives(&model, x, T)[az], 0.0, 1e-9);
}

TEST_P(SimbodyQuadrotorTest, FreeFall) {
  const QuadrotorParams p;
  SimbodyQuadrotorModel model(p, GetParam());
  std::vector<double> x(model.num_states());
  model.SetInitialState(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                        Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(),
                        Eigen::Vector4d::Zero(), x.data());
  testing::Rk4 rk4(model.num_states());
  const auto f = [&](double, const double* xs, double* xdot) {
    model.CalcDerivatives(xs, Eigen::Vector4d::Zero(), Eigen::Vector3d::Zero(),
                          xdot);
  };
  const double h = 1e-3;
  double worst = 0.0;
  for (int k = 1; k <= 2000; ++k) {
    rk4.Step(f, (k - 1) * h, h, x.data());
    const double t = k * h;
    Eigen::Vector3d p_W, v_W;
    model.ReadOutputs(x.data(), &p_W, &v_W, nullptr, nullptr);
    worst = std::max(worst, std::abs(p_W.z() + 0.5 * p.gravity_mps2 * t * t));
    worst = std::max(worst, std::abs(v_W.z() + p.gravity_mps2 * t));
    worst = std::max(worst, p_W.head<2>().norm());
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(SimbodyQuadrotorPhysicsTest, TorqueFreeTumbleConservesEnergyAndMomentum) {
  const QuadrotorParams p;
  const Eigen::Matrix3d& J = p.inertia_kgm2;
  SimbodyQuadrotorModel model(p, RotorModel::kForces);
  std::vector<double> x(model.num_states());
  model.SetInitialState(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                        Eigen::Matrix3d::Identity(),
                        Eigen::Vector3d(0.1, 0.2, 5.0), Eigen::Vector4d::Zero(),
                        x.data());
  double min_wz = 5.0;
  const auto energy_and_momentum = [&](double* E, Eigen::Vector3d* L_W) {
    Eigen::Matrix3d R;
    Eigen::Vector3d w;
    model.ReadOutputs(x.data(), nullptr, nullptr, &R, &w);
    *E = 0.5 * w.dot(J * w);
    *L_W = R * (J * w);
    min_wz = std::min(min_wz, w.z());
  };
  double E0;
  Eigen::Vector3d L0;
  energy_and_momentum(&E0, &L0);
  testing::Rk4 rk4(model.num_states());
  const auto f = [&](double, const double* xs, double* xdot) {
    model.CalcDerivatives(xs, Eigen::Vector4d::Zero(), Eigen::Vector3d::Zero(),
                          xdot);
  };
  const double h = 5e-4;
  double worst_E = 0.0;
  double worst_L = 0.0;
  double worst_q = 0.0;  // | |q| - 1 | of the integrated quaternion, x[0..4)
  for (int k = 1; k <= 20000; ++k) {
    rk4.Step(f, (k - 1) * h, h, x.data());
    worst_q = std::max(worst_q, std::abs(Eigen::Map<const Eigen::Vector4d>(x.data()).norm() - 1));
    if (k % 20 == 0) {
      double E;
      Eigen::Vector3d L;
      energy_and_momentum(&E, &L);
      worst_E = std::max(worst_E, std::abs(E - E0) / E0);
      worst_L = std::max(worst_L, (L - L0).norm() / L0.norm());
    }
  }
  EXPECT_LT(worst_E, 1e-8);
  EXPECT_LT(worst_L, 1e-8);
  // 10 s of a 5 rad/s tumble without projecting the quaternion back onto
  // |q| = 1 (docs/simbody.md states this bound).
  EXPECT_LT(worst_q, 1e-9) << worst_q;
  EXPECT_LT(min_wz, -4.0) << "the spin about the intermediate axis should flip";
}

TEST(SimbodyQuadrotorPhysicsTest, ForcesModelMatchesRigidBody) {
  QuadrotorParams p;
  p.linear_drag_coefficient_Ns_per_m = 0.05;
  const Eigen::Vector3d f_ext(0.01, -0.02, 0.005);
  SimbodyQuadrotorModel model(p, RotorModel::kForces);
  const double hover = p.mass_kg * p.gravity_mps2 / 4;
  // Different frequencies and phases per rotor: every torque axis moves.
  const auto thrust = [&](double t) {
    const double freq[4] = {0.7, 1.1, 1.3, 1.9};
    Eigen::Vector4d T;
    for (int i = 0; i < 4; ++i) {
      T(i) = hover * (1.0 + 0.03 * std::sin(2 * kPi * freq[i] * t + i));
    }
    return T;
  };
  const Eigen::Matrix3d R0 =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 1, 0).normalized())
          .toRotationMatrix();
  const Eigen::Vector3d p0(0.5, -1, 2), v0(0.2, 0.1, -0.3), w0(0.4, -0.2, 0.3);

  std::vector<double> xs(model.num_states());
  model.SetInitialState(p0, v0, R0, w0, thrust(0), xs.data());
  Eigen::Matrix<double, 13, 1> xr;
  SetRigidBodyState(p0, v0, R0, w0, xr.data());

  testing::Rk4 rk4_s(model.num_states());
  testing::Rk4 rk4_r(RigidBodyState::kSize);
  const auto fs = [&](double t, const double* x, double* xdot) {
    model.CalcDerivatives(x, thrust(t), f_ext, xdot);
  };
  const auto fr = [&](double t, const double* x, double* xdot) {
    RigidBodyDerivatives(p, x, thrust(t), f_ext, xdot);
  };
  const double h = 1e-3;
  double worst_p = 0.0, worst_R = 0.0, worst_v = 0.0, worst_w = 0.0;
  double total_angle = 0.0;
  for (int k = 1; k <= 5000; ++k) {
    rk4_s.Step(fs, (k - 1) * h, h, xs.data());
    rk4_r.Step(fr, (k - 1) * h, h, xr.data());
    Eigen::Vector3d p_W, v_W, w_B;
    Eigen::Matrix3d R_WB;
    model.ReadOutputs(xs.data(), &p_W, &v_W, &R_WB, &w_B);
    const Eigen::Matrix3d R_r = RigidBodyRotationWB(xr.data());
    worst_p = std::max(worst_p, (p_W - xr.segment<3>(0)).norm());
    worst_v = std::max(worst_v, (v_W - xr.segment<3>(3)).norm());
    worst_w = std::max(worst_w, (w_B - xr.segment<3>(10)).norm());
    worst_R = std::max(worst_R, AngleBetween(R_WB, R_r));
    total_angle = std::max(total_angle, AngleBetween(R0, R_r));
  }
  EXPECT_LT(worst_p, 1e-8);
  EXPECT_LT(worst_R, 1e-8);
  EXPECT_LT(worst_v, 1e-8);
  EXPECT_LT(worst_w, 1e-8);
  EXPECT_GT(total_angle, 0.5) << "the test should exercise real rotation";
}

// kBodies, by hand. Total angular momentum about the centre of mass, in B:
//   H = J w + h e3,  h = J_r sum_i omega_i  (omega_i: rotor rates relative
// to the frame; J includes the rotors locked to it).
// Euler: J w_dot + h_dot e3 + w x (J w) + w x (h e3) = tau.
// Each rotor alone about its axis: J_r (w_dot_z + omega_dot_i) = motor_i,
// and motor_i = 0 when omega_i equals its command. So h_dot = -4 J_r w_dot_z,
// and with w = (w_x, 0, 0) (principal axis, w x J w = 0), w x (h e3) =
// (0, -w_x h, 0):
//   w_dot_x = tau_x / J_xx
//   w_dot_y = (tau_y + w_x h) / J_yy                (the gyroscopic term)
//   w_dot_z = tau_z / (J_zz - 4 J_r)                (rotors keep spinning)
TEST(SimbodyQuadrotorPhysicsTest, GyroscopicTorqueOfSpinningRotors) {
  const QuadrotorParams p;
  SimbodyQuadrotorModel model(p, RotorModel::kBodies);
  // Clockwise rotors (0, 2) faster than counter-clockwise ones: net rotor
  // momentum along -z_B. Opposite pairs equal: no thrust torque in x, y.
  const Eigen::Vector4d T(2.0, 1.0, 2.0, 1.0);
  const double wx = 2.0;
  std::vector<double> x(model.num_states());
  model.SetInitialState(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                        Eigen::Matrix3d::Identity(), Eigen::Vector3d(wx, 0, 0),
                        T, x.data());
  const double k = p.rotor_thrust_coefficient;
  const double J_r = p.rotor_spin_inertia_kgm2;
  const double h = J_r * (2 * std::sqrt(1.0 / k) - 2 * std::sqrt(2.0 / k));
  ASSERT_LT(h, 0.0);
  const double tau_z = 0.015 * (2.0 - 1.0 + 2.0 - 1.0);
  const std::vector<double> xdot = Derivatives(&model, x, T);
  const Eigen::Vector3d w_dot = AngularAccelerationB(model, x, xdot);
  EXPECT_NEAR(w_dot.x(), 0.0, 1e-9);
  const double expected_y = wx * h / 0.007;  // -5.80 rad/s^2
  EXPECT_NEAR(w_dot.y(), expected_y, 1e-9 * std::abs(expected_y));
  const double expected_z = tau_z / (0.006 - 4 * J_r);
  EXPECT_NEAR(w_dot.z(), expected_z, 1e-9 * expected_z);
  // The forces-only model has no gyroscopic term and the locked inertia.
  SimbodyQuadrotorModel forces(p, RotorModel::kForces);
  std::vector<double> xf(forces.num_states());
  forces.SetInitialState(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                         Eigen::Matrix3d::Identity(),
                         Eigen::Vector3d(wx, 0, 0), T, xf.data());
  const Eigen::Vector3d w_dot_f =
      AngularAccelerationB(forces, xf, Derivatives(&forces, xf, T));
  EXPECT_NEAR(w_dot_f.y(), 0.0, 1e-12);
  EXPECT_NEAR(w_dot_f.z(), tau_z / 0.006, 1e-9);
}

// A rotor below its commanded rate is driven by its motor with
// J_r K (omega_cmd - omega) = 3e-5 * 1000 * (-10) for rotor 1 (spin +1,
// 10 rad/s slow: torque +0.3 N m on the rotor about z_B); the frame gets
// -0.3 N m: w_dot_z = -0.3 / (J_zz - 4 J_r), and the rotor accelerates by
// 0.3 / J_r - w_dot_z.
TEST(SimbodyQuadrotorPhysicsTest, RotorAccelerationReactsOnTheFrame) {
  const QuadrotorParams p;
  SimbodyQuadrotorModel model(p, RotorModel::kBodies);
  const Eigen::Vector4d T = HoverThrusts(p);
  std::vector<double> x(model.num_states());
  model.SetInitialState(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                        Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), T,
                        x.data());
  const int rotor_u = model.num_q() + 6;
  x[rotor_u + 1] -= 10.0;
  const double J_r = p.rotor_spin_inertia_kgm2;
  const double motor = J_r * SimbodyQuadrotorModel::kDefaultRotorSpeedTrackingRatePerS * 10.0;
  const std::vector<double> xdot = Derivatives(&model, x, T);
  const Eigen::Vector3d w_dot = AngularAccelerationB(model, x, xdot);
  const double expected_z = -motor / (0.006 - 4 * J_r);
  EXPECT_NEAR(w_dot.z(), expected_z, 1e-9 * std::abs(expected_z));
  EXPECT_NEAR(w_dot.head<2>().norm(), 0.0, 1e-9);
  EXPECT_NEAR(xdot[rotor_u + 1], motor / J_r - expected_z, 1e-6);
  EXPECT_NEAR(xdot[rotor_u + 0], -expected_z, 1e-6);
}

TEST(SimbodyQuadrotorPhysicsTest, RotorRatesFollowTheThrust) {
  const QuadrotorParams p;
  SimbodyQuadrotorModel model(p, RotorModel::kBodies);
  std::vector<double> x(model.num_states());
  model.SetInitialState(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                        Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(),
                        HoverThrusts(p), x.data());
  const Eigen::Vector4d T = Eigen::Vector4d::Constant(2.5);
  testing::Rk4 rk4(model.num_states());
  const auto f = [&](double, const double* xs, double* xdot) {
    model.CalcDerivatives(xs, T, Eigen::Vector3d::Zero(), xdot);
  };
  for (int k = 0; k < 50; ++k) rk4.Step(f, k * 1e-3, 1e-3, x.data());
  const Eigen::Vector4d expected = model.RotorRatesForThrust(T);
  EXPECT_LT((model.ReadRotorRates(x.data()) - expected).cwiseAbs().maxCoeff(),
            1e-6 * expected.cwiseAbs().maxCoeff());
  // Equal steps on both spin directions: the reactions cancel, no yaw.
  Eigen::Vector3d w_B;
  model.ReadOutputs(x.data(), nullptr, nullptr, nullptr, &w_B);
  EXPECT_LT(w_B.norm(), 1e-9);
}

TEST(SimbodyQuadrotorPhysicsTest, MovedModelKeepsWorking) {
  const QuadrotorParams p;
  SimbodyQuadrotorModel a(p, RotorModel::kBodies);
  std::vector<double> x(a.num_states());
  a.SetInitialState(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                    Eigen::Matrix3d::Identity(), Eigen::Vector3d(1, 2, 3),
                    HoverThrusts(p), x.data());
  const std::vector<double> before = Derivatives(&a, x, HoverThrusts(p));
  SimbodyQuadrotorModel b(std::move(a));
  EXPECT_EQ(Derivatives(&b, x, HoverThrusts(p)), before);
  SimbodyQuadrotorModel c(p, RotorModel::kBodies);
  c = std::move(b);
  EXPECT_EQ(Derivatives(&c, x, HoverThrusts(p)), before);
}

}  // namespace
}  // namespace roterr

namespace roterr {
namespace {

// The default derivative path (forces computed by the model, Simbody's
// operators) against the force-element path that realizes Acceleration:
// the same derivatives at random states and inputs, with drag, an
// external force, rotor offsets above the centre of mass and spinning
// rotors, so every force term is exercised.
TEST_P(SimbodyQuadrotorTest, OperatorPathGivesTheForceElementDerivatives) {
  QuadrotorParams p;
  p.linear_drag_coefficient_Ns_per_m = 0.3;
  for (int i = 0; i < 4; ++i) p.rotor_positions_m_B(2, i) = 0.02;
  using Path = SimbodyQuadrotorModel::DerivativePath;
  SimbodyQuadrotorModel fast(p, GetParam(), SimbodyQuadrotorModel::kDefaultRotorSpeedTrackingRatePerS,
                             Path::kOperators);
  SimbodyQuadrotorModel reference(p, GetParam(),
                                  SimbodyQuadrotorModel::kDefaultRotorSpeedTrackingRatePerS,
                                  Path::kRealizeAcceleration);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0, scale = 0;
  for (int k = 0; k < 200; ++k) {
    const Eigen::Quaterniond q = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized();
    std::vector<double> x(fast.num_states());
    fast.SetInitialState(Eigen::Vector3d(u(rng), u(rng), u(rng)),
                         Eigen::Vector3d(3 * u(rng), 3 * u(rng), 3 * u(rng)),
                         q.toRotationMatrix(), Eigen::Vector3d(5 * u(rng), 5 * u(rng), 5 * u(rng)),
                         Eigen::Vector4d(2 + u(rng), 2 + u(rng), 2 + u(rng), 2 + u(rng)), x.data());
    if (GetParam() == RotorModel::kBodies)
      for (int i = 0; i < 4; ++i) x[fast.num_q() + 6 + i] *= 1 + 0.2 * u(rng);  // off command
    const Eigen::Vector4d T(1.5 + u(rng), 1.5 + u(rng), 1.5 + u(rng), 1.5 + u(rng));
    const Eigen::Vector3d f_ext(u(rng), u(rng), u(rng));
    const std::vector<double> a = Derivatives(&fast, x, T, f_ext);
    const std::vector<double> b = Derivatives(&reference, x, T, f_ext);
    for (size_t i = 0; i < a.size(); ++i) {
      worst = std::max(worst, std::abs(a[i] - b[i]));
      scale = std::max(scale, std::abs(b[i]));
    }
  }
  EXPECT_GT(scale, 1.0);  // the derivatives are not all small
  EXPECT_LT(worst, 1e-12 * scale);
}

}  // namespace
}  // namespace roterr
