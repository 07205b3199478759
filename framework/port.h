#pragma once

#include <string>
#include <string_view>
#include <typeindex>
#include <vector>

#include <Eigen/Core>

namespace roterr {

class System;
class Context;
class LeafContext;

/// Views of numeric port values and states: no copies, no allocation.
using VectorOut = Eigen::Map<Eigen::VectorXd>;
using VectorIn = Eigen::Map<const Eigen::VectorXd>;

/// What a port carries. Numeric values are stored as `size` doubles: a
/// scalar is 1, a vector N, a rotation matrix 9 (column-major). Abstract
/// ports carry any copyable C++ type, checked by type when connected.
enum class PortType { kScalar, kVector, kRotation, kAbstract };

std::string_view PortTypeName(PortType type);

/// Units of ports (PortBase::unit), spelt one way so that two blocks that
/// mean the same quantity compare equal.
namespace units {
inline constexpr const char* kMeter = "m";
inline constexpr const char* kMeterPerSecond = "m/s";
inline constexpr const char* kMeterPerSecond2 = "m/s^2";
inline constexpr const char* kMeterPerSecond3 = "m/s^3";
inline constexpr const char* kMeterPerSecond4 = "m/s^4";
inline constexpr const char* kRadian = "rad";
inline constexpr const char* kRadianPerSecond = "rad/s";
inline constexpr const char* kRadianPerSecond2 = "rad/s^2";
inline constexpr const char* kNewton = "N";
inline constexpr const char* kNewtonMeter = "N*m";
}  // namespace units

/// Which inputs an output depends on directly (feedthrough). Outputs that
/// depend on state only (integrators, plants, holds) declare None(), which
/// is what lets a feedback loop through them be non-algebraic. The context
/// also keeps an output's cached value until one of these inputs (or the
/// block's state, or time) changes, so an output must name every input its
/// calc reads. (Outputs of blocks with cache entries count as depending on
/// all inputs.)
struct PortDeps {
  static PortDeps All() { return PortDeps{true, {}}; }
  static PortDeps None() { return PortDeps{false, {}}; }
  static PortDeps On(std::vector<int> inputs) {
    return PortDeps{false, std::move(inputs)};
  }
  bool all = true;
  std::vector<int> inputs;
};

/// What is common to input and output ports.
class PortBase {
 public:
  PortBase(const System* system, int index, std::string name, PortType type,
           int size, std::vector<std::string> components,
           std::type_index abstract_type)
      : system_(system),
        index_(index),
        name_(std::move(name)),
        type_(type),
        size_(size),
        components_(std::move(components)),
        abstract_type_(abstract_type) {}

  const System& system() const { return *system_; }
  int index() const { return index_; }
  const std::string& name() const { return name_; }
  PortType type() const { return type_; }
  /// Number of doubles (0 for abstract ports).
  int size() const { return size_; }
  /// Names of the components, for CSV headers ("x", "y", "z").
  const std::vector<std::string>& component_names() const {
    return components_;
  }
  std::type_index abstract_type() const { return abstract_type_; }
  /// The physical unit of the numbers ("N", "N*m", "rad/s", "m/s^2"), or
  /// "" for a port that has none: rotation matrices, dimensionless values,
  /// and generic blocks (gain, adder, hold, logger) that carry whatever they
  /// are given. DiagramBuilder::Connect refuses to connect two ports whose
  /// units are both given and differ; a unit-less port connects to any
  /// port. A port whose components differ in unit names them by group
  /// ("thrust N, tau N*m"). Blocks set it with LeafSystem::SetUnit.
  const std::string& unit() const { return unit_; }
  /// "block.port" (with the block's name inside its diagram).
  std::string FullName() const;
  /// "vector(3)", "rotation", "scalar", "abstract(T)".
  std::string TypeDescription() const;
  /// unit(), or "no unit" when there is none (for messages).
  std::string UnitDescription() const;

 private:
  friend class LeafSystem;
  friend class DiagramBuilder;
  const System* system_;
  int index_;
  std::string name_;
  PortType type_;
  int size_;
  std::vector<std::string> components_;
  std::type_index abstract_type_;
  std::string unit_;
};

/// An input port. Leaf systems read it inside their calc methods with
/// Eval / EvalScalar / EvalRotation / EvalAbstract.
class InputPort : public PortBase {
 public:
  using PortBase::PortBase;

  bool has_default() const { return has_default_; }
  const Eigen::VectorXd& default_value() const { return default_; }

  inline Eigen::Map<const Eigen::VectorXd> Eval(
      const LeafContext& context) const;
  /// Eval as a fixed-size view, for a port of N components: the block's
  /// arithmetic on it then compiles to straight-line code instead of
  /// loops over a size known only at run time. Throws std::logic_error if
  /// the port's size is not N.
  template <int N>
  inline Eigen::Map<const Eigen::Matrix<double, N, 1>> EvalFixed(
      const LeafContext& context) const;
  inline double EvalScalar(const LeafContext& context) const;
  inline Eigen::Map<const Eigen::Matrix3d> EvalRotation(
      const LeafContext& context) const;
  template <typename T>
  const T& EvalAbstract(const LeafContext& context) const;

 private:
  friend class LeafSystem;
  [[noreturn]] void ThrowSizeIsNot(int n) const;
  bool has_default_ = false;
  Eigen::VectorXd default_;
};

/// An output port. Evaluate it from the Context of the system that owns it
/// or of any diagram that contains it.
class OutputPort : public PortBase {
 public:
  OutputPort(const System* system, int index, std::string name, PortType type,
             int size, std::vector<std::string> components,
             std::type_index abstract_type, PortDeps deps)
      : PortBase(system, index, std::move(name), type, size,
                 std::move(components), abstract_type),
        deps_(std::move(deps)) {}

  const PortDeps& deps() const { return deps_; }

  /// Outputs that are a slice of their block's own state are read in place
  /// (no calc method, no copy): which state, and where the slice starts.
  enum class StateView { kNone, kContinuous, kDiscrete };
  StateView state_view() const { return state_view_; }
  int state_offset() const { return state_offset_; }
  /// Outputs that are a slice of one of their block's cache entries
  /// (LeafSystem::DeclareCacheOutputPort) are read in place as well: the
  /// entry's index (-1 for other outputs), and where the slice starts.
  int cache_entry() const { return cache_entry_; }
  int cache_offset() const { return cache_offset_; }

  Eigen::Map<const Eigen::VectorXd> Eval(const Context& context) const;
  Eigen::Map<const Eigen::Matrix3d> EvalRotation(const Context& context) const;
  template <typename T>
  const T& EvalAbstract(const Context& context) const;

 private:
  friend class LeafSystem;
  PortDeps deps_;
  StateView state_view_ = StateView::kNone;
  int state_offset_ = 0;
  int cache_entry_ = -1;
  int cache_offset_ = 0;
};

}  // namespace roterr
