// `roterr linearize`: a diagram file's linear model about an operating
// point, its poles, and the poles of each metric and gain set side by side.

#include <cmath>
#include <complex>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "roterr/blocks/metric_block.h"
#include "roterr/diagrams/diagram_loader.h"
#include "roterr/diagrams/diagram_spec.h"
#include "roterr/diagrams/operating_point.h"
#include "roterr/diagrams/paper_diagrams.h"
#include "roterr/framework/csv_writer.h"
#include "roterr/framework/linearize.h"
#include "roterr/framework/simulator.h"
#include "roterr/tools/cli_common.h"
#include "roterr/tools/commands.h"
#include "roterr/version.h"

namespace roterr::cli {
namespace {

struct LinearizeCliOptions {
  std::string file;
  std::vector<std::string> sets;
  std::string at;  // "": t = 0, the file's initial state
  std::string about;
  std::string holds = "sampled";
  bool taylor = false;
  std::string metrics;
  std::vector<std::string> variants;
  std::vector<std::string> outputs;
  std::string out;
  bool matrices = false;
};

// One model to linearize: a label and the overrides that make it.
struct Variant {
  std::string label;
  std::vector<DiagramOverride> overrides;
};

std::string Trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  const size_t b = s.find_last_not_of(" \t");
  return s.substr(a, b - a + 1);
}

// --metrics: "all" (the paper's metrics) or a comma-separated list; each
// --variant "LABEL: block.key=value; block.key=value": the product of both.
std::vector<Variant> ParseVariants(const LinearizeCliOptions& o) {
  std::vector<Variant> metrics;
  if (!o.metrics.empty()) {
    std::vector<std::string> names;
    if (o.metrics == "all") {
      for (MetricId id : PaperMetrics()) names.push_back(std::string(MetricLetter(id)));
    } else {
      size_t start = 0;
      while (start <= o.metrics.size()) {
        const size_t comma = std::min(o.metrics.find(',', start), o.metrics.size());
        names.push_back(Trim(o.metrics.substr(start, comma - start)));
        start = comma + 1;
      }
    }
    for (const std::string& name : names) {
      const PaperMetricChoice c = ResolvePaperMetric(name, "--metrics", "--plugin PATH");
      const std::string type = c.id ? MetricBlockTypeName(*c.id) : c.type;
      const std::string label = c.id ? std::string(MetricLetter(*c.id)) : c.type;
      for (const Variant& v : metrics)
        if (v.label == label) throw InputError("--metrics: '" + label + "' is listed twice");
      metrics.push_back({label, {{"metric", "type", type, "--metrics " + name}}});
    }
  }
  std::vector<Variant> gains;
  for (const std::string& text : o.variants) {
    const size_t colon = text.find(':');
    if (colon == std::string::npos || Trim(text.substr(0, colon)).empty())
      throw InputError("--variant '" + EscapeControlCharacters(text) +
                       "': expected 'LABEL: block.key=value; block.key=value'");
    Variant v;
    v.label = Trim(text.substr(0, colon));
    const std::string body = text.substr(colon + 1);
    size_t start = 0;
    while (start <= body.size()) {
      const size_t semi = std::min(body.find(';', start), body.size());
      const std::string assignment = Trim(body.substr(start, semi - start));
      start = semi + 1;
      if (assignment.empty()) continue;
      DiagramOverride d = DiagramOverride::Parse(assignment);
      d.source = "--variant " + v.label + ": " + assignment;
      v.overrides.push_back(d);
    }
    if (v.overrides.empty())
      throw InputError("--variant '" + v.label + "': no block.key=value after the label");
    for (const Variant& w : gains)
      if (w.label == v.label) throw InputError("--variant: '" + v.label + "' is given twice");
    gains.push_back(v);
  }
  if (metrics.empty() && gains.empty()) return {{"", {}}};
  if (metrics.empty()) return gains;
  if (gains.empty()) return metrics;
  std::vector<Variant> all;
  for (const Variant& m : metrics)
    for (const Variant& g : gains) {
      Variant v{m.label + " " + g.label, m.overrides};
      v.overrides.insert(v.overrides.end(), g.overrides.begin(), g.overrides.end());
      all.push_back(v);
    }
  return all;
}

double ParseTime(const std::string& text) {
  double v = NAN;
  size_t used = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
  }
  if (used != text.size() || !std::isfinite(v) || v < 0)
    throw InputError("--at " + EscapeControlCharacters(text) +
                     ": must be a finite time >= 0 in seconds");
  return v;
}

struct Result {
  Variant variant;
  LinearModel model;
  std::vector<Pole> poles;
  std::string operating_point;
};

Result LinearizeVariant(const LinearizeCliOptions& o, const Variant& variant,
                        const LinearizeOptions& lo_in) {
  LoadOptions load;
  for (const auto& s : o.sets) load.overrides.push_back(DiagramOverride::Parse(s));
  for (const auto& d : variant.overrides) load.overrides.push_back(d);
  DiagramSpec spec = LoadDiagramFile(o.file, load);
  ReportLeftOutParams(spec);
  BuiltDiagram built = BuildDiagram(spec);
  const Diagram& diagram = *built.diagram;
  LinearizeOptions lo = lo_in;
  lo.simulator = spec.simulation.options();
  std::unique_ptr<Context> context;
  std::string where;
  if (o.about == "hover") {
    context = diagram.CreateDefaultContext();
    const HoverPoint h = SetHoverAtGoal(diagram, context.get(), spec.simulation.duration_s);
    char b[200];
    std::snprintf(b, sizeof b, "hover at the goal of '%s': p_W (%g, %g, %g) m, yaw %g rad, t = %g s",
                  h.reference.c_str(), h.p_W.x(), h.p_W.y(), h.p_W.z(), h.yaw_rad, h.time_s);
    where = b;
  } else {
    const double t = o.at.empty() ? 0.0 : ParseTime(o.at);
    if (t > spec.simulation.duration_s)
      throw InputError("--at " + o.at + ": beyond the run's duration (" +
                       FormatParamValue(spec.simulation.duration_s) + " s, " +
                       spec.SimulationWhere("duration_s") +
                       "); raise it with --set simulation.duration_s=T");
    Simulator sim(diagram, nullptr, spec.simulation.options());
    sim.AdvanceTo(t);
    context = sim.context().Clone();
    where = "the run's state at t = " + FormatParamValue(t) + " s";
  }
  std::vector<const OutputPort*> outputs;
  for (const std::string& name : o.outputs) {
    const size_t dot = name.rfind('.');
    if (dot == std::string::npos)
      throw InputError("--outputs '" + name + "': expected block.port");
    outputs.push_back(
        &diagram.GetSubsystemByPath(name.substr(0, dot)).GetOutputPort(name.substr(dot + 1)));
  }
  Result r;
  r.variant = variant;
  r.operating_point = where;
  try {
    r.model = Linearize(diagram, *context, {}, outputs, lo);
  } catch (const InputError& e) {
    std::string what = e.what();
    const size_t hint = what.find("; linearize at an equilibrium");
    if (hint != std::string::npos)
      what = what.substr(0, hint) +
             (o.about == "hover" ? "; give --taylor for a first-order Taylor model here"
                                 : "; try --about hover, or --taylor for a first-order Taylor "
                                   "model here");
    const std::string msg =
        spec.file + (variant.label.empty() ? "" : " (" + variant.label + ")") + ": " + what;
    throw InputError(msg);
  }
  r.poles = Poles(r.model);
  return r;
}

std::string Complex(std::complex<double> c, int digits = 4) {
  char b[64];
  // Parts below 1e-9 1/s are the differences' noise about an exact 0.
  if (std::abs(c.real()) < 1e-9) c.real(0.0);
  if (std::abs(c.imag()) < 1e-9) c.imag(0.0);
  if (std::isinf(c.real())) return "-inf";
  if (c.imag() == 0) std::snprintf(b, sizeof b, "%.*g", digits, c.real());
  else
    std::snprintf(b, sizeof b, "%.*g %s %.*gj", digits, c.real(), c.imag() < 0 ? "-" : "+",
                  digits, std::abs(c.imag()));
  return b;
}

// The poles shown once per conjugate pair (the one with +j), slowest first.
std::vector<Pole> Shown(const std::vector<Pole>& poles) {
  std::vector<Pole> out;
  for (const Pole& p : poles)
    if (!p.overwritten && p.s.imag() > -1e-9) out.push_back(p);
  return out;
}

std::string PoleText(const Pole& p) {
  std::string s = Complex(p.s);
  if (p.s.imag() > 0) {
    const size_t plus = s.find(" + ");
    s = s.substr(0, plus) + " ± " + s.substr(plus + 3);
  }
  return s;
}

// `text` padded with spaces to `width` columns (a "±" is two bytes, one column).
std::string Pad(const std::string& text, size_t width) {
  size_t columns = 0;
  for (unsigned char c : text) columns += (c & 0xC0) != 0x80;
  return text + std::string(columns < width ? width - columns : 1, ' ');
}

std::string Table(const std::vector<Result>& results) {
  std::string out;
  char b[256];
  const LinearModel& m0 = results[0].model;
  out += "operating point: " + results[0].operating_point + "\n";
  if (m0.is_discrete())
    std::snprintf(b, sizeof b,
                  "model: the sampled loop at T = %g s, %d states; s = ln(z) / T\n",
                  m0.period_s, m0.num_states());
  else
    std::snprintf(b, sizeof b, "model: continuous, %d states\n", m0.num_states());
  out += b;
  if (results.size() == 1) {
    const Result& r = results[0];
    std::snprintf(b, sizeof b, "%-28s %12s %10s%s\n", "pole s [1/s]", "wn [rad/s]", "zeta",
                  r.model.is_discrete() ? "   |z|" : "");
    out += b;
    int overwritten = 0;
    for (const Pole& p : r.poles) overwritten += p.overwritten;
    for (const Pole& p : Shown(r.poles)) {
      std::snprintf(b, sizeof b, "%12.4g %10.4f", p.natural_frequency_radps, p.damping_ratio);
      out += Pad(PoleText(p), 28) + b;
      if (r.model.is_discrete()) {
        std::snprintf(b, sizeof b, "   %.6f", std::abs(p.z));
        out += b;
      }
      out += "\n";
    }
    if (overwritten > 0)
      out += std::to_string(overwritten) +
             " more at z = 0: values overwritten at each sample (the holds)\n";
  } else {
    std::vector<std::vector<Pole>> shown;
    size_t rows = 0;
    for (const Result& r : results) {
      shown.push_back(Shown(r.poles));
      rows = std::max(rows, shown.back().size());
    }
    std::string header;
    for (const Result& r : results) header += Pad(r.variant.label, 20);
    while (!header.empty() && header.back() == ' ') header.pop_back();
    out += "poles s [1/s], one per conjugate pair:\n" + header + "\n";
    for (size_t i = 0; i < rows; ++i) {
      std::string line;
      for (const auto& col : shown) line += Pad(i < col.size() ? PoleText(col[i]) : "", 20);
      while (!line.empty() && line.back() == ' ') line.pop_back();
      out += line + "\n";
    }
  }
  return out;
}

nlohmann::json MatrixJson(const Eigen::MatrixXd& M) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index j = 0; j < M.cols(); ++j) row.push_back(M(i, j));
    rows.push_back(row);
  }
  return rows;
}

nlohmann::json ResultJson(const Result& r) {
  const LinearModel& m = r.model;
  nlohmann::json j;
  j["label"] = r.variant.label;
  nlohmann::json sets = nlohmann::json::array();
  for (const auto& d : r.variant.overrides) sets.push_back(d.block + "." + d.key + "=" + d.value);
  j["overrides"] = sets;
  j["operating_point"] = r.operating_point;
  j["time_s"] = m.time_s;
  j["discrete"] = m.is_discrete();
  j["period_s"] = m.period_s;
  j["state_names"] = m.state_names;
  j["output_names"] = m.output_names;
  j["A"] = MatrixJson(m.A);
  j["C"] = MatrixJson(m.C);
  j["f0"] = std::vector<double>(m.f0.data(), m.f0.data() + m.f0.size());
  j["error_estimate"] = m.error_estimate;
  nlohmann::json poles = nlohmann::json::array();
  for (const Pole& p : r.poles) {
    nlohmann::json q;
    q["s"] = p.overwritten ? nlohmann::json(nullptr)
                           : nlohmann::json::array({p.s.real(), p.s.imag()});
    if (m.is_discrete()) q["z"] = {p.z.real(), p.z.imag()};
    q["natural_frequency_radps"] =
        p.overwritten ? nlohmann::json(nullptr) : nlohmann::json(p.natural_frequency_radps);
    q["damping_ratio"] = p.damping_ratio;
    q["overwritten"] = p.overwritten;
    poles.push_back(q);
  }
  j["poles"] = poles;
  return j;
}

std::string CsvNumber(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

std::string PolesCsv(const std::vector<Result>& results) {
  std::string out = "variant,index,s_re,s_im,z_re,z_im,natural_frequency_radps,damping_ratio,"
                    "overwritten\n";
  for (const Result& r : results) {
    int i = 0;
    for (const Pole& p : r.poles) {
      out += "\"" + r.variant.label + "\"," + std::to_string(i++) + ",";
      out += (p.overwritten ? "" : CsvNumber(p.s.real())) + "," +
             (p.overwritten ? "" : CsvNumber(p.s.imag())) + ",";
      out += (r.model.is_discrete() ? CsvNumber(p.z.real()) + "," + CsvNumber(p.z.imag())
                                    : std::string(",")) +
             ",";
      out += (p.overwritten ? "" : CsvNumber(p.natural_frequency_radps)) + "," +
             CsvNumber(p.damping_ratio) + "," + (p.overwritten ? "true" : "false") + "\n";
    }
  }
  return out;
}

std::string MatricesText(const Result& r) {
  const LinearModel& m = r.model;
  std::string out = "\nstates:";
  for (size_t i = 0; i < m.state_names.size(); ++i)
    out += "\n  " + std::to_string(i) + "  " + m.state_names[i];
  out += "\nA (row: the rate or next value of a state; column: a state):\n";
  char b[64];
  for (Eigen::Index i = 0; i < m.A.rows(); ++i) {
    for (Eigen::Index j = 0; j < m.A.cols(); ++j) {
      std::snprintf(b, sizeof b, " %10.4g", m.A(i, j));
      out += b;
    }
    out += "\n";
  }
  std::snprintf(b, sizeof b, "error estimate of the differences: %.2g\n", m.error_estimate);
  out += b;
  return out;
}

void RunLinearize(const LinearizeCliOptions& o) {
  if (!o.about.empty() && o.about != "hover")
    throw InputError("--about '" + EscapeControlCharacters(o.about) +
                     "': the one operating point by name is 'hover'");
  if (!o.about.empty() && !o.at.empty())
    throw InputError("--at and --about hover are two operating points: give one");
  LinearizeOptions lo;
  if (o.holds == "sampled") lo.holds = HoldsMode::kSampled;
  else if (o.holds == "passthrough") lo.holds = HoldsMode::kPassthrough;
  else
    throw InputError("--holds '" + EscapeControlCharacters(o.holds) +
                     "' is not one of: sampled, passthrough");
  lo.taylor = o.taylor;
  const std::string ext = o.out.size() >= 5 ? o.out.substr(o.out.size() - 5) : "";
  const bool json = ext == ".json", csv = o.out.size() >= 4 && o.out.substr(o.out.size() - 4) == ".csv";
  if (!o.out.empty() && !json && !csv)
    throw InputError("--out '" + o.out + "': the name must end in .json or .csv");
  std::vector<Result> results;
  for (const Variant& v : ParseVariants(o)) results.push_back(LinearizeVariant(o, v, lo));
  std::string text = Table(results);
  if (o.matrices)
    for (const Result& r : results) text += MatricesText(r);
  WriteStdout(text);
  if (o.out.empty()) return;
  if (json) {
    nlohmann::json j;
    j["roterr_version"] = ROTERR_VERSION;
    j["git_revision"] = ROTERR_GIT_REVISION;
    j["machine"] = CpuModelName();
    j["file"] = o.file;
    j["sets"] = o.sets;
    j["holds"] = o.holds;
    j["taylor"] = o.taylor;
    nlohmann::json models = nlohmann::json::array();
    for (const Result& r : results) models.push_back(ResultJson(r));
    j["models"] = models;
    WriteFileAtomically(o.out, j.dump(1) + "\n");
  } else {
    WriteFileAtomically(o.out, PolesCsv(results));
  }
  spdlog::info("wrote {}", o.out);
}

}  // namespace

void AddLinearizeCommand(CLI::App& app) {
  static LinearizeCliOptions o;
  auto* c = app.add_subcommand(
      "linearize",
      "Linearize a diagram file about an operating point: the model's poles (damping, "
      "natural frequency), per metric and gain set side by side (docs/analysis.md)");
  c->add_option("file", o.file, "diagram file (JSON, see docs/diagrams.md)")->required();
  c->add_option("--set", o.sets, "override before checking: block.param=value (as for run)")
      ->type_name("BLOCK.PARAM=VALUE");
  c->add_option("--at", o.at,
                "linearize the run's state at time T (default 0: the file's initial state)")
      ->type_name("T");
  c->add_option("--about", o.about,
                "'hover': the plant at rest at the reference's goal position and yaw")
      ->type_name("hover");
  c->add_option("--holds", o.holds,
                "sampled: the discrete loop at the hold period (eigenvalues z, shown as "
                "s = ln z / T); passthrough: the holds as wires, the continuous loop")
      ->capture_default_str();
  c->add_flag("--taylor", o.taylor,
              "a first-order Taylor model where the point is no equilibrium (else an error)");
  c->add_option("--metrics", o.metrics,
                "the block 'metric' as each of these types in turn: letters, names or "
                "registered types, comma-separated, or 'all' (the paper's)")
      ->type_name("LIST");
  c->add_option("--variant", o.variants,
                "a gain set to compare: 'LABEL: block.key=value; block.key=value' "
                "(repeatable; with --metrics, every metric with every variant)")
      ->type_name("'LABEL: SETS'");
  c->add_option("--outputs", o.outputs, "also linearize these outputs (block.port; repeatable)")
      ->type_name("BLOCK.PORT");
  c->add_flag("--matrices", o.matrices, "also print the state names and A");
  c->add_option("--out", o.out,
                "write FILE.json (names, A, C, f0, poles of every model) or FILE.csv (poles)")
      ->type_name("FILE");
  c->callback([]() { RunLinearize(o); });
}

}  // namespace roterr::cli
