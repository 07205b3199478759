#include "roterr/framework/errors.h"
#include "roterr/framework/parameters.h"
#include "roterr/blocks/quadrotor_params.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include <Eigen/Eigenvalues>

namespace roterr {
namespace {

constexpr double kPi = 3.14159265358979323846;

template <typename Derived>
std::string FormatValues(const Eigen::DenseBase<Derived>& m) {
  std::ostringstream out;
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    for (Eigen::Index c = 0; c < m.cols(); ++c) {
      if (r + c > 0) out << (c == 0 ? "; " : " ");
      out << m(r, c);
    }
  }
  return out.str();
}

[[noreturn]] void Fail(const std::string& field, const std::string& value,
                       const std::string& requirement) {
  throw ParamError(field, "QuadrotorParams: " + field + " (" + value +
                              ") " + requirement);
}

void CheckPositive(const char* field, double v) {
  if (!std::isfinite(v) || !(v > 0.0)) Fail(field, FormatNumber(v), "must be finite and > 0");
}

void CheckNonNegative(const char* field, double v) {
  if (!std::isfinite(v) || !(v >= 0.0)) Fail(field, FormatNumber(v), "must be finite and >= 0");
}

void CheckFinite(const char* field, double v) {
  if (!std::isfinite(v)) Fail(field, FormatNumber(v), "must be finite");
}

void ValidateInertia(const Eigen::Matrix3d& J) {
  const char* field = "inertia_kgm2";
  if (!J.allFinite()) Fail(field, FormatValues(J), "must be finite");
  const double scale = J.cwiseAbs().maxCoeff();
  // A tolerance, not exact equality, so that values parsed from text or
  // rotated into B still pass.
  if ((J - J.transpose()).cwiseAbs().maxCoeff() > 1e-12 * scale) {
    Fail(field, FormatValues(J), "must be symmetric");
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(J);
  const Eigen::Vector3d moments = eig.eigenvalues();  // ascending
  if (!(moments(0) > 0.0)) {
    Fail(field, FormatValues(J),
         "must be positive definite (principal moments (" +
             FormatValues(moments.transpose()) + "))");
  }
  // Sorted ascending, only the largest moment can exceed the sum of the
  // other two. The slack admits a thin disc (equality) after round-off.
  if (moments(2) > moments(0) + moments(1) + 1e-12 * moments(2)) {
    Fail(field, FormatValues(J),
         "principal moments (" + FormatValues(moments.transpose()) +
             ") violate the triangle inequality (each must be <= the sum of "
             "the other two)");
  }
}

}  // namespace

Eigen::Matrix<double, 3, 4> QuadrotorParams::RotorPositionsFromArms(
    double arm_length_m, double arm_angle_rad) {
  const double x = arm_length_m * std::cos(arm_angle_rad);
  const double y = arm_length_m * std::sin(arm_angle_rad);
  Eigen::Matrix<double, 3, 4> r;
  // Columns in the documented order: front-left, back-left, back-right,
  // front-right.
  r << x, -x, -x, x,
       y, y, -y, -y,
       0, 0, 0, 0;
  return r;
}

void QuadrotorParams::SetArmGeometry(double arm_length, double arm_angle) {
  arm_length_m = arm_length;
  arm_angle_rad = arm_angle;
  rotor_positions_m_B = RotorPositionsFromArms(arm_length, arm_angle);
}

void QuadrotorParams::ResolveGivenArms(const std::vector<std::string>& given) {
  auto has = [&](const char* n) { return std::find(given.begin(), given.end(), n) != given.end(); };
  if ((has("arm_length_m") || has("arm_angle_rad")) && !has("rotor_positions_m_B")) {
    const Eigen::RowVector4d z = rotor_positions_m_B.row(2);
    SetArmGeometry(arm_length_m, arm_angle_rad);
    rotor_positions_m_B.row(2) = z;
  }
}

void QuadrotorParams::Validate() const {
  CheckPositive("mass_kg", mass_kg);
  ValidateInertia(inertia_kgm2);
  CheckPositive("arm_length_m", arm_length_m);
  if (!std::isfinite(arm_angle_rad) || !(arm_angle_rad > 0.0) ||
      !(arm_angle_rad < kPi / 2)) {
    // At 0 or pi/2 two rotors share a body axis and roll or pitch torque
    // can no longer be produced independently.
    Fail("arm_angle_rad", FormatNumber(arm_angle_rad),
         "must be finite and in (0, pi/2)");
  }
  if (!rotor_positions_m_B.allFinite()) {
    Fail("rotor_positions_m_B", FormatValues(rotor_positions_m_B),
         "must be finite");
  }
  // The arm fields and the positions are two descriptions of one geometry;
  // a loader that sets only one of them must not be silently ignored.
  const Eigen::Matrix<double, 3, 4> expected =
      RotorPositionsFromArms(arm_length_m, arm_angle_rad);
  const double mismatch =
      (rotor_positions_m_B.topRows<2>() - expected.topRows<2>())
          .cwiseAbs()
          .maxCoeff();
  if (mismatch > 1e-9 * arm_length_m) {
    Fail("rotor_positions_m_B", FormatValues(rotor_positions_m_B),
         "must match arm_length_m (" + FormatNumber(arm_length_m) +
             ") and arm_angle_rad (" + FormatNumber(arm_angle_rad) +
             ") in x and y; set them with SetArmGeometry()");
  }
  for (int i = 0; i < 4; ++i) {
    if (spin_directions(i) != 1.0 && spin_directions(i) != -1.0) {
      Fail("spin_directions", FormatValues(spin_directions.transpose()),
           "must each be +1 or -1");
    }
  }
  // Adjacent rotors with the same spin make yaw and pitch torque columns of
  // the allocation parallel: the mixer could not be inverted.
  if (spin_directions(0) != spin_directions(2) ||
      spin_directions(1) != spin_directions(3) ||
      spin_directions(0) == spin_directions(1)) {
    Fail("spin_directions", FormatValues(spin_directions.transpose()),
         "must spin diagonal rotors (0, 2) and (1, 3) the same way and "
         "adjacent rotors opposite");
  }
  CheckPositive("rotor_drag_torque_ratio_m", rotor_drag_torque_ratio_m);
  CheckNonNegative("motor_time_constant_s", motor_time_constant_s);
  CheckFinite("rotor_thrust_min_N", rotor_thrust_min_N);
  CheckFinite("rotor_thrust_max_N", rotor_thrust_max_N);
  CheckFinite("thrust_to_weight", thrust_to_weight);
  if (thrust_to_weight != 0 && thrust_to_weight < 1)
    Fail("thrust_to_weight", FormatNumber(thrust_to_weight),
         "must be 0 (use rotor_thrust_max_N) or at least 1 (the vehicle must lift itself)");
  if (rotor_thrust_min_N > RotorThrustMaxN()) {
    Fail("rotor_thrust_min_N", FormatNumber(rotor_thrust_min_N),
         std::string("must be <= ") +
             (thrust_to_weight > 0 ? "thrust_to_weight m g / 4 (" : "rotor_thrust_max_N (") +
             FormatNumber(RotorThrustMaxN()) + ")");
  }
  CheckPositive("rotor_spin_inertia_kgm2", rotor_spin_inertia_kgm2);
  CheckPositive("rotor_thrust_coefficient", rotor_thrust_coefficient);
  CheckNonNegative("linear_drag_coefficient_Ns_per_m",
                   linear_drag_coefficient_Ns_per_m);
  CheckNonNegative("gravity_mps2", gravity_mps2);
}

Eigen::Matrix4d AllocationMatrix(const QuadrotorParams& params) {
  Eigen::Matrix4d A;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d r = params.rotor_positions_m_B.col(i);
    // r x (0, 0, T) = (r_y T, -r_x T, 0): the z offset of a rotor does not
    // matter for a thrust along z_B.
    A(0, i) = 1.0;
    A(1, i) = r.y();
    A(2, i) = -r.x();
    A(3, i) = -params.spin_directions(i) * params.rotor_drag_torque_ratio_m;
  }
  return A;
}

}  // namespace roterr

namespace roterr {

const ParamSchema& QuadrotorParams::Schema() {
  using Q = QuadrotorParams;
  // (0, pi/2) open, as Validate() requires; InRange() is closed.
  const ParamCheck arm_angle = [](const ParamValue& v) {
    const double a = std::get<double>(v);
    return std::isfinite(a) && a > 0.0 && a < kPi / 2
               ? std::string()
               : std::string("must be finite and in (0, pi/2)");
  };
  static const ParamSchema schema =
      ParamSchemaBuilder<Q>("QuadrotorParams")
          .Real("mass_kg", &Q::mass_kg, "kg",
                "total vehicle mass, rotors included", Positive())
          .Matrix("inertia_kgm2", &Q::inertia_kgm2, "kg m^2",
                  "inertia about the centre of mass in B, rotors included; "
                  "symmetric positive definite")
          .Real("arm_length_m", &Q::arm_length_m, "m",
                "distance from the centre of mass to each rotor axis",
                Positive())
          .Real("arm_angle_rad", &Q::arm_angle_rad, "rad",
                "angle of arm 0 from the body x axis, in (0, pi/2)", arm_angle)
          .Matrix("rotor_positions_m_B", &Q::rotor_positions_m_B, "m",
                  "rotor hub positions in B (columns = rotors 0..3); x, y "
                  "must match arm_length_m and arm_angle_rad")
          .Vector("spin_directions", &Q::spin_directions, "",
                  "+1: rotor spins about +z_B, -1: about -z_B; diagonal "
                  "rotors alike, adjacent ones opposite")
          .Real("rotor_drag_torque_ratio_m", &Q::rotor_drag_torque_ratio_m, "m",
                "rotor drag torque per unit thrust", Positive())
          .Real("motor_time_constant_s", &Q::motor_time_constant_s, "s",
                "first-order motor time constant; 0 means ideal motors",
                NonNegative())
          .Real("rotor_thrust_min_N", &Q::rotor_thrust_min_N, "N",
                "lower rotor thrust limit")
          .Real("rotor_thrust_max_N", &Q::rotor_thrust_max_N, "N",
                "upper rotor thrust limit")
          .Real("rotor_spin_inertia_kgm2", &Q::rotor_spin_inertia_kgm2,
                "kg m^2", "inertia of one rotor about its spin axis",
                Positive())
          .Real("rotor_thrust_coefficient", &Q::rotor_thrust_coefficient,
                "N/(rad/s)^2", "k in thrust = k omega^2", Positive())
          .Real("linear_drag_coefficient_Ns_per_m",
                &Q::linear_drag_coefficient_Ns_per_m, "N s/m",
                "translational drag force -c v_W", NonNegative())
          .Real("gravity_mps2", &Q::gravity_mps2, "m/s^2",
                "magnitude of gravity, along -z_W", NonNegative())
          .Choice("motor_model", &Q::motor_model,
                  {{"thrust_lag", MotorModel::kThrustLag},
                   {"rotor_speed", MotorModel::kRotorSpeed}},
                  "thrust_lag: the thrust lags its command; rotor_speed: the rotor speed "
                  "lags sqrt(T_cmd / k) within the thrust limits, thrust k omega^2")
          .Real("thrust_to_weight", &Q::thrust_to_weight, "-",
                "0: rotor_thrust_max_N applies; >= 1: each rotor's limit is "
                "thrust_to_weight m g / 4", NonNegative())
          .Rule([](const Q& p) { p.Validate(); })
          .Build();
  return schema;
}

}  // namespace roterr
