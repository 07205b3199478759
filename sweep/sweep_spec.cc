#include "roterr/sweep/sweep_spec.h"

#include "roterr/framework/csv_writer.h"
#include "roterr/framework/system.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "roterr/blocks/quadrotor_params.h"
#include "roterr/diagrams/diagram_spec.h"
#include "roterr/diagrams/strict_json.h"

namespace roterr {
namespace {

using json = nlohmann::json;
using internal::Join;
using internal::JsonKind;
using internal::Show;
constexpr double kDeg = M_PI / 180.0;
constexpr size_t kMaxSweepFileBytes = 16u << 20;
constexpr int64_t kMaxAxisValues = 10000000;
constexpr size_t kMaxBases = 1000;

// 53 random bits as a double in [0, 1).
double Uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

class SweepReader {
 public:
  SweepReader(std::string file, const std::vector<DiagramOverride>& extra,
              const BlockRegistry* registry)
      : file_(std::move(file)), extra_(extra) {
    spec_.registry = registry;
  }

  SweepSpec Read(const std::string& text) {
    spec_.text = text;
    const json root = internal::ParseStrict(text, file_, "");
    if (!root.is_object()) Fail("", "a sweep file is a JSON object, got " + JsonKind(root));
    Keys(root, "", {"$schema", "format", "version", "description", "base", "set", "axes",
                    "combine", "measures"});
    const json& format = Required(root, "format", "", "\"roterr-sweep\"");
    if (!format.is_string() || format.get<std::string>() != kSweepFormat)
      Fail("/format", std::string("must be \"") + kSweepFormat + "\", got " + Show(format));
    const json& version = Required(root, "version", "", "the format version, 1");
    if (!version.is_number_integer() || version.get<int64_t>() < 1 ||
        version.get<int64_t>() > kSweepFormatVersion)
      Fail("/version", "this roterr reads version 1, got " + Show(version));
    spec_.file = file_;
    if (const json* d = Optional(root, "description")) spec_.description = String(*d, "/description");
    const json& base = Required(root, "base", "", "the base diagram file, or a list of them");
    if (base.is_array()) {
      if (base.empty() || base.size() > kMaxBases)
        Fail("/base", "a list of base diagrams needs 1 to " + std::to_string(kMaxBases) +
                          " files, got " + std::to_string(base.size()));
      for (size_t i = 0; i < base.size(); ++i) ReadBase(String(base[i], Join("/base", i)), Join("/base", i));
    } else {
      ReadBase(String(base, "/base"), "/base");
    }
    spec_.base_file = spec_.base_files[0];
    spec_.base_text = spec_.base_texts[0];
    if (const json* s = Optional(root, "set")) ReadSet(*s);
    for (const DiagramOverride& o : extra_) spec_.fixed.push_back(o);
    // Each base with the fixed overrides must load: every axis is checked
    // against each.
    for (size_t b = 0; b < spec_.base_files.size(); ++b) bases_.push_back(LoadBase(spec_.fixed, b));
    base_ = bases_[0];
    if (base.is_array() && base.size() > 1) {
      // The bases are the first axis: the slowest in a product.
      SweepAxis axis;
      axis.where = "/base";
      axis.kind = "base";
      axis.columns = {"base"};
      for (size_t i = 0; i < base.size(); ++i) {
        axis.settings.emplace_back();
        axis.cells.push_back({base[i].get<std::string>()});
      }
      spec_.axes.push_back(axis);
    }
    if (const json* c = Optional(root, "combine")) {
      spec_.combine = String(*c, "/combine");
      if (spec_.combine != "product" && spec_.combine != "zip")
        Fail("/combine", "must be \"product\" or \"zip\", got " + Show(*c));
    }
    if (const json* m = Optional(root, "measures")) ReadMeasures(*m);
    const json& axes = Required(root, "axes", "", "the list of axes");
    if (!axes.is_array() || axes.empty())
      Fail("/axes", "must be a non-empty list of axes, got " + Show(axes));
    // The run count from the axes' sizes as written, before any is
    // expanded: a product of huge axes is refused at once, not after
    // gigabytes of values.
    if (spec_.combine == "product") {
      double n = 1;
      for (const json& a : axes) n *= WrittenSize(a);
      n *= static_cast<double>(spec_.base_files.size());
      if (n > static_cast<double>(kMaxSweepRuns))
        Fail("/axes", "the product of the axes has " + FormatNumber(n) + " runs; at most " +
                          std::to_string(kMaxSweepRuns));
    }
    for (size_t i = 0; i < axes.size(); ++i) ReadAxis(axes[i], Join("/axes", i));
    CountRuns();
    return std::move(spec_);
  }

 private:
  [[noreturn]] void Fail(const std::string& where, const std::string& detail) const {
    throw DiagramError(file_, where, detail);
  }

  const json* Optional(const json& obj, const char* key) const {
    auto it = obj.find(key);
    return it == obj.end() ? nullptr : &*it;
  }
  const json& Required(const json& obj, const char* key, const std::string& path,
                       const std::string& what) const {
    const json* j = Optional(obj, key);
    if (j == nullptr) Fail(path, std::string("missing \"") + key + "\" (" + what + ")");
    return *j;
  }
  void Keys(const json& obj, const std::string& path, const std::set<std::string>& allowed) const {
    if (!obj.is_object()) Fail(path, "must be an object, got " + Show(obj));
    for (auto it = obj.begin(); it != obj.end(); ++it)
      if (!allowed.count(it.key()))
        Fail(Join(path, it.key()),
             "unknown key '" + it.key() + "'; allowed here: " + JoinNames(allowed));
  }
  std::string String(const json& j, const std::string& where) const {
    if (!j.is_string()) Fail(where, "must be a string, got " + Show(j));
    return j.get<std::string>();
  }
  double Number(const json& j, const std::string& where) const {
    if (!j.is_number()) Fail(where, "must be a number, got " + Show(j));
    const double v = j.get<double>();
    if (!std::isfinite(v)) Fail(where, "must be finite, got " + Show(j));
    return v;
  }
  int64_t Count(const json& obj, const std::string& path) const {
    const json& c = Required(obj, "count", path, "how many values");
    if (!c.is_number_integer() || c.get<int64_t>() < 1 || c.get<int64_t>() > kMaxAxisValues)
      Fail(Join(path, "count"), "must be an integer from 1 to " +
                                    std::to_string(kMaxAxisValues) + ", got " + Show(c));
    return c.get<int64_t>();
  }
  uint64_t Seed(const json& obj, const std::string& path) const {
    const json& s = Required(obj, "seed", path, "the random generator's seed, an integer");
    if (!s.is_number_unsigned() && !(s.is_number_integer() && s.get<int64_t>() >= 0))
      Fail(Join(path, "seed"), "must be a non-negative integer, got " + Show(s));
    return s.get<uint64_t>();
  }

  void ReadBase(const std::string& base, const std::string& where) {
    namespace fs = std::filesystem;
    fs::path p(base);
    if (p.is_relative()) p = fs::path(file_).parent_path() / p;
    const std::string file = p.lexically_normal().string();
    std::string text;
    if (const std::string problem = ReadFileBounded(file, kMaxDiagramFileBytes, &text);
        !problem.empty())
      Fail(where, "cannot read the base diagram '" + file + "': " + problem);
    if (std::find(spec_.base_files.begin(), spec_.base_files.end(), file) != spec_.base_files.end())
      Fail(where, "'" + base + "' is already a base of this sweep");
    if (const std::string problem = ControlCharacterProblem(base); !problem.empty())
      Fail(where, "'" + Printable(base) + "' " + problem);
    spec_.base_files.push_back(file);
    spec_.base_texts.push_back(std::move(text));
  }

  // "block.key" -> (block, key).
  std::pair<std::string, std::string> SplitPath(const std::string& path,
                                                const std::string& where) const {
    const size_t dot = path.find('.');
    if (dot == std::string::npos || dot == 0 || dot + 1 == path.size())
      Fail(where, "'" + path + "' is not of the form block.key (as for --set)");
    return {path.substr(0, dot), path.substr(dot + 1)};
  }

  DiagramOverride MakeOverride(const std::string& path, const std::string& value,
                               const std::string& where) const {
    const auto [block, key] = SplitPath(path, where);
    return DiagramOverride{block, key, value, file_ + " " + where};
  }

  void ReadSet(const json& s) {
    if (!s.is_object()) Fail("/set", "must be an object of \"block.key\": value, got " + Show(s));
    for (auto it = s.begin(); it != s.end(); ++it)
      spec_.fixed.push_back(MakeOverride(it.key(), it.value().dump(), Join("/set", it.key())));
  }

  DiagramSpec LoadBase(const std::vector<DiagramOverride>& overrides, size_t b = 0) const {
    LoadOptions options;
    options.overrides = overrides;
    options.registry = spec_.registry;
    return LoadDiagramString(spec_.base_texts[b], spec_.base_files[b], options);
  }

  void ReadMeasures(const json& m) {
    Keys(m, "/measures",
         {"position_tolerance_m", "tilt_tolerance_deg", "bound_m", "startup_s", "tube_m"});
    auto positive = [&](const char* key, double* out) {
      if (const json* v = Optional(m, key)) {
        const std::string where = Join("/measures", key);
        *out = Number(*v, where);
        if (!(*out > 0)) Fail(where, "must be positive, got " + Show(*v));
      }
    };
    positive("position_tolerance_m", &spec_.measures.position_tolerance_m);
    positive("tilt_tolerance_deg", &spec_.measures.tilt_tolerance_deg);
    positive("bound_m", &spec_.measures.bound_m);
    positive("tube_m", &spec_.measures.tube_m);
    if (const json* v = Optional(m, "startup_s")) {
      spec_.measures.startup_s = Number(*v, "/measures/startup_s");
      if (!(spec_.measures.startup_s >= 0))
        Fail("/measures/startup_s", "must be 0 or more, got " + Show(*v));
    }
    if (spec_.measures.tilt_tolerance_deg >= 180)
      Fail("/measures/tilt_tolerance_deg", "must be below 180");
  }

  // A list of numbers, or {"linspace" | "uniform" | "normal": {...}}.
  std::vector<double> Numbers(const json& j, const std::string& where) const {
    if (j.is_array()) {
      if (j.empty()) Fail(where, "must hold at least one number");
      std::vector<double> v;
      for (size_t i = 0; i < j.size(); ++i) v.push_back(Number(j[i], Join(where, i)));
      return v;
    }
    if (!j.is_object() || j.size() != 1)
      Fail(where, "must be a list of numbers or one of {\"linspace\": ...}, {\"uniform\": ...}, "
                  "{\"normal\": ...}, got " + Show(j));
    const std::string kind = j.begin().key();
    return Generated(kind, j.begin().value(), Join(where, kind));
  }

  std::vector<double> Generated(const std::string& kind, const json& g,
                                const std::string& path) const {
    if (kind == "linspace") {
      Keys(g, path, {"start", "stop", "count"});
      const double a = Number(Required(g, "start", path, "first value"), Join(path, "start"));
      const double b = Number(Required(g, "stop", path, "last value"), Join(path, "stop"));
      const int64_t n = Count(g, path);
      std::vector<double> v(static_cast<size_t>(n));
      for (int64_t i = 0; i < n; ++i)
        v[i] = n == 1 ? a : (i == n - 1 ? b : a + (b - a) * static_cast<double>(i) / (n - 1));
      return v;
    }
    if (kind == "uniform") {
      Keys(g, path, {"low", "high", "count", "seed"});
      const double lo = Number(Required(g, "low", path, "lower bound"), Join(path, "low"));
      const double hi = Number(Required(g, "high", path, "upper bound"), Join(path, "high"));
      if (!(lo < hi)) Fail(Join(path, "high"), "must be above low");
      return UniformNumbers(Count(g, path), lo, hi, Seed(g, path));
    }
    if (kind == "normal") {
      Keys(g, path, {"mean", "stddev", "count", "seed"});
      const double mean = Number(Required(g, "mean", path, "the mean"), Join(path, "mean"));
      const double sd = Number(Required(g, "stddev", path, "the standard deviation"),
                               Join(path, "stddev"));
      if (sd < 0) Fail(Join(path, "stddev"), "must not be negative");
      return NormalNumbers(Count(g, path), mean, sd, Seed(g, path));
    }
    Fail(path, "unknown generator '" + kind + "'; one of: linspace, uniform, normal");
  }

  // The value of `path` in the base diagram, for a "scale" axis.
  ParamValue BaseValue(const std::string& path, const std::string& where) const {
    const auto [block, key] = SplitPath(path, where);
    try {
      if (block == kVehicleName) return QuadrotorParams::Schema().Get(&base_.vehicle, key);
      if (block == kSimulationName)
        return SimulationSettings::Schema().Get(&base_.simulation, key);
      const BlockSpec* b = base_.FindBlock(block);
      if (b == nullptr)
        Fail(where, "no block named '" + block + "' in " + spec_.base_file +
                        "; blocks are: " + JoinNames(base_.block_names()));
      return b->params.Get(key);
    } catch (const DiagramError&) {
      throw;
    } catch (const InputError& e) {
      Fail(where, e.what());
    }
  }

  std::string Scaled(const ParamValue& v, double f, const std::string& where) const {
    // A product that overflows is named with both factors (JSON has no
    // infinity: it would otherwise read as a list of nulls).
    auto finite = [&](double base, double scaled) {
      if (!std::isfinite(scaled))
        Fail(where, "scale " + FormatNumber(f) + " times the base value " + FormatNumber(base) +
                        " is not a finite number");
      return scaled;
    };
    if (const double* d = std::get_if<double>(&v)) return FormatNumber(finite(*d, *d * f));
    if (const int* i = std::get_if<int>(&v)) return FormatNumber(finite(*i, *i * f));
    if (const Eigen::VectorXd* x = std::get_if<Eigen::VectorXd>(&v)) {
      const Eigen::VectorXd y = *x * f;
      for (Eigen::Index k = 0; k < y.size(); ++k) finite((*x)[k], y[k]);
      return ParamValueJson(y);
    }
    if (const Eigen::MatrixXd* m = std::get_if<Eigen::MatrixXd>(&v)) {
      const Eigen::MatrixXd y = *m * f;
      for (Eigen::Index k = 0; k < y.size(); ++k) finite(m->data()[k], y.data()[k]);
      return ParamValueJson(y);
    }
    Fail(where, "a \"scale\" axis multiplies numbers; this parameter is not a number");
  }

  // A vehicle field given on a block would change only that block; a
  // vehicle.KEY that some block gives itself would miss that block.
  void CheckVehiclePath(const std::string& path, const std::string& where) const {
    for (size_t b = 0; b < bases_.size(); ++b) CheckVehiclePath(path, where, bases_[b], spec_.base_files[b]);
  }
  void CheckVehiclePath(const std::string& path, const std::string& where,
                        const DiagramSpec& base_, const std::string& base_file) const {
    const auto [block, key] = SplitPath(path, where);
    const ParamSchema& vehicle = QuadrotorParams::Schema();
    if (block != kVehicleName) {
      if (vehicle.has_field(key) && base_.FindBlock(block) != nullptr &&
          base_.FindBlock(block)->params.schema().has_field(key))
        Fail(where, "'" + path + "' is a vehicle parameter: sweep vehicle." + key +
                        " so that every block using it (controller, mixer, plant) changes "
                        "together");
      return;
    }
    if (!vehicle.has_field(key)) return;  // the loader names the bad key
    for (const BlockSpec& b : base_.blocks) {
      if (!b.params.schema().has_field(key)) continue;
      const auto& f = b.from_vehicle;
      if (std::find(f.begin(), f.end(), key) == f.end())
        Fail(where, "block '" + b.name + "' of " + base_file + " gives " + key +
                        " itself (" + b.WhereIs(key) + "), so a sweep of vehicle." + key +
                        " would not change it; remove it there so that it takes the "
                        "vehicle's");
    }
  }

  // How many values an axis (or a list of numbers) has as written: a list's
  // length, a generator's "count", a tilt grid's product; 1 when unknown
  // (ReadAxis then says what is wrong).
  static double WrittenSize(const json& a) {
    auto numbers = [](const json& j) -> double {
      if (j.is_array()) return static_cast<double>(j.size());
      if (j.is_object() && j.contains("count") && j["count"].is_number())
        return std::max(1.0, j["count"].get<double>());
      return 1.0;
    };
    if (!a.is_object()) return 1.0;
    for (const char* k : {"values", "scale"})
      if (a.contains(k)) return numbers(a[k]);
    for (const char* k : {"linspace", "uniform", "normal", "so3_uniform"})
      if (a.contains(k)) return numbers(a[k]);
    if (a.contains("tilt_grid") && a["tilt_grid"].is_object()) {
      double n = 1;
      for (const char* k : {"tilt_deg", "azimuth_deg", "yaw_deg"})
        if (a["tilt_grid"].contains(k)) n *= numbers(a["tilt_grid"][k]);
      return n;
    }
    return 1.0;
  }

  void ReadAxis(const json& a, const std::string& where) {
    static const std::set<std::string> kKinds = {"values", "linspace", "uniform", "normal",
                                                 "scale", "so3_uniform", "tilt_grid"};
    Keys(a, where, {"path", "name", "values", "linspace", "uniform", "normal", "scale",
                    "so3_uniform", "tilt_grid"});
    SweepAxis axis;
    axis.where = where;
    const json& p = Required(a, "path", where, "the setting to vary, block.key");
    const std::string path_where = Join(where, "path");
    if (p.is_string()) {
      axis.paths.push_back(p.get<std::string>());
    } else if (p.is_array() && !p.empty()) {
      for (size_t i = 0; i < p.size(); ++i) axis.paths.push_back(String(p[i], Join(path_where, i)));
    } else {
      Fail(path_where, "must be \"block.key\" or a list of them, got " + Show(p));
    }
    for (const std::string& path : axis.paths) {
      SplitPath(path, path_where);
      CheckVehiclePath(path, path_where);
      for (const SweepAxis& other : spec_.axes)
        for (const std::string& q : other.paths)
          if (q == path) Fail(path_where, "'" + path + "' is already swept by " + other.where);
    }
    for (const std::string& k : kKinds)
      if (a.contains(k)) {
        if (!axis.kind.empty())
          Fail(where, "give one of " + JoinNames(kKinds) + ", not both " + axis.kind + " and " + k);
        axis.kind = k;
      }
    if (axis.kind.empty()) Fail(where, "give the values: one of " + JoinNames(kKinds));
    const json& body = a[axis.kind];
    const std::string body_where = Join(where, axis.kind);
    std::string name = axis.paths.size() == 1 ? axis.paths[0] : JoinNames(axis.paths);
    if (const json* n = Optional(a, "name")) {
      name = String(*n, Join(where, "name"));
      // The name heads sweep.csv's columns and the figures' labels.
      if (name.empty()) Fail(Join(where, "name"), "must not be empty");
      if (const std::string problem = ControlCharacterProblem(name); !problem.empty())
        Fail(Join(where, "name"), "'" + Printable(name) + "' " + problem);
      for (const SweepAxis& other : spec_.axes)
        for (const std::string& c : other.columns)
          if (c == name || c.rfind(name + ".", 0) == 0)
            Fail(Join(where, "name"), "'" + name + "' is already a column of " + other.where +
                                          "; give each axis its own name");
    }

    auto add = [&](std::vector<std::string> settings, std::vector<std::string> cells) {
      axis.settings.push_back(std::move(settings));
      axis.cells.push_back(std::move(cells));
    };
    std::vector<size_t> to_check;  // value indices loaded on the base
    if (axis.kind == "values") {
      if (!body.is_array() || body.empty())
        Fail(body_where, "must be a non-empty list of values, got " + Show(body));
      axis.columns = {name};
      for (size_t i = 0; i < body.size(); ++i) {
        const json& v = body[i];
        const std::string text = v.dump();
        add(std::vector<std::string>(axis.paths.size(), text),
            {v.is_string() ? v.get<std::string>() : text});
        to_check.push_back(i);
      }
    } else if (axis.kind == "linspace" || axis.kind == "uniform" || axis.kind == "normal") {
      const std::vector<double> v = Generated(axis.kind, body, body_where);
      axis.columns = {name};
      for (double x : v) add(std::vector<std::string>(axis.paths.size(), FormatNumber(x)),
                             {FormatNumber(x)});
      // Range checks are what fail: the smallest and the largest value.
      const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
      to_check = {static_cast<size_t>(lo - v.begin()), static_cast<size_t>(hi - v.begin())};
    } else if (axis.kind == "scale") {
      if (bases_.size() > 1)
        Fail(body_where, "a \"scale\" axis multiplies the base diagram's value, and this "
                         "sweep has several bases; give the values instead");
      const std::vector<double> f = Numbers(body, body_where);
      axis.columns = {name + ".scale"};
      std::vector<ParamValue> base;
      for (const std::string& path : axis.paths) base.push_back(BaseValue(path, path_where));
      for (double x : f) {
        std::vector<std::string> settings;
        for (const ParamValue& b : base) settings.push_back(Scaled(b, x, path_where));
        add(settings, {FormatNumber(x)});
      }
      const auto [lo, hi] = std::minmax_element(f.begin(), f.end());
      to_check = {static_cast<size_t>(lo - f.begin()), static_cast<size_t>(hi - f.begin())};
    } else if (axis.kind == "so3_uniform") {
      Keys(body, body_where, {"count", "seed"});
      const auto q = UniformQuaternions(Count(body, body_where), Seed(body, body_where));
      for (const char* c : {".qw", ".qx", ".qy", ".qz"}) axis.columns.push_back(name + c);
      for (const auto& x : q) AddQuaternion(axis, x, {});
      to_check = {0};
    } else {  // tilt_grid
      Keys(body, body_where, {"tilt_deg", "azimuth_deg", "yaw_deg"});
      const auto part = [&](const char* key) {
        const json* j = Optional(body, key);
        return j ? Numbers(*j, Join(body_where, key)) : std::vector<double>{0.0};
      };
      const std::vector<double> tilt = part("tilt_deg"), az = part("azimuth_deg"),
                                yaw = part("yaw_deg");
      for (const char* c : {".tilt_deg", ".azimuth_deg", ".yaw_deg"})
        axis.columns.push_back(name + c);
      if (static_cast<double>(tilt.size()) * az.size() * yaw.size() > kMaxAxisValues)
        Fail(body_where, "more than " + std::to_string(kMaxAxisValues) + " attitudes");
      for (double t : tilt)
        for (double z : az)
          for (double y : yaw)
            AddQuaternion(axis, TiltYawQuaternion(t * kDeg, z * kDeg, y * kDeg),
                          {FormatNumber(t), FormatNumber(z), FormatNumber(y)});
      to_check = {0};
    }
    spec_.axes.push_back(axis);
    // Each chosen value on the base alone: a wrong path, type or range is
    // found now, named by the axis, not in the middle of the sweep.
    for (size_t i : to_check) {
      std::vector<DiagramOverride> overrides = spec_.fixed;
      for (size_t k = 0; k < axis.paths.size(); ++k)
        overrides.push_back(MakeOverride(axis.paths[k], axis.settings[i][k], where));
      try {
        for (size_t b = 0; b < bases_.size(); ++b) LoadBase(overrides, b);
      } catch (const DiagramError& e) {
        Fail(where, "value " + std::to_string(i) + " (" + JoinNames(axis.cells[i]) +
                        ") does not fit " + e.file() + ": " +
                        (e.where().empty() ? "" : e.where() + ": ") + e.detail());
      }
    }
  }

  void AddQuaternion(SweepAxis& axis, const std::vector<double>& q,
                     std::vector<std::string> cells) {
    const std::string text = "{\"quat_wxyz\": [" + FormatNumber(q[0]) + ", " +
                             FormatNumber(q[1]) + ", " + FormatNumber(q[2]) + ", " +
                             FormatNumber(q[3]) + "]}";
    if (cells.empty())
      for (double x : q) cells.push_back(FormatNumber(x));
    axis.settings.emplace_back(axis.paths.size(), text);
    axis.cells.push_back(std::move(cells));
  }

  void CountRuns() {
    if (spec_.combine == "zip") {
      const size_t n = spec_.axes[0].size();
      for (const SweepAxis& a : spec_.axes)
        if (a.size() != n)
          Fail(a.where, "\"combine\": \"zip\" needs axes of one length: " +
                            spec_.axes[0].where + " has " + std::to_string(n) +
                            " values, this one " + std::to_string(a.size()));
      spec_.num_runs = static_cast<int64_t>(n);
      return;
    }
    double n = 1;
    for (const SweepAxis& a : spec_.axes) n *= static_cast<double>(a.size());
    if (n > static_cast<double>(kMaxSweepRuns))
      Fail("/axes", "the product of the axes has " + FormatNumber(n) + " runs; at most " +
                        std::to_string(kMaxSweepRuns));
    spec_.num_runs = static_cast<int64_t>(n);
  }

  std::string file_;
  std::vector<DiagramOverride> extra_;
  SweepSpec spec_;
  std::vector<DiagramSpec> bases_;  // each base with the fixed overrides
  DiagramSpec base_;                // the first
};

}  // namespace

std::vector<size_t> SweepSpec::ValueIndices(int64_t index) const {
  std::vector<size_t> v(axes.size());
  if (combine == "zip") {
    std::fill(v.begin(), v.end(), static_cast<size_t>(index));
    return v;
  }
  for (size_t k = axes.size(); k-- > 0;) {
    v[k] = static_cast<size_t>(index % static_cast<int64_t>(axes[k].size()));
    index /= static_cast<int64_t>(axes[k].size());
  }
  return v;
}

size_t SweepSpec::BaseIndex(int64_t index) const {
  return base_files.size() > 1 ? ValueIndices(index)[0] : 0;
}

int64_t SweepSpec::FirstRunOfBase(size_t b) const {
  if (base_files.size() < 2) return 0;
  if (combine == "zip") return static_cast<int64_t>(b);
  return static_cast<int64_t>(b) * (num_runs / static_cast<int64_t>(base_files.size()));
}

std::vector<DiagramOverride> SweepSpec::Overrides(int64_t index) const {
  std::vector<DiagramOverride> o = fixed;
  const std::vector<size_t> v = ValueIndices(index);
  for (size_t k = 0; k < axes.size(); ++k)
    for (size_t p = 0; p < axes[k].paths.size(); ++p) {
      const std::string& path = axes[k].paths[p];
      const size_t dot = path.find('.');
      o.push_back(DiagramOverride{path.substr(0, dot), path.substr(dot + 1),
                                  axes[k].settings[v[k]][p], file + " " + axes[k].where});
    }
  return o;
}

std::vector<std::string> SweepSpec::AxisColumns() const {
  std::vector<std::string> c;
  for (const SweepAxis& a : axes) c.insert(c.end(), a.columns.begin(), a.columns.end());
  return c;
}

std::vector<std::string> SweepSpec::AxisCells(int64_t index) const {
  std::vector<std::string> c;
  const std::vector<size_t> v = ValueIndices(index);
  for (size_t k = 0; k < axes.size(); ++k)
    c.insert(c.end(), axes[k].cells[v[k]].begin(), axes[k].cells[v[k]].end());
  return c;
}

int SweepSpec::FindAxis(const std::string& path) const {
  for (size_t k = 0; k < axes.size(); ++k) {
    for (const std::string& p : axes[k].paths)
      if (p == path) return static_cast<int>(k);
    for (const std::string& c : axes[k].columns)
      if (c == path) return static_cast<int>(k);
  }
  return -1;
}

SweepSpec LoadSweepString(const std::string& text, const std::string& file,
                          const std::vector<DiagramOverride>& extra,
                          const BlockRegistry* registry) {
  return SweepReader(file, extra, registry).Read(text);
}

SweepSpec LoadSweepFile(const std::string& path, const std::vector<DiagramOverride>& extra,
                        const BlockRegistry* registry) {
  std::string text;
  if (std::string problem = ReadFileBounded(path, kMaxSweepFileBytes, &text); !problem.empty()) {
    if (problem == "is a folder") problem = "is a folder, not a sweep file";
    throw DiagramError(path, "", problem);
  }
  return LoadSweepString(text, path, extra, registry);
}

std::vector<double> UniformNumbers(int64_t count, double low, double high, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<double> v(static_cast<size_t>(count));
  for (double& x : v) x = low + (high - low) * Uniform01(rng);
  return v;
}

std::vector<double> NormalNumbers(int64_t count, double mean, double stddev, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<double> v(static_cast<size_t>(count));
  for (size_t i = 0; i < v.size(); i += 2) {
    const double u1 = 1.0 - Uniform01(rng);  // (0, 1]: the log is finite
    const double u2 = Uniform01(rng);
    const double r = std::sqrt(-2.0 * std::log(u1));
    v[i] = mean + stddev * r * std::cos(2 * M_PI * u2);
    if (i + 1 < v.size()) v[i + 1] = mean + stddev * r * std::sin(2 * M_PI * u2);
  }
  return v;
}

std::vector<std::vector<double>> UniformQuaternions(int64_t count, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<std::vector<double>> q(static_cast<size_t>(count));
  for (auto& x : q) {
    // Shoemake (Graphics Gems III, 1992): for u1, u2, u3 uniform in [0, 1),
    // (sqrt(1-u1) sin 2pi u2, sqrt(1-u1) cos 2pi u2, sqrt(u1) sin 2pi u3,
    // sqrt(u1) cos 2pi u3) is uniform on the unit 3-sphere, so the rotation
    // is uniform (Haar) on SO(3).
    const double u1 = Uniform01(rng), u2 = Uniform01(rng), u3 = Uniform01(rng);
    const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
    x = {a * std::sin(2 * M_PI * u2), a * std::cos(2 * M_PI * u2), b * std::sin(2 * M_PI * u3),
         b * std::cos(2 * M_PI * u3)};
    if (x[0] < 0)
      for (double& c : x) c = -c;
  }
  return q;
}

std::vector<double> TiltYawQuaternion(double tilt_rad, double azimuth_rad, double yaw_rad) {
  // q_yaw = (cos y/2, 0, 0, sin y/2); q_tilt = (cos t/2, sin t/2 n), n = (cz, sz, 0).
  const double cy = std::cos(0.5 * yaw_rad), sy = std::sin(0.5 * yaw_rad);
  const double ct = std::cos(0.5 * tilt_rad), st = std::sin(0.5 * tilt_rad);
  const double nx = std::cos(azimuth_rad), ny = std::sin(azimuth_rad);
  // (cy, 0, 0, sy) (x) (ct, st nx, st ny, 0).
  std::vector<double> q = {cy * ct, cy * st * nx - sy * st * ny, cy * st * ny + sy * st * nx,
                           sy * ct};
  if (q[0] < 0)
    for (double& c : q) c = -c;
  return q;
}


}  // namespace roterr
