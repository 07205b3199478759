#pragma once

// Strict JSON for diagram files: a SAX handler that builds nlohmann's DOM
// but refuses duplicate keys, deep nesting and huge inputs, the parse that
// turns its errors into DiagramErrors with line and column, and small
// helpers for JSON paths and messages. Internal to the diagrams library
// (not installed); diagram_loader.cc reads files with it.

#include <cstddef>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "roterr/diagrams/diagram_loader.h"  // the limits

namespace roterr::internal {

using json = nlohmann::json;

inline constexpr size_t kMaxJsonValues = 2000000;

/// A JSON Pointer token: "~" -> "~0", "/" -> "~1".
std::string PointerToken(const std::string& key);
/// path + "/" + key (escaped), and path + "/" + index.
std::string Join(const std::string& path, const std::string& key);
std::string Join(const std::string& path, size_t index);

// Builds the DOM like nlohmann's own parser, but refuses duplicate keys
// (nlohmann keeps the last one silently), nesting deeper than
// kMaxJsonDepth and more than kMaxJsonValues values, so that no input can
// exhaust the stack or the memory of the code that walks the result.
class StrictSax {
 public:
  explicit StrictSax(json* root) : root_(root) {}

  bool null() { return Put(json(nullptr)); }
  bool boolean(bool v) { return Put(json(v)); }
  bool number_integer(json::number_integer_t v) { return Put(json(v)); }
  bool number_unsigned(json::number_unsigned_t v) { return Put(json(v)); }
  bool number_float(json::number_float_t v, const json::string_t&) {
    return Put(json(v));
  }
  bool string(json::string_t& v) { return Put(json(std::move(v))); }
  bool binary(json::binary_t&) {
    error_ = "binary values are not JSON";
    return false;
  }
  bool start_object(std::size_t) {
    if (!Open(json::object())) return false;
    keys_.emplace_back();
    return true;
  }
  bool key(json::string_t& k) {
    if (!keys_.back().insert(k).second) {
      error_ = "duplicate key '" + k + "'";
      error_path_ = Path() + "/" + PointerToken(k);
      return false;
    }
    key_ = k;
    return true;
  }
  bool end_object() {
    keys_.pop_back();
    stack_.pop_back();
    return true;
  }
  bool start_array(std::size_t) { return Open(json::array()); }
  bool end_array() {
    stack_.pop_back();
    return true;
  }
  bool parse_error(std::size_t position, const std::string& token, const json::exception& e) {
    syntax_error_ = e.what();
    number_overflow_ = e.id == 406;
    error_position_ = position;
    error_token_ = token;
    return false;
  }

  const std::string& syntax_error() const { return syntax_error_; }
  /// The error is a number out of the range of a double (1e999).
  bool number_overflow() const { return number_overflow_; }
  /// Byte offset where the parser stopped, and the last token it read.
  std::size_t error_position() const { return error_position_; }
  const std::string& error_token() const { return error_token_; }
  const std::string& error() const { return error_; }
  const std::string& error_path() const { return error_path_; }

 private:
  bool Count() {
    if (++values_ > kMaxJsonValues) {
      error_ = "more than " + std::to_string(kMaxJsonValues) + " values";
      error_path_ = Path();
      return false;
    }
    return true;
  }
  // Stores v where the parser is: the root, the next array element or the
  // value of the current key. Returns where it went.
  json* Place(json&& v) {
    if (stack_.empty()) {
      *root_ = std::move(v);
      return root_;
    }
    json* top = stack_.back();
    if (top->is_array()) {
      top->push_back(std::move(v));
      return &top->back();
    }
    json& slot = (*top)[key_];
    slot = std::move(v);
    return &slot;
  }
  bool Put(json&& v) {
    if (!Count()) return false;
    Place(std::move(v));
    return true;
  }
  bool Open(json&& container) {
    if (!Count()) return false;
    if (stack_.size() >= static_cast<size_t>(kMaxJsonDepth)) {
      error_ = "nesting deeper than " + std::to_string(kMaxJsonDepth) + " levels";
      error_path_ = Path();
      return false;
    }
    stack_.push_back(Place(std::move(container)));
    return true;
  }
  // The JSON path of the innermost open container's current element.
  std::string Path() const {
    std::string p;
    // Walk from the root: each open container contributes the key or
    // index under which the next one sits.
    for (size_t i = 0; i + 1 < stack_.size(); ++i) {
      const json* c = stack_[i];
      if (c->is_array()) {
        p += "/" + std::to_string(c->size() - 1);
      } else {
        for (auto it = c->begin(); it != c->end(); ++it)
          if (&it.value() == stack_[i + 1]) p += "/" + PointerToken(it.key());
      }
    }
    return p;
  }

  json* root_;
  std::vector<json*> stack_;
  std::vector<std::set<std::string>> keys_;
  std::string key_;
  size_t values_ = 0;
  std::string syntax_error_, error_, error_path_;
  bool number_overflow_ = false;
  std::size_t error_position_ = 0;
  std::string error_token_;
};


/// Parses `text` strictly; throws DiagramError naming `file` and, for
/// syntax errors and number overflows, line and column (or `where`, when
/// the text is not a file's: a --set value).
json ParseStrict(const std::string& text, const std::string& file, const std::string& where);

/// "an integer", "an object", ...: what a value is, for messages.
std::string JsonKind(const json& j);
/// A short rendering of a value for messages (long arrays are cut).
std::string Show(const json& j);

}  // namespace roterr::internal
