#include "roterr/blocks/rotation_metrics.h"

#include <cmath>
#include <cstring>
#include <functional>
#include <iomanip>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

namespace roterr {
namespace {

constexpr double kPi = 3.14159265358979323846;

double Deg(double degrees) { return degrees * kPi / 180.0; }

// Elementary rotations written out here rather than taken from the code under
// test, so that golden inputs do not depend on it.
Eigen::Matrix3d Rx(double a) {
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return R;
}
Eigen::Matrix3d Ry(double a) {
  Eigen::Matrix3d R;
  R << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return R;
}
Eigen::Matrix3d Rz(double a) {
  Eigen::Matrix3d R;
  R << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return R;
}

// Uniform random rotation: a normalized 4-d Gaussian is a uniform unit
// quaternion; Eigen does the conversion, independent of the code under test.
Eigen::Matrix3d RandomRotation(std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng), normal(rng));
  q.normalize();
  return q.toRotationMatrix();
}

Eigen::Vector3d RandomUnitVector(std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::Vector3d v(normal(rng), normal(rng), normal(rng));
  return v.normalized();
}

Eigen::Vector3d RandomHorizontalUnitVector(std::mt19937& rng) {
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  const double a = angle(rng);
  return Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
}

std::string Str(const Eigen::MatrixXd& M) {
  std::ostringstream out;
  out << std::setprecision(17);
  Eigen::IOFormat fmt(Eigen::FullPrecision, 0, ", ", "; ", "", "", "[", "]");
  out << M.format(fmt);
  return out.str();
}

std::string Num(double value) {
  std::ostringstream out;
  out << std::setprecision(17) << value;
  return out.str();
}

::testing::AssertionResult VecNear(const Eigen::Vector3d& actual,
                                   const Eigen::Vector3d& expected,
                                   double tol) {
  const double err = (actual - expected).norm();
  if (err <= tol) return ::testing::AssertionSuccess();
  std::ostringstream out;
  out << std::setprecision(17) << "actual " << Str(actual.transpose())
      << " expected " << Str(expected.transpose()) << " |diff| " << err
      << " > tol " << tol;
  return ::testing::AssertionFailure() << out.str();
}

::testing::AssertionResult MatNear(const Eigen::Matrix3d& actual,
                                   const Eigen::Matrix3d& expected,
                                   double tol) {
  const double err = (actual - expected).cwiseAbs().maxCoeff();
  if (err <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "actual " << Str(actual) << " expected " << Str(expected)
         << " max |diff| " << err << " > tol " << tol;
}

std::string ThrownMessage(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(nothing thrown)";
}

// Every metric of one (R_WB, R_WD) pair, through the per-metric functions.
struct AllMetrics {
  Eigen::Vector3d A, B, C, D_sin, D_none, E, F, G, ZYX;
};

AllMetrics EvalAll(const Eigen::Matrix3d& R_WB, const Eigen::Matrix3d& R_WD,
                   double a_yaw = 0.5) {
  AllMetrics m;
  m.A = MetricA(R_WB, R_WD);
  m.B = MetricB(R_WB, R_WD);
  m.C = MetricC(R_WB, R_WD);
  m.D_sin = MetricD(R_WB, R_WD, DYawTerm::kSin);
  m.D_none = MetricD(R_WB, R_WD, DYawTerm::kNone);
  m.E = MetricE(R_WB, R_WD);
  m.F = MetricF(R_WB, R_WD, a_yaw);
  m.G = MetricG(R_WB, R_WD);
  m.ZYX = MetricZYX(R_WB, R_WD);
  return m;
}

// ---------------------------------------------------------------------------
// SO(3) helpers
// ---------------------------------------------------------------------------

TEST(HatVeeTest, HatIsCrossProductAndVeeInvertsIt) {
  const Eigen::Vector3d a(0.3, -1.2, 2.5);
  const Eigen::Vector3d b(-0.7, 0.4, 1.1);
  EXPECT_TRUE(VecNear(Hat(a) * b, a.cross(b), 1e-15));
  EXPECT_TRUE(MatNear(Hat(a).transpose(), -Hat(a), 0.0));
  EXPECT_EQ(Vee(Hat(a)), a);
}

TEST(RotationFromAxisAngleTest, QuarterTurnAboutX) {
  // Rot(x, pi/2) takes y to z and z to -y.
  const Eigen::Matrix3d R =
      RotationFromAxisAngle(Eigen::Vector3d::UnitX(), kPi / 2);
  EXPECT_TRUE(VecNear(R * Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(),
                      1e-15));
  EXPECT_TRUE(VecNear(R * Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitY(),
                      1e-15));
  EXPECT_TRUE(MatNear(R, Rx(kPi / 2), 1e-15));
  EXPECT_TRUE(MatNear(RotationFromAxisAngle(Eigen::Vector3d::UnitZ(), 0.3),
                      Rz(0.3), 1e-15));
  EXPECT_EQ(ExpSO3(Eigen::Vector3d::Zero()), Eigen::Matrix3d::Identity());
  EXPECT_TRUE(MatNear(ExpSO3(Eigen::Vector3d(0, -0.4, 0)), Ry(-0.4), 1e-15));
}

TEST(AxisAngleFromRotationTest, RecoversRandomAxisAngles) {
  const unsigned seed = 11;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(0.0, kPi);
  // Angles over the whole range plus ones within rounding of 0 and pi.
  std::vector<double> angles = {1e-300, 1e-12, 1e-8, kPi / 2, kPi - 1e-6,
                                kPi - 1e-10, kPi - 1e-13};
  for (int i = 0; i < 2000; ++i) angles.push_back(angle(rng));
  for (double rho : angles) {
    const Eigen::Vector3d n = RandomUnitVector(rng);
    const Eigen::Matrix3d R = Eigen::AngleAxisd(rho, n).toRotationMatrix();
    SCOPED_TRACE("seed " + std::to_string(seed) + " rho " + Num(rho) +
                 " n " + Str(n.transpose()));
    const AxisAngle aa = AxisAngleFromRotation(R);
    EXPECT_NEAR(aa.angle_rad, rho, 4e-16 * std::max(1.0, rho));
    // Near pi the axis is well conditioned only through the symmetric part:
    // the skew part has size sin(rho) ~ 1e-13 and would leave ~1e-3 error.
    EXPECT_TRUE(VecNear(aa.axis, n, 1e-14));
    EXPECT_TRUE(VecNear(LogSO3(R), rho * n, 1e-14));
  }
}

TEST(AxisAngleFromRotationTest, UndefinedAxisChoices) {
  // Identity: angle 0, axis +x.
  const AxisAngle identity = AxisAngleFromRotation(Eigen::Matrix3d::Identity());
  EXPECT_EQ(identity.angle_rad, 0.0);
  EXPECT_EQ(identity.axis, Eigen::Vector3d::UnitX());
  EXPECT_EQ(LogSO3(Eigen::Matrix3d::Identity()), Eigen::Vector3d::Zero());
  // Half turns, exact matrices 2 n n^T - I: the axis sign makes the largest
  // component positive.
  const Eigen::Vector3d n(0.6, -0.8, 0.0);
  const Eigen::Matrix3d half_turn =
      2.0 * n * n.transpose() - Eigen::Matrix3d::Identity();
  const AxisAngle aa = AxisAngleFromRotation(half_turn);
  EXPECT_NEAR(aa.angle_rad, kPi, 1e-15);
  EXPECT_TRUE(VecNear(aa.axis, Eigen::Vector3d(-0.6, 0.8, 0.0), 1e-15));
  const Eigen::Matrix3d about_z = Eigen::Vector3d(-1, -1, 1).asDiagonal();
  EXPECT_TRUE(VecNear(AxisAngleFromRotation(about_z).axis,
                      Eigen::Vector3d::UnitZ(), 0.0));
}

TEST(WrapToPiTest, RangeIsHalfOpen) {
  EXPECT_EQ(WrapToPi(kPi), kPi);
  EXPECT_EQ(WrapToPi(-kPi), kPi);
  EXPECT_EQ(WrapToPi(0.0), 0.0);
  EXPECT_NEAR(WrapToPi(1.5 * kPi), -0.5 * kPi, 1e-15);
  EXPECT_NEAR(WrapToPi(-1.5 * kPi), 0.5 * kPi, 1e-15);
  EXPECT_NEAR(WrapToPi(2 * kPi + 0.1), 0.1, 1e-15);
  EXPECT_NEAR(WrapToPi(-2 * kPi - 0.1), -0.1, 1e-15);
}

TEST(WrapToPiTest, IsTheExactRemainderEverywhere) {
  // The in-range shortcut must give the remainder's bits: angles on both
  // sides of +-pi (one ulp apart), in range and far out, and non-finite ones.
  auto reference = [](double a) {
    double w = std::remainder(a, 2.0 * kPi);
    if (w <= -kPi) w += 2.0 * kPi;
    return w;
  };
  std::vector<double> angles = {kPi, -kPi, std::nextafter(kPi, 0.0), std::nextafter(kPi, 4.0),
                                std::nextafter(-kPi, 0.0), std::nextafter(-kPi, -4.0), 0.0, -0.0,
                                1e-300, -1e-300, 2 * kPi, -2 * kPi, 3 * kPi, 1e9};
  for (int i = -4000; i <= 4000; ++i) angles.push_back(i * 1e-3 * kPi);
  for (double a : angles) {
    const double got = WrapToPi(a), want = reference(a);
    EXPECT_EQ(std::memcmp(&got, &want, sizeof got), 0) << "angle " << a;
  }
  EXPECT_TRUE(std::isnan(WrapToPi(std::nan(""))));
  EXPECT_TRUE(std::isnan(WrapToPi(std::numeric_limits<double>::infinity())));
}

TEST(EulerZYXTest, MatchesEq21AndRoundTrips) {
  const unsigned seed = 12;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> any(-kPi, kPi);
  std::uniform_real_distribution<double> pitch(-kPi / 2 + 1e-3, kPi / 2 - 1e-3);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d rpy(any(rng), pitch(rng), any(rng));
    SCOPED_TRACE("seed " + std::to_string(seed) + " rpy " +
                 Str(rpy.transpose()));
    const Eigen::Matrix3d R = RotationFromEulerZYX(rpy);
    EXPECT_TRUE(MatNear(R, Rz(rpy.z()) * Ry(rpy.y()) * Rx(rpy.x()), 1e-15));
    EXPECT_TRUE(VecNear(EulerZYXFromRotation(R), rpy, 1e-12));
  }
}

TEST(EulerZYXTest, GimbalLockPutsEverythingInRoll) {
  // R = Rz(0.2) Ry(pi/2) Rx(0.5): only phi - psi = 0.3 is defined; psi = 0.
  const Eigen::Matrix3d R_up = Rz(0.2) * Ry(kPi / 2) * Rx(0.5);
  EXPECT_TRUE(VecNear(EulerZYXFromRotation(R_up),
                      Eigen::Vector3d(0.3, kPi / 2, 0.0), 1e-12));
  // R = Rz(0.2) Ry(-pi/2) Rx(0.5): only phi + psi = 0.7 is defined.
  const Eigen::Matrix3d R_down = Rz(0.2) * Ry(-kPi / 2) * Rx(0.5);
  EXPECT_TRUE(VecNear(EulerZYXFromRotation(R_down),
                      Eigen::Vector3d(0.7, -kPi / 2, 0.0), 1e-12));
  EXPECT_TRUE(MatNear(RotationFromEulerZYX(EulerZYXFromRotation(R_down)),
                      R_down, 1e-12));
}

// ---------------------------------------------------------------------------
// Thrust-vector / yaw decomposition
// ---------------------------------------------------------------------------

TEST(DecomposeTest, InvariantsOnRandomErrors) {
  const unsigned seed = 21;
  std::mt19937 rng(seed);
  const Eigen::Vector3d e3 = Eigen::Vector3d::UnitZ();
  for (int i = 0; i < 5000; ++i) {
    const Eigen::Matrix3d R_e = RandomRotation(rng);
    SCOPED_TRACE("seed " + std::to_string(seed) + " i " + std::to_string(i) +
                 " R_e " + Str(R_e));
    const TiltYawDecomposition d = Decompose(R_e);
    // n_tv . e3 = 0: exactly, by construction from z_des_B x e3.
    EXPECT_EQ(d.n_tv.dot(e3), 0.0);
    EXPECT_NEAR(d.n_tv.norm(), 1.0, 1e-15);
    // R_tv turns z_des_B = R_e^T e3 onto e3.
    EXPECT_TRUE(VecNear(d.R_tv * (R_e.transpose() * e3), e3, 1e-14));
    // R_yaw is a rotation about body z by rho_yaw n_yaw.
    EXPECT_TRUE(VecNear(d.R_yaw * e3, e3, 1e-14));
    EXPECT_TRUE(MatNear(d.R_yaw * d.R_yaw.transpose(),
                        Eigen::Matrix3d::Identity(), 1e-14));
    EXPECT_NEAR(d.R_yaw.determinant(), 1.0, 1e-14);
    EXPECT_TRUE(MatNear(d.R_yaw, ExpSO3(d.rho_yaw * d.n_yaw), 1e-14));
    EXPECT_TRUE(d.n_yaw == e3 || d.n_yaw == -e3);
    // eq. (7) read backwards: R_yaw R_tv = R_e.
    EXPECT_TRUE(MatNear(d.R_yaw * d.R_tv, R_e, 1e-14));
    // The angles: rho_tv between the z axes, rho_yaw in [0, pi].
    EXPECT_NEAR(std::cos(d.rho_tv), R_e(2, 2), 1e-14);
    EXPECT_GE(d.rho_yaw, 0.0);
    EXPECT_LE(d.rho_yaw, kPi);
  }
}

TEST(DecomposeTest, GoldenTiltThenYaw) {
  // R_e = Rz(psi) Rx(a): z_des_B = R_e^T e3 = Rx(-a) e3 = (0, sin a, cos a),
  // so z_des_B x e3 = (sin a, 0, 0): n_tv = sign(a) x, rho_tv = |a|,
  // R_tv = Rx(a), and R_yaw = R_e Rx(a)^T = Rz(psi).
  const TiltYawDecomposition d = Decompose(Rz(Deg(60)) * Rx(Deg(30)));
  EXPECT_NEAR(d.rho_tv, Deg(30), 1e-15);
  EXPECT_TRUE(VecNear(d.n_tv, Eigen::Vector3d::UnitX(), 1e-15));
  EXPECT_TRUE(MatNear(d.R_tv, Rx(Deg(30)), 1e-15));
  EXPECT_TRUE(MatNear(d.R_yaw, Rz(Deg(60)), 1e-15));
  EXPECT_NEAR(d.rho_yaw, Deg(60), 1e-15);
  EXPECT_EQ(d.n_yaw, Eigen::Vector3d::UnitZ());

  const TiltYawDecomposition neg = Decompose(Rz(Deg(-60)) * Rx(Deg(-30)));
  EXPECT_NEAR(neg.rho_tv, Deg(30), 1e-15);
  EXPECT_TRUE(VecNear(neg.n_tv, -Eigen::Vector3d::UnitX(), 1e-15));
  EXPECT_NEAR(neg.rho_yaw, Deg(60), 1e-15);
  EXPECT_EQ(neg.n_yaw, -Eigen::Vector3d::UnitZ());
}

TEST(DecomposeTest, SingularChoices) {
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX();
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  // No error: n_tv = +x, n_yaw = +e3, everything else identity/zero.
  const TiltYawDecomposition none = Decompose(Eigen::Matrix3d::Identity());
  EXPECT_EQ(none.rho_tv, 0.0);
  EXPECT_EQ(none.n_tv, x);
  EXPECT_EQ(none.R_tv, Eigen::Matrix3d::Identity());
  EXPECT_EQ(none.rho_yaw, 0.0);
  EXPECT_EQ(none.n_yaw, z);
  // Pure yaw of exactly pi, diag(-1, -1, 1): rho_yaw = pi, n_yaw = +e3.
  const TiltYawDecomposition yaw_pi =
      Decompose(Eigen::Vector3d(-1, -1, 1).asDiagonal());
  EXPECT_EQ(yaw_pi.rho_tv, 0.0);
  EXPECT_NEAR(yaw_pi.rho_yaw, kPi, 1e-15);
  EXPECT_EQ(yaw_pi.n_yaw, z);
  // A yaw a rounding error past pi, Rz(pi + 1e-17): atan2 returns -pi
  // (pi - 1e-17 is not representable), i.e. rho_yaw is pi and the sign is
  // again undefined: +e3, not -e3.
  Eigen::Matrix3d yaw_past_pi;
  yaw_past_pi << -1, 1e-17, 0, -1e-17, -1, 0, 0, 0, 1;
  const TiltYawDecomposition past = Decompose(yaw_past_pi);
  EXPECT_EQ(past.rho_yaw, kPi);
  EXPECT_EQ(past.n_yaw, z);
  // Roll of exactly pi, diag(1, -1, -1): z axes opposite, n_tv = +x, and
  // the whole error is that tilt (R_yaw = I up to rounding of sin(pi)).
  const TiltYawDecomposition roll_pi =
      Decompose(Eigen::Vector3d(1, -1, -1).asDiagonal());
  EXPECT_NEAR(roll_pi.rho_tv, kPi, 1e-15);
  EXPECT_EQ(roll_pi.n_tv, x);
  EXPECT_NEAR(roll_pi.rho_yaw, 0.0, 1e-15);
  // Pitch of exactly pi, diag(-1, 1, -1): again n_tv = +x is chosen, so the
  // remainder is R_e Rx(pi)^T = diag(-1, -1, 1), a yaw of pi with +e3.
  const TiltYawDecomposition pitch_pi =
      Decompose(Eigen::Vector3d(-1, 1, -1).asDiagonal());
  EXPECT_NEAR(pitch_pi.rho_tv, kPi, 1e-15);
  EXPECT_EQ(pitch_pi.n_tv, x);
  EXPECT_NEAR(pitch_pi.rho_yaw, kPi, 1e-15);
  EXPECT_EQ(pitch_pi.n_yaw, z);
}

TEST(DecomposeTest, FreeFunctionsMatchStruct) {
  const Eigen::Matrix3d R_e = Rz(-2.0) * Ry(0.4) * Rx(-0.9);
  const TiltYawDecomposition d = Decompose(R_e);
  EXPECT_EQ(rho_tv(R_e), d.rho_tv);
  EXPECT_EQ(n_tv(R_e), d.n_tv);
  EXPECT_EQ(R_tv(R_e), d.R_tv);
  EXPECT_EQ(R_yaw(R_e), d.R_yaw);
  EXPECT_EQ(rho_yaw(R_e), d.rho_yaw);
  EXPECT_EQ(n_yaw(R_e), d.n_yaw);
  EXPECT_GT(d.rho_tv, 0.1);
  EXPECT_GT(d.rho_yaw, 0.1);
}

// ---------------------------------------------------------------------------
// Golden values
// ---------------------------------------------------------------------------

struct Golden {
  const char* label;
  Eigen::Matrix3d R_DB;  // The error R_e.
  AllMetrics expected;   // F with a_yaw = 0.5.
  // If false, the golden error is also applied on top of a tilted, yawed
  // desired attitude (R_WB = R_WD R_DB), which checks R_e = R_WD^T R_WB and
  // the body frame. Off for exact half turns: rounding then picks the sign.
  bool exact_only;
};

void CheckGolden(const Golden& g) {
  const Eigen::Matrix3d R_WD_tilted = Rz(0.7) * Ry(-0.4) * Rx(1.1);
  std::vector<Eigen::Matrix3d> desired = {Eigen::Matrix3d::Identity()};
  if (!g.exact_only) desired.push_back(R_WD_tilted);
  for (std::size_t i = 0; i < desired.size(); ++i) {
    SCOPED_TRACE(std::string(g.label) +
                 (i == 0 ? ", R_WD = I" : ", R_WD tilted"));
    const Eigen::Matrix3d& R_WD = desired[i];
    const AllMetrics m = EvalAll(R_WD * g.R_DB, R_WD);
    constexpr double kTol = 1e-14;
    EXPECT_TRUE(VecNear(m.A, g.expected.A, kTol)) << "A";
    EXPECT_TRUE(VecNear(m.B, g.expected.B, kTol)) << "B";
    EXPECT_TRUE(VecNear(m.C, g.expected.C, kTol)) << "C";
    EXPECT_TRUE(VecNear(m.D_sin, g.expected.D_sin, kTol)) << "D kSin";
    EXPECT_TRUE(VecNear(m.D_none, g.expected.D_none, kTol)) << "D kNone";
    EXPECT_TRUE(VecNear(m.E, g.expected.E, kTol)) << "E";
    EXPECT_TRUE(VecNear(m.F, g.expected.F, kTol)) << "F";
    EXPECT_TRUE(VecNear(m.G, g.expected.G, kTol)) << "G";
    // ZYX compares Euler angles of R_WB and R_WD, not R_e: the golden value
    // holds for R_WD = I only.
    if (i == 0) {
      EXPECT_TRUE(VecNear(m.ZYX, g.expected.ZYX, kTol)) << "ZYX";
    }
  }
}

const Eigen::Vector3d kX = Eigen::Vector3d::UnitX();
const Eigen::Vector3d kZ = Eigen::Vector3d::UnitZ();

TEST(GoldenTest, Roll10Deg) {
  // R_e = Rx(a), a = 10 deg: rho_e = a, n_e = x. Pure tilt: z_des_B =
  // (0, sin a, cos a), n_tv = x, rho_tv = a, rho_yaw = 0.
  //   A = sin(10 deg) x = 0.17364817766693033 x
  //   B = E = 2 sin(5 deg) x = 0.17431148549531633 x
  //   C = F = G = a x = 0.17453292519943295 x   (F: 0.5 a + 0.5 a)
  //   D = sin(rho_tv) x (rho_tv <= 90 deg, no yaw term in either option)
  //   ZYX = (a, 0, 0): phi = atan2(R21, R22) = atan2(sin a, cos a).
  const double a = Deg(10);
  CheckGolden({"roll 10 deg",
               Rx(a),
               {std::sin(a) * kX, 2 * std::sin(a / 2) * kX, a * kX,
                std::sin(a) * kX, std::sin(a) * kX, 2 * std::sin(a / 2) * kX,
                a * kX, a * kX, a * kX},
               false});
}

TEST(GoldenTest, Roll170Deg) {
  // R_e = Rx(a), a = 170 deg; as above but rho_tv > 90 deg:
  //   A = sin(170 deg) x = sin(10 deg) x = 0.17364817766693033 x
  //   B = E = 2 sin(85 deg) x = 1.9923893961834911 x
  //   C = F = G = 2.9670597283903604 x
  //   D = n_tv = x (magnitude capped at 1, eq. 17)
  //   ZYX = (170 deg, 0, 0).
  const double a = Deg(170);
  CheckGolden({"roll 170 deg",
               Rx(a),
               {std::sin(a) * kX, 2 * std::sin(a / 2) * kX, a * kX, kX, kX,
                2 * std::sin(a / 2) * kX, a * kX, a * kX, a * kX},
               false});
}

TEST(GoldenTest, Yaw90Deg) {
  // R_e = Rz(90 deg): z_des_B = e3, so rho_tv = 0 and R_yaw = R_e,
  // rho_yaw = rho_e = pi/2, n_yaw = n_e = e3.
  //   A = sin(90 deg) e3 = e3;   B = E = 2 sin(45 deg) e3 = sqrt(2) e3
  //   C = G = pi/2 e3;           F = 0.5 (pi/2) e3 + 0.5 * 0 = pi/4 e3
  //   D kSin = sin(90 deg) e3 = e3;  D kNone = 0
  //   ZYX = (0, 0, pi/2).
  CheckGolden({"yaw 90 deg",
               Rz(kPi / 2),
               {kZ, std::sqrt(2.0) * kZ, kPi / 2 * kZ, kZ,
                Eigen::Vector3d::Zero(), std::sqrt(2.0) * kZ, kPi / 4 * kZ,
                kPi / 2 * kZ, kPi / 2 * kZ},
               false});
}

TEST(GoldenTest, Yaw180Deg) {
  // R_e = Rz(pi) = diag(-1, -1, 1) exactly: tr R_e = -1 (eq. 9 would divide
  // by zero), n_e = +-e3. Choices: quaternion (0, 0, 0, 1) from the largest
  // diagonal, sign(0) = +1 -> B = 2 e3; log map -> +e3 (largest component
  // positive); n_yaw = +e3.
  //   A = sin(pi) e3 = 0;  B = E = 2 e3;  C = G = pi e3;  F = pi/2 e3
  //   D kSin = sin(pi) e3 = 0 (to rounding), D kNone = 0
  //   ZYX = (0, 0, wrap(atan2(0, -1))) = (0, 0, pi).
  const Eigen::Matrix3d R_e = Eigen::Vector3d(-1, -1, 1).asDiagonal();
  CheckGolden({"yaw 180 deg",
               R_e,
               {Eigen::Vector3d::Zero(), 2 * kZ, kPi * kZ,
                Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 2 * kZ,
                kPi / 2 * kZ, kPi * kZ, kPi * kZ},
               true});
}

TEST(GoldenTest, DiagonalTilt) {
  // R_e = Rot(n, 0.5) with n = (1, -1, 0)/sqrt(2) horizontal: a pure tilt,
  // n_tv = n, rho_tv = 0.5, no yaw. Rodrigues, c = cos 0.5, s = sin 0.5:
  //   R_e = c I + s [n]x + (1 - c) n n^T, so
  //   R00 = (1 + c)/2, R10 = -(1 - c)/2, R20 = R21 = s/sqrt(2), R22 = c.
  //   A = D = sin(0.5) n = 0.479425538604203 n
  //   B = E = 2 sin(0.25) n = 0.49480791850904607 n
  //   C = F = G = 0.5 n
  //   ZYX: phi = atan2(s/sqrt2, c), theta = -asin(s/sqrt2),
  //        psi = atan2(-(1 - c), 1 + c).
  const Eigen::Vector3d n = Eigen::Vector3d(1, -1, 0) / std::sqrt(2.0);
  const double c = std::cos(0.5);
  const double s = std::sin(0.5);
  const Eigen::Matrix3d R_e = c * Eigen::Matrix3d::Identity() +
                              s * (Eigen::Matrix3d() << 0, 0, n.y(), 0, 0,
                                   -n.x(), -n.y(), n.x(), 0)
                                      .finished() +
                              (1 - c) * n * n.transpose();
  const Eigen::Vector3d zyx(std::atan2(s / std::sqrt(2.0), c),
                            -std::asin(s / std::sqrt(2.0)),
                            std::atan2(-(1 - c), 1 + c));
  CheckGolden({"diagonal tilt",
               R_e,
               {s * n, 2 * std::sin(0.25) * n, 0.5 * n, s * n, s * n,
                2 * std::sin(0.25) * n, 0.5 * n, 0.5 * n, zyx},
               false});
}

TEST(GoldenTest, TiltAndYaw) {
  // R_e = Rz(psi) Rx(a), psi = 60 deg, a = 30 deg. Decomposition (see
  // DecomposeTest.GoldenTiltThenYaw): rho_tv = a, n_tv = x, rho_yaw = psi,
  // n_yaw = e3.
  //   D kSin = sin a x + sin psi e3 = (1/2, 0, sqrt(3)/2);  D kNone = (1/2,0,0)
  //   E = (2 sin 15 deg, 0, 2 sin 30 deg) = (0.5176380902050415, 0, 1)
  //   G = (pi/6, 0, pi/3)
  // Full rotation. R_e = [[cp, -sp ca, sp sa], [sp, cp ca, -cp sa],
  // [0, sa, ca]], so A = 1/2 (R21 - R12, R02 - R20, R10 - R01)
  //   = ((1 + cp) sa / 2, sp sa / 2, sp (1 + ca) / 2)
  //   = (0.375, 0.21650635094610965, 0.80801270189221941).
  // Quaternion: qz(60) qx(30) = (c30, 0, 0, s30)(c15, s15, 0, 0)
  //   w = c30 c15,
  //   vec = c30 (s15, 0, 0) + c15 (0, 0, s30) + (0, 0, s30) x (s15, 0, 0)
  //     = (c30 s15, s30 s15, s30 c15)  [e3 x e1 = e2]
  //   B = 2 vec = (sqrt3 s15, s15, c15) = (0.4482877360840463,
  //     0.25881904510252074, 0.96592582628906831).
  //   rho_e = 2 acos(c30 c15); C = rho_e n_e = rho_e vec / sin(rho_e / 2).
  //   F = 0.5 C + 0.5 (pi/6) x.
  //   ZYX: R_e = F(psi, 0, a) of eq. (21), so (a, 0, psi).
  const double a = Deg(30);
  const double psi = Deg(60);
  const double c15 = std::cos(Deg(15));
  const double s15 = std::sin(Deg(15));
  const double c30 = std::cos(Deg(30));
  const double s30 = std::sin(Deg(30));
  const Eigen::Vector3d A((1 + std::cos(psi)) * std::sin(a) / 2,
                          std::sin(psi) * std::sin(a) / 2,
                          std::sin(psi) * (1 + std::cos(a)) / 2);
  const Eigen::Vector3d vec(c30 * s15, s30 * s15, s30 * c15);
  const double rho_e = 2 * std::acos(c30 * c15);
  const Eigen::Vector3d C = rho_e * vec / std::sin(rho_e / 2);
  const Eigen::Vector3d D_sin(std::sin(a), 0, std::sin(psi));
  const Eigen::Vector3d D_none(std::sin(a), 0, 0);
  const Eigen::Vector3d E(2 * std::sin(a / 2), 0, 2 * std::sin(psi / 2));
  const Eigen::Vector3d G(a, 0, psi);
  CheckGolden({"tilt and yaw",
               Rz(psi) * Rx(a),
               {A, 2 * vec, C, D_sin, D_none, E, 0.5 * C + 0.5 * a * kX, G,
                Eigen::Vector3d(a, 0, psi)},
               false});
}

TEST(GoldenTest, ErrorIsInTheBodyFrame) {
  // Desired yaw 90 deg, current = desired then rolled 10 deg about its own
  // body x axis. In the world frame that roll is about R_WD x = world y, so a
  // world-frame (or R R_des^T) metric would point along y; the body-frame
  // error points along x.
  const Eigen::Matrix3d R_WD = Rz(kPi / 2);
  const Eigen::Matrix3d R_WB = Rz(kPi / 2) * Rx(Deg(10));
  const AllMetrics m = EvalAll(R_WB, R_WD);
  const double a = Deg(10);
  EXPECT_TRUE(VecNear(m.A, std::sin(a) * kX, 1e-15));
  EXPECT_TRUE(VecNear(m.B, 2 * std::sin(a / 2) * kX, 1e-15));
  EXPECT_TRUE(VecNear(m.C, a * kX, 1e-15));
  EXPECT_TRUE(VecNear(m.D_sin, std::sin(a) * kX, 1e-15));
  EXPECT_TRUE(VecNear(m.E, 2 * std::sin(a / 2) * kX, 1e-15));
  EXPECT_TRUE(VecNear(m.F, a * kX, 1e-15));
  EXPECT_TRUE(VecNear(m.G, a * kX, 1e-15));
  // Euler: (10 deg, 0, 90 deg) - (0, 0, 90 deg).
  EXPECT_TRUE(VecNear(m.ZYX, a * kX, 1e-15));
}

TEST(GoldenTest, ZYXWrapsEachAngle) {
  // Yaw 170 deg desired, -170 deg current: -170 - 170 = -340 deg wraps to
  // +20 deg. Likewise roll -175 vs 175 deg gives +10 deg.
  const Eigen::Matrix3d R_WD = Rz(Deg(170)) * Rx(Deg(175));
  const Eigen::Matrix3d R_WB = Rz(Deg(-170)) * Rx(Deg(-175));
  EXPECT_TRUE(VecNear(MetricZYX(R_WB, R_WD),
                      Eigen::Vector3d(Deg(10), 0, Deg(20)), 1e-13));
}

// ---------------------------------------------------------------------------
// Small errors: e_R ~ theta for R_e = Exp(theta)
// ---------------------------------------------------------------------------

// The decomposed metrics agree with theta only to first order: with
// R_e = Exp(theta) = R_yaw R_tv = Exp(a) Exp(b), a = rho_yaw n_yaw vertical
// and b = rho_tv n_tv horizontal, Baker-Campbell-Hausdorff gives
//   theta = a + b + 1/2 a x b + O(|theta|^3).
// a x b is horizontal, so a = theta_z e3 + O(3) and
//   b = theta_xy - 1/2 theta_z e3 x theta_xy
//     = (theta_x + theta_y theta_z / 2, theta_y - theta_x theta_z / 2, 0).
// For |theta| = 1e-4 the 1/2 a x b term is ~2.5e-5 relative, so it must be
// added before a 1e-6 relative comparison. sin and 2 sin(./2) differ from the
// angle only at third order, so D, E and G all equal a + b to O(3), and
//   F = a_yaw theta + (1 - a_yaw) b.
// Euler angles: Exp(theta) = Rz(psi) Ry(th) Rx(phi) = e^Z e^Y e^X, and
//   theta = X + Y + Z + 1/2 (Z x Y + Z x X + Y x X) + O(3)
//         = (phi, th, psi) + 1/2 (-psi th, psi phi, -th phi),
// so (phi, th, psi) = theta + 1/2 (theta_y theta_z, -theta_x theta_z,
// theta_x theta_y). This holds when R_WD has no tilt (a yaw is fine).
struct SecondOrder {
  Eigen::Vector3d tilt;        // b
  Eigen::Vector3d decomposed;  // a + b
  Eigen::Vector3d euler;       // (phi, th, psi)
};

SecondOrder SecondOrderOf(const Eigen::Vector3d& t) {
  SecondOrder s;
  s.tilt = Eigen::Vector3d(t.x() + t.y() * t.z() / 2,
                           t.y() - t.x() * t.z() / 2, 0.0);
  s.decomposed = s.tilt + Eigen::Vector3d(0, 0, t.z());
  s.euler = t + 0.5 * Eigen::Vector3d(t.y() * t.z(), -t.x() * t.z(),
                                      t.x() * t.y());
  return s;
}

void CheckSmallAngles(double magnitude, bool second_order, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> yaw(-kPi, kPi);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d theta = magnitude * RandomUnitVector(rng);
    const Eigen::Matrix3d R_WD = RandomRotation(rng);
    const Eigen::Matrix3d R_WD_level = Rz(yaw(rng));
    const double a_yaw = unit(rng);
    const Eigen::Matrix3d R_WB = R_WD * ExpSO3(theta);
    const Eigen::Matrix3d R_WB_level = R_WD_level * ExpSO3(theta);
    SCOPED_TRACE("seed " + std::to_string(seed) + " i " + std::to_string(i) +
                 " theta " + Str(theta.transpose()) + " R_WD " + Str(R_WD));
    const SecondOrder s = second_order
                              ? SecondOrderOf(theta)
                              : SecondOrder{Eigen::Vector3d(theta.x(),
                                                            theta.y(), 0),
                                            theta, theta};
    const double tol = 1e-6 * magnitude;
    const AllMetrics m = EvalAll(R_WB, R_WD, a_yaw);
    EXPECT_TRUE(VecNear(m.A, theta, tol)) << "A";
    EXPECT_TRUE(VecNear(m.B, theta, tol)) << "B";
    EXPECT_TRUE(VecNear(m.C, theta, tol)) << "C";
    EXPECT_TRUE(VecNear(m.D_sin, s.decomposed, tol)) << "D kSin";
    EXPECT_TRUE(VecNear(m.D_none, s.tilt, tol)) << "D kNone";
    EXPECT_TRUE(VecNear(m.E, s.decomposed, tol)) << "E";
    EXPECT_TRUE(VecNear(m.F, a_yaw * theta + (1 - a_yaw) * s.tilt, tol))
        << "F, a_yaw " << a_yaw;
    EXPECT_TRUE(VecNear(m.G, s.decomposed, tol)) << "G";
    EXPECT_TRUE(VecNear(MetricZYX(R_WB_level, R_WD_level), s.euler, tol))
        << "ZYX";
  }
}

TEST(SmallAngleTest, EveryMetricIsThetaAt1e4WithSecondOrderTerms) {
  CheckSmallAngles(1e-4, true, 31);
}

TEST(SmallAngleTest, EveryMetricIsThetaAt1e7) {
  // Here the second-order terms are below 3e-8 relative, so every metric is
  // compared with theta itself. acos-based angles would fail: acos(1 - x)
  // near x = eps has an error of ~1e-8 rad, ~10% of theta.
  CheckSmallAngles(1e-7, false, 32);
}

// ---------------------------------------------------------------------------
// Properties
// ---------------------------------------------------------------------------

TEST(PropertiesTest, FInterpolatesBetweenTiltOnlyAndC) {
  const unsigned seed = 41;
  std::mt19937 rng(seed);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Matrix3d R_WB = RandomRotation(rng);
    const Eigen::Matrix3d R_WD = RandomRotation(rng);
    SCOPED_TRACE("seed " + std::to_string(seed) + " i " + std::to_string(i) +
                 " R_WB " + Str(R_WB) + " R_WD " + Str(R_WD));
    EXPECT_TRUE(VecNear(MetricF(R_WB, R_WD, 1.0), MetricC(R_WB, R_WD), 0.0));
    const TiltYawDecomposition d = Decompose(R_WD.transpose() * R_WB);
    const Eigen::Vector3d F0 = MetricF(R_WB, R_WD, 0.0);
    EXPECT_EQ(F0.z(), 0.0);
    EXPECT_TRUE(VecNear(F0, d.rho_tv * d.n_tv, 1e-15));
    EXPECT_TRUE(VecNear(F0, MetricG(R_WB, R_WD) - d.rho_yaw * d.n_yaw, 1e-15));
  }
}

TEST(PropertiesTest, PureTiltErrors) {
  // For R_e = Rot(n, rho) with n horizontal the tilt is the whole error
  // (n_tv = n_e, rho_tv = rho_e, R_yaw = I), so E = B, G = C (= F), and D = A
  // while rho <= pi/2; beyond, |D| = 1 along n.
  const unsigned seed = 42;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(0.0, kPi);
  std::vector<double> rhos = {0.0, 1e-9, kPi / 2, kPi / 2 + 1e-9, kPi - 1e-7};
  for (int i = 0; i < 2000; ++i) rhos.push_back(angle(rng));
  for (double rho : rhos) {
    const Eigen::Vector3d n = RandomHorizontalUnitVector(rng);
    const Eigen::Matrix3d R_WD = RandomRotation(rng);
    const Eigen::Matrix3d R_WB =
        R_WD * Eigen::AngleAxisd(rho, n).toRotationMatrix();
    SCOPED_TRACE("seed " + std::to_string(seed) + " rho " +
                 Num(rho) + " n " +
                 Str(n.transpose()) + " R_WD " + Str(R_WD));
    const AllMetrics m = EvalAll(R_WB, R_WD);
    // Rounding in R_WD^T R_WB (~1e-16) moves z_des_B; near rho = pi its
    // horizontal part is only sin(rho) long, so n_tv moves by 1e-16 / sin(rho)
    // there: the split is ill-conditioned, and the tolerance says so.
    const double tol = 1e-14 + 4e-15 / std::sin(std::max(rho, kPi / 2));
    EXPECT_TRUE(VecNear(m.E, m.B, tol));
    EXPECT_TRUE(VecNear(m.G, m.C, tol));
    EXPECT_TRUE(VecNear(m.F, m.C, tol));
    if (rho <= kPi / 2) {
      EXPECT_TRUE(VecNear(m.D_sin, m.A, tol));
    } else {
      EXPECT_TRUE(VecNear(m.D_sin, n, tol));
      EXPECT_NEAR(m.D_sin.norm(), 1.0, tol);
      // A, by contrast, falls off as sin(rho).
      EXPECT_NEAR(m.A.norm(), std::sin(rho), 1e-14);
    }
  }
}

TEST(PropertiesTest, ZeroExactlyWhenAtDesired) {
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const AllMetrics at_identity = EvalAll(I, I);
  for (const Eigen::Vector3d& e :
       {at_identity.A, at_identity.B, at_identity.C, at_identity.D_sin,
        at_identity.D_none, at_identity.E, at_identity.F, at_identity.G,
        at_identity.ZYX}) {
    EXPECT_EQ(e, Eigen::Vector3d::Zero());
  }
  const unsigned seed = 43;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> log_angle(-3.0, std::log10(kPi));
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Matrix3d R = RandomRotation(rng);
    SCOPED_TRACE("seed " + std::to_string(seed) + " i " + std::to_string(i) +
                 " R " + Str(R));
    const AllMetrics same = EvalAll(R, R);
    for (const Eigen::Vector3d& e : {same.A, same.B, same.C, same.D_sin,
                                     same.D_none, same.E, same.F, same.G,
                                     same.ZYX}) {
      EXPECT_LT(e.norm(), 1e-14);
    }
    // Any other attitude (error angle >= 1e-3 rad, up to pi) gives a nonzero
    // B, C, E, F, G, ZYX. A and D are the exceptions (see next test).
    const double rho = std::pow(10.0, log_angle(rng));
    const Eigen::Matrix3d R_other = R * ExpSO3(rho * RandomUnitVector(rng));
    const AllMetrics other = EvalAll(R_other, R);
    for (const Eigen::Vector3d& e :
         {other.B, other.C, other.E, other.F, other.G, other.ZYX}) {
      EXPECT_GT(e.norm(), 1e-4);
    }
  }
}

TEST(PropertiesTest, SinMetricsVanishAtHalfTurns) {
  // Why "zero exactly at R = R_des" excludes A and D: A = sin(rho_e) n_e is 0
  // at every half turn, and D's yaw term is sin(rho_yaw) n_yaw (kSin) or
  // absent (kNone), so a pure half-turn yaw gives D = 0.
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d roll_pi = Eigen::Vector3d(1, -1, -1).asDiagonal();
  const Eigen::Matrix3d yaw_pi = Eigen::Vector3d(-1, -1, 1).asDiagonal();
  EXPECT_LT(MetricA(roll_pi, I).norm(), 1e-15);
  EXPECT_LT(MetricD(yaw_pi, I, DYawTerm::kSin).norm(), 1e-15);
  EXPECT_EQ(MetricD(yaw_pi, I, DYawTerm::kNone), Eigen::Vector3d::Zero());
  // While D keeps its tilt response at a half-turn tilt: n_tv = +x.
  EXPECT_TRUE(VecNear(MetricD(roll_pi, I, DYawTerm::kSin), kX, 1e-15));
}

TEST(PropertiesTest, PureYawHasNoTiltComponentInDecomposedMetrics) {
  const unsigned seed = 44;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> yaw(-kPi + 1e-6, kPi - 1e-6);
  for (int i = 0; i < 1000; ++i) {
    const double psi = yaw(rng);
    // i even: exact level desired attitude; i odd: random desired attitude.
    const Eigen::Matrix3d R_WD =
        i % 2 == 0 ? Eigen::Matrix3d::Identity() : RandomRotation(rng);
    const Eigen::Matrix3d R_WB = R_WD * Rz(psi);
    SCOPED_TRACE("seed " + std::to_string(seed) + " psi " +
                 Num(psi) + " R_WD " + Str(R_WD));
    const double tol = i % 2 == 0 ? 0.0 : 1e-14;
    const AllMetrics m = EvalAll(R_WB, R_WD);
    EXPECT_TRUE(VecNear(m.D_sin, std::sin(psi) * kZ, std::max(tol, 1e-15)));
    EXPECT_TRUE(VecNear(m.D_none, Eigen::Vector3d::Zero(), tol));
    EXPECT_TRUE(VecNear(m.E, 2 * std::sin(psi / 2) * kZ, std::max(tol, 1e-15)));
    EXPECT_TRUE(VecNear(m.G, psi * kZ, std::max(tol, 1e-15)));
    EXPECT_LE(m.D_sin.head<2>().norm(), tol);
    EXPECT_LE(m.E.head<2>().norm(), tol);
    EXPECT_LE(m.G.head<2>().norm(), tol);
  }
}

TEST(PropertiesTest, DYawTermNoneVersusSin) {
  const unsigned seed = 45;
  std::mt19937 rng(seed);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Matrix3d R_WB = RandomRotation(rng);
    const Eigen::Matrix3d R_WD = RandomRotation(rng);
    SCOPED_TRACE("seed " + std::to_string(seed) + " i " + std::to_string(i) +
                 " R_WB " + Str(R_WB) + " R_WD " + Str(R_WD));
    const TiltYawDecomposition d = Decompose(R_WD.transpose() * R_WB);
    const Eigen::Vector3d none = MetricD(R_WB, R_WD, DYawTerm::kNone);
    const Eigen::Vector3d with_sin = MetricD(R_WB, R_WD, DYawTerm::kSin);
    // kNone is exactly eq. (17): horizontal only.
    EXPECT_EQ(none.z(), 0.0);
    const Eigen::Vector3d eq17 =
        d.rho_tv <= kPi / 2 ? Eigen::Vector3d(std::sin(d.rho_tv) * d.n_tv)
                            : d.n_tv;
    EXPECT_TRUE(VecNear(none, eq17, 1e-15));
    EXPECT_TRUE(VecNear(with_sin - none, std::sin(d.rho_yaw) * d.n_yaw, 1e-15));
    // The default is kSin.
    EXPECT_EQ(MetricD(R_WB, R_WD), with_sin);
  }
}

// ---------------------------------------------------------------------------
// Finite everywhere
// ---------------------------------------------------------------------------

::testing::AssertionResult AllFiniteAndBounded(const Eigen::Matrix3d& R_WB,
                                               const Eigen::Matrix3d& R_WD) {
  const AllMetrics m = EvalAll(R_WB, R_WD);
  const TiltYawDecomposition d = Decompose(R_WD.transpose() * R_WB);
  const double s2 = std::sqrt(2.0);
  struct Check {
    const char* name;
    Eigen::Vector3d value;
    double max_norm;
  };
  const Check checks[] = {
      {"A", m.A, 1.0},          {"B", m.B, 2.0},
      {"C", m.C, kPi},          {"D kSin", m.D_sin, s2},
      {"D kNone", m.D_none, 1.0}, {"E", m.E, 2 * s2},
      {"F", m.F, kPi},          {"G", m.G, kPi * s2},
      {"ZYX", m.ZYX, kPi * std::sqrt(3.0)},
      {"n_tv", d.n_tv, 1.0},    {"n_yaw", d.n_yaw, 1.0},
  };
  for (const Check& c : checks) {
    if (!c.value.allFinite() || !(c.value.norm() <= c.max_norm * (1 + 1e-14))) {
      return ::testing::AssertionFailure()
             << c.name << " = " << Str(c.value.transpose())
             << " is not finite or exceeds " << c.max_norm;
    }
  }
  if (!d.R_tv.allFinite() || !d.R_yaw.allFinite() ||
      !std::isfinite(d.rho_tv) || !std::isfinite(d.rho_yaw)) {
    return ::testing::AssertionFailure() << "decomposition not finite";
  }
  for (int k = 0; k < 3; ++k) {
    if (!(m.ZYX[k] > -kPi && m.ZYX[k] <= kPi)) {
      return ::testing::AssertionFailure()
             << "ZYX[" << k << "] = " << m.ZYX[k] << " outside (-pi, pi]";
    }
  }
  return ::testing::AssertionSuccess();
}

TEST(FiniteTest, HundredThousandRandomPairs) {
  const unsigned seed = 51;
  std::mt19937 rng(seed);
  int failures = 0;
  for (int i = 0; i < 100000 && failures < 5; ++i) {
    const Eigen::Matrix3d R_WB = RandomRotation(rng);
    const Eigen::Matrix3d R_WD = RandomRotation(rng);
    const ::testing::AssertionResult ok = AllFiniteAndBounded(R_WB, R_WD);
    if (!ok) {
      ++failures;
      ADD_FAILURE() << ok.message() << "\n  seed " << seed << " i " << i
                    << " R_WB " << Str(R_WB) << " R_WD " << Str(R_WD);
    }
  }
}

TEST(FiniteTest, SingularSets) {
  // Exact singular errors: identity (rho = 0), half turns about x, y, z and
  // random axes (rho_e = pi, tr R_e = -1), horizontal half turns (rho_tv = pi),
  // yaw half turns on top of tilts (rho_yaw = pi), gimbal lock for ZYX. Each
  // applied with R_WD = I (exact) and with random R_WD, and perturbed by
  // tiny rotations so both sides of each singularity are hit.
  const unsigned seed = 52;
  std::mt19937 rng(seed);
  const auto half_turn = [](const Eigen::Vector3d& n) {
    return Eigen::Matrix3d(2.0 * n * n.transpose() -
                           Eigen::Matrix3d::Identity());
  };
  std::vector<Eigen::Matrix3d> singular = {
      Eigen::Matrix3d::Identity(),
      Eigen::Vector3d(1, -1, -1).asDiagonal(),
      Eigen::Vector3d(-1, 1, -1).asDiagonal(),
      Eigen::Vector3d(-1, -1, 1).asDiagonal(),
      Rz(kPi),
      Rx(kPi),
      Ry(kPi / 2),
      Ry(-kPi / 2),
      Rz(kPi) * Rx(0.3),
      Rz(kPi) * Rx(kPi / 2),
      Rz(0.4) * Rx(kPi),
  };
  for (int i = 0; i < 50; ++i) {
    singular.push_back(half_turn(RandomUnitVector(rng)));
    singular.push_back(half_turn(RandomHorizontalUnitVector(rng)));
    singular.push_back(Rz(kPi) * half_turn(RandomHorizontalUnitVector(rng)));
    singular.push_back(
        Rz(kPi) * Eigen::AngleAxisd(std::uniform_real_distribution<double>(
                                        0.0, kPi)(rng),
                                    RandomHorizontalUnitVector(rng))
                      .toRotationMatrix());
  }
  const std::vector<double> perturbations = {0.0, 1e-300, 1e-16, 1e-12, 1e-8};
  int failures = 0;
  for (std::size_t s = 0; s < singular.size() && failures < 5; ++s) {
    for (double p : perturbations) {
      for (int variant = 0; variant < 4; ++variant) {
        const Eigen::Matrix3d R_e =
            singular[s] * ExpSO3(p * RandomUnitVector(rng));
        const Eigen::Matrix3d R_WD =
            variant == 0 ? Eigen::Matrix3d::Identity() : RandomRotation(rng);
        // variant 3 also swaps the roles, giving R_e^T.
        const Eigen::Matrix3d R_WB = R_WD * R_e;
        const ::testing::AssertionResult ok =
            variant == 3 ? AllFiniteAndBounded(R_WD, R_WB)
                         : AllFiniteAndBounded(R_WB, R_WD);
        if (!ok) {
          ++failures;
          ADD_FAILURE() << ok.message() << "\n  seed " << seed << " set " << s
                        << " perturbation " << p << " variant " << variant
                        << " R_WB " << Str(R_WB) << " R_WD " << Str(R_WD);
        }
      }
    }
  }
}

// ---------------------------------------------------------------------------
// Options, names, dispatch
// ---------------------------------------------------------------------------

TEST(OptionsTest, ValidationNamesFieldAndValue) {
  EXPECT_NO_THROW(MetricOptions{}.Validate());
  EXPECT_NO_THROW((MetricOptions{0.0, DYawTerm::kNone}.Validate()));
  EXPECT_NO_THROW((MetricOptions{1.0, DYawTerm::kSin}.Validate()));
  EXPECT_EQ(ThrownMessage([] { MetricOptions{1.5}.Validate(); }),
            "MetricOptions: a_yaw (1.5) must be in [0, 1]");
  EXPECT_EQ(ThrownMessage([] { MetricOptions{-0.25}.Validate(); }),
            "MetricOptions: a_yaw (-0.25) must be in [0, 1]");
  EXPECT_EQ(ThrownMessage([] {
              MetricOptions{std::numeric_limits<double>::quiet_NaN()}
                  .Validate();
            }),
            "MetricOptions: a_yaw (nan) must be in [0, 1]");
  EXPECT_EQ(ThrownMessage([] {
              MetricOptions{0.5, static_cast<DYawTerm>(7)}.Validate();
            }),
            "MetricOptions: d_yaw (7) must be kNone or kSin");
}

TEST(OptionsTest, MetricsRejectBadOptions) {
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  EXPECT_EQ(ThrownMessage([&] { MetricF(I, I, 2.0); }),
            "MetricOptions: a_yaw (2) must be in [0, 1]");
  EXPECT_EQ(ThrownMessage([&] { MetricD(I, I, static_cast<DYawTerm>(-1)); }),
            "MetricOptions: d_yaw (-1) must be kNone or kSin");
  // EvalMetric validates all options whatever the metric.
  EXPECT_EQ(ThrownMessage([&] {
              EvalMetric(MetricId::kA, I, I, MetricOptions{1.5});
            }),
            "MetricOptions: a_yaw (1.5) must be in [0, 1]");
  EXPECT_EQ(ThrownMessage([&] {
              EvalMetric(static_cast<MetricId>(99), I, I);
            }),
            "MetricId (99) is not a valid metric id");
}

TEST(NamesTest, LettersAndNamesRoundTrip) {
  const std::vector<std::pair<std::string, std::string>> expected = {
      {"A", "so3_sin"},
      {"B", "quat_half_angle"},
      {"C", "rotation_vector"},
      {"D", "tilt_prioritized_sin"},
      {"E", "decomposed_half_angle"},
      {"F", "mixed_angle"},
      {"G", "decomposed_angle"},
      {"ZYX", "euler_zyx"}};
  ASSERT_EQ(kAllMetricIds.size(), expected.size());
  for (std::size_t i = 0; i < kAllMetricIds.size(); ++i) {
    const MetricId id = kAllMetricIds[i];
    EXPECT_EQ(MetricLetter(id), expected[i].first);
    EXPECT_EQ(MetricName(id), expected[i].second);
    EXPECT_EQ(MetricFromName(expected[i].first), id);
    EXPECT_EQ(MetricFromName(expected[i].second), id);
  }
  // Case-insensitive.
  EXPECT_EQ(MetricFromName("a"), MetricId::kA);
  EXPECT_EQ(MetricFromName("zyx"), MetricId::kZYX);
  EXPECT_EQ(MetricFromName("Decomposed_Angle"), MetricId::kG);
  EXPECT_EQ(MetricFromName("ROTATION_VECTOR"), MetricId::kC);
}

TEST(NamesTest, UnknownNameListsValidNames) {
  const std::string message = ThrownMessage([] { MetricFromName("H"); });
  EXPECT_NE(message.find("unknown metric 'H'"), std::string::npos) << message;
  for (MetricId id : kAllMetricIds) {
    EXPECT_NE(message.find(std::string(MetricLetter(id))), std::string::npos)
        << message;
    EXPECT_NE(message.find(std::string(MetricName(id))), std::string::npos)
        << message;
  }
  EXPECT_EQ(ThrownMessage([] { MetricFromName(""); }).rfind(
                "MetricFromName: unknown metric ''", 0),
            0u);
  EXPECT_EQ(ThrownMessage([] { MetricLetter(static_cast<MetricId>(99)); }),
            "MetricId (99) is not a valid metric id");
  EXPECT_EQ(ThrownMessage([] { MetricName(static_cast<MetricId>(-3)); }),
            "MetricId (-3) is not a valid metric id");
}

TEST(EvalMetricTest, DispatchesToEachMetricWithOptions) {
  std::mt19937 rng(61);
  const Eigen::Matrix3d R_WB = RandomRotation(rng);
  const Eigen::Matrix3d R_WD = RandomRotation(rng);
  const MetricOptions options{0.3, DYawTerm::kNone};
  EXPECT_EQ(EvalMetric(MetricId::kA, R_WB, R_WD), MetricA(R_WB, R_WD));
  EXPECT_EQ(EvalMetric(MetricId::kB, R_WB, R_WD), MetricB(R_WB, R_WD));
  EXPECT_EQ(EvalMetric(MetricId::kC, R_WB, R_WD), MetricC(R_WB, R_WD));
  EXPECT_EQ(EvalMetric(MetricId::kD, R_WB, R_WD), MetricD(R_WB, R_WD));
  EXPECT_EQ(EvalMetric(MetricId::kD, R_WB, R_WD, options),
            MetricD(R_WB, R_WD, DYawTerm::kNone));
  EXPECT_EQ(EvalMetric(MetricId::kE, R_WB, R_WD), MetricE(R_WB, R_WD));
  EXPECT_EQ(EvalMetric(MetricId::kF, R_WB, R_WD), MetricF(R_WB, R_WD, 0.5));
  EXPECT_EQ(EvalMetric(MetricId::kF, R_WB, R_WD, options),
            MetricF(R_WB, R_WD, 0.3));
  EXPECT_EQ(EvalMetric(MetricId::kG, R_WB, R_WD), MetricG(R_WB, R_WD));
  EXPECT_EQ(EvalMetric(MetricId::kZYX, R_WB, R_WD), MetricZYX(R_WB, R_WD));
  // The metrics differ from each other on this input, so a swapped case
  // would be caught.
  for (std::size_t i = 0; i < kAllMetricIds.size(); ++i) {
    for (std::size_t j = i + 1; j < kAllMetricIds.size(); ++j) {
      EXPECT_GT((EvalMetric(kAllMetricIds[i], R_WB, R_WD) -
                 EvalMetric(kAllMetricIds[j], R_WB, R_WD))
                    .norm(),
                1e-3)
          << MetricLetter(kAllMetricIds[i]) << " vs "
          << MetricLetter(kAllMetricIds[j]);
    }
  }
}

}  // namespace
}  // namespace roterr

namespace roterr {
namespace {

// Metric E is computed from the decomposition's sines and cosines without
// the angles; it must equal eq. (18) written with them, 2 sin(rho_tv / 2)
// n_tv + 2 sin(rho_yaw / 2) n_yaw, to round-off: on random rotations, on
// small ones, and near the half turns of tilt and of yaw.
TEST(MetricETest, HalfAngleFormsEqualTheAngleForm) {
  std::mt19937 rng(20261216);
  auto angle_form = [](const Eigen::Matrix3d& R_WB, const Eigen::Matrix3d& R_WD) {
    const TiltYawDecomposition d = Decompose(ErrorRotation(R_WB, R_WD));
    return Eigen::Vector3d(2.0 * std::sin(0.5 * d.rho_tv) * d.n_tv +
                           2.0 * std::sin(0.5 * d.rho_yaw) * d.n_yaw);
  };
  double worst = 0;
  // 1.5707 and 1.5709 add tilt-then-yaw rotations just below and just
  // above a quarter turn of tilt, where MetricE changes from its direct
  // form to the decomposition.
  for (double magnitude : {1e-9, 1e-4, 0.3, 1.5, 1.5707, 1.5709, 3.0, 3.14159, 3.1415926535}) {
    for (int i = 0; i < 300; ++i) {
      const Eigen::Matrix3d R_WD = RandomRotation(rng);
      // Random error rotations, pure yaws and tilt-then-yaw ones.
      Eigen::Matrix3d R_e;
      switch (i % 3) {
        case 0: R_e = ExpSO3(magnitude * RandomUnitVector(rng)); break;
        case 1: R_e = ExpSO3(Eigen::Vector3d(0, 0, (i % 2 ? 1 : -1) * magnitude)); break;
        default:
          R_e = ExpSO3(Eigen::Vector3d(0, 0, magnitude)) *
                ExpSO3(magnitude * RandomHorizontalUnitVector(rng));
      }
      const Eigen::Matrix3d R_WB = R_WD * R_e;
      worst = std::max(worst, (MetricE(R_WB, R_WD) - angle_form(R_WB, R_WD)).norm());
    }
  }
  EXPECT_LT(worst, 1e-14);
}

// The tilt rotation is built from the tilt's sine and cosine, not from the
// angle: it must equal Rot(n_tv, rho_tv) as eq. (5)-(6) define it.
TEST(DecomposeTest, TiltRotationIsTheAxisAngleRotation) {
  std::mt19937 rng(11);
  double worst = 0;
  for (double magnitude : {1e-8, 0.5, 2.0, 3.1, 3.14159265}) {
    for (int i = 0; i < 200; ++i) {
      const Eigen::Matrix3d R_e = ExpSO3(magnitude * RandomUnitVector(rng));
      const TiltYawDecomposition d = Decompose(R_e);
      worst = std::max(worst, (d.R_tv - RotationFromAxisAngle(d.n_tv, d.rho_tv)).norm());
    }
  }
  EXPECT_LT(worst, 1e-14);
}

}  // namespace
}  // namespace roterr
