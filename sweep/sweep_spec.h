#pragma once

// A sweep file (docs/sweeps.md): a base diagram, fixed overrides, axes of
// values and how they combine, and the thresholds of the per-run measures;
// read strictly and expanded into runs.

#include <cstdint>
#include <string>
#include <vector>

#include "roterr/diagrams/diagram_loader.h"

namespace roterr {

/// The format name and highest version of sweep files.
inline constexpr const char* kSweepFormat = "roterr-sweep";
inline constexpr int kSweepFormatVersion = 1;
/// At most this many runs in one sweep (the product of the axes).
inline constexpr int64_t kMaxSweepRuns = 100000000;

/// The thresholds of the per-run measures ("measures" in a sweep file).
struct MeasureSettings {
  /// A run has converged when, from some time to its end, the vehicle is
  /// within position_tolerance_m of the goal and its body z axis within
  /// tilt_tolerance_deg of the commanded one.
  double position_tolerance_m = 0.1;
  double tilt_tolerance_deg = 5.0;
  /// A run diverges (and stops) when the vehicle gets farther than this
  /// from the reference (for a set point, the goal).
  double bound_m = 100.0;
  /// The tracking measures (RMS and largest position error, mean attitude
  /// error and thrust) leave out the first startup_s of the run.
  double startup_s = 0.0;
  /// tube_time_s is the time from which the position error stays within
  /// tube_m of the reference to the end.
  double tube_m = 0.02;
};

/// One axis: the diagram settings it changes and its values.
struct SweepAxis {
  /// `block.key` paths (the syntax of --set); each value is set on each.
  std::vector<std::string> paths;
  /// Where the axis is in the sweep file ("/axes/2").
  std::string where;
  /// How it was given: "values", "linspace", "uniform", "normal", "scale",
  /// "so3_uniform" or "tilt_grid".
  std::string kind;
  /// The CSV columns it contributes (one for most kinds; four quaternion
  /// components for so3_uniform, tilt/azimuth/yaw for tilt_grid).
  std::vector<std::string> columns;
  /// Per value: the JSON text set on each path (for "scale": one per path).
  std::vector<std::vector<std::string>> settings;
  /// Per value: the CSV cells, one per column.
  std::vector<std::vector<std::string>> cells;
  size_t size() const { return cells.size(); }
};

/// A sweep file, resolved: every axis expanded.
struct SweepSpec {
  std::string file;       ///< the sweep file, as given
  std::string text;       ///< the sweep file's text, read once
  std::string base_file;  ///< the (first) base diagram's path (relative to the cwd)
  std::string base_text;  ///< its text, read once
  /// Every base diagram: one, or the list "base" gives (with two or more,
  /// axis 0 is the base axis: column "base", no override, the bases in the
  /// file's order; a list of one is that one base).
  std::vector<std::string> base_files, base_texts;
  std::string description;
  /// The block types the base diagrams are loaded with: nullptr for
  /// ProjectBlocks() (which holds the loaded plugins' types too), or a
  /// registry of one's own (docs/own_metric.md) that outlives the spec.
  const BlockRegistry* registry = nullptr;
  /// Fixed overrides ("set", then the command line's --set).
  std::vector<DiagramOverride> fixed;
  std::vector<SweepAxis> axes;
  /// "product" (the last axis varies fastest) or "zip".
  std::string combine = "product";
  MeasureSettings measures;
  int64_t num_runs = 0;

  /// The index into base_files of run `index`'s base (0 with one base).
  size_t BaseIndex(int64_t index) const;
  /// The first run with base `b`.
  int64_t FirstRunOfBase(size_t b) const;
  /// The value index of every axis for run `index` (0 <= index < num_runs).
  std::vector<size_t> ValueIndices(int64_t index) const;
  /// The overrides of run `index`: the fixed ones, then each axis's.
  std::vector<DiagramOverride> Overrides(int64_t index) const;
  /// The CSV header cells of the axes, and run `index`'s cells.
  std::vector<std::string> AxisColumns() const;
  std::vector<std::string> AxisCells(int64_t index) const;
  /// The axis whose path is `path` (one of its paths or columns); -1 if
  /// none.
  int FindAxis(const std::string& path) const;
};

/// Reads a sweep file strictly (unknown keys, bad values and bad
/// references are DiagramErrors naming the file and JSON path), loads the
/// base diagram with the fixed overrides, and checks every axis value on
/// it. `extra` are command-line --set overrides, applied after the file's.
/// `registry`: SweepSpec::registry.
SweepSpec LoadSweepFile(const std::string& path,
                        const std::vector<DiagramOverride>& extra = {},
                        const BlockRegistry* registry = nullptr);
SweepSpec LoadSweepString(const std::string& text, const std::string& file,
                          const std::vector<DiagramOverride>& extra = {},
                          const BlockRegistry* registry = nullptr);

/// Rotations uniform over SO(3) (Shoemake's method: a unit quaternion from
/// three uniform numbers), each as (w, x, y, z) with w >= 0; deterministic
/// for a seed on every platform.
std::vector<std::vector<double>> UniformQuaternions(int64_t count, uint64_t seed);
/// Uniform numbers in [low, high) and normal ones (Box-Muller), from the
/// 64-bit Mersenne Twister: the same values on every platform.
std::vector<double> UniformNumbers(int64_t count, double low, double high, uint64_t seed);
std::vector<double> NormalNumbers(int64_t count, double mean, double stddev, uint64_t seed);
/// The quaternion (w, x, y, z) of Rz(yaw) * Rot(n, tilt), n = (cos azimuth,
/// sin azimuth, 0): a tilt by `tilt` about a horizontal axis, then a yaw.
std::vector<double> TiltYawQuaternion(double tilt_rad, double azimuth_rad, double yaw_rad);


}  // namespace roterr
