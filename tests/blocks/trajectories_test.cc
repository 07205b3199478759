// The tracking trajectories: each derivative against finite differences of
// the one below it, the minimum-snap solver against the closed-form
// rest-to-rest polynomial, its continuity at every knot, and its
// optimality against perturbations that keep every constraint.
#include "roterr/blocks/trajectories.h"

#include "roterr/blocks/flip_maneuver.h"
#include "roterr/blocks/rotation_metrics.h"

#include <cmath>
#include <functional>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

namespace roterr {
namespace {

// The reference's values, rows: p, v, a, j, s (3 each) and yaw, rate, accel.
Eigen::Matrix<double, 18, 1> Flat(const ReferenceSource& r, double t) {
  const FlatReference f = r.Evaluate(t);
  Eigen::Matrix<double, 18, 1> x;
  x << f.p_W, f.v_W, f.a_W, f.j_W, f.s_W, f.yaw_rad, f.yaw_rate_radps, f.yaw_accel_radps2;
  return x;
}

// Each of v, a, j, s against the central difference of the one before it,
// and yaw rate and acceleration likewise: the largest error relative to the
// derivative's largest size over the times, which must be below `tol`.
// With h = 1e-4 s the difference's truncation error is h^2/6 of the third
// derivative: about 1e-9 relative for these paths.
void ExpectDerivativesMatch(const ReferenceSource& r, const std::vector<double>& times,
                            double tol, const std::string& what) {
  const double h = 1e-4;
  const std::pair<int, int> pairs[] = {{0, 3}, {3, 6}, {6, 9}, {9, 12}};
  for (const auto& [below, above] : pairs) {
    double worst = 0, scale = 1e-12;
    for (double t : times) {
      // (A matrix, not auto: the expression would keep the temporaries.)
      const Eigen::Matrix<double, 18, 1> fd = (Flat(r, t + h) - Flat(r, t - h)) / (2 * h);
      worst = std::max(worst, (fd.segment<3>(below) - Flat(r, t).segment<3>(above)).norm());
      scale = std::max(scale, Flat(r, t).segment<3>(above).norm());
    }
    EXPECT_LT(worst / scale, tol) << what << ": derivative at rows " << above;
  }
  for (int k : {15, 16}) {
    // A yaw acceleration that is zero (a steady turn) is checked against
    // 1e-3 rad/s^2 of scale: the difference of a constant rate is round-off.
    double worst = 0, scale = 1e-3;
    for (double t : times) {
      // A tangent heading is atan2's, in (-pi, pi]: its difference wraps.
      double diff = Flat(r, t + h)[k] - Flat(r, t - h)[k];
      if (k == 15) diff = std::remainder(diff, 2 * M_PI);
      const double fd = diff / (2 * h);
      worst = std::max(worst, std::abs(fd - Flat(r, t)[k + 1]));
      scale = std::max(scale, std::abs(Flat(r, t)[k + 1]));
    }
    EXPECT_LT(worst / scale, tol) << what << ": yaw derivative " << k + 1 - 15;
  }
}

std::vector<double> Times(double t0, double t1, int n) {
  std::vector<double> v;
  for (int i = 0; i < n; ++i) v.push_back(t0 + (t1 - t0) * (i + 0.37) / n);
  return v;
}

TEST(TrajectoriesTest, CircleDerivativesMatchFiniteDifferences) {
  for (HeadingMode heading : {HeadingMode::kFixed, HeadingMode::kTangent, HeadingMode::kTurning}) {
    for (bool clockwise : {false, true}) {
      CircleTrajectoryParams p;
      p.radius_m = 1.5;
      p.period_s = 4;
      p.phase_rad = 0.3;
      p.clockwise = clockwise;
      p.heading = heading;
      p.heading_period_s = -7;
      p.time_scale = 1.7;
      const CircleTrajectory c(p);
      ExpectDerivativesMatch(c, Times(0, 8, 41), 1e-6, "circle");
      // On the circle, at the radius, at the speed 2 pi r / period.
      const FlatReference f = c.Evaluate(1.234);
      EXPECT_NEAR((f.p_W - p.centre_W).norm(), 1.5, 1e-12);
      EXPECT_NEAR(f.v_W.norm(), 2 * M_PI * 1.5 * 1.7 / 4, 1e-12);
      EXPECT_NEAR(f.a_W.norm(), std::pow(2 * M_PI * 1.7 / 4, 2) * 1.5, 1e-12);
    }
  }
  // The start point is at phase_rad from +x; counter-clockwise goes +y first.
  CircleTrajectoryParams p;
  const FlatReference f = CircleTrajectory(p).Evaluate(0);
  EXPECT_TRUE(f.p_W.isApprox(Eigen::Vector3d(1, 0, 1), 1e-15));
  EXPECT_GT(f.v_W.y(), 0);
  // Tangent heading points along the velocity.
  p.heading = HeadingMode::kTangent;
  const FlatReference g = CircleTrajectory(p).Evaluate(2.0);
  EXPECT_NEAR(std::remainder(g.yaw_rad - std::atan2(g.v_W.y(), g.v_W.x()), 2 * M_PI), 0, 1e-15);
  EXPECT_NEAR(g.yaw_rate_radps, 2 * M_PI / 10, 1e-12);
}

TEST(TrajectoriesTest, LissajousDerivativesMatchFiniteDifferences) {
  for (HeadingMode heading : {HeadingMode::kFixed, HeadingMode::kTangent, HeadingMode::kTurning}) {
    LissajousTrajectoryParams p;
    p.heading = heading;
    p.amplitudes_m = Eigen::Vector3d(1.0, 0.5, 0.2);
    p.frequencies_hz = Eigen::Vector3d(0.25, 0.5, 0.75);
    p.phases_rad = Eigen::Vector3d(0.1, 0.0, 1.0);
    p.time_scale = 0.8;
    ExpectDerivativesMatch(LissajousTrajectory(p), Times(0, 10, 53), 1e-6, "lissajous");
  }
  // The default is a figure-8 through the centre at t = 0 and 5 s.
  const LissajousTrajectory eight{LissajousTrajectoryParams{}};
  EXPECT_TRUE(eight.Evaluate(0).p_W.isApprox(Eigen::Vector3d(0, 0, 1), 1e-15));
  EXPECT_NEAR((eight.Evaluate(5).p_W - Eigen::Vector3d(0, 0, 1)).norm(), 0, 1e-12);
  EXPECT_NEAR(eight.Evaluate(2.5).p_W.x(), 1.0, 1e-12);
}

TEST(TrajectoriesTest, YawSpinRampsThenTurnsAtItsRate) {
  YawSpinParams p;
  p.yaw_rad = 0.2;
  p.rate_radps = 3;
  p.ramp_s = 2;
  const YawSpin spin(p);
  EXPECT_TRUE(spin.Evaluate(0).isApprox(Eigen::Vector3d(0.2, 0, 0)));
  EXPECT_TRUE(spin.Evaluate(1).isApprox(Eigen::Vector3d(0.2 + 0.75, 1.5, 1.5)));
  EXPECT_TRUE(spin.Evaluate(3).isApprox(Eigen::Vector3d(0.2 + 3 + 3, 3, 0)));
  const double h = 1e-5;
  for (double t : {0.5, 1.7, 2.5, 4.0}) {
    EXPECT_NEAR((spin.Evaluate(t + h)[0] - spin.Evaluate(t - h)[0]) / (2 * h), spin.Evaluate(t)[1],
                1e-8);
    EXPECT_NEAR((spin.Evaluate(t + h)[1] - spin.Evaluate(t - h)[1]) / (2 * h), spin.Evaluate(t)[2],
                1e-8);
  }
  p.time_scale = 2;
  EXPECT_TRUE(YawSpin(p).Evaluate(1.5).isApprox(Eigen::Vector3d(0.2 + 3 + 3, 6, 0)));
}

TEST(MinimumSnapTest, OneSegmentIsTheClosedFormRestToRestPolynomial) {
  // x(s) = x0 + d (35 s^4 - 84 s^5 + 70 s^6 - 20 s^7), s = (t - t0) / T:
  // the degree-7 polynomial with zero velocity, acceleration and jerk at
  // both ends.
  const double t0 = 0.5, T = 2.5, x0 = -1, d = 3;
  for (InteriorWaypoints mode : {InteriorWaypoints::kFree, InteriorWaypoints::kRest}) {
    const PiecewisePolynomial p = MinimumSnap({t0, t0 + T}, {x0, x0 + d}, mode);
    for (double s : {0.0, 0.1, 0.35, 0.5, 0.8, 1.0}) {
      const double s4 = std::pow(s, 4);
      const double x = x0 + d * s4 * (35 - 84 * s + 70 * s * s - 20 * s * s * s);
      const double v = d * (140 * std::pow(s, 3) - 420 * s4 + 420 * s4 * s - 140 * s4 * s * s) / T;
      const double snap = d * (840 - 10080 * s + 25200 * s * s - 16800 * s * s * s) / std::pow(T, 4);
      const auto e = p.Evaluate(t0 + s * T);
      if (s > 0 && s < 1) {
        EXPECT_NEAR(e[0], x, 1e-12) << s;
        EXPECT_NEAR(e[1], v, 1e-12) << s;
        EXPECT_NEAR(e[4], snap, 1e-9) << s;
      }
    }
    EXPECT_EQ(p.Evaluate(t0 - 1)[0], x0);
    EXPECT_NEAR(p.Evaluate(t0 + T + 1)[0], x0 + d, 1e-14);
    EXPECT_EQ(p.Evaluate(t0 + T + 1)[1], 0);
  }
}

// Integral of the squared snap over the spline plus eps times the bump
// b(s) = s^4 (1 - s)^4 on segment `bumped` (Simpson's rule per segment,
// 200 intervals: exact to round-off for these polynomial integrands). The
// bump keeps every waypoint and the value and first three derivatives at
// both of its ends, so the bumped curve is as admissible as the spline.
double SnapCost(const PiecewisePolynomial& p, size_t bumped = 0, double eps = 0) {
  double cost = 0;
  for (size_t i = 0; i + 1 < p.knots.size(); ++i) {
    const double a = p.knots[i], b = p.knots[i + 1], T = b - a;
    const int n = 200;
    const double h = T / n;
    for (int k = 0; k <= n; ++k) {
      // Inside the segment, so that its own polynomial is used.
      const double t = std::clamp(a + k * h, a + 1e-12 * T, b - 1e-12 * T);
      const double s = (t - a) / T;
      double snap = p.Evaluate(t)[4];
      if (i == bumped)  // d^4/ds^4 of s^4 - 4 s^5 + 6 s^6 - 4 s^7 + s^8, in t
        snap += eps * (24 - 480 * s + 2160 * s * s - 3360 * s * s * s + 1680 * std::pow(s, 4)) /
                std::pow(T, 4);
      const double w = (k == 0 || k == n) ? 1 : (k % 2 ? 4 : 2);
      cost += w * h / 3 * snap * snap;
    }
  }
  return cost;
}

TEST(MinimumSnapTest, FreeInteriorIsContinuousUpToTheSixthAndOptimal) {
  const std::vector<double> times = {0, 1.0, 2.5, 3.0, 5.0, 6.2, 8.0};
  const std::vector<double> values = {0, 1.0, -0.5, 0.3, 2.0, 2.1, 0};
  const PiecewisePolynomial p = MinimumSnap(times, values, InteriorWaypoints::kFree);
  for (size_t i = 0; i + 1 < times.size(); ++i) {
    EXPECT_NEAR(p.SegmentDerivative(i, 0, false), values[i], 1e-12);
    EXPECT_NEAR(p.SegmentDerivative(i, 0, true), values[i + 1], 1e-12);
  }
  for (size_t i = 0; i + 2 < times.size(); ++i)
    for (int m = 1; m <= 6; ++m) {
      const double left = p.SegmentDerivative(i, m, true), right = p.SegmentDerivative(i + 1, m, false);
      EXPECT_NEAR(left, right, 1e-9 * std::max(1.0, std::abs(left)))
          << "knot " << i + 1 << ", derivative " << m;
    }
  for (int m = 1; m <= 3; ++m) {
    EXPECT_NEAR(p.SegmentDerivative(0, m, false), 0, 1e-12);
    EXPECT_NEAR(p.SegmentDerivative(times.size() - 2, m, true), 0, 1e-12);
  }
  // Minimal: a bump s^4 (1 - s)^4 on any segment, either way, only raises
  // the snap cost; so does making every waypoint a rest point.
  const double best = SnapCost(p);
  for (size_t i = 0; i + 1 < times.size(); ++i)
    for (double eps : {-0.01, 0.01}) EXPECT_GT(SnapCost(p, i, eps), best) << i << " " << eps;
  EXPECT_GT(SnapCost(MinimumSnap(times, values, InteriorWaypoints::kRest)), best);
}

TEST(MinimumSnapTest, RestInteriorStopsAtEveryWaypoint) {
  const std::vector<double> times = {0, 1, 3, 4};
  const std::vector<double> values = {0, 2, 1, 5};
  const PiecewisePolynomial p = MinimumSnap(times, values, InteriorWaypoints::kRest);
  for (size_t i = 0; i + 1 < times.size(); ++i)
    for (int m = 1; m <= 3; ++m) {
      EXPECT_NEAR(p.SegmentDerivative(i, m, false), 0, 1e-10);
      EXPECT_NEAR(p.SegmentDerivative(i, m, true), 0, 1e-10);
    }
  // Each segment is the closed form, scaled to its own rise and duration.
  const double s = 0.3, T = 2, d = -1;
  const double closed = 2 + d * std::pow(s, 4) * (35 - 84 * s + 70 * s * s - 20 * s * s * s);
  EXPECT_NEAR(p.Evaluate(1 + s * T)[0], closed, 1e-12);
}

TEST(MinimumSnapTest, AClosedLoopJoinsUpToTheSixthAndRepeats) {
  const std::vector<double> times = {0, 1.0, 2.5, 4.0, 5.0};
  const std::vector<double> values = {0, 1.0, -0.5, 0.3, 0};
  const PiecewisePolynomial p = MinimumSnap(times, values, InteriorWaypoints::kFree, true);
  for (int m = 1; m <= 6; ++m) {
    const double end = p.SegmentDerivative(3, m, true), start = p.SegmentDerivative(0, m, false);
    EXPECT_NEAR(end, start, 1e-9 * std::max(1.0, std::abs(end))) << "derivative " << m;
  }
  EXPECT_GT(std::abs(p.SegmentDerivative(0, 1, false)), 0.1);  // not at rest: it keeps going
  for (double t : {0.3, 1.7, 4.9})
    EXPECT_NEAR((p.Evaluate(t + 10) - p.Evaluate(t)).norm(), 0, 1e-9) << t;
  EXPECT_NEAR((p.Evaluate(-0.7) - p.Evaluate(4.3)).norm(), 0, 1e-9);
  // At the start and at every whole lap it is moving, as everywhere else.
  for (double t : {0.0, 5.0, 10.0}) {
    EXPECT_NEAR(p.Evaluate(t)[1], p.SegmentDerivative(0, 1, false), 1e-12) << t;
    EXPECT_NEAR(p.Evaluate(t)[4], p.SegmentDerivative(0, 4, false), 1e-9) << t;
  }
  PolynomialTrajectoryParams params;
  params.times_s = Eigen::Map<const Eigen::VectorXd>(times.data(), 5);
  params.positions_W = Eigen::VectorXd::Zero(15);
  params.positions_W << 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1, 0, 0, 1;
  params.yaws_rad = Eigen::VectorXd::Zero(5);
  params.closed = true;
  ExpectDerivativesMatch(PolynomialTrajectory(params), Times(0.01, 14.9, 71), 1e-6, "closed");
  params.positions_W[14] = 2;  // ends elsewhere
  EXPECT_THROW(PolynomialTrajectory{params}, ParamError);
}

TEST(TrajectoriesTest, PolynomialTrajectoryDerivativesMatchAndScaleWithTime) {
  PolynomialTrajectoryParams p;
  p.times_s = (Eigen::VectorXd(6) << 0, 1.5, 3, 4, 6, 7.5).finished();
  p.positions_W = (Eigen::VectorXd(18) << 0, 0, 1, 1, 0.5, 1.5, 2, -0.5, 1, 1, -1, 2, 0, 0, 1.5,
                   0, 0, 1)
                      .finished();
  p.yaws_rad = (Eigen::VectorXd(6) << 0, 0.5, 1, 0.5, 0, 0).finished();
  const PolynomialTrajectory slow(p);
  ExpectDerivativesMatch(slow, Times(0.01, 7.49, 61), 1e-6, "polynomial");
  p.time_scale = 2;
  const PolynomialTrajectory fast(p);
  for (double t : {0.4, 1.1, 2.9}) {
    const FlatReference a = slow.Evaluate(2 * t), b = fast.Evaluate(t);
    EXPECT_TRUE(b.p_W.isApprox(a.p_W, 1e-14));
    EXPECT_TRUE(b.v_W.isApprox(2 * a.v_W, 1e-14));
    EXPECT_TRUE(b.s_W.isApprox(16 * a.s_W, 1e-14));
    EXPECT_NEAR(b.yaw_accel_radps2, 4 * a.yaw_accel_radps2, 1e-12);
  }
}

TEST(TrajectoriesTest, BadParametersNameTheField) {
  auto message = [](const std::function<void()>& make) {
    try {
      make();
    } catch (const ParamError& e) {
      return e.field() + ": " + e.what();
    }
    return std::string("no error");
  };
  CircleTrajectoryParams c;
  c.period_s = 0;
  EXPECT_EQ(message([&] { CircleTrajectory{c}; }).substr(0, 9), "period_s:");
  c.period_s = 1;
  c.time_scale = std::nan("");
  EXPECT_EQ(message([&] { CircleTrajectory{c}; }).substr(0, 11), "time_scale:");
  c.time_scale = 0;
  EXPECT_EQ(message([&] { CircleTrajectory{c}; }).substr(0, 11), "time_scale:");
  LissajousTrajectoryParams l;
  l.frequencies_hz.setZero();
  EXPECT_NE(message([&] { LissajousTrajectory{l}; }).find("give no motion"), std::string::npos);
  PolynomialTrajectoryParams p;
  p.times_s = Eigen::Vector2d(1, 1);
  EXPECT_NE(message([&] { PolynomialTrajectory{p}; }).find("times_s[1] (1) <= times_s[0] (1)"),
            std::string::npos);
  YawSpinParams y;
  y.ramp_s = -1;
  EXPECT_EQ(message([&] { YawSpin{y}; }).substr(0, 7), "ramp_s:");
}

}  // namespace
}  // namespace roterr

namespace roterr {
namespace {

TEST(FlipManeuverTest, PassesThroughOutsideAndTurnsInside) {
  FlipManeuverParams p;
  p.t_start_s = 1;
  p.duration_s = 0.8;
  const FlipManeuver flip(p);
  auto c = flip.CreateDefaultContext();
  const Eigen::Matrix3d R_in = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()).toRotationMatrix();
  c->FixInput(flip.get_input_port(0), Eigen::Map<const Eigen::VectorXd>(R_in.data(), 9));
  c->FixInput(flip.get_input_port(1), Eigen::VectorXd::Constant(1, 5.0));
  c->FixInput(flip.get_input_port(2), Eigen::Vector3d(0.1, 0.2, 0.3));
  c->FixInput(flip.get_input_port(3), Eigen::Vector3d(1, 2, 3));
  c->FixInput(flip.get_input_port(4), Eigen::Map<const Eigen::VectorXd>(R_in.data(), 9));
  c->FixInput(flip.get_input_port(5), Eigen::Vector3d(0.5, 0, 0));
  auto R_out = [&](double t) {
    c->SetTime(t);
    const Eigen::VectorXd v = flip.get_output_port(0).Eval(*c);
    return Eigen::Matrix3d(Eigen::Map<const Eigen::Matrix3d>(v.data()));
  };
  EXPECT_EQ(R_out(0.5), R_in);
  EXPECT_EQ(Eigen::VectorXd(flip.get_output_port(1).Eval(*c))[0], 5.0);
  EXPECT_EQ(Eigen::Vector3d(flip.get_output_port(3).Eval(*c)), Eigen::Vector3d(1, 2, 3));
  // Half way: upside down about the heading's x axis (yaw 0.5 rad),
  // thrust a tenth of the weight.
  const Eigen::Matrix3d half = R_out(1.4);
  const Eigen::Matrix3d expected =
      (Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  EXPECT_TRUE(half.isApprox(expected, 1e-12));
  EXPECT_NEAR(Eigen::VectorXd(flip.get_output_port(1).Eval(*c))[0], 0.1 * 0.665 * 9.81, 1e-12);
  // The body rate: the difference of R_WD, expressed in B (R_WB = R_in).
  for (double t : {1.1, 1.3, 1.6}) {
    const double h = 1e-6;
    const Eigen::Vector3d w_D = LogSO3(R_out(t).transpose() * R_out(t + h)) / (2 * h) -
                                LogSO3(R_out(t).transpose() * R_out(t - h)) / (2 * h);
    R_out(t);
    const Eigen::Vector3d w_B = flip.get_output_port(2).Eval(*c);
    EXPECT_NEAR((w_B - R_in.transpose() * R_out(t) * w_D).norm(), 0, 1e-5 * w_D.norm()) << t;
  }
  EXPECT_EQ(R_out(1.81), R_in);  // handed back
  // With the heading turning too (a yaw rate and acceleration on yaw_des),
  // the rate and acceleration are those of R_WD = Rz(psi(t)) R_x(phi(t)).
  auto R_turning = [&](double t) {
    c->FixInput(flip.get_input_port(5), Eigen::Vector3d(0.5 + 2 * t + 1.5 * t * t, 2 + 3 * t, 3));
    return R_out(t);
  };
  for (double t : {1.2, 1.5}) {
    const double h = 1e-5;
    const Eigen::Matrix3d R0 = R_turning(t), Rp = R_turning(t + h), Rm = R_turning(t - h);
    const Eigen::Vector3d phi_p = LogSO3(R0.transpose() * Rp), phi_m = LogSO3(R0.transpose() * Rm);
    const Eigen::Vector3d w_D = (phi_p - phi_m) / (2 * h), alpha_D = (phi_p + phi_m) / (h * h);
    R_turning(t);
    const Eigen::Matrix3d R_BD = R_in.transpose() * R0;
    EXPECT_NEAR((Eigen::Vector3d(flip.get_output_port(2).Eval(*c)) - R_BD * w_D).norm(), 0,
                1e-6 * w_D.norm()) << t;
    EXPECT_NEAR((Eigen::Vector3d(flip.get_output_port(3).Eval(*c)) - R_BD * alpha_D).norm(), 0,
                1e-4 * alpha_D.norm()) << t;
  }
}

TEST(FlipManeuverTest, ATurnTooFastForTheRotorsIsRefused) {
  FlipManeuverParams p;
  p.duration_s = 0.3;
  try {
    FlipManeuver flip(p);
    FAIL() << "a 0.3 s flip was accepted";
  } catch (const ParamError& e) {
    EXPECT_EQ(e.field(), "duration_s");
    EXPECT_NE(std::string(e.what()).find("is too short for the vehicle"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("it needs at least 0.49"), std::string::npos) << e.what();
  }
  // By hand: at the peak (tau = 1/2 - 1/(2 sqrt 3), phi = 0.414 rad) the
  // collective is m g (0.1 + 0.9 (1 + cos phi) / 2) = 6.28 N, under 2 T_max,
  // so two rotors can give all of it: roll torque L sin(0.88) 6.28 N.
  const double phi = 2 * M_PI * (10 * std::pow(0.2113248654, 3) - 15 * std::pow(0.2113248654, 4) +
                                 6 * std::pow(0.2113248654, 5));
  const double S = 0.665 * 9.81 * (0.1 + 0.9 * 0.5 * (1 + std::cos(phi)));
  EXPECT_NEAR(p.AvailableTorque(), 0.153 * std::sin(0.88) * S, 1e-6);
  p.duration_s = 0.5;  // needs 0.726 N m of 0.741
  EXPECT_NO_THROW(FlipManeuver{p});
  p.axis = FlipAxis::kPitch;  // the pitch lever is L cos(0.88), and J_yy is larger
  EXPECT_NEAR(p.AvailableTorque(), 0.153 * std::cos(0.88) * S, 1e-6);
  EXPECT_THROW(FlipManeuver{p}, ParamError);
  p.duration_s = 0.65;
  EXPECT_NO_THROW(FlipManeuver{p});
}

}  // namespace
}  // namespace roterr
