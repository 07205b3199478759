#include "roterr/framework/errors.h"
#include "roterr/blocks/mixer_math.h"

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include <Eigen/LU>
#include <gtest/gtest.h>

namespace roterr {
namespace {

// The allocation of the default vehicle, written out by hand from the
// documented layout (blocks/quadrotor_params.h) so that blocks/ tests do
// not depend on plants/: rotors 0 front-left, 1 back-left, 2 back-right,
// 3 front-right; spins (-1, +1, -1, +1); drag ratio 0.015 m.
Eigen::Matrix4d HandAllocation() {
  const double x = 0.153 * std::cos(0.88);
  const double y = 0.153 * std::sin(0.88);
  const double k = 0.015;
  Eigen::Matrix4d A;
  A << 1, 1, 1, 1,
       y, y, -y, -y,
       -x, x, x, -x,
       k, -k, k, -k;
  return A;
}

constexpr double kMin = 0.0;
constexpr double kMax = 4.0;
const double kHoverN = 0.665 * 9.81;

class MixerMathTest : public ::testing::Test {
 protected:
  const Eigen::Matrix4d A_ = HandAllocation();
  const Eigen::Matrix4d A_inv_ = A_.inverse();
};

TEST_F(MixerMathTest, IdealMixThenWrenchGivesTheCommandBack) {
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    const double F = 20.0 * u(rng);  // negative thrust allowed
    const Eigen::Vector3d tau(u(rng), u(rng), 0.1 * u(rng));
    const Eigen::Vector4d w = Wrench(A_, MixIdeal(A_inv_, F, tau));
    EXPECT_NEAR(w(0), F, 1e-12) << "seed 12345, trial " << trial;
    EXPECT_LT((w.tail<3>() - tau).norm(), 1e-12) << "trial " << trial;
  }
}

TEST_F(MixerMathTest, TorqueSignsMatchTheRotorLayout) {
  // Positive roll torque: the +y rotors (0 front-left, 1 back-left) push
  // harder than the -y ones.
  Eigen::Vector4d T = MixIdeal(A_inv_, kHoverN, Eigen::Vector3d(0.01, 0, 0));
  EXPECT_GT(T(0), T(3));
  EXPECT_GT(T(1), T(2));
  EXPECT_NEAR(T(0), T(1), 1e-12);
  // Positive pitch torque (nose down): the back rotors (1, 2) push harder.
  T = MixIdeal(A_inv_, kHoverN, Eigen::Vector3d(0, 0.01, 0));
  EXPECT_GT(T(1), T(0));
  EXPECT_GT(T(2), T(3));
  // Positive yaw torque: the clockwise rotors (0, 2) push harder, their
  // drag reacting counter-clockwise on the frame.
  T = MixIdeal(A_inv_, kHoverN, Eigen::Vector3d(0, 0, 0.01));
  EXPECT_GT(T(0), T(1));
  EXPECT_GT(T(2), T(3));
  EXPECT_NEAR(T(0), T(2), 1e-12);
}

TEST_F(MixerMathTest, SaturatedEqualsIdealWhenFeasible) {
  const Eigen::Vector3d tau(0.02, -0.03, 0.005);
  MixSaturationInfo info;
  const Eigen::Vector4d T =
      MixSaturated(A_inv_, kHoverN, tau, kMin, kMax, &info);
  EXPECT_LT((T - MixIdeal(A_inv_, kHoverN, tau)).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(info.roll_pitch_scale, 1.0);
  EXPECT_EQ(info.yaw_scale, 1.0);
  EXPECT_NEAR(info.thrust_N, kHoverN, 1e-12);
}

TEST_F(MixerMathTest, GivesUpYawFirst) {
  // Hover plus a yaw torque far beyond what the rotors can make while
  // holding thrust: yaw is cut, thrust and roll/pitch are kept exactly.
  const Eigen::Vector3d tau(0.01, 0.0, 0.5);
  MixSaturationInfo info;
  const Eigen::Vector4d T =
      MixSaturated(A_inv_, kHoverN, tau, kMin, kMax, &info);
  const Eigen::Vector4d w = Wrench(A_, T);
  EXPECT_NEAR(w(0), kHoverN, 1e-12);
  EXPECT_NEAR(w(1), 0.01, 1e-12);
  EXPECT_NEAR(w(2), 0.0, 1e-12);
  EXPECT_GT(w(3), 0.0);           // still yawing the right way
  EXPECT_LT(w(3), 0.5 * 0.2);     // but far less than asked
  EXPECT_NEAR(w(3), info.yaw_scale * 0.5, 1e-12);
  EXPECT_EQ(info.roll_pitch_scale, 1.0);
  // The most loaded rotor touches a limit: no yaw was given away needlessly.
  EXPECT_NEAR(std::min(T.minCoeff() - kMin, kMax - T.maxCoeff()), 0.0, 1e-12);
}

TEST_F(MixerMathTest, GivesUpThrustBeforeRollPitch) {
  // Near full thrust a large roll torque only fits if the total drops.
  const double F = 15.5;  // 3.875 N per rotor
  const Eigen::Vector3d tau(0.2, 0.0, 0.05);
  MixSaturationInfo info;
  const Eigen::Vector4d T = MixSaturated(A_inv_, F, tau, kMin, kMax, &info);
  const Eigen::Vector4d w = Wrench(A_, T);
  EXPECT_NEAR(w(1), 0.2, 1e-12);  // roll kept in full
  EXPECT_NEAR(w(2), 0.0, 1e-12);
  EXPECT_LT(w(0), F - 0.1);       // thrust given up
  EXPECT_NEAR(w(0), info.thrust_N, 1e-12);
  // Roll alone spreads the rotors by 2 * 0.2 / (4 y); they hit max exactly.
  EXPECT_NEAR(T.maxCoeff(), kMax, 1e-12);
  // Yaw had no room left at that thrust on the saturated rotors.
  EXPECT_NEAR(info.yaw_scale, 0.0, 1e-12);
  EXPECT_NEAR(w(3), 0.0, 1e-12);
}

TEST_F(MixerMathTest, ScalesRollPitchOnlyWhenNothingElseHelps) {
  // A roll/pitch torque no thrust can fit: scaled down, direction kept.
  const Eigen::Vector3d tau(0.6, -0.4, 0.0);
  MixSaturationInfo info;
  const Eigen::Vector4d T =
      MixSaturated(A_inv_, kHoverN, tau, kMin, kMax, &info);
  const Eigen::Vector4d w = Wrench(A_, T);
  EXPECT_LT(info.roll_pitch_scale, 1.0);
  EXPECT_GT(info.roll_pitch_scale, 0.0);
  EXPECT_NEAR(w(1) * tau(1) - w(2) * tau(0), 0.0, 1e-12);  // parallel
  EXPECT_NEAR(w(1), info.roll_pitch_scale * tau(0), 1e-12);
  // The spread uses the whole range.
  EXPECT_NEAR(T.maxCoeff(), kMax, 1e-12);
  EXPECT_NEAR(T.minCoeff(), kMin, 1e-12);
}

TEST_F(MixerMathTest, NeverLeavesTheLimits) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 2000; ++trial) {
    const double F = 10.0 + 12.0 * u(rng);
    const Eigen::Vector3d tau(u(rng), u(rng), 0.2 * u(rng));
    MixSaturationInfo info;
    const Eigen::Vector4d T = MixSaturated(A_inv_, F, tau, kMin, kMax, &info);
    EXPECT_GE(T.minCoeff(), kMin) << "seed 2024, trial " << trial;
    EXPECT_LE(T.maxCoeff(), kMax) << "seed 2024, trial " << trial;
    EXPECT_GE(info.roll_pitch_scale, 0.0);
    EXPECT_LE(info.roll_pitch_scale, 1.0);
    EXPECT_GE(info.yaw_scale, 0.0);
    EXPECT_LE(info.yaw_scale, 1.0);
    // Priority: yaw is only cut when roll/pitch is fully kept or already
    // cut, and thrust moves only if yaw could not have made it fit.
    if (info.yaw_scale < 1.0 - 1e-12 && info.roll_pitch_scale == 1.0) {
      const Eigen::Vector4d no_yaw =
          MixIdeal(A_inv_, info.thrust_N, Eigen::Vector3d(tau(0), tau(1), 0));
      EXPECT_GE(no_yaw.minCoeff(), kMin - 1e-12) << trial;
      EXPECT_LE(no_yaw.maxCoeff(), kMax + 1e-12) << trial;
    }
  }
}

TEST_F(MixerMathTest, ClampsThrustCommandsOutsideTheRange) {
  Eigen::Vector4d T =
      MixSaturated(A_inv_, -3.0, Eigen::Vector3d::Zero(), kMin, kMax);
  EXPECT_EQ(T, Eigen::Vector4d::Zero());
  T = MixSaturated(A_inv_, 100.0, Eigen::Vector3d::Zero(), kMin, kMax);
  EXPECT_EQ(T, Eigen::Vector4d::Constant(kMax));
}

TEST_F(MixerMathTest, MixDispatchesOnMode) {
  MixerParams params;
  const Eigen::Vector3d tau(0, 0, 0.5);
  params.mode = MixerParams::Mode::kIdeal;
  EXPECT_EQ(Mix(params, A_inv_, kHoverN, tau),
            MixIdeal(A_inv_, kHoverN, tau));
  params.mode = MixerParams::Mode::kSaturated;
  EXPECT_EQ(Mix(params, A_inv_, kHoverN, tau),
            MixSaturated(A_inv_, kHoverN, tau, params.rotor_thrust_min_N,
                         params.rotor_thrust_max_N));
}

TEST_F(MixerMathTest, RejectsBadLimitsWithNames) {
  MixerParams params;
  params.rotor_thrust_min_N = 5.0;
  try {
    params.Validate();
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "MixerParams: rotor_thrust_min_N (5) must be <= "
                 "rotor_thrust_max_N (4)");
  }
  params = MixerParams();
  params.rotor_thrust_max_N = std::nan("");
  EXPECT_THROW(params.Validate(), InputError);
  try {
    MixSaturated(A_inv_, 1.0, Eigen::Vector3d::Zero(), 1.0, 0.0);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("MixSaturated: rotor_thrust_min_N (1)"),
              std::string::npos)
        << e.what();
  }
  Eigen::Matrix4d bad = A_inv_;
  bad(2, 0) = -0.1;
  EXPECT_THROW(MixSaturated(bad, 1.0, Eigen::Vector3d::Zero(), kMin, kMax),
               InputError);
}

}  // namespace
}  // namespace roterr
