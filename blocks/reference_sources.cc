#include "roterr/blocks/reference_sources.h"

#include <cmath>

namespace roterr {

ReferenceSource::ReferenceSource() {
  const std::vector<std::string> xyz = {"x", "y", "z"};
  flat_ = DeclareCacheEntry(18, &ReferenceSource::CalcFlat);
  SetUnit(DeclareVectorOutputPort("p_des_W", 3, &ReferenceSource::CalcP, PortDeps::None(), xyz),
          units::kMeter);
  SetUnit(DeclareVectorOutputPort("v_des_W", 3, &ReferenceSource::CalcV, PortDeps::None(), xyz),
          units::kMeterPerSecond);
  SetUnit(DeclareVectorOutputPort("a_ref_W", 3, &ReferenceSource::CalcA, PortDeps::None(), xyz),
          units::kMeterPerSecond2);
  SetUnit(DeclareVectorOutputPort("j_ref_W", 3, &ReferenceSource::CalcJ, PortDeps::None(), xyz),
          units::kMeterPerSecond3);
  SetUnit(DeclareVectorOutputPort("s_ref_W", 3, &ReferenceSource::CalcS, PortDeps::None(), xyz),
          units::kMeterPerSecond4);
  SetUnit(DeclareVectorOutputPort("yaw_des", 3, &ReferenceSource::CalcYaw, PortDeps::None(),
                                  {"yaw", "rate", "accel"}),
          kYawDesUnit);
}

void ReferenceSource::CalcFlat(const LeafContext& c, VectorOut flat) const {
  // A time-independent source (a set point) may not read the time.
  const FlatReference r = Evaluate(time_independent() ? 0.0 : c.time());
  double* f = flat.data();
  Eigen::Map<Eigen::Vector3d>(f + 0) = r.p_W;
  Eigen::Map<Eigen::Vector3d>(f + 3) = r.v_W;
  Eigen::Map<Eigen::Vector3d>(f + 6) = r.a_W;
  Eigen::Map<Eigen::Vector3d>(f + 9) = r.j_W;
  Eigen::Map<Eigen::Vector3d>(f + 12) = r.s_W;
  f[15] = r.yaw_rad;
  f[16] = r.yaw_rate_radps;
  f[17] = r.yaw_accel_radps2;
}
void ReferenceSource::CalcP(const LeafContext& c, VectorOut y) const {
  Eigen::Map<Eigen::Vector3d>(y.data()) = c.EvalCache(flat_).segment<3>(0);
}
void ReferenceSource::CalcV(const LeafContext& c, VectorOut y) const {
  Eigen::Map<Eigen::Vector3d>(y.data()) = c.EvalCache(flat_).segment<3>(3);
}
void ReferenceSource::CalcA(const LeafContext& c, VectorOut y) const {
  Eigen::Map<Eigen::Vector3d>(y.data()) = c.EvalCache(flat_).segment<3>(6);
}
void ReferenceSource::CalcJ(const LeafContext& c, VectorOut y) const {
  Eigen::Map<Eigen::Vector3d>(y.data()) = c.EvalCache(flat_).segment<3>(9);
}
void ReferenceSource::CalcS(const LeafContext& c, VectorOut y) const {
  Eigen::Map<Eigen::Vector3d>(y.data()) = c.EvalCache(flat_).segment<3>(12);
}
void ReferenceSource::CalcYaw(const LeafContext& c, VectorOut y) const {
  Eigen::Map<Eigen::Vector3d>(y.data()) = c.EvalCache(flat_).segment<3>(15);
}

namespace {
void CheckFinite(const char* who, const char* field, const Eigen::Vector3d& v) {
  if (!v.allFinite())
    throw ParamErrorOf(who, field, Eigen::VectorXd(v), "must be finite");
}
void CheckFinite(const char* who, const char* field, double v) {
  if (!std::isfinite(v)) throw ParamErrorOf(who, field, v, "must be finite");
}
}  // namespace

SetpointReference::SetpointReference(const Eigen::Vector3d& p_W, double yaw_rad) {
  DeclareTimeIndependent();  // the same reference at every time
  CheckFinite("SetpointReference", "p_W", p_W);
  CheckFinite("SetpointReference", "yaw_rad", yaw_rad);
  ref_.p_W = p_W;
  ref_.yaw_rad = yaw_rad;
}

FlatReference SetpointReference::Evaluate(double) const { return ref_; }

StepReference::StepReference(const Eigen::Vector3d& p_before_W, double yaw_before_rad,
                             const Eigen::Vector3d& p_after_W, double yaw_after_rad,
                             double t_step_s)
    : t_step_s_(t_step_s) {
  CheckFinite("StepReference", "p_before_W", p_before_W);
  CheckFinite("StepReference", "p_after_W", p_after_W);
  CheckFinite("StepReference", "yaw_before_rad", yaw_before_rad);
  CheckFinite("StepReference", "yaw_after_rad", yaw_after_rad);
  CheckFinite("StepReference", "t_step_s", t_step_s);
  before_.p_W = p_before_W;
  before_.yaw_rad = yaw_before_rad;
  after_.p_W = p_after_W;
  after_.yaw_rad = yaw_after_rad;
}

FlatReference StepReference::Evaluate(double t) const {
  return t < t_step_s_ ? before_ : after_;
}

MinimumJerkTrajectory::MinimumJerkTrajectory(std::vector<double> times_s,
                                             std::vector<Eigen::Vector3d> positions_W,
                                             std::vector<double> yaws_rad)
    : times_(std::move(times_s)), positions_(std::move(positions_W)),
      yaws_(std::move(yaws_rad)) {
  if (times_.size() < 2 || positions_.size() != times_.size() ||
      yaws_.size() != times_.size())
    throw InputError("MinimumJerkTrajectory: needs at least two waypoints and one "
                     "time, position and yaw per waypoint (got " +
                     std::to_string(times_.size()) + " times, " +
                     std::to_string(positions_.size()) + " positions, " +
                     std::to_string(yaws_.size()) + " yaws)");
  for (size_t i = 0; i < times_.size(); ++i) {
    CheckFinite("MinimumJerkTrajectory", "positions_W", positions_[i]);
    CheckFinite("MinimumJerkTrajectory", "yaws_rad", yaws_[i]);
    CheckFinite("MinimumJerkTrajectory", "times_s", times_[i]);
    if (i > 0 && !(times_[i] > times_[i - 1]))
      throw ParamError("times_s", "MinimumJerkTrajectory: times_s must increase strictly; times_s[" +
                       std::to_string(i) + "] (" + FormatParamValue(times_[i]) +
                       ") <= times_s[" + std::to_string(i - 1) + "] (" +
                       FormatParamValue(times_[i - 1]) + ")");
  }
}

FlatReference MinimumJerkTrajectory::Evaluate(double t) const {
  FlatReference r;
  if (t <= times_.front()) {
    r.p_W = positions_.front();
    r.yaw_rad = yaws_.front();
    return r;
  }
  if (t >= times_.back()) {
    r.p_W = positions_.back();
    r.yaw_rad = yaws_.back();
    return r;
  }
  size_t i = 0;
  while (t >= times_[i + 1]) ++i;
  const double T = times_[i + 1] - times_[i];
  const double tau = (t - times_[i]) / T;
  // s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 and its derivatives in t.
  const double t2 = tau * tau, t3 = t2 * tau, t4 = t3 * tau, t5 = t4 * tau;
  const double s0 = 10 * t3 - 15 * t4 + 6 * t5;
  const double s1 = (30 * t2 - 60 * t3 + 30 * t4) / T;
  const double s2 = (60 * tau - 180 * t2 + 120 * t3) / (T * T);
  const double s3 = (60 - 360 * tau + 360 * t2) / (T * T * T);
  const double s4 = (-360 + 720 * tau) / (T * T * T * T);
  const Eigen::Vector3d d = positions_[i + 1] - positions_[i];
  r.p_W = positions_[i] + s0 * d;
  r.v_W = s1 * d;
  r.a_W = s2 * d;
  r.j_W = s3 * d;
  r.s_W = s4 * d;
  const double dy = yaws_[i + 1] - yaws_[i];
  r.yaw_rad = yaws_[i] + s0 * dy;
  r.yaw_rate_radps = s1 * dy;
  r.yaw_accel_radps2 = s2 * dy;
  return r;
}

}  // namespace roterr
