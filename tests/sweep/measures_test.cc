// Each sweep measure against values derived by hand from a few samples.

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "roterr/sweep/measures.h"

namespace roterr {
namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Matrix3d Rot(double deg, const Eigen::Vector3d& axis) {
  return Eigen::AngleAxisd(deg * kDeg, axis.normalized()).toRotationMatrix();
}

const Eigen::Vector3d kGoal(3, 0, 0);

// A sample of a run to the set point kGoal (the reference at every time).
MeasureSample At(double t, Eigen::Vector3d p, Eigen::Matrix3d R_WB = Eigen::Matrix3d::Identity(),
                 Eigen::Matrix3d R_WD = Eigen::Matrix3d::Identity(), bool sat = false) {
  MeasureSample s;
  s.t = t;
  s.p_W = p;
  s.R_WB = R_WB;
  s.R_WD = R_WD;
  s.p_ref_W = kGoal;
  s.saturated = sat;
  return s;
}

TEST(MeasuresTest, SettlingTimeIsTheStartOfTheLastStretchInside) {
  MeasureAccumulator acc({}, kGoal, 0);
  acc.Add(At(0, {0, 0, 0}));        // 3 m away
  acc.Add(At(1, {3.05, 0, 0}));     // inside
  acc.Add(At(2, {3.2, 0, 0}));      // outside again (0.2 m)
  acc.Add(At(3, {3.0, 0.05, 0}));   // inside
  acc.Add(At(4, {3.0, 0, 0.01}));   // inside
  const RunMeasures m = acc.Finish();
  EXPECT_TRUE(m.converged);
  EXPECT_EQ(m.settling_time_s, 3);
  EXPECT_EQ(m.samples, 5);
  EXPECT_NEAR(m.final_position_error_m, 0.01, 1e-15);
}

TEST(MeasuresTest, TiltOutsideTheToleranceIsNotSettled) {
  MeasureAccumulator acc({}, kGoal, 0);
  acc.Add(At(0, kGoal, Rot(4, Eigen::Vector3d::UnitX())));  // 4 deg: inside
  acc.Add(At(1, kGoal, Rot(6, Eigen::Vector3d::UnitX())));  // 6 deg: outside
  RunMeasures m = acc.Finish();
  EXPECT_FALSE(m.converged);
  EXPECT_TRUE(std::isnan(m.settling_time_s));
  EXPECT_NEAR(m.max_tilt_error_deg, 6, 1e-9);
  // A yaw error alone is not a tilt error.
  MeasureAccumulator yaw({}, kGoal, 0);
  yaw.Add(At(0, kGoal, Rot(40, Eigen::Vector3d::UnitZ())));
  m = yaw.Finish();
  EXPECT_TRUE(m.converged);
  EXPECT_EQ(m.settling_time_s, 0);
  EXPECT_NEAR(m.max_attitude_error_deg, 40, 1e-9);
  EXPECT_NEAR(m.max_tilt_error_deg, 0, 1e-6);
  EXPECT_NEAR(m.final_yaw_error_deg, 40, 1e-12);
}

TEST(MeasuresTest, AttitudeAndTiltErrorsAreRelativeToTheCommand) {
  // Commanded: 30 deg roll. Body: 30 deg roll then... the same: no error.
  // Body: 30 deg pitch: error angle between Rx(30) and Ry(30), tilt error
  // the angle between their z axes.
  const Eigen::Matrix3d R_WD = Rot(30, Eigen::Vector3d::UnitX());
  const Eigen::Matrix3d R_WB = Rot(30, Eigen::Vector3d::UnitY());
  MeasureAccumulator acc({}, kGoal, 0);
  acc.Add(At(0, kGoal, R_WD, R_WD));
  acc.Add(At(1, kGoal, R_WB, R_WD));
  const RunMeasures m = acc.Finish();
  // z_D = (0, -sin 30, cos 30), z_B = (sin 30, 0, cos 30): cos = cos^2 30 = 0.75.
  EXPECT_NEAR(m.max_tilt_error_deg, std::acos(0.75) / kDeg, 1e-9);
  // tr(Rx(30)^T Ry(30)) = cos30 + cos30 + cos30 cos30 ... by hand:
  // Rx^T Ry has trace c + c*c + c with c = cos 30 (sin terms cancel in the
  // diagonal), so cos(angle) = (2c + c^2 - 1) / 2.
  const double c = std::cos(30 * kDeg);
  EXPECT_NEAR(m.max_attitude_error_deg, std::acos((2 * c + c * c - 1) / 2) / kDeg, 1e-9);
  EXPECT_NEAR(m.initial_attitude_error_deg, 0, 1e-6);
}

TEST(MeasuresTest, PathErrorIsTheDistanceFromTheStartGoalLine) {
  MeasureAccumulator acc({}, kGoal, 0);
  acc.Add(At(0, {0, 0, 0}));
  acc.Add(At(1, {1, 0.5, 0}));    // 0.5 m off the x axis
  acc.Add(At(2, {2, 0.3, -0.4}));  // 0.5 m too
  acc.Add(At(3, {4, 0, 0.2}));    // beyond the goal, 0.2 m off
  const RunMeasures m = acc.Finish();
  EXPECT_NEAR(m.max_path_error_m, 0.5, 1e-15);
  // In the horizontal plane only y counts: 0.5, 0.3, 0.
  EXPECT_NEAR(m.max_horizontal_path_error_m, 0.5, 1e-15);
  EXPECT_EQ(m.min_altitude_m, -0.4);
  EXPECT_EQ(m.altitude_lost_m, 0.4);  // it started at z = 0
  MeasureAccumulator up({}, kGoal, 0);
  up.Add(At(0, {0, 0, 1}));
  up.Add(At(1, {0, 0, 1.5}));
  EXPECT_EQ(up.Finish().altitude_lost_m, 0);  // never below the start
}

TEST(MeasuresTest, PathErrorWhenTheGoalIsTheStartIsTheDistanceFromIt) {
  MeasureAccumulator acc({}, Eigen::Vector3d(1, 1, 1), 0);
  acc.Add(At(0, {1, 1, 1}));
  acc.Add(At(1, {1, 1, 0}));  // fell by 1 m
  acc.Add(At(2, {1.6, 1.8, 1}));  // 1 m aside
  EXPECT_NEAR(acc.Finish().max_path_error_m, 1.0, 1e-15);
}

TEST(MeasuresTest, HorizontalPathErrorIgnoresAltitude) {
  // A step along y: the horizontal error is |x|, whatever z does.
  MeasureAccumulator acc({}, Eigen::Vector3d(0, 3, 0), 0);
  acc.Add(At(0, {0, 0, 0}));
  acc.Add(At(1, {-0.2, 1, -0.9}));
  acc.Add(At(2, {0.1, 2.5, 0.3}));
  const RunMeasures m = acc.Finish();
  EXPECT_NEAR(m.max_horizontal_path_error_m, 0.2, 1e-15);
  EXPECT_NEAR(m.max_path_error_m, std::hypot(0.2, 0.9), 1e-15);
}

TEST(MeasuresTest, TiltSettlingIgnoresThePosition) {
  MeasureAccumulator acc({}, kGoal, 0);
  acc.Add(At(0, {0, 0, 0}, Rot(30, Eigen::Vector3d::UnitX())));
  acc.Add(At(0.5, {0, 0, 0}, Rot(3, Eigen::Vector3d::UnitX())));  // tilt inside, far away
  acc.Add(At(1.0, {1, 0, 0}));
  const RunMeasures m = acc.Finish();
  EXPECT_EQ(m.tilt_settling_time_s, 0.5);
  EXPECT_FALSE(m.converged);
  // Level: the body z axis within 5 deg of the world's (here the same).
  EXPECT_EQ(m.level_time_s, 0.5);
}

TEST(MeasuresTest, LevelTimeIsAboutTheWorldNotTheCommand) {
  // Commanded 30 deg of roll and flying it: no tilt error, but not level.
  MeasureAccumulator acc({}, kGoal, 0);
  const Eigen::Matrix3d R = Rot(30, Eigen::Vector3d::UnitX());
  acc.Add(At(0, kGoal, R, R));
  acc.Add(At(1, kGoal, Rot(4, Eigen::Vector3d::UnitY()), R));
  acc.Add(At(2, kGoal));
  const RunMeasures m = acc.Finish();
  EXPECT_EQ(m.tilt_settling_time_s, 2);
  EXPECT_EQ(m.level_time_s, 1);
}

TEST(MeasuresTest, FinalYawErrorWrapsAroundPi) {
  MeasureAccumulator acc({}, kGoal, -170 * kDeg);
  acc.Add(At(0, kGoal, Rot(170, Eigen::Vector3d::UnitZ())));
  EXPECT_NEAR(acc.Finish().final_yaw_error_deg, 20, 1e-9);
}

// Samples come at accepted steps, unevenly spaced near events: each one's
// flag holds until the next. Counting samples (before the fix) gave 2/5.
TEST(MeasuresTest, SaturatedFractionIsWeightedByTime) {
  MeasureAccumulator acc({}, kGoal, 0);
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  acc.Add(At(0, kGoal, I, I, true));      // saturated on [0, 0.5)
  acc.Add(At(0.5, kGoal, I, I, false));
  acc.Add(At(0.6, kGoal, I, I, true));    // saturated on [0.6, 0.61)
  acc.Add(At(0.61, kGoal, I, I, false));
  acc.Add(At(2, kGoal, I, I, true));      // the last sample has no duration
  EXPECT_NEAR(acc.Finish().saturated_fraction, 0.51 / 2, 1e-15);
}

TEST(MeasuresTest, SaturatedFractionOfOneSampleIsItsFlag) {
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  MeasureAccumulator saturated({}, kGoal, 0), free({}, kGoal, 0);
  saturated.Add(At(0, kGoal, I, I, true));
  free.Add(At(0, kGoal, I, I, false));
  EXPECT_EQ(saturated.Finish().saturated_fraction, 1.0);
  EXPECT_EQ(free.Finish().saturated_fraction, 0.0);
}

// A value that is not finite in any entry of the position or either
// rotation ends the run as not finite (the accumulator tests one sum per
// sample and looks at the entries only when it is not finite); a huge but
// finite position leaves the bound instead.
TEST(MeasuresTest, EveryEntryThatIsNotFiniteIsCaught) {
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  for (double bad : {std::nan(""), double(INFINITY), -double(INFINITY)})
    for (int k = 0; k < 21; ++k) {
      MeasureAccumulator acc({}, kGoal, 0);
      acc.Add(At(0, kGoal));
      MeasureSample s = At(0.1, kGoal, I, I);
      if (k < 3) s.p_W[k] = bad;
      else if (k < 12) s.R_WB.data()[k - 3] = bad;
      else s.R_WD.data()[k - 12] = bad;
      EXPECT_FALSE(acc.Add(s)) << "entry " << k << " = " << bad;
      const RunMeasures m = acc.Finish();
      EXPECT_TRUE(m.diverged);
      EXPECT_NE(m.diverged_reason.find("not finite"), std::string::npos) << m.diverged_reason;
    }
  MeasureAccumulator acc({}, kGoal, 0);
  acc.Add(At(0, kGoal));
  EXPECT_FALSE(acc.Add(At(0.1, Eigen::Vector3d(1e200, 0, 0))));
  EXPECT_NE(acc.Finish().diverged_reason.find("left the bound"), std::string::npos);
}

TEST(MeasuresTest, LeavingTheBoundDivergesAndStops) {
  MeasureSettings s;
  s.bound_m = 10;
  MeasureAccumulator acc(s, kGoal, 0);
  EXPECT_TRUE(acc.Add(At(0, {0, 0, 0})));
  EXPECT_TRUE(acc.Add(At(0.5, {3, 0, -9.9})));
  EXPECT_FALSE(acc.Add(At(1.0, {3, 0, -10.5})));
  EXPECT_FALSE(acc.Add(At(1.5, kGoal)));  // ignored: the run has ended
  const RunMeasures m = acc.Finish();
  EXPECT_TRUE(m.diverged);
  EXPECT_FALSE(m.converged);
  EXPECT_EQ(m.diverged_time_s, 1.0);
  EXPECT_NE(m.diverged_reason.find("bound"), std::string::npos) << m.diverged_reason;
  EXPECT_EQ(m.samples, 3);
  EXPECT_EQ(m.min_altitude_m, -10.5);
}

TEST(MeasuresTest, TrackingMeasuresAreAgainstTheMovingReferenceAfterStartup) {
  // Samples at 0, 1, 2, 4 s, each weighing the time to the next; with
  // startup_s 0.5 the one at 0 (0.4 m) is left out, so the errors 0.3 m
  // and 0.1 m weigh 1 s and 2 s: RMS sqrt((0.09 + 2 * 0.01) / 3).
  MeasureSettings settings;
  settings.startup_s = 0.5;
  settings.tube_m = 0.05;
  MeasureAccumulator acc(settings, kGoal, 0);
  auto at = [](double t, const Eigen::Vector3d& ref, double error, double tilt_deg, double thrust) {
    MeasureSample s = At(t, ref + Eigen::Vector3d(0, error, 0), Rot(tilt_deg, Eigen::Vector3d::UnitX()));
    s.p_ref_W = ref;
    s.thrust_N = thrust;
    return s;
  };
  acc.Add(at(0, {0, 0, 1}, 0.4, 20, 9));
  acc.Add(at(1, {1, 0, 1}, 0.3, 10, 7));
  acc.Add(at(2, {2, 1, 1}, 0.1, 4, 6));
  acc.Add(at(4, {2, 2, 1}, 0.0, 0, 5));
  const RunMeasures m = acc.Finish();
  EXPECT_NEAR(m.rms_position_error_m, std::sqrt((0.09 + 2 * 0.01) / 3), 1e-12);
  EXPECT_NEAR(m.max_position_error_m, 0.3, 1e-12);
  EXPECT_NEAR(m.mean_attitude_error_deg, (10 + 2 * 4) / 3.0, 1e-9);
  EXPECT_NEAR(m.mean_thrust_N, (7 + 2 * 6) / 3.0, 1e-12);
  EXPECT_EQ(m.tube_time_s, 4);  // 0.1 m at 2 s is outside the 0.05 m tube
  // The bound is about the reference, not the final goal: 0.4 m off a
  // reference 3 m from kGoal does not diverge with bound_m 1.
  settings.bound_m = 1;
  MeasureAccumulator near(settings, kGoal, 0);
  EXPECT_TRUE(near.Add(at(0, {0, 0, 0}, 0.4, 0, 0)));
  EXPECT_FALSE(near.Add(at(1, {0, 0, 0}, 1.5, 0, 0)));
  EXPECT_NE(near.Finish().diverged_reason.find("1.5 m from the reference"), std::string::npos)
      << near.Finish().diverged_reason;
  // No sample after startup_s: no tracking measures.
  settings.startup_s = 10;
  MeasureAccumulator early(settings, kGoal, 0);
  early.Add(at(0, {0, 0, 0}, 0.01, 0, 1));
  EXPECT_TRUE(std::isnan(early.Finish().rms_position_error_m));
  EXPECT_EQ(early.Finish().tube_time_s, 0);
}

TEST(MeasuresTest, AcosNearOneIsAcos) {
  // Both sides of the switch at 1 - 1e-3, tiny angles, and the far range.
  for (double x = 1e-300; x < 2.5; x *= 1.01) {
    const double c = 1 - x;
    if (c < -1) break;
    EXPECT_NEAR(AcosNearOne(c), std::acos(c), 4e-16 * std::acos(c) + 1e-300) << "1 - " << x;
  }
  EXPECT_EQ(AcosNearOne(1.0), 0.0);
  EXPECT_EQ(AcosNearOne(1.0 + 1e-12), 0.0);  // rounding above 1 is clamped
  EXPECT_EQ(AcosNearOne(-1.5), M_PI);
}

TEST(MeasuresTest, ANonFiniteSampleDiverges) {
  MeasureAccumulator acc({}, kGoal, 0);
  acc.Add(At(0, kGoal));
  EXPECT_FALSE(acc.Add(At(0.25, {NAN, 0, 0})));
  const RunMeasures m = acc.Finish();
  EXPECT_TRUE(m.diverged);
  EXPECT_EQ(m.diverged_time_s, 0);  // the last good sample
  EXPECT_NE(m.diverged_reason.find("not finite"), std::string::npos);
  EXPECT_TRUE(std::isfinite(m.final_position_error_m));
}

TEST(MeasuresTest, CellsLeaveUndefinedValuesEmpty) {
  MeasureAccumulator acc({}, kGoal, 0);
  acc.Add(At(0, {0, 0, 0}));
  const std::vector<std::string> c = acc.Finish().Cells();
  ASSERT_EQ(c.size(), RunMeasures::Columns().size());
  EXPECT_EQ(c[0], "0");  // converged
  EXPECT_EQ(c[1], "");   // settling time
  const auto& columns = RunMeasures::Columns();
  const size_t final_error = std::find(columns.begin(), columns.end(), "final_position_error_m") -
                             columns.begin();
  EXPECT_EQ(c[final_error], "3");  // final position error
}

}  // namespace
}  // namespace roterr
