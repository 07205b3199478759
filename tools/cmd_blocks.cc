// `roterr blocks [TYPE] [--json] [--schema]`: the registered block types,
// their ports and parameters, and the JSON Schema of diagram files.

#include <algorithm>
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "roterr/diagrams/block_types.h"
#include "roterr/diagrams/diagram_loader.h"
#include "roterr/diagrams/diagram_schema.h"
#include "roterr/diagrams/plugins.h"
#include "roterr/framework/block_registry.h"
#include "roterr/tools/commands.h"

namespace roterr::cli {
namespace {

using ordered_json = nlohmann::ordered_json;

std::string Pad(std::string s, size_t width) {
  if (s.size() < width) s += std::string(width - s.size(), ' ');
  return s;
}

std::string Ports(const System& s, bool inputs) {
  std::string out;
  const int n = inputs ? s.num_input_ports() : s.num_output_ports();
  for (int i = 0; i < n; ++i) {
    const PortBase& p = inputs ? static_cast<const PortBase&>(s.get_input_port(i))
                               : static_cast<const PortBase&>(s.get_output_port(i));
    out += (i ? ", " : "") + p.name();
  }
  return out.empty() ? "(none)" : out;
}

std::string Deps(const OutputPort& p, const System& s) {
  const PortDeps& d = p.deps();
  if (d.all) return s.num_input_ports() ? "depends on all inputs" : "";
  if (d.inputs.empty()) return "depends on state/time only";
  std::string names;
  for (int i : d.inputs) names += (names.empty() ? "" : ", ") + s.get_input_port(i).name();
  return "depends on " + names;
}

// A port's unit in the ports table: "-" for none.
std::string UnitColumn(const PortBase& p) { return p.unit().empty() ? "-" : p.unit(); }

// One line of the parameter table's kind column.
std::string Kind(const ParamField& f, const BlockType& t) {
  std::string k = KindName(f.kind, f.rows, f.cols);
  if (f.kind == ParamKind::kChoice) k += ": " + JoinNames(f.choices);
  if (t.IsRotationParam(f.name)) k += " or {rpy_deg|quat_wxyz}";
  return k;
}

// Whether the block's context parameter `name` is structural (a context
// refuses to change it; only a new block can have another value).
bool Structural(const LeafSystem& block, const std::string& name) {
  const ParamSchema* s = block.param_schema();
  return s != nullptr && s->has_field(name) && s->field(name).structural;
}

// Up to the first ". " that ends a sentence (not an ellipsis).
std::string FirstSentence(const std::string& doc) {
  for (size_t at = doc.find(". "); at != std::string::npos; at = doc.find(". ", at + 1))
    if (at == 0 || doc[at - 1] != '.') return doc.substr(0, at + 1);
  return doc;
}

void PrintList(const BlockRegistry& r) {
  size_t width = 0;
  for (int i = 0; i < r.size(); ++i) width = std::max(width, r.at(i).name.size());
  std::printf("Block types (roterr blocks TYPE for ports and parameters):\n\n");
  for (int i = 0; i < r.size(); ++i) {
    const BlockType& t = r.at(i);
    const auto block = t.MakeDefault();
    std::string doc = FirstSentence(t.doc);
    if (const PluginInfo* p = PluginOfType(t.name)) doc += " [plugin " + p->name + "]";
    std::printf("  %s  %s\n", Pad(t.name, width).c_str(), doc.c_str());
    std::printf("  %s  in: %s\n", Pad("", width).c_str(), Ports(*block, true).c_str());
    std::printf("  %s  out: %s\n", Pad("", width).c_str(), Ports(*block, false).c_str());
  }
}

void PrintType(const BlockType& t) {
  const auto block = t.MakeDefault();
  // The unit column is as wide as the block's longest unit.
  size_t unit_width = 5;
  for (int i = 0; i < block->num_input_ports(); ++i)
    unit_width = std::max(unit_width, UnitColumn(block->get_input_port(i)).size());
  for (int i = 0; i < block->num_output_ports(); ++i)
    unit_width = std::max(unit_width, UnitColumn(block->get_output_port(i)).size());
  std::printf("%s", t.name.c_str());
  if (!t.aliases.empty()) std::printf(" (aliases: %s)", JoinNames(t.aliases).c_str());
  if (const PluginInfo* p = PluginOfType(t.name))
    std::printf("\n  from plugin %s %s (%s)", p->name.c_str(), p->version.c_str(), p->path.c_str());
  std::printf("\n  %s\n\nInputs (for the default parameters; unit - is none):\n", t.doc.c_str());
  for (int i = 0; i < block->num_input_ports(); ++i) {
    const InputPort& p = block->get_input_port(i);
    std::string extra;
    if (p.has_default()) {
      extra = "optional, default [";
      for (int k = 0; k < p.default_value().size(); ++k)
        extra += (k ? ", " : "") + FormatParamValue(p.default_value()[k]);
      extra += "]";
    }
    std::printf("  %s %s %s %s\n", Pad(p.name(), 22).c_str(),
                Pad(p.TypeDescription(), 11).c_str(), Pad(UnitColumn(p), unit_width).c_str(),
                extra.c_str());
  }
  if (block->num_input_ports() == 0) std::printf("  (none)\n");
  std::printf("\nOutputs:\n");
  for (int i = 0; i < block->num_output_ports(); ++i) {
    const OutputPort& p = block->get_output_port(i);
    std::printf("  %s %s %s %s\n", Pad(p.name(), 22).c_str(),
                Pad(p.TypeDescription(), 11).c_str(), Pad(UnitColumn(p), unit_width).c_str(),
                Deps(p, *block).c_str());
  }
  std::printf("\nParameters (%s):\n", t.schema().struct_name().c_str());
  for (const ParamField& f : t.schema().fields()) {
    const std::string units = f.units.empty() || f.units == "-" ? "" : ", " + f.units;
    std::string marks;
    if (f.from_vehicle) marks += ", from vehicle";
    if (Structural(*block, f.name)) marks += ", structural: fixed when the block is built";
    std::printf("  %s (%s%s)  default %s%s\n      %s\n", f.name.c_str(), Kind(f, t).c_str(),
                units.c_str(), FormatParamValue(f.default_value).c_str(), marks.c_str(),
                f.doc.c_str());
  }
}

// The same JSON form the loader reads and the saver writes.
ordered_json ValueJson(const ParamValue& v) { return ordered_json::parse(ParamValueJson(v)); }

ordered_json TypeJson(const BlockType& t) {
  const auto block = t.MakeDefault();
  ordered_json j;
  j["name"] = t.name;
  j["aliases"] = t.aliases;
  j["doc"] = t.doc;
  ordered_json params = ordered_json::array();
  for (const ParamField& f : t.schema().fields()) {
    ordered_json p;
    p["name"] = f.name;
    p["kind"] = KindName(f.kind, f.rows, f.cols);
    p["units"] = f.units;
    p["default"] = ValueJson(f.default_value);
    if (!f.choices.empty()) p["choices"] = f.choices;
    if (t.IsRotationParam(f.name)) p["rotation"] = true;
    if (f.from_vehicle) p["from_vehicle"] = true;
    if (Structural(*block, f.name)) p["structural"] = true;
    p["doc"] = f.doc;
    params.push_back(p);
  }
  j["params"] = params;
  if (const PluginInfo* p = PluginOfType(t.name))
    j["plugin"] = {{"name", p->name}, {"version", p->version}, {"path", p->path}};
  ordered_json in = ordered_json::array(), out = ordered_json::array();
  for (int i = 0; i < block->num_input_ports(); ++i) {
    const InputPort& p = block->get_input_port(i);
    in.push_back({{"name", p.name()}, {"type", p.TypeDescription()}, {"size", p.size()},
                  {"unit", p.unit()}, {"optional", p.has_default()}});
  }
  for (int i = 0; i < block->num_output_ports(); ++i) {
    const OutputPort& p = block->get_output_port(i);
    out.push_back({{"name", p.name()}, {"type", p.TypeDescription()}, {"size", p.size()},
                   {"unit", p.unit()}});
  }
  j["inputs"] = in;
  j["outputs"] = out;
  return j;
}

struct BlocksOptions {
  std::string type;
  bool json = false;
  bool schema = false;
};

void Blocks(const BlocksOptions& o) {
  const BlockRegistry& r = ProjectBlocks();
  if (o.schema) {
    if (!o.type.empty() || o.json)
      throw InputError("roterr blocks --schema prints the whole diagram-file schema: give it no "
                       "TYPE and no --json");
    std::fputs(DiagramJsonSchema(r).c_str(), stdout);
    return;
  }
  if (o.json) {
    ordered_json j = ordered_json::array();
    if (!o.type.empty()) {
      j.push_back(TypeJson(r.Get(o.type)));
    } else {
      for (int i = 0; i < r.size(); ++i) j.push_back(TypeJson(r.at(i)));
    }
    std::puts(j.dump(2).c_str());
    return;
  }
  if (o.type.empty()) {
    PrintList(r);
  } else {
    PrintType(r.Get(o.type));
  }
}

}  // namespace

void AddBlocksCommand(CLI::App& app) {
  static BlocksOptions o;
  auto* cmd = app.add_subcommand(
      "blocks", "List the block types a diagram file can use, or show one in detail");
  cmd->add_option("type", o.type, "a block type (or alias) to show in detail");
  cmd->add_flag("--json", o.json, "machine-readable: types, ports and parameters as JSON");
  cmd->add_flag("--schema", o.schema,
                "the JSON Schema of diagram files, generated from the registered types "
                "(docs/diagram.schema.json is its output)");
  cmd->callback([]() { Blocks(o); });
}

}  // namespace roterr::cli
