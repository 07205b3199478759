#include "roterr/blocks/trajectories.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Sparse>
#include <Eigen/SparseLU>

namespace roterr {
namespace {

constexpr double kTwoPi = 2 * 3.14159265358979323846;

ParamCheck NonZero() {
  return [](const ParamValue& v) -> std::string {
    const double x = std::get<double>(v);
    return std::isfinite(x) && x != 0 ? "" : "must be finite and not 0";
  };
}

const std::vector<std::pair<std::string, HeadingMode>>& HeadingChoices() {
  static const std::vector<std::pair<std::string, HeadingMode>> c = {
      {"fixed", HeadingMode::kFixed},
      {"tangent", HeadingMode::kTangent},
      {"turning", HeadingMode::kTurning}};
  return c;
}

constexpr const char* kHeadingDoc =
    "fixed: yaw_rad throughout; tangent: along the horizontal velocity (yaw_rad where it "
    "vanishes: a path that stops jumps there); turning: yaw_rad + 2 pi t / heading_period_s";

// d^k/dt^k of sin(w t + phi) for k = 0..4, divided by nothing: the values
// A w^k sin(w t + phi + k pi / 2).
Eigen::Matrix<double, 5, 1> SineDerivatives(double amplitude, double w, double t, double phi) {
  Eigen::Matrix<double, 5, 1> d;
  const double s = std::sin(w * t + phi), c = std::cos(w * t + phi);
  const double w2 = w * w;
  d << amplitude * s, amplitude * w * c, -amplitude * w2 * s, -amplitude * w2 * w * c,
      amplitude * w2 * w2 * s;
  return d;
}

// k! / (k - m)!: the factor of s^(k - m) in the m-th derivative of s^k.
double Falling(int k, int m) {
  double f = 1;
  for (int i = 0; i < m; ++i) f *= k - i;
  return f;
}

// The yaw, its rate and acceleration of `yaw` into `r`.
void SetYaw(const Eigen::Vector3d& yaw, FlatReference* r) {
  r->yaw_rad = yaw[0];
  r->yaw_rate_radps = yaw[1];
  r->yaw_accel_radps2 = yaw[2];
}

}  // namespace

Eigen::Vector3d HeadingYaw(HeadingMode mode, double yaw_rad, double heading_period_s,
                           double time_scale, double t, const Eigen::Vector3d& v_W,
                           const Eigen::Vector3d& a_W, const Eigen::Vector3d& j_W) {
  switch (mode) {
    case HeadingMode::kFixed:
      return Eigen::Vector3d(yaw_rad, 0, 0);
    case HeadingMode::kTurning: {
      const double rate = kTwoPi * time_scale / heading_period_s;
      return Eigen::Vector3d(yaw_rad + rate * t, rate, 0);
    }
    case HeadingMode::kTangent: {
      // psi = atan2(vy, vx): psi' = N / D with N = vx ay - vy ax and
      // D = vx^2 + vy^2; psi'' = (N' D - N D') / D^2.
      const double D = v_W.x() * v_W.x() + v_W.y() * v_W.y();
      if (!(D > 1e-12)) return Eigen::Vector3d(yaw_rad, 0, 0);
      const double N = v_W.x() * a_W.y() - v_W.y() * a_W.x();
      const double dN = v_W.x() * j_W.y() - v_W.y() * j_W.x();
      const double dD = 2 * (v_W.x() * a_W.x() + v_W.y() * a_W.y());
      return Eigen::Vector3d(std::atan2(v_W.y(), v_W.x()), N / D, (dN * D - N * dD) / (D * D));
    }
  }
  return Eigen::Vector3d(yaw_rad, 0, 0);
}

// ------------------------------------------------------------------ circle

const ParamSchema& CircleTrajectoryParams::Schema() {
  using P = CircleTrajectoryParams;
  static const ParamSchema s =
      ParamSchemaBuilder<P>("CircleTrajectoryParams")
          .Vector("centre_W", &P::centre_W, "m", "centre of the circle (its z is the height)")
          .Real("radius_m", &P::radius_m, "m", "radius", Positive())
          .Real("period_s", &P::period_s, "s", "time per turn at time_scale 1", Positive())
          .Real("phase_rad", &P::phase_rad, "rad", "angle of the start point from +x")
          .Bool("clockwise", &P::clockwise, "turn clockwise seen from above")
          .Choice("heading", &P::heading, HeadingChoices(), kHeadingDoc)
          .Real("yaw_rad", &P::yaw_rad, "rad", "the yaw (fixed), or the yaw at t = 0 (turning)")
          .Real("heading_period_s", &P::heading_period_s, "s",
                "time per heading turn (turning; negative: clockwise)", NonZero())
          .Real("time_scale", &P::time_scale, "-",
                "the path flown this many times as fast", Positive())
          .Build();
  return s;
}

CircleTrajectory::CircleTrajectory(const CircleTrajectoryParams& params) : p_(params) {
  p_.Validate();
}

FlatReference CircleTrajectory::Evaluate(double t) const {
  const double w = (p_.clockwise ? -1 : 1) * kTwoPi * p_.time_scale / p_.period_s;
  // x = r cos(th) = r sin(th + pi/2), y = r sin(th).
  const auto x = SineDerivatives(p_.radius_m, w, t, p_.phase_rad + kTwoPi / 4);
  const auto y = SineDerivatives(p_.radius_m, w, t, p_.phase_rad);
  FlatReference r;
  r.p_W = p_.centre_W + Eigen::Vector3d(x[0], y[0], 0);
  r.v_W = Eigen::Vector3d(x[1], y[1], 0);
  r.a_W = Eigen::Vector3d(x[2], y[2], 0);
  r.j_W = Eigen::Vector3d(x[3], y[3], 0);
  r.s_W = Eigen::Vector3d(x[4], y[4], 0);
  SetYaw(HeadingYaw(p_.heading, p_.yaw_rad, p_.heading_period_s, p_.time_scale, t, r.v_W, r.a_W,
                    r.j_W),
         &r);
  return r;
}

// ---------------------------------------------------------------- lissajous

const ParamSchema& LissajousTrajectoryParams::Schema() {
  using P = LissajousTrajectoryParams;
  static const ParamSchema s =
      ParamSchemaBuilder<P>("LissajousTrajectoryParams")
          .Vector("centre_W", &P::centre_W, "m", "centre")
          .Vector("amplitudes_m", &P::amplitudes_m, "m", "amplitude per axis")
          .Vector("frequencies_hz", &P::frequencies_hz, "Hz",
                  "frequency per axis at time_scale 1", NonNegative())
          .Vector("phases_rad", &P::phases_rad, "rad", "phase per axis")
          .Choice("heading", &P::heading, HeadingChoices(), kHeadingDoc)
          .Real("yaw_rad", &P::yaw_rad, "rad", "the yaw (fixed), or the yaw at t = 0 (turning)")
          .Real("heading_period_s", &P::heading_period_s, "s",
                "time per heading turn (turning; negative: clockwise)", NonZero())
          .Real("time_scale", &P::time_scale, "-",
                "the path flown this many times as fast", Positive())
          .Rule([](const P& p) {
            if (p.amplitudes_m.cwiseProduct(p.frequencies_hz).isZero(0))
              throw ParamErrorOf("LissajousTrajectoryParams", "frequencies_hz",
                                 Eigen::VectorXd(p.frequencies_hz),
                                 "and amplitudes_m give no motion (every axis has a zero "
                                 "amplitude or frequency)");
          })
          .Build();
  return s;
}

LissajousTrajectory::LissajousTrajectory(const LissajousTrajectoryParams& params) : p_(params) {
  p_.Validate();
}

FlatReference LissajousTrajectory::Evaluate(double t) const {
  Eigen::Matrix<double, 5, 3> d;
  for (int i = 0; i < 3; ++i)
    d.col(i) = SineDerivatives(p_.amplitudes_m[i], kTwoPi * p_.frequencies_hz[i] * p_.time_scale,
                               t, p_.phases_rad[i]);
  FlatReference r;
  r.p_W = p_.centre_W + d.row(0).transpose();
  r.v_W = d.row(1).transpose();
  r.a_W = d.row(2).transpose();
  r.j_W = d.row(3).transpose();
  r.s_W = d.row(4).transpose();
  SetYaw(HeadingYaw(p_.heading, p_.yaw_rad, p_.heading_period_s, p_.time_scale, t, r.v_W, r.a_W,
                    r.j_W),
         &r);
  return r;
}

// ------------------------------------------------------------- minimum snap

Eigen::Matrix<double, 5, 1> PiecewisePolynomial::Evaluate(double t) const {
  Eigen::Matrix<double, 5, 1> d = Eigen::Matrix<double, 5, 1>::Zero();
  if (periodic) {
    // A loop has no ends to hold: t wraps into [front, back) and is
    // evaluated on its segment, the start included.
    const double period = knots.back() - knots.front();
    t = knots.front() + std::fmod(t - knots.front(), period);
    if (t < knots.front()) t += period;
    if (!(t < knots.back())) t = knots.front();
  } else if (!(t > knots.front())) {
    d[0] = coefficients.front()[0];
    return d;
  }
  if (!periodic && !(t < knots.back())) {
    d[0] = coefficients.back().sum();  // the value at s = 1
    return d;
  }
  const size_t i = static_cast<size_t>(
      std::upper_bound(knots.begin(), knots.end(), t) - knots.begin() - 1);
  const double T = knots[i + 1] - knots[i];
  const double s = (t - knots[i]) / T;
  const auto& c = coefficients[i];
  double scale = 1;
  for (int m = 0; m <= 4; ++m) {
    double v = 0;
    for (int k = 7; k >= m; --k) v = v * s + Falling(k, m) * c[k];  // Horner in s
    d[m] = v / scale;
    scale *= T;
  }
  return d;
}

double PiecewisePolynomial::SegmentDerivative(size_t i, int m, bool at_end) const {
  const double T = knots[i + 1] - knots[i];
  double v = 0;
  for (int k = m; k <= 7; ++k) v += Falling(k, m) * coefficients[i][k] * (at_end ? 1.0 : k == m);
  return v / std::pow(T, m);
}

PiecewisePolynomial MinimumSnap(const std::vector<double>& times,
                                const std::vector<double>& values, InteriorWaypoints interior,
                                bool periodic) {
  const size_t n = times.size() - 1;  // segments
  PiecewisePolynomial p;
  p.knots = times;
  p.periodic = periodic;
  // Unknowns: 8 coefficients per segment in its normalized time. Rows:
  // the two end values of each segment (2n), rest at both ends (6), and
  // per interior knot 6 more (derivatives 1..6 continuous, or 1..3 zero on
  // each side): 8n rows in all.
  std::vector<Eigen::Triplet<double>> a;
  Eigen::VectorXd b = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(8 * n));
  int row = 0;
  // Row entries for d^m/ds^m of segment i at s = 0 or 1, times `factor`.
  auto add = [&](int r, size_t i, int m, bool at_end, double factor) {
    for (int k = m; k <= 7; ++k)
      if (at_end || k == m)
        a.emplace_back(r, static_cast<int>(8 * i + k), factor * Falling(k, m));
  };
  for (size_t i = 0; i < n; ++i) {
    add(row, i, 0, false, 1);
    b[row++] = values[i];
    add(row, i, 0, true, 1);
    b[row++] = values[i + 1];
  }
  if (periodic) {
    // The join: the last segment's end to the first's start, as at an
    // interior knot.
    const double ratio = (times[n] - times[n - 1]) / (times[1] - times[0]);
    for (int m = 1; m <= 6; ++m) {
      add(row, n - 1, m, true, 1);
      add(row, 0, m, false, -std::pow(ratio, m));
      ++row;
    }
  } else {
    for (int m = 1; m <= 3; ++m) {
      add(row++, 0, m, false, 1);
      add(row++, n - 1, m, true, 1);
    }
  }
  for (size_t i = 0; i + 1 < n; ++i) {
    const double ratio = (times[i + 1] - times[i]) / (times[i + 2] - times[i + 1]);
    if (interior == InteriorWaypoints::kFree) {
      // d^m/dt^m equal: (1/T_i^m) d^m/ds^m of i at 1 = (1/T_{i+1}^m) of
      // i+1 at 0; times T_i^m.
      for (int m = 1; m <= 6; ++m) {
        add(row, i, m, true, 1);
        add(row, i + 1, m, false, -std::pow(ratio, m));
        ++row;
      }
    } else {
      for (int m = 1; m <= 3; ++m) {
        add(row++, i, m, true, 1);
        add(row++, i + 1, m, false, 1);
      }
    }
  }
  Eigen::SparseMatrix<double> A(row, row);
  A.setFromTriplets(a.begin(), a.end());
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
  lu.compute(A);
  if (lu.info() != Eigen::Success)
    throw std::runtime_error("MinimumSnap: the system is singular (" + lu.lastErrorMessage() + ")");
  const Eigen::VectorXd x = lu.solve(b);
  for (size_t i = 0; i < n; ++i) p.coefficients.push_back(x.segment<8>(static_cast<Eigen::Index>(8 * i)));
  return p;
}

std::vector<Eigen::Vector3d> WaypointPositions(const Eigen::VectorXd& flat) {
  std::vector<Eigen::Vector3d> out;
  for (Eigen::Index i = 0; i + 2 < flat.size(); i += 3)
    out.emplace_back(flat[i], flat[i + 1], flat[i + 2]);
  return out;
}

std::vector<Eigen::Vector3d> PolynomialTrajectoryParams::positions() const {
  return WaypointPositions(positions_W);
}

const ParamSchema& PolynomialTrajectoryParams::Schema() {
  using P = PolynomialTrajectoryParams;
  static const ParamSchema s =
      ParamSchemaBuilder<P>("PolynomialTrajectoryParams")
          .Vector("times_s", &P::times_s, "s",
                  "waypoint times at time_scale 1, strictly increasing (2 to 10000)")
          .Vector("positions_W", &P::positions_W, "m",
                  "waypoint positions, flat: x0, y0, z0, x1, y1, z1, ...")
          .Vector("yaws_rad", &P::yaws_rad, "rad", "waypoint yaws")
          .Choice("interior", &P::interior,
                  {{"free", InteriorWaypoints::kFree}, {"rest", InteriorWaypoints::kRest}},
                  "free: interior derivatives free (continuous up to the 6th); rest: at rest "
                  "at every waypoint")
          .Bool("closed", &P::closed,
                "a loop flown again and again: the last waypoint is the first, every "
                "derivative up to the 6th joins there (interior free)")
          .Real("time_scale", &P::time_scale, "-",
                "the path flown this many times as fast", Positive())
          .Rule([](const P& p) {
            const auto n = p.times_s.size();
            const char* who = "PolynomialTrajectoryParams";
            if (n < 2 || n > 10000)
              throw ParamErrorOf(who, "times_s", p.times_s, "must have 2 to 10000 entries");
            for (Eigen::Index i = 1; i < n; ++i)
              if (!(p.times_s[i] > p.times_s[i - 1]))
                throw ParamError("times_s", std::string(who) + ": times_s must increase "
                                 "strictly; times_s[" + std::to_string(i) + "] (" +
                                 FormatParamValue(p.times_s[i]) + ") <= times_s[" +
                                 std::to_string(i - 1) + "] (" +
                                 FormatParamValue(p.times_s[i - 1]) + ")");
            if (p.positions_W.size() != 3 * n)
              throw ParamErrorOf(who, "positions_W", p.positions_W,
                                 "must have 3 entries per waypoint (" + std::to_string(3 * n) +
                                     ")");
            if (p.yaws_rad.size() != n)
              throw ParamErrorOf(who, "yaws_rad", p.yaws_rad,
                                 "must have one entry per waypoint (" + std::to_string(n) + ")");
            if (p.closed) {
              if (p.interior != InteriorWaypoints::kFree)
                throw ParamError("interior", std::string(who) +
                                 ": a closed loop needs interior \"free\" (it never stops)");
              if (n < 3)
                throw ParamErrorOf(who, "times_s", p.times_s,
                                   "must have 3 or more entries for a closed loop");
              if (p.positions_W.tail<3>() != p.positions_W.head<3>())
                throw ParamErrorOf(who, "positions_W", p.positions_W,
                                   "must end where it starts for a closed loop");
              if (p.yaws_rad[n - 1] != p.yaws_rad[0])
                throw ParamErrorOf(who, "yaws_rad", p.yaws_rad,
                                   "must end where it starts for a closed loop");
            }
          })
          .Build();
  return s;
}

PolynomialTrajectory::PolynomialTrajectory(const PolynomialTrajectoryParams& params)
    : time_scale_(params.time_scale) {
  params.Validate();
  const std::vector<double> times(params.times_s.data(),
                                  params.times_s.data() + params.times_s.size());
  const std::vector<Eigen::Vector3d> positions = params.positions();
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<double> v;
    for (const auto& p : positions) v.push_back(p[axis]);
    axes_[axis] = MinimumSnap(times, v, params.interior, params.closed);
  }
  yaw_ = MinimumSnap(times,
                     std::vector<double>(params.yaws_rad.data(),
                                         params.yaws_rad.data() + params.yaws_rad.size()),
                     params.interior, params.closed);
}

FlatReference PolynomialTrajectory::Evaluate(double t) const {
  const double ts = time_scale_ * t;
  const double k[5] = {1, time_scale_, std::pow(time_scale_, 2), std::pow(time_scale_, 3),
                       std::pow(time_scale_, 4)};
  FlatReference r;
  Eigen::Vector3d* out[5] = {&r.p_W, &r.v_W, &r.a_W, &r.j_W, &r.s_W};
  for (int axis = 0; axis < 3; ++axis) {
    const auto d = axes_[axis].Evaluate(ts);
    for (int m = 0; m < 5; ++m) (*out[m])[axis] = k[m] * d[m];
  }
  const auto y = yaw_.Evaluate(ts);
  r.yaw_rad = y[0];
  r.yaw_rate_radps = k[1] * y[1];
  r.yaw_accel_radps2 = k[2] * y[2];
  return r;
}

// ----------------------------------------------------------------- yaw spin

const ParamSchema& YawSpinParams::Schema() {
  using P = YawSpinParams;
  static const ParamSchema s =
      ParamSchemaBuilder<P>("YawSpinParams")
          .Real("yaw_rad", &P::yaw_rad, "rad", "yaw at t = 0")
          .Real("rate_radps", &P::rate_radps, "rad/s", "the yaw rate after the ramp")
          .Real("ramp_s", &P::ramp_s, "s", "time for the rate to grow from 0 (0: at once)",
                NonNegative())
          .Real("time_scale", &P::time_scale, "-", "the spin this many times as fast",
                Positive())
          .Build();
  return s;
}

YawSpin::YawSpin(const YawSpinParams& params) : p_(params) {
  p_.Validate();
  SetUnit(DeclareVectorOutputPort("yaw_des", 3, &YawSpin::CalcYaw, PortDeps::None(),
                                  {"yaw", "rate", "accel"}),
          kYawDesUnit);
}

Eigen::Vector3d YawSpin::Evaluate(double t) const {
  const double ts = p_.time_scale * t, k = p_.time_scale;
  const double rate = p_.rate_radps, ramp = p_.ramp_s;
  if (ts <= 0) return Eigen::Vector3d(p_.yaw_rad, 0, 0);
  if (ts < ramp)
    return Eigen::Vector3d(p_.yaw_rad + 0.5 * rate * ts * ts / ramp, k * rate * ts / ramp,
                           k * k * rate / ramp);
  return Eigen::Vector3d(p_.yaw_rad + 0.5 * rate * ramp + rate * (ts - ramp), k * rate, 0);
}

void YawSpin::CalcYaw(const LeafContext& c, VectorOut y) const {
  Eigen::Map<Eigen::Vector3d>(y.data()) = Evaluate(c.time());
}

}  // namespace roterr
