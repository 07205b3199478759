// Writing diagram files: the resolved spec as JSON, laid out for people
// (short arrays inline, one block per line group), at full precision.
#include "roterr/diagrams/diagram_loader.h"

#include <algorithm>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "roterr/diagrams/block_types.h"
#include "roterr/framework/csv_writer.h"

namespace roterr {
namespace {

using ordered_json = nlohmann::ordered_json;

ordered_json ToJson(const ParamValue& v) {
  switch (v.index()) {
    case 0: return std::get<double>(v);
    case 1: return std::get<int>(v);
    case 2: return std::get<bool>(v);
    case 3: return std::get<std::string>(v);
    case 4: {
      ordered_json a = ordered_json::array();
      const auto& x = std::get<Eigen::VectorXd>(v);
      for (int i = 0; i < x.size(); ++i) a.push_back(x[i]);
      return a;
    }
    case 5: {
      ordered_json a = ordered_json::array();
      const auto& m = std::get<Eigen::MatrixXd>(v);
      for (int r = 0; r < m.rows(); ++r) {
        ordered_json row = ordered_json::array();
        for (int c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
        a.push_back(row);
      }
      return a;
    }
  }
  return nullptr;
}

// Like the shipped files: a container on one line when it fits in 100
// columns, else one element per line.
std::string Inline(const ordered_json& j) {
  if (j.is_array()) {
    std::string out = "[";
    for (size_t i = 0; i < j.size(); ++i) out += (i ? ", " : "") + Inline(j[i]);
    return out + "]";
  }
  if (j.is_object()) {
    std::string out = "{";
    bool first = true;
    for (auto it = j.begin(); it != j.end(); ++it) {
      out += (first ? "" : ", ") + ordered_json(it.key()).dump() + ": " + Inline(it.value());
      first = false;
    }
    return out + "}";
  }
  return j.dump(-1, ' ', false, ordered_json::error_handler_t::replace);
}

void Pretty(const ordered_json& j, size_t indent, std::string* out) {
  const std::string in(indent, ' ');
  const std::string flat = Inline(j);
  if (!j.is_structured() || j.empty() || indent + flat.size() <= 100) {
    *out += flat;
    return;
  }
  const bool array = j.is_array();
  *out += array ? "[\n" : "{\n";
  size_t i = 0;
  for (auto it = j.begin(); it != j.end(); ++it, ++i) {
    *out += in + "  ";
    if (!array) *out += ordered_json(it.key()).dump() + ": ";
    Pretty(it.value(), indent + 2, out);
    *out += i + 1 < j.size() ? ",\n" : "\n";
  }
  *out += in + (array ? "]" : "}");
}

ordered_json ParamsJson(const BlockParams& p, const std::vector<std::string>& skip = {}) {
  ordered_json o = ordered_json::object();
  for (const ParamField& f : p.schema().fields())
    if (std::find(skip.begin(), skip.end(), f.name) == skip.end())
      o[f.name] = ToJson(p.Get(f.name));
  return o;
}

}  // namespace

std::string SaveDiagramJson(const DiagramSpec& spec) {
  ordered_json j;
  if (!spec.schema_ref.empty()) j["$schema"] = spec.schema_ref;
  j["format"] = kDiagramFormat;
  j["version"] = kDiagramFormatVersion;
  if (!spec.description.empty()) j["description"] = spec.description;
  j["vehicle"] = ParamsJson(BlockParams::Of(spec.vehicle));
  ordered_json blocks = ordered_json::array();
  for (const BlockSpec& b : spec.blocks) {
    ordered_json o;
    o["name"] = b.name;
    o["type"] = b.type->name;
    if (!b.description.empty()) o["description"] = b.description;
    // What the block takes from the vehicle stays with the vehicle, so that
    // the saved file, loaded again, still follows --set vehicle.KEY.
    o["params"] = ParamsJson(b.params, b.from_vehicle);
    blocks.push_back(std::move(o));
  }
  j["blocks"] = std::move(blocks);
  ordered_json connections = ordered_json::array();
  for (const ConnectionSpec& c : spec.connections)
    connections.push_back(ordered_json::array({c.from, c.to}));
  j["connections"] = std::move(connections);
  if (!spec.exported_inputs.empty() || !spec.exported_outputs.empty()) {
    ordered_json e = ordered_json::object();
    if (!spec.exported_inputs.empty()) {
      ordered_json in = ordered_json::object();
      for (const ExportSpec& x : spec.exported_inputs) {
        if (x.ports.size() == 1) {
          in[x.name] = x.ports[0];
        } else {
          in[x.name] = x.ports;
        }
      }
      e["inputs"] = std::move(in);
    }
    if (!spec.exported_outputs.empty()) {
      ordered_json out = ordered_json::object();
      for (const ExportSpec& x : spec.exported_outputs) out[x.name] = x.ports.at(0);
      e["outputs"] = std::move(out);
    }
    j["exports"] = std::move(e);
  }
  j["simulation"] = ParamsJson(BlockParams::Of(spec.simulation));
  ordered_json log = ParamsJson(BlockParams::Of(spec.log));
  ordered_json signals = ordered_json::array();
  for (const LogSignalSpec& s : spec.log_signals) {
    const std::string port = s.from.substr(s.from.find('.') + 1);
    if (s.name == port && s.components.empty()) {
      signals.push_back(s.from);
    } else {
      ordered_json o;
      o["from"] = s.from;
      o["name"] = s.name;
      if (!s.components.empty()) o["components"] = s.components;
      signals.push_back(std::move(o));
    }
  }
  log["signals"] = std::move(signals);
  j["log"] = std::move(log);
  std::string out;
  Pretty(j, 0, &out);
  return out + "\n";
}

void SaveDiagramFile(const DiagramSpec& spec, const std::string& path) {
  WriteFileAtomically(path, SaveDiagramJson(spec));
}

std::string ParamValueJson(const ParamValue& value) { return ToJson(value).dump(); }

}  // namespace roterr
