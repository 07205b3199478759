#pragma once

#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <typeindex>
#include <vector>

#include "roterr/framework/abstract_value.h"
#include "roterr/framework/leaf_system.h"
#include "roterr/framework/parameters.h"

namespace roterr {

/// The construction parameters of one block: a `...Params` struct with a
/// static `Schema()`, held type-erased so that a loader can fill it field
/// by field through the schema without knowing the struct. Copyable (deep).
class BlockParams {
 public:
  BlockParams() = default;
  BlockParams(const BlockParams& other);
  BlockParams& operator=(const BlockParams& other);
  BlockParams(BlockParams&&) = default;
  BlockParams& operator=(BlockParams&&) = default;

  /// Holds a copy of `params`, described by P::Schema().
  template <typename P>
  static BlockParams Of(const P& params) {
    BlockParams b;
    b.schema_ = &P::Schema();
    b.value_ = std::make_unique<Value<P>>(params);
    return b;
  }

  /// The same with a schema made at run time (which describes a P and
  /// outlives every copy), for types whose parameters are known only at
  /// run time: the Python module's blocks.
  template <typename P>
  static BlockParams OfWithSchema(const P& params, const ParamSchema* schema) {
    BlockParams b;
    b.schema_ = schema;
    b.value_ = std::make_unique<Value<P>>(params);
    return b;
  }

  bool empty() const { return value_ == nullptr; }
  const ParamSchema& schema() const;
  std::type_index type() const;
  /// The held struct; throws std::logic_error if it is not a P.
  template <typename P>
  const P& get() const {
    CheckType(typeid(P));
    return value_->get<P>();
  }
  const void* data() const { return value_ ? value_->data() : nullptr; }
  void* mutable_data() { return value_ ? value_->mutable_data() : nullptr; }

  /// One field in generic form; throws InputError for an unknown name.
  ParamValue Get(const std::string& name) const;
  /// Sets one field (ParamSchema::Set: type, size and field check).
  void Set(const std::string& name, const ParamValue& value);
  /// Every field check and the struct-level rules (ParamSchema::Validate).
  void Validate() const;

 private:
  void CheckType(std::type_index t) const;
  const ParamSchema* schema_ = nullptr;
  std::unique_ptr<AbstractValue> value_;
};

/// A registered block type: its name (plus aliases), what it does, its
/// construction parameters (schema and defaults) and a factory that makes
/// the LeafSystem from them. The ports are the ones of the made block, so
/// they are listed by making a default instance (MakeDefault).
struct BlockType {
  std::string name;
  std::vector<std::string> aliases;
  std::string doc;
  /// The defaults; their schema describes every parameter.
  BlockParams defaults;
  /// Parameters that are rotation matrices (3x3): a loader may also accept
  /// roll/pitch/yaw or a quaternion for them.
  std::vector<std::string> rotation_params;
  /// Optional: fills parameters whose defaults follow from others, given
  /// the names the user set (e.g. rotor positions from the arm geometry).
  std::function<void(BlockParams*, const std::vector<std::string>& given)>
      resolve;
  std::function<std::unique_ptr<LeafSystem>(const BlockParams&)> make;

  const ParamSchema& schema() const { return defaults.schema(); }
  bool IsRotationParam(const std::string& param) const;
  /// Makes the block from `params` (which must have this type's struct).
  /// Throws InputError when the parameters do not fit together.
  std::unique_ptr<LeafSystem> Make(const BlockParams& params) const;
  std::unique_ptr<LeafSystem> MakeDefault() const { return Make(defaults); }
};

/// Block types by name, for loaders and the `roterr blocks` listing.
/// Thread-safe: types may be added while other threads look them up (a
/// type, once added, stays where it is).
///
///     BlockRegistry r;
///     r.Add<GainBlockParams>("gain", "y = k .* u",
///         [](const GainBlockParams& p) {
///           return std::make_unique<Gain>(p.size, GainParams{p.k});
///         });
///     auto block = r.Get("gain").MakeDefault();
class BlockRegistry {
 public:
  BlockRegistry();
  ~BlockRegistry();
  BlockRegistry(const BlockRegistry&) = delete;
  BlockRegistry& operator=(const BlockRegistry&) = delete;

  /// Registers a type whose parameters are a P (with P::Schema()), default
  /// `defaults`. Throws std::logic_error if the name is taken (a
  /// programming error, not user input). The returned entry stays valid
  /// for the registry's life; set aliases and rotation_params on it.
  template <typename P>
  BlockType& Add(std::string name, std::string doc,
                 std::function<std::unique_ptr<LeafSystem>(const P&)> make,
                 const P& defaults = P{}) {
    auto t = std::make_unique<BlockType>();
    t->name = std::move(name);
    t->doc = std::move(doc);
    t->defaults = BlockParams::Of(defaults);
    t->make = [make](const BlockParams& p) { return make(p.get<P>()); };
    return AddImpl(std::move(t));
  }
  /// Registers a type made by hand (its `defaults` from BlockParams::Of or
  /// OfWithSchema, its `make` set); throws std::logic_error if the name is
  /// taken or empty. The entry stays valid for the registry's life.
  BlockType& AddType(std::unique_ptr<BlockType> type) { return AddImpl(std::move(type)); }
  /// Adds an alias of a registered type; throws std::logic_error if taken.
  void AddAlias(const std::string& type, const std::string& alias);

  /// Moves every type (with its aliases) out of `other` into this registry,
  /// in order, after checking them all: throws std::logic_error naming the
  /// first name or alias that is taken here, and then moves nothing.
  /// LoadPlugin uses it to add a plugin's types to ProjectBlocks().
  void Adopt(BlockRegistry&& other);

  /// The type called `name` or with alias `name`; nullptr if none.
  const BlockType* Find(std::string_view name) const;
  /// The same; throws InputError listing the valid type names.
  const BlockType& Get(std::string_view name) const;
  /// The registered names, in registration order (aliases not included).
  std::vector<std::string> type_names() const;
  int size() const;
  const BlockType& at(int i) const;

 private:
  BlockType& AddImpl(std::unique_ptr<BlockType> type);
  const BlockType* FindLocked(std::string_view name) const;
  // Guards types_: a plugin or a Python block may be registered while
  // other threads load diagrams (the types themselves never move).
  mutable std::mutex mutex_;
  std::vector<std::unique_ptr<BlockType>> types_;
};

}  // namespace roterr
