#include "roterr/framework/errors.h"
#include "roterr/blocks/quadrotor_params.h"

#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/LU>
#include <gtest/gtest.h>

namespace roterr {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// The message of what params.Validate() throws, or "" if it does not.
std::string ValidationMessage(const QuadrotorParams& params) {
  try {
    params.Validate();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(QuadrotorParamsTest, DefaultsAreTheAuthorsVehicle) {
  const QuadrotorParams p;
  EXPECT_NO_THROW(p.Validate());
  EXPECT_EQ(p.mass_kg, 0.665);
  EXPECT_EQ(p.inertia_kgm2, Eigen::Matrix3d(Eigen::Vector3d(0.005, 0.007, 0.006).asDiagonal()));
  EXPECT_EQ(p.arm_length_m, 0.153);
  EXPECT_EQ(p.arm_angle_rad, 0.88);
  EXPECT_EQ(p.rotor_drag_torque_ratio_m, 0.015);
  EXPECT_DOUBLE_EQ(p.motor_time_constant_s, 1.0 / 30.0);
  EXPECT_EQ(p.gravity_mps2, 9.81);
  EXPECT_EQ(p.linear_drag_coefficient_Ns_per_m, 0.0);
  EXPECT_EQ(p.rotor_spin_inertia_kgm2, 3e-5);
}

TEST(QuadrotorParamsTest, RotorLayoutIsTheDocumentedX) {
  const QuadrotorParams p;
  const double x = 0.153 * std::cos(0.88);  // 0.0975
  const double y = 0.153 * std::sin(0.88);  // 0.1179: stretched along y
  EXPECT_GT(y, x);
  // 0 front-left, 1 back-left, 2 back-right, 3 front-right.
  const double expected[4][2] = {{x, y}, {-x, y}, {-x, -y}, {x, -y}};
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(p.rotor_positions_m_B(0, i), expected[i][0], 1e-15) << i;
    EXPECT_NEAR(p.rotor_positions_m_B(1, i), expected[i][1], 1e-15) << i;
    EXPECT_EQ(p.rotor_positions_m_B(2, i), 0.0) << i;
  }
  // Diagonals spin alike; front-left clockwise (-z).
  EXPECT_EQ(p.spin_directions, Eigen::Vector4d(-1, 1, -1, 1));
}

TEST(QuadrotorParamsTest, SetArmGeometrySetsAllThree) {
  QuadrotorParams p;
  p.SetArmGeometry(0.2, 0.5);
  EXPECT_EQ(p.arm_length_m, 0.2);
  EXPECT_EQ(p.arm_angle_rad, 0.5);
  EXPECT_NEAR(p.rotor_positions_m_B(0, 2), -0.2 * std::cos(0.5), 1e-15);
  EXPECT_NEAR(p.rotor_positions_m_B(1, 2), -0.2 * std::sin(0.5), 1e-15);
  EXPECT_NO_THROW(p.Validate());
}

TEST(QuadrotorParamsTest, AllocationMatrixByHand) {
  const QuadrotorParams p;
  const double x = 0.153 * std::cos(0.88);
  const double y = 0.153 * std::sin(0.88);
  const double k = 0.015;
  Eigen::Matrix4d expected;
  // tau = r x (0, 0, T) = (y T, -x T, 0); drag -spin k T about z.
  expected << 1, 1, 1, 1,
              y, y, -y, -y,
              -x, x, x, -x,
              k, -k, k, -k;
  EXPECT_LT((AllocationMatrix(p) - expected).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(QuadrotorParamsTest, TorqueSignsFollowTheLayout) {
  const Eigen::Matrix4d A = AllocationMatrix(QuadrotorParams());
  // Left rotors (+y) pushing harder roll the vehicle right side down:
  // positive tau_x.
  EXPECT_GT((A * Eigen::Vector4d(1, 1, 0, 0))(1), 0);
  // Front rotors (+x) pushing harder lift the nose: negative tau_y.
  EXPECT_LT((A * Eigen::Vector4d(1, 0, 0, 1))(2), 0);
  // Clockwise rotors (0, 2) react counter-clockwise: positive tau_z.
  EXPECT_GT((A * Eigen::Vector4d(1, 0, 1, 0))(3), 0);
  // Opposite pairs cancel every torque.
  EXPECT_LT((A * Eigen::Vector4d::Ones()).tail<3>().norm(), 1e-15);
}

TEST(QuadrotorParamsTest, HoverThrustIsMgOverFour) {
  const QuadrotorParams p;
  const Eigen::Vector4d T =
      AllocationMatrix(p).inverse() *
      Eigen::Vector4d(p.mass_kg * p.gravity_mps2, 0, 0, 0);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(T(i), p.mass_kg * p.gravity_mps2 / 4, 1e-12) << i;
  }
}

TEST(QuadrotorParamsTest, AcceptsThinDiscAndProductsOfInertia) {
  QuadrotorParams p;
  p.inertia_kgm2 = Eigen::Vector3d(0.001, 0.001, 0.002).asDiagonal();
  EXPECT_EQ(ValidationMessage(p), "");
  p.inertia_kgm2 << 0.005, 1e-4, 0, 1e-4, 0.007, 0, 0, 0, 0.006;
  EXPECT_EQ(ValidationMessage(p), "");
  p = QuadrotorParams();
  p.motor_time_constant_s = 0.0;  // ideal motors
  EXPECT_EQ(ValidationMessage(p), "");
}

struct BadCase {
  const char* name;
  std::function<void(QuadrotorParams*)> mutate;
  std::string expected_message_part;
};

TEST(QuadrotorParamsTest, RejectsEachBadParameterByName) {
  const std::vector<BadCase> cases = {
      {"negative mass", [](QuadrotorParams* p) { p->mass_kg = -1; },
       "QuadrotorParams: mass_kg (-1) must be finite and > 0"},
      {"zero mass", [](QuadrotorParams* p) { p->mass_kg = 0; },
       "QuadrotorParams: mass_kg (0) must be finite and > 0"},
      {"nan mass", [](QuadrotorParams* p) { p->mass_kg = kNaN; },
       "QuadrotorParams: mass_kg (nan) must be finite and > 0"},
      {"asymmetric inertia",
       [](QuadrotorParams* p) { p->inertia_kgm2(0, 1) = 1e-4; },
       "QuadrotorParams: inertia_kgm2 (0.005 0.0001 0; 0 0.007 0; 0 0 0.006) "
       "must be symmetric"},
      {"indefinite inertia",
       [](QuadrotorParams* p) { p->inertia_kgm2(1, 1) = -0.007; },
       "must be positive definite (principal moments (-0.007 0.005 0.006))"},
      {"triangle inequality",
       [](QuadrotorParams* p) {
         p->inertia_kgm2 = Eigen::Vector3d(0.001, 0.001, 0.006).asDiagonal();
       },
       "principal moments (0.001 0.001 0.006) violate the triangle inequality"},
      {"infinite inertia",
       [](QuadrotorParams* p) { p->inertia_kgm2(2, 2) = kInf; },
       "QuadrotorParams: inertia_kgm2 (0.005 0 0; 0 0.007 0; 0 0 inf) must be "
       "finite"},
      {"negative arm",
       [](QuadrotorParams* p) { p->SetArmGeometry(-0.1, 0.88); },
       "QuadrotorParams: arm_length_m (-0.1) must be finite and > 0"},
      {"zero arm angle",
       [](QuadrotorParams* p) { p->SetArmGeometry(0.153, 0.0); },
       "QuadrotorParams: arm_angle_rad (0) must be finite and in (0, pi/2)"},
      {"arm length set without positions",
       [](QuadrotorParams* p) { p->arm_length_m = 0.2; },
       "must match arm_length_m (0.2) and arm_angle_rad (0.88) in x and y; "
       "set them with SetArmGeometry()"},
      {"nan rotor position",
       [](QuadrotorParams* p) { p->rotor_positions_m_B(2, 1) = kNaN; },
       "QuadrotorParams: rotor_positions_m_B ("},
      {"spin not unit",
       [](QuadrotorParams* p) { p->spin_directions(1) = 0.5; },
       "QuadrotorParams: spin_directions (-1 0.5 -1 1) must each be +1 or -1"},
      {"adjacent rotors same spin",
       [](QuadrotorParams* p) { p->spin_directions << -1, -1, 1, 1; },
       "QuadrotorParams: spin_directions (-1 -1 1 1) must spin diagonal rotors"},
      {"zero drag ratio",
       [](QuadrotorParams* p) { p->rotor_drag_torque_ratio_m = 0; },
       "QuadrotorParams: rotor_drag_torque_ratio_m (0) must be finite and > 0"},
      {"negative time constant",
       [](QuadrotorParams* p) { p->motor_time_constant_s = -0.01; },
       "QuadrotorParams: motor_time_constant_s (-0.01) must be finite and >= 0"},
      {"min above max",
       [](QuadrotorParams* p) { p->rotor_thrust_min_N = 5; },
       "QuadrotorParams: rotor_thrust_min_N (5) must be <= rotor_thrust_max_N "
       "(4)"},
      {"infinite max thrust",
       [](QuadrotorParams* p) { p->rotor_thrust_max_N = kInf; },
       "QuadrotorParams: rotor_thrust_max_N (inf) must be finite"},
      {"zero spin inertia",
       [](QuadrotorParams* p) { p->rotor_spin_inertia_kgm2 = 0; },
       "QuadrotorParams: rotor_spin_inertia_kgm2 (0) must be finite and > 0"},
      {"negative thrust coefficient",
       [](QuadrotorParams* p) { p->rotor_thrust_coefficient = -1; },
       "QuadrotorParams: rotor_thrust_coefficient (-1) must be finite and > 0"},
      {"negative linear drag",
       [](QuadrotorParams* p) { p->linear_drag_coefficient_Ns_per_m = -0.1; },
       "QuadrotorParams: linear_drag_coefficient_Ns_per_m (-0.1) must be "
       "finite and >= 0"},
      {"nan gravity", [](QuadrotorParams* p) { p->gravity_mps2 = kNaN; },
       "QuadrotorParams: gravity_mps2 (nan) must be finite and >= 0"},
  };
  for (const BadCase& c : cases) {
    QuadrotorParams p;
    c.mutate(&p);
    const std::string message = ValidationMessage(p);
    EXPECT_NE(message.find(c.expected_message_part), std::string::npos)
        << c.name << ": got \"" << message << "\"";
  }
}

}  // namespace
}  // namespace roterr
