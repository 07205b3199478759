#pragma once

#include <memory>
#include <string>
#include <typeindex>
#include <typeinfo>

namespace roterr {

/// A type-erased, cloneable value. Carries non-numeric port values,
/// parameter structs and abstract state (for example a logger's record) in a
/// Context, so that cloning a Context deep-copies them.
class AbstractValue {
 public:
  virtual ~AbstractValue() = default;
  virtual std::unique_ptr<AbstractValue> Clone() const = 0;
  virtual std::type_index type() const = 0;
  /// The same type, as the typeid of the held value.
  virtual const std::type_info& type_info() const = 0;
  virtual const void* data() const = 0;
  virtual void* mutable_data() = 0;

  /// Returns the held value. Throws ContractError naming both types when
  /// the value is not a T.
  template <typename T>
  const T& get() const {
    if (type() != typeid(T)) ThrowWrongType(typeid(T), type());
    return *static_cast<const T*>(data());
  }
  template <typename T>
  T& get_mutable() {
    if (type() != typeid(T)) ThrowWrongType(typeid(T), type());
    return *static_cast<T*>(mutable_data());
  }

  /// Throws ContractError: `what` read as `asked` holds a `held`.
  [[noreturn]] static void ThrowWrongType(const std::type_info& asked,
                                          std::type_index held,
                                          const std::string& what = "an AbstractValue");
};

template <typename T>
class Value final : public AbstractValue {
 public:
  explicit Value(T v) : value_(std::move(v)) {}
  std::unique_ptr<AbstractValue> Clone() const override {
    return std::make_unique<Value<T>>(value_);
  }
  std::type_index type() const override { return typeid(T); }
  const std::type_info& type_info() const override { return typeid(T); }
  const void* data() const override { return &value_; }
  void* mutable_data() override { return &value_; }

 private:
  T value_;
};

}  // namespace roterr
