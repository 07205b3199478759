// QuadrotorParams::Schema(): the fields are the members, by name, with
// their defaults, and setting through the schema validates like Validate().
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "roterr/blocks/quadrotor_params.h"

namespace roterr {
namespace {

using ::testing::HasSubstr;

TEST(QuadrotorParamsSchemaTest, FieldsAreTheMembers) {
  const std::vector<std::string> members = {
      "mass_kg", "inertia_kgm2", "arm_length_m", "arm_angle_rad", "rotor_positions_m_B",
      "spin_directions", "rotor_drag_torque_ratio_m", "motor_time_constant_s",
      "rotor_thrust_min_N", "rotor_thrust_max_N", "rotor_spin_inertia_kgm2",
      "rotor_thrust_coefficient", "linear_drag_coefficient_Ns_per_m", "gravity_mps2",
      "motor_model", "thrust_to_weight"};
  EXPECT_EQ(QuadrotorParams::Schema().field_names(), members);
  EXPECT_EQ(sizeof(QuadrotorParams),
            8 * (12 + 9 + 12 + 4 + 1))  // 12 scalars, inertia, positions, spins, an enum
      << "a member was added to QuadrotorParams: add it to Schema()";
}

TEST(QuadrotorParamsSchemaTest, DefaultsAndValuesGoThroughTheSchema) {
  const ParamSchema& s = QuadrotorParams::Schema();
  QuadrotorParams p;
  EXPECT_EQ(std::get<double>(s.field("mass_kg").default_value), 0.665);
  EXPECT_EQ(std::get<Eigen::MatrixXd>(s.Get(&p, "rotor_positions_m_B")),
            Eigen::MatrixXd(p.rotor_positions_m_B));
  s.Set(&p, "mass_kg", 0.8);
  s.Set(&p, "spin_directions", Eigen::VectorXd(Eigen::Vector4d(1, -1, 1, -1)));
  EXPECT_EQ(p.mass_kg, 0.8);
  EXPECT_EQ(p.spin_directions, Eigen::Vector4d(1, -1, 1, -1));
  EXPECT_NO_THROW(s.Validate(&p));
}

TEST(QuadrotorParamsSchemaTest, ChecksNameTheFieldAndValue) {
  const ParamSchema& s = QuadrotorParams::Schema();
  QuadrotorParams p;
  try {
    s.Set(&p, "mass_kg", -1.0);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "QuadrotorParams: mass_kg (-1) must be finite and > 0");
  }
  EXPECT_THROW(s.Set(&p, "arm_angle_rad", 1.6), InputError);  // > pi/2
  // Rules over several fields run Validate().
  p.arm_length_m = 0.2;  // rotor positions no longer match
  try {
    s.Validate(&p);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("rotor_positions_m_B"));
  }
}

}  // namespace
}  // namespace roterr
