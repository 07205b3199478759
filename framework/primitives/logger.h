#pragma once

#include <string>
#include <vector>

#include "roterr/framework/leaf_system.h"

namespace roterr {

/// What a Logger records on one of its inputs.
struct LogChannel {
  std::string name;  ///< the logger's input port name, and the CSV prefix
  PortType type = PortType::kVector;
  int size = 1;
  std::vector<std::string> components;  ///< "" or one name per component

  /// A channel shaped like `port` (type, size, component names).
  static LogChannel Like(const OutputPort& port, std::string name = "");
};

/// The record of a Logger: one row per sample, all channels side by side.
struct LogData {
  std::vector<double> times;
  std::vector<double> values;  ///< row-major, `row_size` values per sample
  int row_size = 0;

  int num_samples() const { return static_cast<int>(times.size()); }
  double at(int sample, int column) const {
    return values[static_cast<size_t>(sample) * row_size + column];
  }
};

/// Records its inputs at t = k * period into memory (abstract state in the
/// context, so cloned contexts record separately).
///
///     <channel 0>, <channel 1>, ... -> [Logger]
///
/// Memory for the whole run is reserved when Simulator::AdvanceTo starts,
/// so recording does not allocate while stepping.
class Logger final : public LeafSystem {
 public:
  Logger(std::vector<LogChannel> channels, double period_s);
  std::string type_name() const override { return "Logger"; }

  const std::vector<LogChannel>& channels() const { return channels_; }
  double period_s() const { return period_s_; }
  /// "name.component" for every recorded number, in row order.
  std::vector<std::string> column_names() const;
  /// The record in `context` (of this logger or of a diagram holding it).
  const LogData& log(const Context& context) const;
  /// Index of the first column of channel `name`; throws listing names.
  int column_of(const std::string& name) const;

  void Reserve(LeafContext& context, double t_final) const override;

 private:
  void Record(LeafContext& context) const;
  std::vector<LogChannel> channels_;
  std::vector<int> column_start_;
  double period_s_;
  int row_size_ = 0;
};

}  // namespace roterr
