#pragma once

// What a sweep keeps of a run instead of its trajectory: measures updated
// from one sample per accepted integration step (MeasureAccumulator). The
// sweep runner's simulator monitor feeds it from a cascade diagram
// (sweep_runner.cc).

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "roterr/sweep/sweep_spec.h"

namespace roterr {

/// The measures of one run. Angles in degrees, lengths in metres.
struct RunMeasures {
  /// Within the position and tilt tolerances from settling_time_s to the end.
  bool converged = false;
  /// The first sample time from which every later sample is within the
  /// tolerances; NaN when the run did not converge. With the band
  /// witnesses (CascadeProbe::AddBandWitnesses, which sweeps and roterr
  /// run add), steps end at each band crossing, so this and the other
  /// band times below are crossing times.
  double settling_time_s = NAN;
  /// The first sample time from which the tilt error stays below the tilt
  /// tolerance (position not considered): how fast the attitude settles.
  double tilt_settling_time_s = NAN;
  /// The first sample time from which the body z axis stays within the
  /// tilt tolerance of the world's: when the vehicle is level for good
  /// (for a pure roll manoeuvre, |roll| below the tolerance).
  double level_time_s = NAN;
  /// Largest rotation angle of R_WD^T R_WB, and largest angle between the
  /// body z axis and the commanded one.
  double max_attitude_error_deg = 0;
  double max_tilt_error_deg = 0;
  /// Largest distance from the straight line through the start position
  /// and the goal (from the start position when they coincide).
  double max_path_error_m = 0;
  /// The same in the horizontal plane (the x-y distance from the line's
  /// horizontal projection, as in a top view; for a step along y it is |x|).
  double max_horizontal_path_error_m = 0;
  double min_altitude_m = NAN;
  /// How far the vehicle sank below its starting height (0 when it never
  /// did): for a flip, the altitude it lost.
  double altitude_lost_m = NAN;
  /// At the last sample: distance to the goal, |yaw - goal yaw| (yaw as
  /// atan2(R_WB(1,0), R_WB(0,0)), the difference wrapped to [0, 180]).
  double final_position_error_m = NAN;
  double final_yaw_error_deg = NAN;
  /// Share of the run's time during which the thrust clamp, the torque
  /// limit or a rotor limit was active (a rotor command at or beyond a
  /// limit, with a saturating mixer or rotor-speed motors, which cut it
  /// there): each sample's state holds until the next sample, so the short
  /// steps before events weigh by their length, not as whole steps.
  double saturated_fraction = 0;
  /// The run stopped: a value was no longer finite, or the vehicle left the
  /// bound. diverged_time_s is the time of the last good sample.
  bool diverged = false;
  double diverged_time_s = NAN;
  std::string diverged_reason;
  /// Against the moving reference (the position controller's p_des_W at
  /// each sample; for a set point, the goal), from startup_s on: the RMS
  /// and the largest position error, the mean attitude error against the
  /// commanded attitude and the mean thrust, each sample weighing the time
  /// to the next (the last, none). NaN when no sample is at or after
  /// startup_s.
  double rms_position_error_m = NAN;
  double max_position_error_m = NAN;
  double mean_attitude_error_deg = NAN;
  double mean_thrust_N = NAN;
  /// The first sample time from which the position error stays within
  /// tube_m to the end; NaN when it does not.
  double tube_time_s = NAN;
  /// At t = 0: the attitude error's angle, its tilt, and the yaw error.
  double initial_attitude_error_deg = NAN;
  double initial_tilt_error_deg = NAN;
  double initial_yaw_error_deg = NAN;
  int64_t samples = 0;

  /// The CSV columns of the measures, and this run's cells (NaN empty):
  /// both from Fields().
  static const std::vector<std::string>& Columns();
  std::vector<std::string> Cells() const;

  /// One measure as sweep.csv and measures.json name it: a flag, a number
  /// or a text member. The one list of the measures that files carry; a
  /// new measure is a member above, its line in Fields() (measures.cc) and
  /// its row in docs/sweeps.md's table.
  struct Field {
    const char* name;
    bool RunMeasures::*flag = nullptr;
    double RunMeasures::*number = nullptr;
    std::string RunMeasures::*text = nullptr;
  };
  static const std::vector<Field>& Fields();
};

/// acos(c) for c in [-1, 1] (clamped), by its series where c is within
/// 1e-3 of 1 (to the last bit; tested against std::acos) and std::acos
/// elsewhere: the per-sample attitude angle of the mean attitude error.
double AcosNearOne(double c);

/// One sample of a run.
struct MeasureSample {
  double t = 0;
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_WB = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d R_WD = Eigen::Matrix3d::Identity();
  /// The position reference at t (for a set point, the goal).
  Eigen::Vector3d p_ref_W = Eigen::Vector3d::Zero();
  double thrust_N = 0;
  bool saturated = false;
};

/// Updates the measures sample by sample. Cheap per sample: it keeps
/// monotonic stand-ins (cosines, squared distances) and converts them once
/// in Finish().
class MeasureAccumulator {
 public:
  MeasureAccumulator(const MeasureSettings& settings, const Eigen::Vector3d& goal_W,
                     double goal_yaw_rad);
  /// Adds a sample; returns false (and marks the run diverged) when the
  /// vehicle is beyond the bound or the sample is not finite.
  bool Add(const MeasureSample& s);
  /// Marks the run diverged at the last sample with `reason`.
  void Diverge(const std::string& reason);
  RunMeasures Finish() const;

 private:
  MeasureSettings settings_;
  Eigen::Vector3d goal_W_, start_W_, line_W_ = Eigen::Vector3d::Zero();
  double goal_yaw_rad_;
  double cos_tilt_tolerance_, position_tolerance2_, bound2_;
  double min_cos_attitude_ = 1, min_cos_tilt_ = 1, max_line2_ = 0, max_hline2_ = 0;
  Eigen::Vector2d hline_W_ = Eigen::Vector2d::Zero();
  bool tilt_inside_ = false, level_ = false;
  double tilt_inside_since_ = NAN, level_since_ = NAN;
  double min_z_ = INFINITY;
  // Time with a saturated command: each sample's flag holds until the next
  // sample (samples come at accepted steps, unevenly spaced near events).
  double saturated_s_ = 0, first_t_ = 0;
  bool inside_ = false;
  double inside_since_ = NAN;
  // Tracking, from startup_s: time-weighted sums (each sample's values
  // hold until the next), the largest squared error, and the tube.
  double track_s_ = 0, sum_e2_ = 0, sum_attitude_deg_ = 0, sum_thrust_ = 0, max_e2_ = -1;
  double last_e2_ = 0, last_attitude_deg_ = 0, last_thrust_ = 0;
  bool in_tube_ = false;
  double in_tube_since_ = NAN;
  // Of the last sample, what Finish() and Diverge() read: its time,
  // position, R_WB(0, 0) and R_WB(1, 0) (its yaw) and saturation.
  double last_t_ = 0;
  Eigen::Vector3d last_p_W_ = Eigen::Vector3d::Zero();
  std::array<double, 2> last_yaw_ = {1, 0};
  bool last_saturated_ = false;
  RunMeasures m_;
};

}  // namespace roterr
