#include "roterr/diagrams/strict_json.h"


#include "roterr/diagrams/diagram_spec.h"

namespace roterr::internal {

std::string PointerToken(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

std::string Join(const std::string& path, const std::string& key) {
  return path + "/" + PointerToken(key);
}
std::string Join(const std::string& path, size_t index) {
  return path + "/" + std::to_string(index);
}

namespace {
// 1-based line and column of byte `offset` of `text`.
std::pair<int, int> LineColumn(const std::string& text, size_t offset) {
  int line = 1, column = 1;
  for (size_t i = 0; i < offset && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return {line, column};
}
}  // namespace

json ParseStrict(const std::string& text, const std::string& file,
                 const std::string& where) {
  json root;
  StrictSax sax(&root);
  const bool ok = json::sax_parse(text, &sax, json::input_format_t::json, true, false);
  if (ok) return root;
  if (sax.number_overflow()) {
    // nlohmann reports where the number ends, without line or column.
    const std::string& token = sax.error_token();
    const size_t end = sax.error_position();
    const auto [line, column] =
        LineColumn(text, end >= token.size() ? end - token.size() : 0);
    const std::string detail = "the number " + token +
                               " is out of the range of a double (about +-1.8e308)";
    if (!where.empty()) throw DiagramError(file, where, detail);
    throw DiagramError(file, "", detail, line, column);
  }
  if (!sax.syntax_error().empty()) {
    // The place comes from the parser's byte count (the characters it read,
    // the last being where it stopped), not from its message; the message
    // ("[json.exception.parse_error.101] parse error at line 3, column 14:
    // syntax error while parsing ...") gives only the description, shown
    // whole if its form ever changes.
    const std::string& m = sax.syntax_error();
    const size_t read = sax.error_position();
    const auto [line, column] = LineColumn(text, read > 0 ? read - 1 : 0);
    std::string detail = m;
    const size_t lead = m.find("parse error");
    const size_t colon = lead == std::string::npos ? lead : m.find(": ", lead);
    if (colon != std::string::npos) detail = m.substr(colon + 2);
    if (!where.empty()) throw DiagramError(file, where, "invalid JSON: " + detail);
    throw DiagramError(file, "", detail, line, column);
  }
  std::string w = where.empty() ? (sax.error_path().empty() ? "/" : sax.error_path())
                                : where;
  throw DiagramError(file, w, sax.error());
}

std::string JsonKind(const json& j) {
  switch (j.type()) {
    case json::value_t::null: return "null";
    case json::value_t::boolean: return "a boolean";
    case json::value_t::string: return "a string";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned: return "an integer";
    case json::value_t::number_float: return "a number";
    case json::value_t::object: return "an object";
    case json::value_t::array: return "an array";
    default: return "a value";
  }
}

std::string Show(const json& j) {
  std::string s = j.dump(-1, ' ', false, json::error_handler_t::replace);
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

}  // namespace roterr::internal
