#include "roterr/framework/port.h"

#include <stdexcept>

#include "roterr/framework/context.h"
#include "roterr/framework/system.h"

namespace roterr {

std::string_view PortTypeName(PortType type) {
  switch (type) {
    case PortType::kScalar: return "scalar";
    case PortType::kVector: return "vector";
    case PortType::kRotation: return "rotation";
    case PortType::kAbstract: return "abstract";
  }
  return "?";
}

std::string PortBase::FullName() const {
  return system_->PathName() + "." + name_;
}

void InputPort::ThrowSizeIsNot(int n) const {
  throw std::logic_error("input port '" + FullName() + "' has " + std::to_string(size()) +
                         " components, read as " + std::to_string(n));
}

std::string PortBase::TypeDescription() const {
  switch (type_) {
    case PortType::kScalar: return "scalar";
    case PortType::kVector: return "vector(" + std::to_string(size_) + ")";
    case PortType::kRotation: return "rotation";
    case PortType::kAbstract:
      return std::string("abstract(") + abstract_type_.name() + ")";
  }
  return "?";
}

std::string PortBase::UnitDescription() const {
  return unit_.empty() ? "no unit" : unit_;
}

Eigen::Map<const Eigen::VectorXd> OutputPort::Eval(
    const Context& context) const {
  return Eigen::Map<const Eigen::VectorXd>(context.EvalOutput(*this), size());
}

Eigen::Map<const Eigen::Matrix3d> OutputPort::EvalRotation(
    const Context& context) const {
  return Eigen::Map<const Eigen::Matrix3d>(context.EvalOutput(*this));
}

}  // namespace roterr
