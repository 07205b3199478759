#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include <Eigen/Core>

#include "roterr/framework/errors.h"

namespace roterr {

/// A parameter value in its generic form, as the loader and the command line
/// see it. Blocks never see this: they read their own `...Params` struct.
using ParamValue = std::variant<double, int, bool, std::string,
                                Eigen::VectorXd, Eigen::MatrixXd>;

/// What kind of value a parameter field holds.
enum class ParamKind { kReal, kInt, kBool, kChoice, kString, kVector, kMatrix };

/// Human-readable name of a kind, e.g. "real", "vector(3)".
std::string KindName(ParamKind kind, int rows, int cols);

/// The one way a number is written, in messages, files and CSV cells: the
/// shortest text that reads back as the same double (std::to_chars: 0.1,
/// 1e-07, 123456.7), "0" for both zeros, and "nan", "inf", "-inf".
std::string FormatNumber(double v);

/// Formats a value for messages: `0.5`, `[1, 2, 3]`, `"sin"`.
std::string FormatParamValue(const ParamValue& value);

/// Whether two values are the same: same alternative, same size, equal
/// elements (NaN never equals).
bool SameParamValue(const ParamValue& a, const ParamValue& b);

/// A check of one field's value: returns "" when the value is fine, else the
/// rule it breaks ("must be finite and > 0").
using ParamCheck = std::function<std::string(const ParamValue&)>;

/// Common checks. Every real check also rejects NaN and infinity.
ParamCheck Finite();
ParamCheck Positive();
ParamCheck NonNegative();
ParamCheck InRange(double lo, double hi);

/// The description of one field of a `...Params` struct.
struct ParamField {
  std::string name;
  std::string units;  ///< SI units, "" for dimensionless, "-" for none.
  std::string doc;
  ParamKind kind = ParamKind::kReal;
  int rows = 1;  ///< vector size or matrix rows (-1: any size)
  int cols = 1;
  std::vector<std::string> choices;  ///< for kChoice
  ParamValue default_value;
  std::function<ParamValue(const void*)> get;
  std::function<void(void*, const ParamValue&)> set;
  ParamCheck check;
  /// Fixed when the block is built (it sizes the state or an output, or
  /// sets an event's period): a context refuses to change it, so a run can
  /// never hold a value its block does not use. Every other field is
  /// tunable: blocks read it from the context in their calcs.
  bool structural = false;
  /// Follows the vehicle: a diagram file's "vehicle" section sets it unless
  /// the block gives it itself. Declared per field (FromVehicle), never
  /// inferred from a name; the vehicle must have a field of this name.
  bool from_vehicle = false;
};

/// The description of a `...Params` struct: its fields with names, units,
/// documentation and defaults, and its validation. Built once per struct
/// with ParamSchemaBuilder.
class ParamSchema {
 public:
  ParamSchema() = default;
  ParamSchema(std::string struct_name, std::vector<ParamField> fields,
              std::function<void(const void*)> extra_validation);

  const std::string& struct_name() const { return struct_name_; }
  const std::vector<ParamField>& fields() const { return fields_; }
  /// The field called `name`; throws InputError listing the valid names.
  const ParamField& field(const std::string& name) const;
  bool has_field(const std::string& name) const;
  std::vector<std::string> field_names() const;

  /// Checks every field, then the struct-level rules. Throws InputError
  /// naming the struct, the field and the value:
  /// `MixerParams: arm_length_m (-0.1) must be finite and > 0`.
  void Validate(const void* params) const;

  /// Reads one field in generic form.
  ParamValue Get(const void* params, const std::string& name) const;
  /// Sets one field from a generic value, converting where it is exact
  /// (an integer-valued real to int, a 3x1 matrix to a vector). Throws
  /// InputError for an unknown field, a wrong type or size, or a value that
  /// breaks the field's check. Does not run the struct-level rules.
  void Set(void* params, const std::string& name, const ParamValue& v) const;

 private:
  std::string struct_name_;
  std::vector<ParamField> fields_;
  std::function<void(const void*)> extra_;
};

/// Builds the schema of `P` field by field:
///
///     ParamSchemaBuilder<GainParams>("GainParams")
///         .Real("k", &GainParams::k, "", "the gain", Finite())
///         .Build();
template <typename P>
class ParamSchemaBuilder {
 public:
  explicit ParamSchemaBuilder(std::string struct_name)
      : name_(std::move(struct_name)) {}

  ParamSchemaBuilder& Real(const char* name, double P::*m, const char* units,
                           const char* doc, ParamCheck check = Finite()) {
    ParamField f = Base(name, units, doc, ParamKind::kReal, 1, 1);
    f.default_value = P{}.*m;
    f.get = [m](const void* p) -> ParamValue {
      return static_cast<const P*>(p)->*m;
    };
    f.set = [m](void* p, const ParamValue& v) {
      static_cast<P*>(p)->*m = std::get<double>(v);
    };
    f.check = std::move(check);
    fields_.push_back(std::move(f));
    return *this;
  }

  ParamSchemaBuilder& Int(const char* name, int P::*m, const char* units,
                          const char* doc, ParamCheck check = nullptr) {
    ParamField f = Base(name, units, doc, ParamKind::kInt, 1, 1);
    f.default_value = P{}.*m;
    f.get = [m](const void* p) -> ParamValue {
      return static_cast<const P*>(p)->*m;
    };
    f.set = [m](void* p, const ParamValue& v) {
      static_cast<P*>(p)->*m = std::get<int>(v);
    };
    f.check = std::move(check);
    fields_.push_back(std::move(f));
    return *this;
  }

  /// A 64-bit count, read and written as an integer (files hold values up
  /// to 2e9; a larger value set in C++ reads back as INT_MAX).
  ParamSchemaBuilder& Int64(const char* name, int64_t P::*m, const char* units,
                            const char* doc, ParamCheck check = nullptr) {
    ParamField f = Base(name, units, doc, ParamKind::kInt, 1, 1);
    auto narrow = [](int64_t v) {
      return static_cast<int>(std::clamp<int64_t>(v, std::numeric_limits<int>::min(),
                                                 std::numeric_limits<int>::max()));
    };
    f.default_value = narrow(P{}.*m);
    f.get = [m, narrow](const void* p) -> ParamValue {
      return narrow(static_cast<const P*>(p)->*m);
    };
    f.set = [m](void* p, const ParamValue& v) {
      static_cast<P*>(p)->*m = std::get<int>(v);
    };
    f.check = std::move(check);
    fields_.push_back(std::move(f));
    return *this;
  }

  ParamSchemaBuilder& Bool(const char* name, bool P::*m, const char* doc) {
    ParamField f = Base(name, "-", doc, ParamKind::kBool, 1, 1);
    f.default_value = P{}.*m;
    f.get = [m](const void* p) -> ParamValue {
      return static_cast<const P*>(p)->*m;
    };
    f.set = [m](void* p, const ParamValue& v) {
      static_cast<P*>(p)->*m = std::get<bool>(v);
    };
    fields_.push_back(std::move(f));
    return *this;
  }

  ParamSchemaBuilder& String(const char* name, std::string P::*m,
                             const char* doc) {
    ParamField f = Base(name, "-", doc, ParamKind::kString, 1, 1);
    f.default_value = P{}.*m;
    f.get = [m](const void* p) -> ParamValue {
      return static_cast<const P*>(p)->*m;
    };
    f.set = [m](void* p, const ParamValue& v) {
      static_cast<P*>(p)->*m = std::get<std::string>(v);
    };
    fields_.push_back(std::move(f));
    return *this;
  }

  /// An enum field written as one of `choices` (name, value pairs).
  template <typename E>
  ParamSchemaBuilder& Choice(const char* name, E P::*m,
                             std::vector<std::pair<std::string, E>> choices,
                             const char* doc) {
    ParamField f = Base(name, "-", doc, ParamKind::kChoice, 1, 1);
    for (const auto& c : choices) f.choices.push_back(c.first);
    auto to_name = [choices](E e) {
      for (const auto& c : choices)
        if (c.second == e) return c.first;
      return std::string("?");
    };
    f.default_value = to_name(P{}.*m);
    f.get = [m, to_name](const void* p) -> ParamValue {
      return to_name(static_cast<const P*>(p)->*m);
    };
    f.set = [m, choices](void* p, const ParamValue& v) {
      const auto& s = std::get<std::string>(v);
      for (const auto& c : choices)
        if (c.first == s) static_cast<P*>(p)->*m = c.second;
    };
    fields_.push_back(std::move(f));
    return *this;
  }

  /// A fixed-size vector field (Eigen::Matrix<double, N, 1>), or a vector of
  /// any size (Eigen::VectorXd, size checked by `check`).
  template <int N>
  ParamSchemaBuilder& Vector(const char* name, Eigen::Matrix<double, N, 1> P::*m,
                             const char* units, const char* doc,
                             ParamCheck check = Finite()) {
    ParamField f = Base(name, units, doc, ParamKind::kVector,
                        N == Eigen::Dynamic ? -1 : N, 1);
    f.default_value = Eigen::VectorXd(P{}.*m);
    f.get = [m](const void* p) -> ParamValue {
      return Eigen::VectorXd(static_cast<const P*>(p)->*m);
    };
    f.set = [m](void* p, const ParamValue& v) {
      static_cast<P*>(p)->*m = std::get<Eigen::VectorXd>(v);
    };
    f.check = std::move(check);
    fields_.push_back(std::move(f));
    return *this;
  }

  template <int R, int C>
  ParamSchemaBuilder& Matrix(const char* name, Eigen::Matrix<double, R, C> P::*m,
                             const char* units, const char* doc,
                             ParamCheck check = Finite()) {
    ParamField f = Base(name, units, doc, ParamKind::kMatrix, R, C);
    f.default_value = Eigen::MatrixXd(P{}.*m);
    f.get = [m](const void* p) -> ParamValue {
      return Eigen::MatrixXd(static_cast<const P*>(p)->*m);
    };
    f.set = [m](void* p, const ParamValue& v) {
      static_cast<P*>(p)->*m = std::get<Eigen::MatrixXd>(v);
    };
    f.check = std::move(check);
    fields_.push_back(std::move(f));
    return *this;
  }

  /// Marks the field declared last as structural (ParamField::structural):
  ///
  ///     .Real("period_s", &P::period_s, "s", "update period").Structural()
  ParamSchemaBuilder& Structural() {
    if (fields_.empty()) throw std::logic_error("Structural() before any field");
    fields_.back().structural = true;
    return *this;
  }

  /// Marks the field declared last as following the vehicle
  /// (ParamField::from_vehicle): a diagram's "vehicle" section sets it.
  ParamSchemaBuilder& FromVehicle() {
    if (fields_.empty()) throw std::logic_error("FromVehicle() before any field");
    fields_.back().from_vehicle = true;
    return *this;
  }

  /// Struct-level rules that involve several fields; `rule` throws
  /// InputError with a message naming the fields and values.
  ParamSchemaBuilder& Rule(std::function<void(const P&)> rule) {
    rules_.push_back(std::move(rule));
    return *this;
  }

  ParamSchema Build() const {
    auto rules = rules_;
    return ParamSchema(name_, fields_, [rules](const void* p) {
      for (const auto& r : rules) r(*static_cast<const P*>(p));
    });
  }

 private:
  static ParamField Base(const char* name, const char* units, const char* doc,
                         ParamKind kind, int rows, int cols) {
    ParamField f;
    f.name = name;
    f.units = units;
    f.doc = doc;
    f.kind = kind;
    f.rows = rows;
    f.cols = cols;
    return f;
  }

  std::string name_;
  std::vector<ParamField> fields_;
  std::vector<std::function<void(const P&)>> rules_;
};

/// Formats a message "Struct: field (value) rule" for InputError.
std::string ParamErrorMessage(const std::string& struct_name,
                              const std::string& field,
                              const ParamValue& value, const std::string& rule);
/// The error "Struct: field (value) rule" about `field`:
///
///     throw ParamErrorOf("GainParams", "k", p.k, "must have size 1 or 3");
ParamError ParamErrorOf(const std::string& struct_name, const std::string& field,
                        const ParamValue& value, const std::string& rule);

}  // namespace roterr
