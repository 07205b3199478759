#include "roterr/framework/errors.h"
#include "roterr/plants/rigid_body_dynamics.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/LU>
#include <gtest/gtest.h>

#include "roterr/blocks/quadrotor_params.h"
#include "rk4.h"

namespace roterr {
namespace {

using S = RigidBodyState;

constexpr double kPi = 3.14159265358979323846;

Eigen::Matrix<double, 13, 1> MakeState(const Eigen::Vector3d& p,
                                       const Eigen::Vector3d& v,
                                       const Eigen::Matrix3d& R,
                                       const Eigen::Vector3d& w) {
  Eigen::Matrix<double, 13, 1> x;
  SetRigidBodyState(p, v, R, w, x.data());
  return x;
}

Eigen::Matrix<double, 13, 1> Xdot(const QuadrotorParams& p,
                                  const Eigen::Matrix<double, 13, 1>& x,
                                  const Eigen::Vector4d& T,
                                  const Eigen::Vector3d& f = Eigen::Vector3d::Zero()) {
  Eigen::Matrix<double, 13, 1> xdot;
  RigidBodyDerivatives(p, x.data(), T, f, xdot.data());
  return xdot;
}

TEST(RigidBodyDynamicsTest, HoverHasNoAcceleration) {
  const QuadrotorParams p;
  const Eigen::Vector4d T =
      AllocationMatrix(p).inverse() *
      Eigen::Vector4d(p.mass_kg * p.gravity_mps2, 0, 0, 0);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(T(i), p.mass_kg * p.gravity_mps2 / 4, 1e-12);
  }
  const auto x = MakeState(Eigen::Vector3d(1, 2, 3), Eigen::Vector3d::Zero(),
                           Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
  const auto xdot = Xdot(p, x, T);
  EXPECT_LT(xdot.segment<3>(S::kVelocityW).norm(), 1e-9);
  EXPECT_LT(xdot.segment<3>(S::kAngularVelocityB).norm(), 1e-9);
  EXPECT_EQ(xdot.segment<3>(S::kPositionW).norm(), 0.0);
  EXPECT_EQ(xdot.segment<4>(S::kQuaternionWB).norm(), 0.0);
}

TEST(RigidBodyDynamicsTest, GoldenValuesByHand) {
  QuadrotorParams p;
  p.linear_drag_coefficient_Ns_per_m = 0.2;
  const double m = p.mass_kg;
  // Rolled 90 deg about x: body z points along world -y.
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const auto x = MakeState(Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 0, 0), R,
                           Eigen::Vector3d(1, 1, 0));
  const Eigen::Vector4d T(1.0, 0.8, 0.5, 0.5);
  const auto xdot = Xdot(p, x, T, Eigen::Vector3d(0, 0.3, 0));
  // v_dot = (R e3 * 2.8 N + f_ext - c v) / m - g e3.
  EXPECT_NEAR(xdot(S::kVelocityW + 0), -0.2 / m, 1e-12);
  EXPECT_NEAR(xdot(S::kVelocityW + 1), (-2.8 + 0.3) / m, 1e-12);
  EXPECT_NEAR(xdot(S::kVelocityW + 2), -p.gravity_mps2, 1e-12);
  // tau = (y (T0 + T1 - T2 - T3), x (-T0 + T1 + T2 - T3),
  // 0.015 (T0 - T1 + T2 - T3)) = (0.8 y, -0.2 x, 0.003);
  // w x J w = (1,1,0) x (0.005, 0.007, 0) = (0, 0, 0.002).
  const double y = 0.153 * std::sin(0.88);
  const double x_arm = 0.153 * std::cos(0.88);
  const double tau_y = -0.2 * x_arm;
  const double tau_z = 0.003;
  EXPECT_NEAR(xdot(S::kAngularVelocityB + 0), 0.8 * y / 0.005, 1e-12);
  EXPECT_NEAR(xdot(S::kAngularVelocityB + 1), tau_y / 0.007, 1e-12);
  EXPECT_NEAR(xdot(S::kAngularVelocityB + 2), (tau_z - 0.002) / 0.006, 1e-12);
}

TEST(RigidBodyDynamicsTest, QuaternionRateAndNormalisation) {
  const QuadrotorParams p;
  auto x = MakeState(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                     Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 1));
  // Yawing at 1 rad/s from identity: q_dot = 1/2 (1,0,0,0) (x) (0,0,0,1).
  auto xdot = Xdot(p, x, Eigen::Vector4d::Zero());
  EXPECT_EQ(xdot.segment<4>(S::kQuaternionWB),
            Eigen::Vector4d(0, 0, 0, 0.5));

  // A stored quaternion of norm 2 gives the same rotation (thrust direction)
  // but twice the quaternion rate.
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())
          .toRotationMatrix();
  x = MakeState(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), R,
                Eigen::Vector3d(0.1, 0.2, 0.3));
  auto x2 = x;
  x2.segment<4>(S::kQuaternionWB) *= 2.0;
  const Eigen::Vector4d T = Eigen::Vector4d::Constant(1.0);
  xdot = Xdot(p, x, T);
  const auto xdot2 = Xdot(p, x2, T);
  EXPECT_LT((RigidBodyRotationWB(x2.data()) - R).norm(), 1e-15);
  EXPECT_LT((xdot2.segment<3>(S::kVelocityW) - xdot.segment<3>(S::kVelocityW))
                .norm(),
            1e-14);
  EXPECT_LT((xdot2.segment<4>(S::kQuaternionWB) -
             2.0 * xdot.segment<4>(S::kQuaternionWB))
                .norm(),
            1e-15);
  // The state itself is not touched.
  EXPECT_EQ(x2.segment<4>(S::kQuaternionWB).norm(),
            2.0 * x.segment<4>(S::kQuaternionWB).norm());
}

TEST(RigidBodyDynamicsTest, StateRoundTrip) {
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(2.5, Eigen::Vector3d(-1, 0.5, 2).normalized())
          .toRotationMatrix();
  const auto x = MakeState(Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(4, 5, 6),
                           R, Eigen::Vector3d(7, 8, 9));
  EXPECT_EQ(x.segment<3>(S::kPositionW), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(x.segment<3>(S::kVelocityW), Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(x.segment<3>(S::kAngularVelocityB), Eigen::Vector3d(7, 8, 9));
  EXPECT_GE(x(S::kQuaternionWB), 0.0);
  EXPECT_LT((RigidBodyRotationWB(x.data()) - R).norm(), 1e-15);
}

TEST(RigidBodyDynamicsTest, RejectsNonRotations) {
  Eigen::Matrix<double, 13, 1> x;
  Eigen::Matrix3d M = Eigen::Matrix3d::Identity();
  M(2, 2) = -1;  // a reflection
  try {
    SetRigidBodyState(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), M,
                      Eigen::Vector3d::Zero(), x.data());
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "SetRigidBodyState: R_WB (1 0 0; 0 1 0; 0 0 -1) must be a "
                  "rotation matrix"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(SetRigidBodyState(Eigen::Vector3d::Zero(),
                                 Eigen::Vector3d::Zero(),
                                 1.1 * Eigen::Matrix3d::Identity(),
                                 Eigen::Vector3d::Zero(), x.data()),
               InputError);
}

TEST(RigidBodyDynamicsTest, FreeFall) {
  const QuadrotorParams p;
  // A tumble must not leak into the translation when no thrust acts.
  auto x = MakeState(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                     Eigen::Matrix3d::Identity(), Eigen::Vector3d(1, -2, 3));
  testing::Rk4 rk4(S::kSize);
  const auto f = [&](double, const double* xs, double* xdot) {
    RigidBodyDerivatives(p, xs, Eigen::Vector4d::Zero(),
                         Eigen::Vector3d::Zero(), xdot);
  };
  const double h = 1e-3;
  double worst = 0.0;
  for (int k = 1; k <= 2000; ++k) {
    rk4.Step(f, (k - 1) * h, h, x.data());
    const double t = k * h;
    worst = std::max(worst, std::abs(x(2) + 0.5 * p.gravity_mps2 * t * t));
    worst = std::max(worst, std::abs(x(5) + p.gravity_mps2 * t));
    worst = std::max(worst, x.head<2>().norm());
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(RigidBodyDynamicsTest, TorqueFreeTumbleConservesEnergyAndMomentum) {
  const QuadrotorParams p;  // diag(0.005, 0.007, 0.006): all different
  const Eigen::Matrix3d& J = p.inertia_kgm2;
  // Mostly about the intermediate axis (z): the unstable, flipping spin.
  auto x = MakeState(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                     Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.1, 0.2, 5.0));
  const auto energy = [&](const Eigen::Matrix<double, 13, 1>& s) {
    const Eigen::Vector3d w = s.segment<3>(S::kAngularVelocityB);
    return 0.5 * w.dot(J * w);
  };
  const auto momentum_W = [&](const Eigen::Matrix<double, 13, 1>& s) {
    const Eigen::Vector3d w = s.segment<3>(S::kAngularVelocityB);
    return Eigen::Vector3d(RigidBodyRotationWB(s.data()) * (J * w));
  };
  const double E0 = energy(x);
  const Eigen::Vector3d L0 = momentum_W(x);
  testing::Rk4 rk4(S::kSize);
  const auto f = [&](double, const double* xs, double* xdot) {
    RigidBodyDerivatives(p, xs, Eigen::Vector4d::Zero(),
                         Eigen::Vector3d::Zero(), xdot);
  };
  const double h = 1e-4;
  double worst_E = 0.0;
  double worst_L = 0.0;
  double min_wz = 5.0;
  for (int k = 1; k <= 100000; ++k) {
    rk4.Step(f, (k - 1) * h, h, x.data());
    if (k % 100 == 0) {
      worst_E = std::max(worst_E, std::abs(energy(x) - E0) / E0);
      worst_L = std::max(worst_L, (momentum_W(x) - L0).norm() / L0.norm());
      min_wz = std::min(min_wz, x(S::kAngularVelocityB + 2));
    }
  }
  EXPECT_LT(worst_E, 1e-8);
  EXPECT_LT(worst_L, 1e-8);
  EXPECT_LT(min_wz, -4.0) << "the spin should flip over within 10 s";
}

}  // namespace
}  // namespace roterr
