#include "roterr/blocks/flip_maneuver.h"

#include <cmath>
#include <cstdio>
#include <string>

#include <Eigen/Geometry>

#include "roterr/blocks/reference_sources.h"

namespace roterr {
namespace {
constexpr double kTwoPi = 2 * 3.14159265358979323846;
}  // namespace

double FlipManeuverParams::PeakAngularAccel() const {
  return 10.0 / std::sqrt(3.0) * kTwoPi * std::abs(turns) / (duration_s * duration_s);
}

const ParamSchema& FlipManeuverParams::Schema() {
  using P = FlipManeuverParams;
  static const ParamSchema s =
      ParamSchemaBuilder<P>("FlipManeuverParams")
          .Real("t_start_s", &P::t_start_s, "s", "when the turn starts", NonNegative())
          .Real("duration_s", &P::duration_s, "s", "how long the turn takes", Positive())
          .Choice("axis", &P::axis, {{"roll", FlipAxis::kRoll}, {"pitch", FlipAxis::kPitch}},
                  "roll: about the heading's x axis; pitch: about its y axis")
          .Real("turns", &P::turns, "-", "whole turns (negative: the other way)")
          .Real("inverted_thrust_fraction", &P::inverted_thrust_fraction, "-",
                "the thrust upside down as a share of the weight", InRange(0, 1))
          .Bool("feedforward", &P::feedforward,
                "command the turn's body rate and acceleration, not only its attitude")
          .Real("mass_kg", &P::mass_kg, "kg", "vehicle mass", Positive())
          .FromVehicle()
          .Real("gravity_mps2", &P::gravity_mps2, "m/s^2", "gravity", NonNegative())
          .FromVehicle()
          .Matrix("inertia_kgm2", &P::inertia_kgm2, "kg m^2", "vehicle inertia (body frame)")
          .FromVehicle()
          .Real("arm_length_m", &P::arm_length_m, "m", "centre to rotor axis", Positive())
          .FromVehicle()
          .Real("rotor_thrust_max_N", &P::rotor_thrust_max_N, "N", "upper rotor thrust limit",
                Positive())
          .FromVehicle()
          .Rule([](const P& p) {
            if (p.turns == 0)
              throw ParamError("turns", "FlipManeuverParams: turns must not be 0");
            // An X frame turns about x or y with two rotors at their limit
            // and two off: sqrt(2) L T_max at most.
            const double J = p.axis == FlipAxis::kRoll ? p.inertia_kgm2(0, 0) : p.inertia_kgm2(1, 1);
            const double need = J * p.PeakAngularAccel();
            const double have = std::sqrt(2.0) * p.arm_length_m * p.rotor_thrust_max_N;
            auto g3 = [](double v) {
              char b[32];
              std::snprintf(b, sizeof b, "%.3g", v);
              return std::string(b);
            };
            if (need > have)
              throw ParamError(
                  "duration_s",
                  "FlipManeuverParams: duration_s " + FormatParamValue(p.duration_s) +
                      " is too short for the vehicle: the turn's peak angular acceleration " +
                      g3(p.PeakAngularAccel()) + " rad/s^2 needs " + g3(need) +
                      " N m, and the rotors give at most " + g3(have) +
                      " N m (sqrt(2) arm_length_m rotor_thrust_max_N); it needs at least " +
                      g3(p.duration_s * std::sqrt(need / have)) + " s");
          })
          .Build();
  return s;
}

FlipManeuver::FlipManeuver(const FlipManeuverParams& params) {
  DeclareParameters(params);
  const std::vector<std::string> xyz = {"x", "y", "z"};
  R_in_ = &DeclareRotationInputPort("R_WD_in");
  thrust_in_ = &DeclareVectorInputPort("thrust_in_N", 1);
  w_in_ = &DeclareVectorInputPort("w_des_in_B", 3, xyz);
  alpha_in_ = &DeclareVectorInputPort("alpha_des_in_B", 3, xyz);
  R_WB_ = &DeclareRotationInputPort("R_WB");
  yaw_ = &DeclareVectorInputPort("yaw_des", 3, {"yaw", "rate", "accel"});
  SetUnit(*thrust_in_, units::kNewton);
  SetUnit(*w_in_, units::kRadianPerSecond);
  SetUnit(*alpha_in_, units::kRadianPerSecond2);
  SetUnit(*yaw_, kYawDesUnit);
  const int command = DeclareCacheEntry(16, &FlipManeuver::CalcCommand);
  DeclareCacheOutputPort("R_WD", command, 0, 9, PortType::kRotation);
  SetUnit(DeclareCacheOutputPort("thrust_N", command, 15, 1, PortType::kScalar), units::kNewton);
  SetUnit(DeclareCacheOutputPort("w_des_B", command, 9, 3, PortType::kVector, xyz),
          units::kRadianPerSecond);
  SetUnit(DeclareCacheOutputPort("alpha_des_B", command, 12, 3, PortType::kVector, xyz),
          units::kRadianPerSecond2);
}

void FlipManeuver::CalcCommand(const LeafContext& c, VectorOut command) const {
  const auto& p = c.params<FlipManeuverParams>();
  const double tau = (c.time() - p.t_start_s) / p.duration_s;
  if (!(tau >= 0 && tau <= 1)) {
    Eigen::Map<Eigen::Matrix3d>(command.data()) = R_in_->EvalRotation(c);
    Eigen::Map<Eigen::Vector3d>(command.data() + 9) = w_in_->EvalFixed<3>(c);
    Eigen::Map<Eigen::Vector3d>(command.data() + 12) = alpha_in_->EvalFixed<3>(c);
    command[15] = thrust_in_->EvalFixed<1>(c)[0];
    return;
  }
  const double T = p.duration_s, span = kTwoPi * p.turns;
  const double t2 = tau * tau, t3 = t2 * tau;
  const double phi = span * (10 * t3 - 15 * t3 * tau + 6 * t3 * t2);
  const double rate = span * (30 * t2 - 60 * t3 + 30 * t3 * tau) / T;
  const double accel = span * (60 * tau - 180 * t2 + 120 * t3) / (T * T);
  const Eigen::Vector3d axis =
      p.axis == FlipAxis::kRoll ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const double yaw = yaw_->EvalFixed<3>(c)[0];
  const Eigen::Matrix3d R_WD = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(phi, axis))
                                   .toRotationMatrix();
  const Eigen::Map<const Eigen::Matrix3d> R_WB = R_WB_->EvalRotation(c);
  const Eigen::Matrix3d R_BD = R_WB.transpose() * R_WD;
  Eigen::Map<Eigen::Matrix3d>(command.data()) = R_WD;
  const double k = p.feedforward ? 1.0 : 0.0;
  Eigen::Map<Eigen::Vector3d>(command.data() + 9) = R_BD * (k * rate * axis);
  Eigen::Map<Eigen::Vector3d>(command.data() + 12) = R_BD * (k * accel * axis);
  const double a = p.inverted_thrust_fraction;
  command[15] = p.mass_kg * p.gravity_mps2 * (a + (1 - a) * 0.5 * (1 + std::cos(phi)));
}

}  // namespace roterr
