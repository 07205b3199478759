#include "roterr/framework/primitives/logger.h"

#include <cmath>
#include <cstring>

namespace roterr {

LogChannel LogChannel::Like(const OutputPort& port, std::string name) {
  LogChannel c;
  c.name = name.empty() ? port.name() : std::move(name);
  c.type = port.type();
  c.size = port.size();
  c.components = port.component_names();
  return c;
}

Logger::Logger(std::vector<LogChannel> channels, double period_s)
    : channels_(std::move(channels)), period_s_(period_s) {
  if (channels_.empty()) throw InputError("Logger: needs at least one channel");
  for (const auto& c : channels_) {
    if (c.type == PortType::kAbstract)
      throw InputError("Logger: channel '" + c.name +
                       "' is abstract; only numeric ports can be logged");
    switch (c.type) {
      case PortType::kScalar: DeclareScalarInputPort(c.name); break;
      case PortType::kRotation: DeclareRotationInputPort(c.name); break;
      default: DeclareVectorInputPort(c.name, c.size, c.components); break;
    }
    if (!c.components.empty() && static_cast<int>(c.components.size()) != c.size)
      throw InputError("Logger: channel '" + c.name + "' has " +
                       std::to_string(c.components.size()) +
                       " component names for size " + std::to_string(c.size));
    column_start_.push_back(row_size_);
    row_size_ += get_input_port(num_input_ports() - 1).size();
  }
  LogData empty;
  empty.row_size = row_size_;
  DeclareAbstractState(empty);
  DeclarePeriodicPublish(period_s, 0.0, &Logger::Record);
}

std::vector<std::string> Logger::column_names() const {
  std::vector<std::string> names;
  for (int i = 0; i < num_input_ports(); ++i) {
    const LogChannel& c = channels_[i];
    const int n = get_input_port(i).size();
    for (int k = 0; k < n; ++k) {
      std::string comp;
      if (!c.components.empty()) {
        comp = c.components[k];
      } else if (c.type == PortType::kRotation) {
        // Column-major storage: component k is row k % 3, column k / 3.
        comp = "R" + std::to_string(k % 3) + std::to_string(k / 3);
      } else if (n > 1) {
        comp = std::to_string(k);
      }
      names.push_back(comp.empty() ? c.name : c.name + "." + comp);
    }
  }
  return names;
}

int Logger::column_of(const std::string& name) const {
  for (size_t i = 0; i < channels_.size(); ++i)
    if (channels_[i].name == name) return column_start_[i];
  std::vector<std::string> names;
  for (const auto& c : channels_) names.push_back(c.name);
  throw InputError("Logger '" + PathName() + "' has no channel '" + name +
                   "'; channels are: " + JoinNames(names));
}

const LogData& Logger::log(const Context& context) const {
  return context.leaf(*this).abstract_state<LogData>();
}

void Logger::Reserve(LeafContext& context, double t_final) const {
  LogData& log = context.mutable_abstract_state<LogData>();
  const double span = std::max(0.0, t_final - context.time());
  const size_t extra = static_cast<size_t>(std::ceil(span / period_s_)) + 2;
  log.times.reserve(log.times.size() + extra);
  log.values.reserve(log.values.size() + extra * row_size_);
}

void Logger::Record(LeafContext& context) const {
  LogData& log = context.mutable_abstract_state<LogData>();
  log.times.push_back(context.time());
  for (int i = 0; i < num_input_ports(); ++i) {
    const InputPort& port = get_input_port(i);
    const double* v = context.EvalInput(i);
    log.values.insert(log.values.end(), v, v + port.size());
  }
}

}  // namespace roterr
