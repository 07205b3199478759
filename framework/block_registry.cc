#include "roterr/framework/block_registry.h"

#include <algorithm>
#include <stdexcept>

#include "roterr/framework/errors.h"

namespace roterr {

BlockParams::BlockParams(const BlockParams& other)
    : schema_(other.schema_),
      value_(other.value_ ? other.value_->Clone() : nullptr) {}

BlockParams& BlockParams::operator=(const BlockParams& other) {
  if (this != &other) {
    schema_ = other.schema_;
    value_ = other.value_ ? other.value_->Clone() : nullptr;
  }
  return *this;
}

const ParamSchema& BlockParams::schema() const {
  if (schema_ == nullptr) throw std::logic_error("BlockParams: empty");
  return *schema_;
}

std::type_index BlockParams::type() const {
  if (!value_) throw std::logic_error("BlockParams: empty");
  return value_->type();
}

void BlockParams::CheckType(std::type_index t) const {
  if (!value_ || value_->type() != t)
    throw std::logic_error("BlockParams: holds " +
                           std::string(value_ ? schema_->struct_name()
                                              : "nothing") +
                           ", asked for another type");
}

ParamValue BlockParams::Get(const std::string& name) const {
  return schema().Get(data(), name);
}

void BlockParams::Set(const std::string& name, const ParamValue& value) {
  schema().Set(mutable_data(), name, value);
}

void BlockParams::Validate() const { schema().Validate(data()); }

bool BlockType::IsRotationParam(const std::string& param) const {
  return std::find(rotation_params.begin(), rotation_params.end(), param) !=
         rotation_params.end();
}

std::unique_ptr<LeafSystem> BlockType::Make(const BlockParams& params) const {
  if (params.empty() || params.type() != defaults.type())
    throw std::logic_error("BlockType '" + name + "': parameters of type " +
                           (params.empty() ? std::string("(none)")
                                           : params.schema().struct_name()) +
                           ", expected " + schema().struct_name());
  return make(params);
}

BlockRegistry::BlockRegistry() = default;
BlockRegistry::~BlockRegistry() = default;

// Every public member takes mutex_; the *Locked helpers expect it held.
const BlockType* BlockRegistry::FindLocked(std::string_view name) const {
  for (const auto& t : types_)
    if (t->name == name) return t.get();
  for (const auto& t : types_)
    for (const auto& a : t->aliases)
      if (a == name) return t.get();
  return nullptr;
}

BlockType& BlockRegistry::AddImpl(std::unique_ptr<BlockType> type) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (type->name.empty() || FindLocked(type->name) != nullptr)
    throw std::logic_error("BlockRegistry: type name '" + type->name +
                           "' is empty or already registered");
  types_.push_back(std::move(type));
  return *types_.back();
}

void BlockRegistry::AddAlias(const std::string& type, const std::string& alias) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (alias.empty() || FindLocked(alias) != nullptr)
    throw std::logic_error("BlockRegistry: alias '" + alias +
                           "' is empty or already registered");
  for (auto& t : types_)
    if (t->name == type) {
      t->aliases.push_back(alias);
      return;
    }
  throw std::logic_error("BlockRegistry: no type '" + type + "' to alias");
}

void BlockRegistry::Adopt(BlockRegistry&& other) {
  if (&other == this) return;
  std::scoped_lock lock(mutex_, other.mutex_);
  std::vector<std::string> incoming;
  for (const auto& t : other.types_) {
    incoming.push_back(t->name);
    for (const auto& a : t->aliases) incoming.push_back(a);
  }
  for (const std::string& n : incoming)
    if (FindLocked(n) != nullptr)
      throw std::logic_error("BlockRegistry: '" + n + "' is already registered");
  for (auto& t : other.types_) types_.push_back(std::move(t));
  other.types_.clear();
}

const BlockType* BlockRegistry::Find(std::string_view name) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return FindLocked(name);
}

const BlockType& BlockRegistry::Get(std::string_view name) const {
  if (const BlockType* t = Find(name)) return *t;
  throw InputError("unknown block type '" + std::string(name) +
                   "'; valid types are: " + JoinNames(type_names()));
}

std::vector<std::string> BlockRegistry::type_names() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::string> names;
  for (const auto& t : types_) names.push_back(t->name);
  return names;
}

int BlockRegistry::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return static_cast<int>(types_.size());
}

const BlockType& BlockRegistry::at(int i) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return *types_.at(static_cast<size_t>(i));
}

}  // namespace roterr
