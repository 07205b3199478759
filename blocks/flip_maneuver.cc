#include "roterr/blocks/flip_maneuver.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include <Eigen/Geometry>

#include "roterr/blocks/reference_sources.h"

namespace roterr {
constexpr double kTwoPi = 2 * 3.14159265358979323846;

namespace {

// The turn angle phi(tau) = 2 pi turns (10 tau^3 - 15 tau^4 + 6 tau^5).
double FlipAngle(double turns, double tau) {
  const double t3 = tau * tau * tau;
  return kTwoPi * turns * (10 * t3 - 15 * t3 * tau + 6 * t3 * tau * tau);
}

// The collective thrust at turn angle phi.
double FlipThrust(const FlipManeuverParams& p, double phi) {
  const double a = p.inverted_thrust_fraction;
  return p.mass_kg * p.gravity_mps2 * (a + (1 - a) * 0.5 * (1 + std::cos(phi)));
}

}  // namespace

double FlipManeuverParams::PeakAngularAccel() const {
  return 10.0 / std::sqrt(3.0) * kTwoPi * std::abs(turns) / (duration_s * duration_s);
}

double FlipManeuverParams::AvailableTorque() const {
  const double lever = arm_length_m * (axis == FlipAxis::kRoll ? std::sin(arm_angle_rad)
                                                               : std::cos(arm_angle_rad));
  const double S = FlipThrust(*this, FlipAngle(turns, 0.5 - 0.5 / std::sqrt(3.0)));
  return lever * std::max(0.0, std::min(S, 4 * rotor_thrust_max_N - S));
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
          .Real("arm_angle_rad", &P::arm_angle_rad, "rad",
                "angle of the first arm from body x (X frame)", InRange(0, 1.5707963267948966))
          .FromVehicle()
          .Real("rotor_thrust_max_N", &P::rotor_thrust_max_N, "N", "upper rotor thrust limit",
                Positive())
          .FromVehicle()
          .Rule([](const P& p) {
            if (p.turns == 0)
              throw ParamError("turns", "FlipManeuverParams: turns must not be 0");
            const double J = p.axis == FlipAxis::kRoll ? p.inertia_kgm2(0, 0) : p.inertia_kgm2(1, 1);
            const double need = J * p.PeakAngularAccel();
            const double have = p.AvailableTorque();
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
                      " N m there (the lever times min(S, 4 T_max - S) for the collective S "
                      "then); it needs at least " +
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
  const double phi = FlipAngle(p.turns, tau);
  const double rate = span * (30 * t2 - 60 * t3 + 30 * t3 * tau) / T;
  const double accel = span * (60 * tau - 180 * t2 + 120 * t3) / (T * T);
  const Eigen::Vector3d axis =
      p.axis == FlipAxis::kRoll ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d yaw = yaw_->EvalFixed<3>(c);
  const Eigen::Matrix3d R_axis = Eigen::AngleAxisd(phi, axis).toRotationMatrix();
  const Eigen::Matrix3d R_WD = Eigen::AngleAxisd(yaw[0], Eigen::Vector3d::UnitZ()) * R_axis;
  const Eigen::Map<const Eigen::Matrix3d> R_WB = R_WB_->EvalRotation(c);
  const Eigen::Matrix3d R_BD = R_WB.transpose() * R_WD;
  Eigen::Map<Eigen::Matrix3d>(command.data()) = R_WD;
  // R_WD = Rz(psi) R_axis(phi): in D, w_D = phi' e_axis + R_axis^T psi' e_z,
  // and alpha_D = phi'' e_axis + R_axis^T psi'' e_z - phi' e_axis x (R_axis^T psi' e_z).
  const Eigen::Vector3d yaw_rate_D = R_axis.transpose() * (yaw[1] * Eigen::Vector3d::UnitZ());
  const Eigen::Vector3d w_D = rate * axis + yaw_rate_D;
  const Eigen::Vector3d alpha_D = accel * axis +
                                  R_axis.transpose() * (yaw[2] * Eigen::Vector3d::UnitZ()) -
                                  (rate * axis).cross(yaw_rate_D);
  const double k = p.feedforward ? 1.0 : 0.0;
  Eigen::Map<Eigen::Vector3d>(command.data() + 9) = R_BD * (k * w_D);
  Eigen::Map<Eigen::Vector3d>(command.data() + 12) = R_BD * (k * alpha_D);
  command[15] = FlipThrust(p, phi);
}

}  // namespace roterr
