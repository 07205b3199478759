#include "roterr/framework/system.h"

#include <cctype>
#include <cstdio>

#include "roterr/framework/context.h"
#include "roterr/framework/errors.h"
#include "roterr/framework/flat_system.h"

namespace roterr {

System::~System() = default;

std::string NameProblem(const std::string& name) {
  constexpr size_t kMaxNameLength = 64;
  bool ok = !name.empty() && name.size() <= kMaxNameLength;
  for (char c : name)
    ok = ok && (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-');
  return ok ? std::string() : "must be 1 to 64 characters, each a letter, a digit, '_' or '-'";
}

std::string Printable(const std::string& text) {
  std::string out;
  for (unsigned char c : text) {
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\x%02X", c);
      out += buf;
    }
  }
  return out;
}

std::string EscapeControlCharacters(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char ch : text) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if ((c < 0x20 && c != '\n' && c != '\t') || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\x%02X", c);
      out += buf;
    } else {
      out += ch;
    }
  }
  return out;
}

std::string ControlCharacterProblem(std::string_view text) {
  for (size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c < 0x20 || c == 0x7f) {
      char buf[80];
      std::snprintf(buf, sizeof(buf), "holds the control character \\x%02X at byte %zu", c, i);
      return buf;
    }
  }
  return "";
}

std::string System::PathName() const {
  std::string path = name_.empty() ? "<" + type_name() + ">" : name_;
  // The root diagram's name is not part of the path: paths are relative to
  // the outermost diagram, the way users write connections.
  for (const System* p = parent_; p != nullptr && p->parent_ != nullptr;
       p = p->parent_) {
    path = p->name_ + "/" + path;
  }
  return path;
}

namespace {
template <typename Ports>
std::vector<std::string> Names(const Ports& ports) {
  std::vector<std::string> names;
  for (const auto& p : ports) names.push_back(p->name());
  return names;
}

std::string Describe(const System& s) {
  return "block '" + s.PathName() + "' (" + s.type_name() + ")";
}
}  // namespace

std::vector<std::string> System::input_port_names() const {
  return Names(inputs_);
}
std::vector<std::string> System::output_port_names() const {
  return Names(outputs_);
}

bool System::HasInputPort(std::string_view name) const {
  for (const auto& p : inputs_)
    if (p->name() == name) return true;
  return false;
}

bool System::HasOutputPort(std::string_view name) const {
  for (const auto& p : outputs_)
    if (p->name() == name) return true;
  return false;
}

const InputPort& System::GetInputPort(std::string_view name) const {
  for (const auto& p : inputs_)
    if (p->name() == name) return *p;
  throw InputError(Describe(*this) + " has no input port '" +
                   std::string(name) +
                   "'; input ports are: " + JoinNames(input_port_names()));
}

const OutputPort& System::GetOutputPort(std::string_view name) const {
  for (const auto& p : outputs_)
    if (p->name() == name) return *p;
  throw InputError(Describe(*this) + " has no output port '" +
                   std::string(name) +
                   "'; output ports are: " + JoinNames(output_port_names()));
}

void System::CheckNewPortName(const std::string& name, bool input) const {
  if (const std::string problem = NameProblem(name); !problem.empty())
    throw InputError(Describe(*this) + ": port name '" + Printable(name) + "' " + problem);
  if (input ? HasInputPort(name) : HasOutputPort(name))
    throw InputError(Describe(*this) + ": duplicate " +
                     (input ? "input" : "output") + " port '" + name + "'");
}

const FlatSystem& System::flat() const {
  // Two threads making the first contexts of one leaf both get here; the
  // flattening runs once and neither sees it half done.
  std::call_once(flat_once_, [this] {
    auto f = std::make_shared<FlatSystem>();
    DoFlatten(f.get());
    flat_ = std::move(f);
  });
  return *flat_;
}

std::unique_ptr<Context> System::CreateDefaultContext() const {
  return std::make_unique<Context>(*this);
}

}  // namespace roterr
