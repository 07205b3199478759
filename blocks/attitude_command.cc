#include "roterr/blocks/attitude_command.h"

#include <algorithm>

#include "roterr/blocks/attitude_command_math.h"
#include "roterr/blocks/reference_sources.h"

namespace roterr {

const ParamSchema& AttitudeCommandParams::Schema() {
  static const ParamSchema s =
      ParamSchemaBuilder<AttitudeCommandParams>("AttitudeCommandParams")
          .Real("mass_kg", &AttitudeCommandParams::mass_kg, "kg",
                "vehicle mass (thrust force = m u)", Positive())
          .FromVehicle()
          .Real("gravity_mps2", &AttitudeCommandParams::gravity_mps2, "m/s^2",
                "gravity along -z", NonNegative())
          .FromVehicle()
          .Choice("thrust_mode", &AttitudeCommandParams::thrust_mode,
                  {{"project_z", ThrustMode::kProjectZ}, {"norm", ThrustMode::kNorm}},
                  "project_z: u = f . z_B (current body z); norm: u = |f|")
          .Real("thrust_min_N", &AttitudeCommandParams::thrust_min_N, "N",
                "lower limit of the total thrust")
          .Real("thrust_max_N", &AttitudeCommandParams::thrust_max_N, "N",
                "upper limit of the total thrust")
          .Bool("tracking_feedforward", &AttitudeCommandParams::tracking_feedforward,
                "desired body rate and acceleration from jerk and snap")
          .Rule([](const AttitudeCommandParams& p) {
            if (p.thrust_min_N > p.thrust_max_N)
              throw ParamError("thrust_min_N", "AttitudeCommandParams: thrust_min_N (" +
                               FormatParamValue(p.thrust_min_N) +
                               ") must be <= thrust_max_N (" +
                               FormatParamValue(p.thrust_max_N) + ")");
          })
          .Build();
  return s;
}

AttitudeCommand::AttitudeCommand(const AttitudeCommandParams& params) {
  DeclareTimeIndependent();
  DeclareParameters(params);
  const std::vector<std::string> xyz = {"x", "y", "z"};
  a_des_ = &DeclareVectorInputPort("a_des_W", 3, xyz);
  R_WB_ = &DeclareRotationInputPort("R_WB");
  yaw_ = &DeclareVectorInputPort("yaw_des", 3, {"yaw", "rate", "accel"});
  j_ = &DeclareVectorInputPort("j_ref_W", 3, xyz);
  s_ = &DeclareVectorInputPort("s_ref_W", 3, xyz);
  a_ref_ = &DeclareVectorInputPort("a_ref_W", 3, xyz);
  SetInputDefault(*j_, Eigen::Vector3d::Zero());
  SetInputDefault(*s_, Eigen::Vector3d::Zero());
  SetInputDefault(*a_ref_, Eigen::Vector3d::Zero());
  SetUnit(*a_des_, units::kMeterPerSecond2);
  SetUnit(*yaw_, kYawDesUnit);
  SetUnit(*j_, units::kMeterPerSecond3);
  SetUnit(*s_, units::kMeterPerSecond4);
  SetUnit(*a_ref_, units::kMeterPerSecond2);
  // One solve gives all four outputs: they view its cache entry in place.
  const int command = DeclareCacheEntry(16, &AttitudeCommand::CalcCommand);
  DeclareCacheOutputPort("R_WD", command, 0, 9, PortType::kRotation);
  SetUnit(DeclareCacheOutputPort("thrust_N", command, 15, 1, PortType::kScalar), units::kNewton);
  SetUnit(DeclareCacheOutputPort("w_des_B", command, 9, 3, PortType::kVector, xyz),
          units::kRadianPerSecond);
  SetUnit(DeclareCacheOutputPort("alpha_des_B", command, 12, 3, PortType::kVector, xyz),
          units::kRadianPerSecond2);
}

void AttitudeCommand::CalcCommand(const LeafContext& c, VectorOut command) const {
  const auto& p = c.params<AttitudeCommandParams>();
  const Eigen::Vector3d g_W = p.gravity_mps2 * Eigen::Vector3d::UnitZ();
  const Eigen::Map<const Eigen::Matrix3d> R_WB = R_WB_->EvalRotation(c);
  const Eigen::Vector3d yaw = yaw_->EvalFixed<3>(c);
  const Eigen::Vector3d f_W = a_des_->EvalFixed<3>(c) + g_W;
  const Eigen::Matrix3d R_WD =
      DesiredAttitudeFromThrustAndYaw(ThrustDirection(f_W, R_WB.col(2)), yaw[0]);
  Eigen::Map<Eigen::Matrix3d>(command.data()) = R_WD;
  const double u = p.thrust_mode == ThrustMode::kProjectZ ? f_W.dot(R_WB.col(2)) : f_W.norm();
  command[15] = std::clamp(p.mass_kg * u, p.thrust_min_N, p.thrust_max_N);
  if (!p.tracking_feedforward) {
    Eigen::Map<Eigen::Matrix<double, 6, 1>>(command.data() + 9).setZero();
    return;
  }
  // The rates of the reference's own attitude (built from a_ref, not from
  // the feedback-corrected a_des: feedback has no known derivatives),
  // expressed in the current body frame.
  const DesiredRates r =
      DesiredRatesFromFlatOutputs(a_ref_->EvalFixed<3>(c) + g_W, j_->EvalFixed<3>(c),
                                  s_->EvalFixed<3>(c), yaw[0], yaw[1], yaw[2]);
  if (r.w_D.isZero(0) && r.alpha_D.isZero(0)) {
    // A set point: the rates are exactly zero in any frame.
    Eigen::Map<Eigen::Matrix<double, 6, 1>>(command.data() + 9).setZero();
    return;
  }
  const Eigen::Matrix3d R_BD = R_WB.transpose() * R_WD;
  Eigen::Map<Eigen::Vector3d>(command.data() + 9) = R_BD * r.w_D;
  Eigen::Map<Eigen::Vector3d>(command.data() + 12) = R_BD * r.alpha_D;
}

}  // namespace roterr
