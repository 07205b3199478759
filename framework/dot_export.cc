#include "roterr/framework/dot_export.h"

#include <cctype>
#include <sstream>

#include "roterr/framework/diagram.h"
#include "roterr/framework/flat_system.h"
#include "roterr/framework/leaf_system.h"

namespace roterr {
namespace {

// A node id: the block's path as a quoted DOT string ("outer/inner/k"),
// so that different blocks always get different ids ("a-b" and "a_b"
// used to meet in n_a_b) and the same diagram always gives the same text.
std::string Quoted(const std::string& text) {
  std::string id = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') id += '\\';
    id += c;
  }
  return id + "\"";
}

std::string Id(const System& s) { return Quoted(s.PathName()); }

std::string Escape(const std::string& in) {
  std::string out;
  for (char c : in) {
    if (c == '{' || c == '}' || c == '|' || c == '<' || c == '>' || c == '"' ||
        c == '\\')
      out += '\\';
    out += c;
  }
  return out;
}

void EmitNode(const System& s, std::ostringstream& os, const std::string& in) {
  if (s.is_diagram()) {
    const auto& d = static_cast<const Diagram&>(s);
    os << in << "subgraph " << Quoted("cluster_" + s.PathName()) << " {\n";
    os << in << "  label=\"" << Escape(s.name().empty() ? "diagram" : s.name())
       << "\";\n  " << in << "style=rounded;\n";
    for (int i = 0; i < d.num_subsystems(); ++i)
      EmitNode(d.subsystem(i), os, in + "  ");
    os << in << "}\n";
    return;
  }
  os << in << Id(s) << " [shape=record, label=\"{{";
  for (int i = 0; i < s.num_input_ports(); ++i)
    os << (i ? "|" : "") << "<i" << i << "> " << Escape(s.get_input_port(i).name());
  os << "}|" << Escape(s.name()) << "\\n(" << Escape(s.type_name()) << ")|{";
  for (int i = 0; i < s.num_output_ports(); ++i)
    os << (i ? "|" : "") << "<o" << i << "> "
       << Escape(s.get_output_port(i).name());
  os << "}}\"];\n";
}

// The leaf port behind a (possibly nested) diagram port.
std::string OutputEndpoint(const OutputPort& p) {
  const System* s = &p.system();
  const OutputPort* port = &p;
  while (s->is_diagram()) {
    const auto& d = static_cast<const Diagram&>(*s);
    port = d.exported_outputs()[port->index()].source;
    s = &port->system();
  }
  return Id(*s) + ":o" + std::to_string(port->index());
}

std::vector<std::string> InputEndpoints(const InputPort& p) {
  if (!p.system().is_diagram())
    return {Id(p.system()) + ":i" + std::to_string(p.index())};
  const auto& d = static_cast<const Diagram&>(p.system());
  std::vector<std::string> out;
  for (const InputPort* dest : d.exported_inputs()[p.index()].destinations)
    for (const auto& e : InputEndpoints(*dest)) out.push_back(e);
  return out;
}

void EmitEdges(const System& s, std::ostringstream& os) {
  if (!s.is_diagram()) return;
  const auto& d = static_cast<const Diagram&>(s);
  for (const auto& c : d.connections())
    for (const auto& to : InputEndpoints(*c.destination))
      os << "  " << OutputEndpoint(*c.source) << " -> " << to << ";\n";
  for (int i = 0; i < d.num_subsystems(); ++i) EmitEdges(d.subsystem(i), os);
}

}  // namespace

std::string ToDot(const System& system) {
  std::ostringstream os;
  os << "digraph roterr {\n  rankdir=LR;\n  node [fontname=\"Helvetica\"];\n";
  EmitNode(system, os, "  ");
  EmitEdges(system, os);
  // The outermost system's own ports, drawn as plain nodes.
  for (int i = 0; i < system.num_input_ports(); ++i) {
    const std::string n = "in_" + std::to_string(i);
    os << "  " << n << " [shape=plaintext, label=\""
       << Escape(system.get_input_port(i).name()) << "\"];\n";
    for (const auto& to : InputEndpoints(system.get_input_port(i)))
      os << "  " << n << " -> " << to << ";\n";
  }
  for (int i = 0; i < system.num_output_ports(); ++i) {
    const std::string n = "out_" + std::to_string(i);
    os << "  " << n << " [shape=plaintext, label=\""
       << Escape(system.get_output_port(i).name()) << "\"];\n";
    os << "  " << OutputEndpoint(system.get_output_port(i)) << " -> " << n
       << ";\n";
  }
  os << "}\n";
  return os.str();
}

}  // namespace roterr
