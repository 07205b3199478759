// Reading diagram files: the strict loader (every key, type, size and value
// checked, overrides applied first), files and streams, and the simulation
// settings programs take from their own options. JSON syntax is
// strict_json's; writing is diagram_saver.cc's.
#include "roterr/diagrams/diagram_loader.h"

#include "roterr/blocks/attitude_controller.h"
#include "roterr/blocks/firmware_controllers.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include <nlohmann/json.hpp>

#include "roterr/diagrams/block_types.h"
#include "roterr/diagrams/strict_json.h"
#include "roterr/framework/csv_writer.h"
#include "roterr/framework/system.h"
#include "roterr/plants/quadrotor_plant.h"

namespace roterr {
namespace {

using internal::Join;
using internal::JsonKind;
using internal::ParseStrict;
using internal::PointerToken;
using internal::Show;
using internal::StrictSax;
using json = nlohmann::json;

// ------------------------------------------------------------ the loader

// One parameter as given: its JSON value and where (path or --set).
struct Entry {
  std::string key;
  json value;
  std::string where;
};

class Loader {
 public:
  Loader(std::string file, const LoadOptions& options)
      : file_(std::move(file)),
        registry_(options.registry ? options.registry : &ProjectBlocks()) {
    for (const DiagramOverride& o : options.overrides) {
      Entry e;
      e.key = o.key;
      e.where = o.origin();
      e.value = OverrideValue(o);
      overrides_[o.block].push_back(std::move(e));
      override_order_.push_back(o);
    }
  }

  // Sets this loader's overrides of block `name` on `params`, as ReadBlock
  // does for a file's block (without its file entries and the vehicle,
  // which `params` holds already).
  void ApplyToBlock(const std::string& name, const BlockType& type, BlockParams* params) {
    auto o = overrides_.find(name);
    if (o == overrides_.end()) return;
    for (const Entry& e : o->second)
      if (e.key == "type") Fail(e.where, "a block's type is not a parameter; it needs a new build");
    std::vector<std::pair<std::string, std::string>> given;
    ApplyEntries(o->second, params, &type, "block '" + name + "' (" + type.name + ")", &given);
    std::vector<std::string> names;
    for (const auto& g : given) names.push_back(g.first);
    if (type.resolve) type.resolve(params, names);
    try {
      params->Validate();
    } catch (const InputError& e) {
      std::string where = given.front().second;
      const std::string field = FieldOf(e, params->schema());
      for (const auto& g : given)
        if (g.first == field) where = g.second;
      Fail(where, e.what());
    }
  }

  SimulationSettings LoadSimulationOnly() {
    spec_.file = file_;
    ReadSimulation(nullptr);
    return spec_.simulation;
  }

  DiagramSpec Load(const json& file_root) {
    spec_.file = file_;
    // --set controller.type=NAME rewrites the file's paper controller
    // (metric -> attitude_controller) before anything is read.
    // Given more than once, the last one counts (as for any --set).
    json swapped;
    const json* root_ptr = &file_root;
    const DiagramOverride* controller = nullptr;
    for (const DiagramOverride& o : override_order_) {
      if (o.block != kControllerName) continue;
      if (o.key != "type")
        Fail(o.origin(), "'controller' takes only type (controller.type=" +
                             JoinNames(ControllerNames()) + "); set the controller's own "
                             "parameters on its block, e.g. attitude_controller.yaw_weight");
      controller = &o;
    }
    if (controller != nullptr) {
      swapped = file_root;
      root_ptr = &swapped;
      SwapController(&swapped, OverrideValue(*controller), controller->origin());
    }
    const json& root = *root_ptr;
    if (!root.is_object()) Fail("/", "a diagram file holds one JSON object, not " + JsonKind(root));
    const json& format = Required(root, "format", "", "\"" + std::string(kDiagramFormat) + "\"");
    if (!format.is_string() || format.get<std::string>() != kDiagramFormat)
      Fail("/format", "must be \"" + std::string(kDiagramFormat) + "\", got " + Show(format));
    const json& version = Required(root, "version", "", "the format version, 1");
    if (!version.is_number_integer() && !version.is_number_unsigned())
      Fail("/version", "must be an integer, got " + JsonKind(version) + " (" +
                           Show(version) + ")");
    if (version.get<long long>() != kDiagramFormatVersion)
      Fail("/version", "unsupported format version " + Show(version) +
                           "; this roterr reads version " +
                           std::to_string(kDiagramFormatVersion));
    CheckKeys(root, "", "the top level",
              {"$schema", "format", "version", "description", "vehicle", "blocks",
               "connections", "exports", "simulation", "log"});
    if (const json* s = Optional(root, "$schema")) spec_.schema_ref = String(*s, "/$schema");
    if (const json* d = Optional(root, "description"))
      spec_.description = String(*d, "/description");

    const json& blocks = Required(root, "blocks", "", "the list of blocks");
    if (!blocks.is_array()) Fail("/blocks", "must be an array of blocks, got " + JsonKind(blocks));
    if (blocks.size() > kMaxBlocks)
      Fail("/blocks", std::to_string(blocks.size()) + " blocks; at most " +
                          std::to_string(kMaxBlocks));
    ReadBlockNames(blocks);
    CheckOverrideTargets();
    ReadVehicle(Optional(root, "vehicle"));
    for (size_t i = 0; i < blocks.size(); ++i) ReadBlock(blocks[i], Join("/blocks", i));

    if (const json* c = Optional(root, "connections")) ReadConnections(*c);
    if (const json* e = Optional(root, "exports")) ReadExports(*e);
    ReadSimulation(Optional(root, "simulation"));
    ReadLog(Optional(root, "log"));
    CheckLoopRates();
    return std::move(spec_);
  }

 private:
  [[noreturn]] void Fail(const std::string& where, const std::string& detail) const {
    throw DiagramError(file_, where, detail);
  }

  json OverrideValue(const DiagramOverride& o) const {
    // JSON if it parses, else the text itself as a string (`metric.type=G`)
    // unless it reads as a number JSON cannot hold: a number is checked
    // like a number of a file, whatever its source.
    json root;
    StrictSax sax(&root);
    if (json::sax_parse(o.value, &sax, json::input_format_t::json, true, false))
      return root;
    if (sax.number_overflow())
      Fail(o.origin(), "the number " + sax.error_token() +
                           " is out of the range of a double (about +-1.8e308)");
    if (sax.syntax_error().empty()) Fail(o.origin(), sax.error());
    const char* begin = o.value.c_str();
    char* end = nullptr;
    errno = 0;
    const double d = std::strtod(begin, &end);
    if (end != begin && *end == '\0') {
      if (std::isnan(d) || std::isinf(d))
        Fail(o.origin(), "'" + o.value + "' is not a finite number");
      Fail(o.origin(), "'" + o.value + "' is not a JSON number: write it in decimal "
                       "(e.g. 16, 0.5, 1e-3)");
    }
    return json(o.value);
  }

  const json* Optional(const json& obj, const char* key) const {
    auto it = obj.find(key);
    return it == obj.end() ? nullptr : &*it;
  }
  const json& Required(const json& obj, const char* key, const std::string& path,
                       const std::string& what) const {
    if (const json* j = Optional(obj, key)) return *j;
    Fail(path.empty() ? "/" : path,
         "missing required key '" + std::string(key) + "' (" + what + ")");
  }
  void CheckKeys(const json& obj, const std::string& path, const std::string& what,
                 std::initializer_list<const char*> allowed) const {
    for (auto it = obj.begin(); it != obj.end(); ++it) {
      bool ok = false;
      for (const char* a : allowed) ok = ok || it.key() == a;
      if (!ok) {
        std::vector<std::string> names(allowed.begin(), allowed.end());
        Fail(Join(path, it.key()), "unknown key '" + it.key() + "' in " + what +
                                       "; valid keys are: " + JoinNames(names));
      }
    }
  }
  std::string String(const json& j, const std::string& path) const {
    if (!j.is_string()) Fail(path, "must be a string, got " + JsonKind(j) + " (" + Show(j) + ")");
    return j.get<std::string>();
  }
  const json& Object(const json& j, const std::string& path, const std::string& what) const {
    if (!j.is_object()) Fail(path, what + " must be an object, got " + JsonKind(j));
    return j;
  }

  // --- the controller swap (docs/controllers.md)

  // The "from" and "to" of connection `c` as written (either form); empty
  // when it is neither form (ReadConnections reports it).
  static std::pair<std::string, std::string> Ends(const json& c) {
    auto text = [](const json* j) { return j && j->is_string() ? j->get<std::string>() : ""; };
    if (c.is_array() && c.size() == 2) return {text(&c[0]), text(&c[1])};
    if (c.is_object())
      return {text(c.contains("from") ? &c["from"] : nullptr),
              text(c.contains("to") ? &c["to"] : nullptr)};
    return {"", ""};
  }

  // The paper's gains as the file's attitude_controller gives them, with
  // --set attitude_controller.kR_per_s2 / kw_per_s on top (the paper's
  // gains too: the rule converts them, and they are taken out of the
  // overrides of the new block). Every parameter the file gives the block
  // is checked as the paper controller checks it, so a typo is an error
  // under a swap as without one.
  PaperAttitudeGains GainsOf(const json& block, const std::string& path,
                             const std::string& name) {
    const BlockType& type = *registry_->Find("attitude_controller");
    BlockParams p = type.defaults;
    std::vector<Entry> entries;
    if (const json* params = Optional(block, "params")) {
      Object(*params, path + "/params", "\"params\"");
      for (auto it = params->begin(); it != params->end(); ++it)
        entries.push_back({it.key(), it.value(), Join(path + "/params", it.key())});
    }
    auto o = overrides_.find("attitude_controller");
    if (o != overrides_.end()) {
      std::vector<Entry> rest;
      for (Entry& e : o->second)
        (e.key == "kR_per_s2" || e.key == "kw_per_s" ? entries : rest).push_back(e);
      o->second = std::move(rest);
    }
    std::vector<std::pair<std::string, std::string>> given;
    ApplyEntries(entries, &p, &type, "block 'attitude_controller' (attitude_controller)",
                 &given);
    const auto& a = p.get<AttitudeControllerParams>();
    auto where = [&](const char* field) {  // the last to set it
      for (auto g = given.rbegin(); g != given.rend(); ++g)
        if (g->first == field) return g->second;
      return path;
    };
    auto show = [](const Eigen::Vector3d& v) {
      return FormatParamValue(ParamValue(Eigen::VectorXd(v)));
    };
    for (int i = 0; i < 3; ++i) {
      if (!(a.kR_per_s2[i] > 0))
        Fail(where("kR_per_s2"), "the tuning rule of controller.type needs positive attitude "
                                 "gains; kR_per_s2 is " + show(a.kR_per_s2));
      if (!(a.kw_per_s[i] > 0))
        Fail(where("kw_per_s"), "the tuning rule of controller.type needs positive attitude "
                                "gains; kw_per_s is " + show(a.kw_per_s));
    }
    // Brescianini has one pair of time constants for roll and pitch.
    if (name == "brescianini" &&
        (a.kR_per_s2.x() != a.kR_per_s2.y() || a.kw_per_s.x() != a.kw_per_s.y()))
      Fail(where(a.kR_per_s2.x() != a.kR_per_s2.y() ? "kR_per_s2" : "kw_per_s"),
           "controller.type=brescianini has one time constant for roll and pitch, so the "
           "rule needs equal x and y gains; kR_per_s2 is " + show(a.kR_per_s2) +
               " and kw_per_s " + show(a.kw_per_s));
    PaperAttitudeGains g;
    g.kR_per_s2 = a.kR_per_s2;
    g.kw_per_s = a.kw_per_s;
    return g;
  }

  static json Array(const Eigen::Vector3d& v) { return json::array({v[0], v[1], v[2]}); }

  void SwapController(json* root, const json& value, const std::string& where) {
    const std::vector<std::string>& names = ControllerNames();
    if (value.is_string() &&
        std::find(names.begin(), names.end(), value.get<std::string>()) == names.end()) {
      if (const BlockType* own = registry_->Find(value.get<std::string>())) {
        // A controller of one's own (a plugin's, a Python block's) takes
        // the paper controller's place, ports and connections: it is
        // attitude_controller.type=NAME, given before any other --set.
        std::vector<std::string> missing;
        const auto block = own->MakeDefault();
        bool has_in = false, has_out = false;
        for (int i = 0; i < block->num_input_ports(); ++i)
          has_in = has_in || block->get_input_port(i).name() == "e_R_B";
        for (int i = 0; i < block->num_output_ports(); ++i)
          has_out = has_out || block->get_output_port(i).name() == "torque_Nm_B";
        if (!has_in || !has_out)
          Fail(where, "controller.type=" + own->name + ": a block type of one's own takes the "
                      "paper controller's place, so it needs an input e_R_B and an output "
                      "torque_Nm_B (and may have w_B, w_des_B, alpha_des_B); " + own->name +
                      " has " + (has_in ? "no output torque_Nm_B" : "no input e_R_B"));
        Entry e;
        e.key = "type";
        e.value = own->name;
        e.where = where;
        auto& entries = overrides_["attitude_controller"];
        entries.insert(entries.begin(), std::move(e));
        return;
      }
    }
    if (!value.is_string() ||
        std::find(names.begin(), names.end(), value.get<std::string>()) == names.end())
      Fail(where, "unknown controller " + Show(value) + "; controllers are: " +
                      JoinNames(names) + " (docs/controllers.md), or a registered block type "
                      "with the paper controller's ports (a plugin's)");
    const std::string name = value.get<std::string>();
    if (name == "paper") return;
    if (!root->is_object() || !root->contains("blocks") || !(*root)["blocks"].is_array())
      return;  // Load reports what is wrong with the file itself
    json& blocks = (*root)["blocks"];
    const std::string kAc = "attitude_controller";
    size_t ac = blocks.size();
    for (size_t i = 0; i < blocks.size(); ++i) {
      const json& b = blocks[i];
      if (b.is_object() && b.contains("name") && b["name"] == kAc) ac = i;
      if (b.is_object() && b.contains("name") && b["name"] == "rate_controller" &&
          name == "px4")
        Fail(where, "controller.type=px4 adds a block 'rate_controller', and " +
                        Join("/blocks", i) + " already has that name");
    }
    if (ac == blocks.size())
      Fail(where, "controller.type replaces the paper's block 'attitude_controller' "
                  "(with the metric in front of it); this diagram has no block of that name");
    const std::string ac_path = Join("/blocks", ac);
    json& block = blocks[ac];
    const std::string type = block.contains("type") && block["type"].is_string()
                                 ? block["type"].get<std::string>()
                                 : "";
    const BlockType* t = registry_->Find(type);
    if (t == nullptr || t->name != "attitude_controller")
      Fail(where, "controller.type replaces a block 'attitude_controller' of type "
                  "attitude_controller; " + ac_path + " is of type " + Show(block["type"]));
    const PaperAttitudeGains gains = GainsOf(block, ac_path, name);
    json kept = json::object();  // what the new torque block takes over
    if (const json* p = Optional(block, "params"); p && p->is_object())
      for (const char* key : {"max_torque_norm_Nm", "inertia_kgm2"})
        if (const json* v = Optional(*p, key)) kept[key] = *v;

    if (!root->contains("connections") || !(*root)["connections"].is_array())
      Fail(where, "controller.type rewires the metric's inputs to the new controller; "
                  "this diagram has no \"connections\"");
    json& connections = (*root)["connections"];
    std::string metric;
    for (size_t i = 0; i < connections.size(); ++i)
      if (const auto [from, to] = Ends(connections[i]); to == kAc + ".e_R_B") {
        if (!metric.empty())
          Fail(Join("/connections", i), "attitude_controller.e_R_B is connected twice");
        metric = from.substr(0, from.find('.'));
      }
    if (metric.empty())
      Fail(where, "controller.type takes the attitudes from the metric wired into "
                  "attitude_controller.e_R_B; that input is not connected");
    std::string R_WB, R_WD, w_B;
    for (const json& c : connections) {
      const auto [from, to] = Ends(c);
      if (to == metric + ".R_WB") R_WB = from;
      if (to == metric + ".R_WD") R_WD = from;
      if (to == kAc + ".w_B") w_B = from;
    }
    if (R_WB.empty() || R_WD.empty() || w_B.empty())
      Fail(where, "controller.type needs " + metric + ".R_WB, " + metric + ".R_WD and " +
                      kAc + ".w_B connected; " +
                      (R_WB.empty() ? metric + ".R_WB" : R_WD.empty() ? metric + ".R_WD"
                                                                     : kAc + ".w_B") +
                      " is not");
    // The metric stays, as an observer: its e_R is logged as before, and
    // drives nothing. The file's connections keep their places (errors
    // name /connections/N as in the file): e_R_B's becomes the new R_WB
    // input, PX4's unused alpha_des_B the R_WD input; the rest is appended.
    const std::string torque_from = name == "px4" ? "rate_controller.torque_Nm_B"
                                                  : kAc + ".torque_Nm_B";
    // PX4's rate loop holds its own torque: a zero-order hold behind it
    // would sample the previous one (a period of delay the paper's chain
    // does not have), so what read the hold reads the rate loop.
    std::string hold;
    for (const json& c : connections) {
      const auto [from, to] = Ends(c);
      if (name != "px4" || from != kAc + ".torque_Nm_B") continue;
      const std::string b = to.substr(0, to.find('.'));
      for (const json& x : blocks)
        if (x.is_object() && x.contains("name") && x["name"] == b && x.contains("type") &&
            x["type"].is_string()) {
          const BlockType* ht = registry_->Find(x["type"].get<std::string>());
          if (ht != nullptr && ht->name == "zero_order_hold") hold = b;
        }
    }
    json rewired = json::array();
    bool R_WD_placed = false;
    for (size_t i = 0; i < connections.size(); ++i) {
      const json& c = connections[i];
      const auto [from, to] = Ends(c);
      if (to == kAc + ".e_R_B") {  // once: checked above
        rewired.push_back(json::array({R_WB, kAc + ".R_WB"}));
      } else if (name == "px4" && to == kAc + ".alpha_des_B") {
        rewired.push_back(json::array({R_WD, kAc + ".R_WD"}));
        R_WD_placed = true;
      } else if (from == kAc + ".torque_Nm_B" || (!hold.empty() && from == hold + ".y")) {
        rewired.push_back(json::array({torque_from, to}));
      } else {
        rewired.push_back(c);
      }
    }
    if (!R_WD_placed) rewired.push_back(json::array({R_WD, kAc + ".R_WD"}));
    json params = json::object();
    json rate_block;
    std::string new_type;
    if (name == "px4") {
      new_type = "px4_attitude_controller";
      params["gain_per_s"] = Array(TunedPx4(gains).gain_per_s);
      json rate = kept;
      rate["kp_per_s"] = Array(TunedRate(gains).kp_per_s);
      rate_block = json{{"name", "rate_controller"},
                        {"type", "rate_controller"},
                        {"description", "added by controller.type=px4: PX4's rate loop, "
                                        "tuned to the file's attitude gains"},
                        {"params", rate}};
      rewired.push_back(json::array({kAc + ".w_sp_B", "rate_controller.w_sp_B"}));
      rewired.push_back(json::array({w_B, "rate_controller.w_B"}));
    } else {
      params = kept;
      if (name == "mellinger") {
        new_type = "mellinger_attitude_controller";
        const auto m = TunedMellinger(gains);
        params["kR_per_s2"] = Array(m.kR_per_s2);
        params["kw_per_s"] = Array(m.kw_per_s);
      } else if (name == "brescianini") {
        new_type = "brescianini_attitude_controller";
        const auto b = TunedBrescianini(gains);
        params["tau_tilt_s"] = b.tau_tilt_s;
        params["tau_yaw_s"] = b.tau_yaw_s;
        params["tau_rate_tilt_s"] = b.tau_rate_tilt_s;
        params["tau_rate_yaw_s"] = b.tau_rate_yaw_s;
      } else {
        new_type = "lee_attitude_controller";
        const auto l = TunedLee(gains);
        params["kR_per_s2"] = Array(l.kR_per_s2);
        params["kw_per_s"] = Array(l.kw_per_s);
      }
    }
    block = json{{"name", kAc},
                 {"type", new_type},
                 {"description", "set by controller.type=" + name +
                                     ", tuned to the file's attitude gains by the rule of "
                                     "docs/controllers.md"},
                 {"params", params}};
    // Appended after the file's blocks, which keep their /blocks/N. (After
    // the last use of `block`: appending moves the blocks.)
    if (!rate_block.is_null()) blocks.push_back(rate_block);
    connections = rewired;
    // Logs and exports of the old torque (or of its hold) read the new one.
    if (name == "px4") {
      auto retarget = [&](json& j) {
        if (j.is_string() && (j.get<std::string>() == kAc + ".torque_Nm_B" ||
                              (!hold.empty() && j.get<std::string>() == hold + ".y")))
          j = torque_from;
      };
      if (root->contains("log") && (*root)["log"].is_object() &&
          (*root)["log"].contains("signals") && (*root)["log"]["signals"].is_array())
        for (json& sig : (*root)["log"]["signals"]) {
          retarget(sig);
          if (sig.is_object() && sig.contains("from")) retarget(sig["from"]);
        }
      if (root->contains("exports") && (*root)["exports"].is_object() &&
          (*root)["exports"].contains("outputs") && (*root)["exports"]["outputs"].is_object())
        for (auto& [k, v] : (*root)["exports"]["outputs"].items()) retarget(v);
    }
  }

  // A rate loop fed by an attitude stage must run at least as fast.
  void CheckLoopRates() const {
    for (const ConnectionSpec& c : spec_.connections) {
      const std::string from = c.from.substr(0, c.from.find('.'));
      const std::string to = c.to.substr(0, c.to.find('.'));
      const BlockSpec* a = spec_.FindBlock(from);
      const BlockSpec* r = spec_.FindBlock(to);
      if (a == nullptr || r == nullptr || a->type->name != "px4_attitude_controller" ||
          r->type->name != "rate_controller")
        continue;
      const double T_att = a->params.get<Px4AttitudeControllerParams>().period_s;
      const double T_rate = r->params.get<RateControllerParams>().period_s;
      if (T_att > 0 && T_rate > T_att)
        Fail(r->WhereIs("period_s"),
             "block '" + r->name + "' (rate_controller): period_s (" + Show(json(T_rate)) +
                 " s) is longer than the period_s of its attitude stage '" + a->name + "' (" +
                 Show(json(T_att)) + " s); the rate loop must run at least as fast");
    }
  }

  // --- blocks

  void ReadBlockNames(const json& blocks) {
    std::map<std::string, std::string> first;
    for (size_t i = 0; i < blocks.size(); ++i) {
      const std::string path = Join("/blocks", i);
      const json& b = Object(blocks[i], path, "a block");
      const std::string name = String(Required(b, "name", path, "the block's name"),
                                      path + "/name");
      if (const std::string problem = NameProblem(name); !problem.empty())
        Fail(path + "/name", "block name '" + Printable(name) + "' " + problem);
      if (name == kLogBlockName || name == kSimulationName || name == kVehicleName ||
          name == kControllerName)
        Fail(path + "/name", "block name '" + name +
                                 "' is reserved (the \"log\" section's logger, "
                                 "--set simulation.<key>, vehicle.<key> and controller.type)");
      auto [it, fresh] = first.emplace(name, path);
      if (!fresh) Fail(path + "/name", "duplicate block name '" + name + "' (also " +
                                           it->second + ")");
      names_.push_back(name);
    }
  }

  void CheckOverrideTargets() const {
    for (const DiagramOverride& o : override_order_) {
      if (o.block == kSimulationName || o.block == kLogBlockName || o.block == kVehicleName ||
          o.block == kControllerName)
        continue;
      bool found = false;
      for (const auto& n : names_) found = found || n == o.block;
      if (!found)
        Fail(o.origin(), "no block named '" + o.block + "'; blocks are: " +
                             JoinNames(names_) + " (and vehicle, simulation, log, controller)");
    }
  }

  // Converts a JSON value to the generic form of `field`; Set checks the
  // kind and size.
  ParamValue ToParamValue(const json& j, const ParamField& field, bool rotation,
                          const std::string& struct_name, const std::string& where) const {
    auto expected = [&](const std::string& got) {
      std::string kinds = KindName(field.kind, field.rows, field.cols);
      if (rotation)
        kinds += " (a list of rows), {\"rpy_deg\": [roll, pitch, yaw]} or "
                 "{\"quat_wxyz\": [w, x, y, z]}";
      Fail(where, struct_name + ": " + field.name + " expects " + kinds + ", got " + got);
    };
    auto numbers = [&](const json& a, size_t n, const std::string& what) {
      if (!a.is_array() || a.size() != n)
        Fail(where, struct_name + ": " + field.name + ": " + what + " must be an array of " +
                        std::to_string(n) + " numbers, got " + Show(a));
      std::vector<double> v;
      for (const json& x : a) {
        if (!x.is_number())
          Fail(where, struct_name + ": " + field.name + ": " + what +
                          " must hold numbers, got " + Show(a));
        v.push_back(x.get<double>());
      }
      return v;
    };
    switch (j.type()) {
      case json::value_t::boolean: return j.get<bool>();
      case json::value_t::string: return j.get<std::string>();
      case json::value_t::number_integer:
      case json::value_t::number_unsigned: {
        const double d = j.get<double>();
        if (d >= std::numeric_limits<int>::min() && d <= std::numeric_limits<int>::max())
          return static_cast<int>(j.get<long long>());
        return d;
      }
      case json::value_t::number_float: return j.get<double>();
      case json::value_t::object: {
        if (!rotation) expected("an object " + Show(j));
        if (j.size() != 1) expected(Show(j));
        Eigen::MatrixXd R;
        if (const json* rpy = Optional(j, "rpy_deg")) {
          const std::vector<double> a = numbers(*rpy, 3, "rpy_deg");
          for (double x : a)
            if (!std::isfinite(x))
              Fail(where, struct_name + ": " + field.name + ": rpy_deg must be finite");
          constexpr double kDeg = M_PI / 180.0;
          R = PlantInitialState::FromRollPitchYaw(a[0] * kDeg, a[1] * kDeg, a[2] * kDeg);
        } else if (const json* q = Optional(j, "quat_wxyz")) {
          const std::vector<double> a = numbers(*q, 4, "quat_wxyz");
          try {
            R = PlantInitialState::FromQuaternion(a[0], a[1], a[2], a[3]);
          } catch (const InputError& e) {
            Fail(where, struct_name + ": " + field.name + ": " + e.what());
          }
        } else {
          expected(Show(j));
        }
        return R;
      }
      case json::value_t::array: {
        if (j.size() > kMaxArrayElements)
          Fail(where, struct_name + ": " + field.name + " has " + std::to_string(j.size()) +
                          " elements; at most " + std::to_string(kMaxArrayElements));
        if (j.empty()) return Eigen::VectorXd(0);
        if (j.front().is_array()) {
          const size_t cols = j.front().size();
          if (cols == 0 || j.size() * cols > kMaxArrayElements) expected(Show(j));
          Eigen::MatrixXd m(j.size(), cols);
          for (size_t r = 0; r < j.size(); ++r) {
            if (!j[r].is_array() || j[r].size() != cols)
              Fail(where, struct_name + ": " + field.name +
                              ": a matrix is a list of rows of equal length; row " +
                              std::to_string(r) + " is " + Show(j[r]));
            for (size_t c = 0; c < cols; ++c) {
              if (!j[r][c].is_number()) expected(Show(j));
              m(r, c) = j[r][c].get<double>();
            }
          }
          return m;
        }
        Eigen::VectorXd v(j.size());
        for (size_t i = 0; i < j.size(); ++i) {
          if (!j[i].is_number()) expected(Show(j));
          v[i] = j[i].get<double>();
        }
        return v;
      }
      default: break;
    }
    expected(JsonKind(j));
    return 0.0;  // not reached: expected() throws
  }

  // Sets each entry on `params` (schema checks); records what was given.
  void ApplyEntries(const std::vector<Entry>& entries, BlockParams* params,
                    const BlockType* type, const std::string& what,
                    std::vector<std::pair<std::string, std::string>>* given) const {
    const ParamSchema& schema = params->schema();
    for (const Entry& e : entries) {
      if (!schema.has_field(e.key))
        Fail(e.where, "unknown " + std::string(type ? "parameter" : "key") + " '" + e.key +
                          "' of " + what + "; valid " + (type ? "parameters" : "keys") +
                          " are: " + JoinNames(schema.field_names()));
      const ParamField& f = schema.field(e.key);
      const ParamValue v = ToParamValue(e.value, f, type && type->IsRotationParam(e.key),
                                        schema.struct_name(), e.where);
      try {
        params->Set(e.key, v);
      } catch (const InputError& err) {
        Fail(e.where, err.what());
      }
      given->emplace_back(e.key, e.where);
    }
  }

  template <typename Settings>
  void ReadSettings(const json* section, const std::string& path, const std::string& name,
                    Settings* out, std::initializer_list<const char*> other_keys,
                    std::vector<std::pair<std::string, std::string>>* given_out = nullptr) {
    std::vector<Entry> entries;
    if (section != nullptr) {
      Object(*section, path, "\"" + name + "\"");
      for (auto it = section->begin(); it != section->end(); ++it) {
        bool other = false;
        for (const char* k : other_keys) other = other || it.key() == k;
        if (!other) entries.push_back({it.key(), it.value(), Join(path, it.key())});
      }
    }
    auto o = overrides_.find(name);
    if (o != overrides_.end())
      for (const Entry& e : o->second) entries.push_back(e);
    BlockParams params = BlockParams::Of(*out);
    std::vector<std::pair<std::string, std::string>> given;
    ApplyEntries(entries, &params, nullptr, "\"" + name + "\"", &given);
    if constexpr (std::is_same_v<Settings, QuadrotorParams>) {
      // As for a block: new arms without rotor positions move the rotors.
      std::vector<std::string> names;
      for (const auto& g : given) names.push_back(g.first);
      static_cast<QuadrotorParams*>(params.mutable_data())->ResolveGivenArms(names);
    }
    try {
      params.Validate();
    } catch (const InputError& e) {
      std::string where = path;
      const std::string field = FieldOf(e, params.schema());
      for (const auto& g : given) if (g.first == field) where = g.second;
      Fail(where, e.what());
    }
    *out = params.get<Settings>();
    if (given_out != nullptr) *given_out = std::move(given);
  }

  void ReadVehicle(const json* v) {
    ReadSettings(v, "/vehicle", kVehicleName, &spec_.vehicle, {}, &spec_.vehicle_given);
  }

  // The vehicle's value for each parameter of the block that the vehicle
  // has and that the block does not give itself.
  void ApplyVehicle(const std::vector<Entry>& block_entries, BlockSpec* block) const {
    const BlockParams vehicle = BlockParams::Of(spec_.vehicle);
    const ParamSchema& schema = block->params.schema();
    for (const ParamField& f : vehicle.schema().fields()) {
      // Only the fields the block declares to follow the vehicle: a block
      // field that merely shares a name keeps its own value.
      if (!schema.has_field(f.name) || !schema.field(f.name).from_vehicle) continue;
      bool own = false;
      for (const Entry& e : block_entries) own = own || e.key == f.name;
      if (own) continue;
      std::string where = "/vehicle";
      for (const auto& g : spec_.vehicle_given)
        if (g.first == f.name) where = g.second;
      try {
        block->params.Set(f.name, vehicle.Get(f.name));
      } catch (const InputError& e) {
        Fail(where, "the vehicle's " + f.name + " does not fit block '" + block->name +
                        "': " + e.what());
      }
      block->from_vehicle.push_back(f.name);
      block->from_vehicle_where.push_back(where);
    }
  }

  void ReadBlock(const json& b, const std::string& path) {
    CheckKeys(b, path, "a block", {"name", "type", "params", "description"});
    BlockSpec block;
    block.path = path;
    block.name = b["name"].get<std::string>();  // checked by ReadBlockNames
    std::string type_where = path + "/type";
    std::string type_name = String(Required(b, "type", path, "the block's type"), type_where);
    const std::string file_type_name = type_name;
    std::vector<Entry> entries;
    if (const json* p = Optional(b, "params")) {
      Object(*p, path + "/params", "\"params\"");
      for (auto it = p->begin(); it != p->end(); ++it)
        entries.push_back({it.key(), it.value(), Join(path + "/params", it.key())});
    }
    const size_t n_file_entries = entries.size();
    auto o = overrides_.find(block.name);
    if (o != overrides_.end()) {
      for (const Entry& e : o->second) {
        if (e.key == "type") {
          if (!e.value.is_string())
            Fail(e.where, "a block type must be a string, got " + Show(e.value));
          type_name = e.value.get<std::string>();
          type_where = e.where;
        } else {
          entries.push_back(e);
        }
      }
    }
    if (const json* d = Optional(b, "description"))
      block.description = String(*d, path + "/description");
    block.type = registry_->Find(type_name);
    if (block.type == nullptr) {
      // A changed type is most likely meant as one of its kind (a metric for
      // a metric): those are listed, with their aliases, when the file's own
      // type is known; else every type.
      const BlockType* file_type = registry_->Find(file_type_name);
      // A plugin's type is known once the plugin is loaded.
      const std::string plugin_hint =
          "; a plugin's type is known once the plugin is loaded (roterr --plugin PATH, "
          "ROTERR_PLUGIN_PATH, roterr.load_plugin; docs/plugins.md)";
      if (file_type == nullptr || type_where == path + "/type")
        Fail(type_where, "unknown block type '" + type_name + "'; valid types are: " +
                             JoinNames(registry_->type_names()) + plugin_hint);
      std::vector<std::string> kin;
      for (const std::string& n : registry_->type_names()) {
        const BlockType* t = registry_->Find(n);
        if (t->defaults.type() != file_type->defaults.type()) continue;
        kin.push_back(t->aliases.empty() ? n : n + " (" + JoinNames(t->aliases) + ")");
      }
      Fail(type_where, "unknown block type '" + type_name + "'; the types like the file's " +
                           file_type->name + " (taking its parameters) are: " + JoinNames(kin) +
                           "; `roterr blocks` lists every type" + plugin_hint);
    }
    if (type_where != path + "/type") {
      // The type was changed by an override. When the new type takes
      // another parameter struct (another schema) (a plugin's metric with parameters of its
      // own in place of a catalogue metric's a_yaw and d_yaw), the file's
      // parameters it does not have were written for the file's type and
      // are left out; an override naming one is still an error.
      const BlockType* file_type = registry_->Find(file_type_name);
      if (file_type != nullptr && &file_type->schema() != &block.type->schema()) {
        std::vector<Entry> kept;
        for (size_t i = 0; i < entries.size(); ++i) {
          if (i < n_file_entries && !block.type->schema().has_field(entries[i].key))
            block.left_out.push_back(entries[i].key);
          else
            kept.push_back(entries[i]);
        }
        entries = std::move(kept);
      }
    }
    block.params = block.type->defaults;
    ApplyVehicle(entries, &block);
    ApplyEntries(entries, &block.params, block.type,
                 "block '" + block.name + "' (" + block.type->name + ")", &block.given);
    if (block.type->resolve) block.type->resolve(&block.params, block.given_names());
    try {
      block.params.Validate();
    } catch (const InputError& e) {
      const std::string field = FieldOf(e, block.params.schema());
      Fail(field.empty() ? path + "/params" : block.WhereIs(field), e.what());
    }
    spec_.blocks.push_back(std::move(block));
  }

  // --- connections, exports, log

  std::string PortName(const json& j, const std::string& path) const {
    const std::string s = String(j, path);
    const size_t dot = s.find('.');
    if (dot == std::string::npos || dot == 0 || dot + 1 == s.size())
      Fail(path, "'" + s + "' is not of the form block.port");
    return s;
  }

  void ReadConnections(const json& c) {
    if (!c.is_array()) Fail("/connections", "must be an array, got " + JsonKind(c));
    if (c.size() > kMaxConnections)
      Fail("/connections", std::to_string(c.size()) + " connections; at most " +
                               std::to_string(kMaxConnections));
    for (size_t i = 0; i < c.size(); ++i) {
      const std::string path = Join("/connections", i);
      ConnectionSpec s;
      s.path = path;
      const json& e = c[i];
      if (e.is_array()) {
        if (e.size() != 2)
          Fail(path, "a connection is [\"block.output\", \"block.input\"] or "
                     "{\"from\": ..., \"to\": ...}, got " + Show(e));
        s.from_path = path + "/0";
        s.to_path = path + "/1";
        s.from = PortName(e[0], s.from_path);
        s.to = PortName(e[1], s.to_path);
      } else if (e.is_object()) {
        CheckKeys(e, path, "a connection", {"from", "to"});
        s.from_path = path + "/from";
        s.to_path = path + "/to";
        s.from = PortName(Required(e, "from", path, "\"block.output\""), s.from_path);
        s.to = PortName(Required(e, "to", path, "\"block.input\""), s.to_path);
      } else {
        Fail(path, "a connection is [\"block.output\", \"block.input\"] or "
                   "{\"from\": ..., \"to\": ...}, got " + JsonKind(e));
      }
      spec_.connections.push_back(std::move(s));
    }
  }

  void ReadExports(const json& e) {
    Object(e, "/exports", "\"exports\"");
    CheckKeys(e, "/exports", "\"exports\"", {"inputs", "outputs"});
    size_t ports = 0;
    for (const char* k : {"inputs", "outputs"})
      if (const json* x = Optional(e, k))
        for (const json& v : *x) ports += v.is_array() ? v.size() : 1;
    if (ports > kMaxConnections)
      Fail("/exports", std::to_string(ports) + " exported ports; at most " +
                           std::to_string(kMaxConnections));
    if (const json* in = Optional(e, "inputs")) {
      Object(*in, "/exports/inputs", "\"inputs\"");
      for (auto it = in->begin(); it != in->end(); ++it) {
        ExportSpec x;
        x.name = it.key();
        x.path = Join("/exports/inputs", it.key());
        if (it.value().is_array()) {
          if (it.value().empty()) Fail(x.path, "must list at least one input");
          for (size_t i = 0; i < it.value().size(); ++i)
            x.ports.push_back(PortName(it.value()[i], Join(x.path, i)));
        } else {
          x.ports.push_back(PortName(it.value(), x.path));
        }
        spec_.exported_inputs.push_back(std::move(x));
      }
    }
    if (const json* out = Optional(e, "outputs")) {
      Object(*out, "/exports/outputs", "\"outputs\"");
      for (auto it = out->begin(); it != out->end(); ++it) {
        ExportSpec x;
        x.name = it.key();
        x.path = Join("/exports/outputs", it.key());
        x.ports.push_back(PortName(it.value(), x.path));
        spec_.exported_outputs.push_back(std::move(x));
      }
    }
  }

  void ReadSimulation(const json* s) {
    ReadSettings(s, "/simulation", kSimulationName, &spec_.simulation, {},
                 &spec_.simulation_given);
  }

  void ReadLog(const json* l) {
    if (l != nullptr) {
      Object(*l, "/log", "\"log\"");
      CheckKeys(*l, "/log", "\"log\"", {"period_s", "signals"});
    }
    ReadSettings(l, "/log", kLogBlockName, &spec_.log, {"signals"});
    if (l == nullptr) return;
    const json* signals = Optional(*l, "signals");
    if (signals == nullptr) return;
    if (!signals->is_array())
      Fail("/log/signals", "must be an array, got " + JsonKind(*signals));
    if (signals->size() > kMaxLogSignals)
      Fail("/log/signals", std::to_string(signals->size()) + " signals; at most " +
                               std::to_string(kMaxLogSignals));
    for (size_t i = 0; i < signals->size(); ++i) {
      const std::string path = Join("/log/signals", i);
      const json& s = (*signals)[i];
      LogSignalSpec sig;
      sig.path = path;
      if (s.is_string()) {
        sig.from = PortName(s, path);
      } else if (s.is_object()) {
        CheckKeys(s, path, "a log signal", {"from", "name", "components"});
        sig.from = PortName(Required(s, "from", path, "\"block.output\""), path + "/from");
        if (const json* n = Optional(s, "name")) {
          sig.name = String(*n, path + "/name");
          // The name heads log.csv's columns.
          if (const std::string problem = ControlCharacterProblem(sig.name); !problem.empty())
            Fail(path + "/name", "'" + Printable(sig.name) + "' " + problem);
        }
        if (const json* c = Optional(s, "components")) {
          if (!c->is_array() || c->empty() || c->size() > kMaxArrayElements)
            Fail(path + "/components", "must be a non-empty array of names");
          for (size_t k = 0; k < c->size(); ++k)
            sig.components.push_back(String((*c)[k], Join(path + "/components", k)));
        }
      } else {
        Fail(path, "a log signal is \"block.output\" or {\"from\": ..., \"name\": ...}, "
                   "got " + JsonKind(s));
      }
      if (sig.name.empty()) sig.name = sig.from.substr(sig.from.find('.') + 1);
      if (const std::string problem = NameProblem(sig.name); !problem.empty())
        Fail(s.is_object() ? path + "/name" : path,
             "log channel name '" + Printable(sig.name) + "' " + problem);
      spec_.log_signals.push_back(std::move(sig));
    }
  }

  std::string file_;
  const BlockRegistry* registry_;
  std::map<std::string, std::vector<Entry>> overrides_;
  std::vector<DiagramOverride> override_order_;
  std::vector<std::string> names_;
  DiagramSpec spec_;
};

}  // namespace

DiagramOverride DiagramOverride::Parse(const std::string& assignment) {
  const size_t eq = assignment.find('=');
  const size_t dot = assignment.find('.');
  if (eq == std::string::npos || dot == std::string::npos || dot == 0 || dot + 1 >= eq)
    throw InputError("--set '" + assignment +
                     "' must be of the form block.param=value (e.g. "
                     "metric.type=G, vehicle.mass_kg=0.7, simulation.duration_s=2)");
  DiagramOverride o;
  o.block = assignment.substr(0, dot);
  o.key = assignment.substr(dot + 1, eq - dot - 1);
  o.value = assignment.substr(eq + 1);
  return o;
}

std::string DiagramOverride::origin() const {
  return source.empty() ? "--set " + block + "." + key + "=" + value : source;
}

DiagramSpec LoadDiagramString(const std::string& text, const std::string& file_name,
                              const LoadOptions& options) {
  if (text.size() > kMaxDiagramFileBytes)
    throw DiagramError(file_name, "",
                       "the file has " + std::to_string(text.size()) +
                           " bytes; a diagram file may have at most " +
                           std::to_string(kMaxDiagramFileBytes));
  const json root = ParseStrict(text, file_name, "");
  Loader loader(file_name, options);
  return loader.Load(root);
}

void ApplyParamOverrides(const std::vector<DiagramOverride>& overrides,
                         const std::string& block_name, const BlockType& type,
                         BlockParams* params, const std::string& file_name) {
  for (const DiagramOverride& o : overrides)
    if (o.block != block_name)
      throw std::logic_error("ApplyParamOverrides: an override of '" + o.block +
                             "' given for block '" + block_name + "'");
  LoadOptions options;
  options.overrides = overrides;
  Loader loader(file_name, options);
  loader.ApplyToBlock(block_name, type, params);
}

DiagramSpec LoadDiagramFile(const std::string& path, const LoadOptions& options) {
  // "-" is standard input; pipes and /dev/stdin are read as streams (no
  // size known up front), so the size limit is checked while reading.
  const std::string name = path == "-" ? "<stdin>" : path;
  std::string text;
  if (std::string problem = ReadFileBounded(path, kMaxDiagramFileBytes, &text);
      !problem.empty()) {
    if (problem == "is a folder") problem = "is a folder, not a diagram file";
    throw DiagramError(name, "", problem + (problem.rfind("has more", 0) == 0
                                                ? "; a diagram file may have at most that"
                                                : ""));
  }
  return LoadDiagramString(text, name, options);
}

SimulationSettings SimulationSettingsFrom(const std::vector<DiagramOverride>& overrides,
                                         const std::string& what) {
  for (const DiagramOverride& o : overrides)
    if (o.block != kSimulationName)
      throw InputError("SimulationSettingsFrom: '" + o.origin() + "' is not a simulation key");
  LoadOptions options;
  options.overrides = overrides;
  Loader loader(what, options);
  return loader.LoadSimulationOnly();
}

}  // namespace roterr
