#include "roterr/sweep/measures.h"

#include <algorithm>
#include <cmath>

#include "roterr/framework/parameters.h"

namespace roterr {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Angle in degrees of a rotation with trace `trace` (from the cosine; the
// maxima the measures report are far from 0, where acos is imprecise).
double AngleDegFromCos(double c) { return std::acos(std::clamp(c, -1.0, 1.0)) / kDeg; }

}  // namespace

double AcosNearOne(double c) {
  // acos(1 - x) = sqrt(2x) (1 + x/12 + 3x^2/160 + 5x^3/896 + 35x^4/18432 + ...):
  // below x = 1e-3 the first omitted term is under 1e-18 of the value.
  // Most samples of a run are that close to its command, and this costs a
  // square root where std::acos costs several times more.
  const double x = 1.0 - c;
  if (x >= 0 && x < 1e-3)
    return std::sqrt(2 * x) *
           (1 + x * (1.0 / 12 + x * (3.0 / 160 + x * (5.0 / 896 + x * (35.0 / 18432)))));
  return std::acos(std::clamp(c, -1.0, 1.0));
}

namespace {

double YawOf(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

double YawErrorDeg(double a, double b) {
  double d = std::remainder(a - b, 2 * M_PI);
  return std::abs(d) / kDeg;
}

std::string Cell(double v) { return std::isfinite(v) ? FormatNumber(v) : std::string(); }

}  // namespace

const std::vector<RunMeasures::Field>& RunMeasures::Fields() {
  using M = RunMeasures;
  auto flag = [](const char* n, bool M::*m) { return Field{n, m, nullptr, nullptr}; };
  auto number = [](const char* n, double M::*m) { return Field{n, nullptr, m, nullptr}; };
  static const std::vector<Field> f = {
      flag("converged", &M::converged),
      number("settling_time_s", &M::settling_time_s),
      number("tilt_settling_time_s", &M::tilt_settling_time_s),
      number("level_time_s", &M::level_time_s),
      number("max_attitude_error_deg", &M::max_attitude_error_deg),
      number("max_tilt_error_deg", &M::max_tilt_error_deg),
      number("max_path_error_m", &M::max_path_error_m),
      number("max_horizontal_path_error_m", &M::max_horizontal_path_error_m),
      number("min_altitude_m", &M::min_altitude_m),
      number("altitude_lost_m", &M::altitude_lost_m),
      number("final_position_error_m", &M::final_position_error_m),
      number("final_yaw_error_deg", &M::final_yaw_error_deg),
      number("saturated_fraction", &M::saturated_fraction),
      flag("diverged", &M::diverged),
      number("diverged_time_s", &M::diverged_time_s),
      Field{"diverged_reason", nullptr, nullptr, &M::diverged_reason},
      number("rms_position_error_m", &M::rms_position_error_m),
      number("max_position_error_m", &M::max_position_error_m),
      number("mean_attitude_error_deg", &M::mean_attitude_error_deg),
      number("mean_thrust_N", &M::mean_thrust_N),
      number("tube_time_s", &M::tube_time_s),
      number("initial_attitude_error_deg", &M::initial_attitude_error_deg),
      number("initial_tilt_error_deg", &M::initial_tilt_error_deg),
      number("initial_yaw_error_deg", &M::initial_yaw_error_deg)};
  return f;
}

const std::vector<std::string>& RunMeasures::Columns() {
  static const std::vector<std::string> c = [] {
    std::vector<std::string> names;
    for (const Field& f : Fields()) names.push_back(f.name);
    return names;
  }();
  return c;
}

std::vector<std::string> RunMeasures::Cells() const {
  std::vector<std::string> cells;
  cells.reserve(Fields().size());
  for (const Field& f : Fields()) {
    if (f.flag != nullptr) {
      cells.push_back(this->*f.flag ? "1" : "0");
    } else if (f.number != nullptr) {
      cells.push_back(Cell(this->*f.number));
    } else {
      cells.push_back(this->*f.text);
    }
  }
  return cells;
}

MeasureAccumulator::MeasureAccumulator(const MeasureSettings& settings,
                                       const Eigen::Vector3d& goal_W, double goal_yaw_rad)
    : settings_(settings), goal_W_(goal_W), goal_yaw_rad_(goal_yaw_rad) {
  cos_tilt_tolerance_ = std::cos(settings.tilt_tolerance_deg * kDeg);
  position_tolerance2_ = settings.position_tolerance_m * settings.position_tolerance_m;
  bound2_ = settings.bound_m * settings.bound_m;
}

bool MeasureAccumulator::Add(const MeasureSample& s) {
  if (m_.diverged) return false;
  // cos of the attitude error angle: (tr(R_WD^T R_WB) - 1) / 2, and of the
  // tilt error: z_D . z_B.
  const double cos_attitude = 0.5 * ((s.R_WD.array() * s.R_WB.array()).sum() - 1.0);
  const double cos_tilt = s.R_WD.col(2).dot(s.R_WB.col(2));
  const double e2 = (s.p_W - goal_W_).squaredNorm();
  const double e_ref2 = (s.p_W - s.p_ref_W).squaredNorm();
  // Every entry of both rotations is in cos_attitude, every position
  // component in e2 or e_ref2, so a value that is not finite makes the sum
  // not finite: one test per sample; the entries are looked at only then
  // (huge but finite positions pass on to the bound).
  if (!std::isfinite(cos_attitude + e2 + e_ref2 + s.thrust_N) &&
      !(s.p_W.allFinite() && s.R_WB.allFinite() && s.R_WD.allFinite() &&
        s.p_ref_W.allFinite() && std::isfinite(s.thrust_N))) {
    Diverge("a sample at t = " + FormatNumber(s.t) + " s is not finite");
    return false;
  }
  if (m_.samples > 0 && last_saturated_) saturated_s_ += s.t - last_t_;
  // A sample from startup_s on weighs the time to the next one.
  if (m_.samples > 0 && last_t_ >= settings_.startup_s) {
    const double dt = s.t - last_t_;
    if (dt > 0) {
      track_s_ += dt;
      sum_e2_ += dt * last_e2_;
      sum_attitude_deg_ += dt * last_attitude_deg_;
      sum_thrust_ += dt * last_thrust_;
    }
  }
  if (s.t >= settings_.startup_s) max_e2_ = std::max(max_e2_, e_ref2);
  last_e2_ = e_ref2;
  last_attitude_deg_ = AcosNearOne(cos_attitude) / kDeg;
  last_thrust_ = s.thrust_N;
  const bool in_tube = e_ref2 <= settings_.tube_m * settings_.tube_m;
  if (in_tube && !in_tube_) in_tube_since_ = s.t;
  in_tube_ = in_tube;
  if (m_.samples == 0) {
    first_t_ = s.t;
    start_W_ = s.p_W;
    const Eigen::Vector3d d = goal_W_ - start_W_;
    if (d.norm() > 1e-9) line_W_ = d.normalized();
    const Eigen::Vector2d h = d.head<2>();
    if (h.norm() > 1e-9) hline_W_ = h.normalized();
    m_.initial_attitude_error_deg = AngleDegFromCos(cos_attitude);
    m_.initial_tilt_error_deg = AngleDegFromCos(cos_tilt);
    m_.initial_yaw_error_deg = YawErrorDeg(YawOf(s.R_WB), YawOf(s.R_WD));
  }
  ++m_.samples;
  last_t_ = s.t;
  last_p_W_ = s.p_W;
  last_yaw_ = {s.R_WB(0, 0), s.R_WB(1, 0)};
  last_saturated_ = s.saturated;
  min_cos_attitude_ = std::min(min_cos_attitude_, cos_attitude);
  min_cos_tilt_ = std::min(min_cos_tilt_, cos_tilt);
  min_z_ = std::min(min_z_, s.p_W.z());
  const Eigen::Vector3d r = s.p_W - start_W_;
  max_line2_ = std::max(max_line2_, (r - r.dot(line_W_) * line_W_).squaredNorm());
  const Eigen::Vector2d rh = r.head<2>();
  max_hline2_ = std::max(max_hline2_, (rh - rh.dot(hline_W_) * hline_W_).squaredNorm());
  const bool tilt_inside = cos_tilt > cos_tilt_tolerance_;
  if (tilt_inside && !tilt_inside_) tilt_inside_since_ = s.t;
  tilt_inside_ = tilt_inside;
  const bool level = s.R_WB(2, 2) > cos_tilt_tolerance_;
  if (level && !level_) level_since_ = s.t;
  level_ = level;
  const bool inside = e2 < position_tolerance2_ && cos_tilt > cos_tilt_tolerance_;
  if (inside && !inside_) inside_since_ = s.t;
  inside_ = inside;
  if (e_ref2 > bound2_) {
    Diverge("left the bound: " + FormatNumber(std::sqrt(e_ref2)) +
            " m from the reference (bound_m " +
            FormatNumber(settings_.bound_m) + ") at t = " + FormatNumber(s.t) + " s");
    return false;
  }
  return true;
}

void MeasureAccumulator::Diverge(const std::string& reason) {
  if (m_.diverged) return;
  m_.diverged = true;
  m_.diverged_time_s = m_.samples > 0 ? last_t_ : 0.0;
  m_.diverged_reason = reason;
}

RunMeasures MeasureAccumulator::Finish() const {
  RunMeasures m = m_;
  if (m.samples == 0) return m;
  m.max_attitude_error_deg = AngleDegFromCos(min_cos_attitude_);
  m.max_tilt_error_deg = AngleDegFromCos(min_cos_tilt_);
  m.max_path_error_m = std::sqrt(max_line2_);
  m.max_horizontal_path_error_m = std::sqrt(max_hline2_);
  m.tilt_settling_time_s = !m.diverged && tilt_inside_ ? tilt_inside_since_ : NAN;
  m.level_time_s = !m.diverged && level_ ? level_since_ : NAN;
  m.min_altitude_m = min_z_;
  m.altitude_lost_m = std::max(0.0, start_W_.z() - min_z_);
  m.final_position_error_m = (last_p_W_ - goal_W_).norm();
  m.final_yaw_error_deg =
      YawErrorDeg(std::atan2(last_yaw_[1], last_yaw_[0]), goal_yaw_rad_);  // YawOf(R_WB)
  // Weighted by time, not by sample count; one sample (or all at one
  // time) has no duration and counts as its own flag.
  const double duration_s = last_t_ - first_t_;
  m.saturated_fraction =
      duration_s > 0 ? saturated_s_ / duration_s : (last_saturated_ ? 1.0 : 0.0);
  if (max_e2_ >= 0) {
    // One sample after startup_s and none later has no duration: its own
    // values are the means.
    const bool timed = track_s_ > 0;
    m.rms_position_error_m = std::sqrt(timed ? sum_e2_ / track_s_ : last_e2_);
    m.max_position_error_m = std::sqrt(max_e2_);
    m.mean_attitude_error_deg = timed ? sum_attitude_deg_ / track_s_ : last_attitude_deg_;
    m.mean_thrust_N = timed ? sum_thrust_ / track_s_ : last_thrust_;
  }
  m.tube_time_s = !m.diverged && in_tube_ ? in_tube_since_ : NAN;
  m.converged = !m.diverged && inside_;
  m.settling_time_s = m.converged ? inside_since_ : NAN;
  return m;
}

}  // namespace roterr
