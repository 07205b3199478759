// The compiled part of the Python module `roterr` (python/roterr/__init__.py
// wraps it): metrics over NumPy arrays, diagram files, runs and sweeps.
// Simulations release the GIL, so Python threads can run several at once.

#include <pybind11/complex.h>
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <map>
#include <optional>
#include <thread>
#include <memory>
#include <string>
#include <vector>

#include "python_block.h"
#include "roterr/diagrams/operating_point.h"
#include "roterr/framework/linearize.h"
#include "roterr/roterr.h"

namespace py = pybind11;

namespace roterr {
namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// A diagram loaded from a file or text, built, ready to simulate (each
// simulation has its own context).
struct PyDiagram {
  DiagramSpec spec;
  BuiltDiagram built;
};

std::vector<DiagramOverride> Overrides(const std::vector<std::string>& sets) {
  std::vector<DiagramOverride> o;
  for (const std::string& s : sets) o.push_back(DiagramOverride::Parse(s));
  return o;
}

std::shared_ptr<PyDiagram> Build(DiagramSpec spec) {
  auto d = std::make_shared<PyDiagram>();
  d->spec = std::move(spec);
  d->built = BuildDiagram(d->spec);
  return d;
}

// A view of rotations in an array of shape (3, 3), (N, 3, 3), (4,) or
// (N, 4) (quaternions w, x, y, z, normalized); At(i) reads and checks the
// i-th. `what` names the argument in messages.
class Rotations {
 public:
  Rotations(const Array& a, const char* what) : a_(a), what_(what), p_(a.data()) {
    if ((a.ndim() == 2 && a.shape(0) == 3 && a.shape(1) == 3) ||
        (a.ndim() == 3 && a.shape(1) == 3 && a.shape(2) == 3)) {
      quaternions_ = false;
      single_ = a.ndim() == 2;
    } else if ((a.ndim() == 1 && a.shape(0) == 4) || (a.ndim() == 2 && a.shape(1) == 4)) {
      quaternions_ = true;
      single_ = a.ndim() == 1;
    } else {
      std::string s = "(";
      for (py::ssize_t i = 0; i < a.ndim(); ++i)
        s += (i ? ", " : "") + std::to_string(a.shape(i));
      s += a.ndim() == 1 ? ",)" : ")";
      throw InputError(std::string(what) + " has shape " + s +
                       "; expected (3, 3) or (N, 3, 3) rotation matrices, or (4,) or (N, 4) "
                       "quaternions (w, x, y, z)");
    }
    size_ = single_ ? 1 : static_cast<size_t>(a.shape(0));
  }
  size_t size() const { return size_; }
  bool single() const { return single_; }

  Eigen::Matrix3d At(size_t i) const {
    Eigen::Matrix3d M;
    if (quaternions_) {
      const double* q = p_ + 4 * i;
      const double n2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
      if (!(std::isfinite(n2) && n2 > 1e-24))
        throw InputError(Name(i) + ": quaternion (" + FormatParamValue(q[0]) + ", " +
                         FormatParamValue(q[1]) + ", " + FormatParamValue(q[2]) + ", " +
                         FormatParamValue(q[3]) + ") must be finite and non-zero");
      M = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
      return M;
    }
    // Row-major (NumPy) rows into Eigen's matrix.
    const double* m = p_ + 9 * i;
    M << m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8];
    // The cheap test first; RotationProblem (which builds the message) only
    // for a matrix that fails it or is near the tolerance.
    const double err = (M.transpose() * M - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    if (!(M.allFinite() && err < 0.5 * kRotationTolerance && M.determinant() > 0))
      if (const std::string problem = RotationProblem(M); !problem.empty())
        throw InputError(Name(i) + " is not a rotation matrix: " + problem);
    return M;
  }

 private:
  std::string Name(size_t i) const {
    return single_ ? std::string(what_) : std::string(what_) + "[" + std::to_string(i) + "]";
  }
  const Array& a_;
  const char* what_;
  const double* p_;
  bool quaternions_ = false, single_ = false;
  size_t size_ = 0;
};

py::array_t<double> MetricError(const std::string& name, const Array& R_WB, const Array& R_WD,
                                double a_yaw, const std::string& d_yaw) {
  const MetricId id = MetricFromName(name);
  MetricOptions options;
  options.a_yaw = a_yaw;
  if (d_yaw == "sin") {
    options.d_yaw = DYawTerm::kSin;
  } else if (d_yaw == "none") {
    options.d_yaw = DYawTerm::kNone;
  } else {
    throw InputError("d_yaw: '" + d_yaw + "' is not one of: sin, none");
  }
  options.Validate();
  const Rotations B(R_WB, "R_WB"), D(R_WD, "R_WD");
  if (B.size() != D.size() && B.size() != 1 && D.size() != 1)
    throw InputError("R_WB holds " + std::to_string(B.size()) + " rotations and R_WD " +
                     std::to_string(D.size()) + "; give the same number, or one of either");
  // One rotation on a side pairs with each of the other's, an empty batch
  // included (NumPy's broadcasting): the result has the other's count.
  const size_t n = B.size() == 1 ? D.size() : B.size();
  const bool single = B.single() && D.single();
  py::array_t<double> out(single ? std::vector<py::ssize_t>{3}
                                 : std::vector<py::ssize_t>{static_cast<py::ssize_t>(n), 3});
  if (n == 0) return out;  // nothing to read: an empty batch has no element 0
  double* o = out.mutable_data();
  {
    py::gil_scoped_release release;
    // A single rotation on one side is read once.
    const Eigen::Matrix3d B0 = B.At(0), D0 = D.At(0);
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d e = EvalMetric(id, B.size() == 1 ? B0 : (i ? B.At(i) : B0),
                                           D.size() == 1 ? D0 : (i ? D.At(i) : D0), options);
      o[3 * i] = e.x();
      o[3 * i + 1] = e.y();
      o[3 * i + 2] = e.z();
    }
  }
  return out;
}

// The log section's record as {"time": array, column: array, ...}.
py::dict Simulate(const PyDiagram& d, py::object t_end) {
  const double t = t_end.is_none() ? d.spec.simulation.duration_s : t_end.cast<double>();
  if (!(t >= 0) || !std::isfinite(t))
    throw InputError("t_end: must be a finite time >= 0, got " + std::to_string(t));
  if (d.built.diagram->num_input_ports() > 0)
    throw InputError(d.spec.file + ": a diagram with exported inputs cannot run on its own");
  CheckRunSize(d.spec, *d.built.diagram, t);
  auto sim = std::make_unique<Simulator>(*d.built.diagram, nullptr, d.spec.simulation.options());
  {
    py::gil_scoped_release release;
    sim->AdvanceTo(t);
  }
  py::dict out;
  if (d.built.log == nullptr) {
    out["time"] = py::array_t<double>(0);
    return out;
  }
  const Logger& logger = *d.built.log;
  const LogData& log = logger.log(sim->context());
  const py::ssize_t n = log.num_samples();
  py::array_t<double> time(n);
  std::copy(log.times.begin(), log.times.end(), time.mutable_data());
  out["time"] = time;
  const std::vector<std::string> names = logger.column_names();
  for (size_t c = 0; c < names.size(); ++c) {
    py::array_t<double> col(n);
    double* p = col.mutable_data();
    for (py::ssize_t s = 0; s < n; ++s) p[s] = log.at(static_cast<int>(s), static_cast<int>(c));
    out[py::str(names[c])] = col;
  }
  return out;
}

// jobs: 0 (every core) to kMaxJobs, as the CLI's --jobs.
void CheckJobs(int jobs) {
  if (jobs < 0 || jobs > kMaxJobs)
    throw InputError("jobs: must be from 0 (every core) to " + std::to_string(kMaxJobs) +
                     ", got " + std::to_string(jobs));
}

// Whether a sweep's diagrams hold a Python block: a base diagram's block,
// or a value of a ".type" axis.
bool UsesPythonBlocks(const SweepSpec& spec) {
  for (size_t b = 0; b < spec.base_texts.size(); ++b) {
    LoadOptions o;
    o.overrides = spec.fixed;
    o.registry = spec.registry;
    const DiagramSpec d = LoadDiagramString(spec.base_texts[b], spec.base_files[b], o);
    for (const BlockSpec& block : d.blocks)
      if (IsPythonBlockType(block.type->name)) return true;
  }
  for (const SweepAxis& a : spec.axes)
    for (size_t p = 0; p < a.paths.size(); ++p) {
      const std::string& path = a.paths[p];
      if (path.size() < 5 || path.compare(path.size() - 5, 5, ".type") != 0) continue;
      for (const std::vector<std::string>& s : a.settings) {
        std::string v = s.size() > p ? s[p] : s.front();
        if (v.size() >= 2 && v.front() == '"' && v.back() == '"') v = v.substr(1, v.size() - 2);
        if (IsPythonBlockType(v)) return true;
      }
    }
  return false;
}

// Threads for `jobs`: 0 is every core, or one when Python blocks run (their
// calls take the GIL in turn, and on two threads the hand-over of the GIL
// made a sweep 3x slower than on one: docs/python.md).
int Threads(int jobs, bool python_blocks) {
  if (jobs > 0) return jobs;
  if (python_blocks) return 1;
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

// The sweep's rows as CSV text (the bytes `roterr sweep` writes).
std::string SweepCsv(const std::string& path, const std::vector<std::string>& sets, int jobs,
                     int64_t limit) {
  CheckJobs(jobs);
  if (limit < 0) throw InputError("limit: must be 0 (every run) or more, got " +
                                  std::to_string(limit));
  const SweepSpec spec = LoadSweepFile(path, Overrides(sets));
  const SweepRunner runner(spec);
  const int threads = Threads(jobs, UsesPythonBlocks(spec));
  const int64_t n = limit > 0 ? std::min(limit, spec.num_runs) : spec.num_runs;
  std::vector<int64_t> indices(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) indices[static_cast<size_t>(i)] = i;
  std::map<int64_t, std::string> lines;
  {
    py::gil_scoped_release release;
    RunParallel(runner, indices, threads, nullptr,
                [&](int64_t i, const RunMeasures& m) { lines[i] = runner.RowLine(i, m); });
  }
  std::string text = runner.HeaderLine();
  for (const auto& [i, l] : lines) text += l;
  return text;
}

py::list Reproduce(const std::string& plant_name, int jobs,
                   const std::vector<std::string>& controllers,
                   const std::vector<std::string>& metrics) {
  CheckJobs(jobs);
  PlantType plant;
  if (plant_name == "rigid_body") {
    plant = PlantType::kRigidBody;
  } else if (plant_name == "simbody") {
    plant = PlantType::kSimbody;
  } else {
    throw InputError("plant: '" + plant_name + "' is not one of: rigid_body, simbody");
  }
  const std::vector<ExperimentSpec> experiments = PaperExperiments();
  // The metrics: Table I's (default), or letters, names and registered
  // block types (a plugin's, a Python class's) in the caller's order.
  std::vector<std::optional<MetricId>> ids;
  std::vector<std::string> types;
  for (size_t k = 0; k < metrics.size(); ++k) {
    const std::string& name = metrics[k];
    if (std::find(metrics.begin(), metrics.begin() + k, name) != metrics.begin() + k)
      throw InputError("metrics: '" + name + "' is listed twice");
    const PaperMetricChoice r = ResolvePaperMetric(
        name, "metrics", "roterr.load_plugin; a Python class: roterr.register_block");
    ids.push_back(r.id);
    types.push_back(r.type);
  }
  if (metrics.empty())
    for (MetricId m : PaperMetrics()) {
      ids.push_back(m);
      types.push_back("");
    }
  std::vector<CascadeConfig> configs;
  std::vector<std::pair<const ExperimentSpec*, MetricId>> which;
  std::vector<size_t> config_row;  // each config's place among the rows
  std::vector<DiagramSpec> type_specs;
  std::vector<std::pair<const ExperimentSpec*, size_t>> type_which;  // and its row
  size_t row = 0;
  for (const ExperimentSpec& e : experiments)
    for (size_t k = 0; k < ids.size(); ++k, ++row) {
      if (ids[k]) {
        configs.push_back(PaperConfig(e, *ids[k], plant));
        which.push_back({&e, *ids[k]});
        config_row.push_back(row);
      } else {
        type_specs.push_back(LoadBuiltInPaperDiagram(e.key, types[k], plant));
        type_which.push_back({&e, row});
      }
    }
  const size_t n_rows = row;
  // Other controllers (docs/controllers.md): the built-in files with
  // controller.type set, the file's metric E observing.
  std::vector<DiagramSpec> specs;
  std::vector<std::pair<const ExperimentSpec*, std::string>> others;
  bool python_controllers = false;
  for (const std::string& c : controllers) python_controllers |= IsPythonBlockType(c);
  for (size_t k = 0; k < controllers.size(); ++k) {
    const std::string& c = controllers[k];
    const auto& names = ControllerNames();
    if (std::find(names.begin(), names.end(), c) == names.end() &&
        ProjectBlocks().Find(c) == nullptr)
      throw InputError("controllers: '" + c + "' is not a controller; they are: " +
                       JoinNames(names) + ", or a block type with the paper controller's ports "
                       "(a plugin's, a roterr.LeafSystem class)");
    if (std::find(controllers.begin(), controllers.begin() + k, c) != controllers.begin() + k)
      throw InputError("controllers: '" + c + "' is listed twice");
    if (c == "paper") continue;
    for (const ExperimentSpec& e : experiments) {
      specs.push_back(LoadBuiltInPaperDiagram(e.key, MetricId::kE, plant, c));
      others.push_back({&e, c});
    }
  }
  bool python_blocks = false;
  for (const std::string& t : types) python_blocks = python_blocks || IsPythonBlockType(t);
  std::vector<CascadeRun> config_runs, type_runs, other_runs;
  {
    py::gil_scoped_release release;
    config_runs = RunAll(configs, jobs > 0 ? jobs : 2);
    type_runs = RunAllCascadeDiagrams(type_specs, jobs > 0 ? jobs : python_blocks ? 1 : 2);
    other_runs = RunAllCascadeDiagrams(specs, jobs > 0 ? jobs : python_controllers ? 1 : 2);
  }
  // The paper's law's rows in experiment-then-metric order, then the other
  // controllers'.
  std::vector<CascadeRun> runs(n_rows);
  std::vector<const ExperimentSpec*> run_experiment(n_rows);
  for (size_t i = 0; i < config_runs.size(); ++i) {
    runs[config_row[i]] = std::move(config_runs[i]);
    run_experiment[config_row[i]] = which[i].first;
  }
  for (size_t i = 0; i < type_runs.size(); ++i) {
    runs[type_which[i].second] = std::move(type_runs[i]);
    run_experiment[type_which[i].second] = type_which[i].first;
  }
  for (size_t i = 0; i < other_runs.size(); ++i) {
    runs.push_back(std::move(other_runs[i]));
    run_experiment.push_back(others[i].first);
  }
  py::list rows;
  for (size_t i = 0; i < runs.size(); ++i) {
    const RunSummary s = Summarize(*run_experiment[i], runs[i]);
    const bool paper = i < n_rows;
    py::dict r;
    r["experiment"] = s.experiment;
    r["controller"] = paper ? std::string("paper") : others[i - n_rows].second;
    r["metric"] = paper ? s.metric_label : std::string();
    r["roll_settling_s"] = s.roll_settling_s;
    r["max_tilt_error_deg"] = s.max_tilt_error_deg;
    r["max_abs_x_m"] = s.max_abs_x_m;
    r["max_line_deviation_m"] = s.max_line_deviation_m;
    r["time_to_0p1m_s"] = s.time_to_0p1m_s;
    r["final_position_error_m"] = s.final_position_error_m;
    r["final_yaw_error_deg"] = s.final_yaw_error_deg;
    r["wall_time_s"] = s.wall_time_s;
    rows.append(r);
  }
  return rows;
}

py::dict PluginDict(const PluginInfo& p) {
  py::dict d;
  d["name"] = p.name;
  d["version"] = p.version;
  d["path"] = p.path;
  d["content_hash"] = p.content_hash;
  d["types"] = p.types;
  return d;
}

// roterr.summarize: the run measures (RunMeasures, as `roterr run` and the
// sweeps compute them) of a run given as arrays of samples, through the
// same MeasureAccumulator.
py::dict SummarizeSamples(const Array& time, const Array& p_W, const Array& R_WB,
                          const Array& R_WD, const Array& p_ref_W, py::object thrust_N,
                          py::object saturated, double yaw_rad, const py::dict& settings) {
  if (time.ndim() != 1) throw InputError("summarize: time must be 1-D, got " +
                                         std::to_string(time.ndim()) + "-D");
  const py::ssize_t n = time.shape(0);
  auto rows = [&](const Array& a, const char* what, py::ssize_t cols) {
    if (a.ndim() != 2 || a.shape(0) != n || a.shape(1) != cols)
      throw InputError(std::string("summarize: ") + what + " must have shape (" +
                       std::to_string(n) + ", " + std::to_string(cols) + "), one row per time");
  };
  rows(p_W, "p_W", 3);
  const Rotations B(R_WB, "R_WB"), D(R_WD, "R_WD");
  if (B.size() != static_cast<size_t>(n) || D.size() != static_cast<size_t>(n))
    throw InputError("summarize: R_WB and R_WD must hold one rotation per time (" +
                     std::to_string(n) + "), got " + std::to_string(B.size()) + " and " +
                     std::to_string(D.size()));
  const bool moving = p_ref_W.ndim() == 2;
  if (moving) {
    rows(p_ref_W, "reference", 3);
  } else if (p_ref_W.ndim() != 1 || p_ref_W.shape(0) != 3) {
    throw InputError("summarize: reference must be a position (3,) or one per time (" +
                     std::to_string(n) + ", 3)");
  }
  Array thrust, sat;
  if (!thrust_N.is_none()) {
    thrust = thrust_N.cast<Array>();
    if (thrust.ndim() != 1 || thrust.shape(0) != n)
      throw InputError("summarize: thrust_N must have one value per time (" +
                       std::to_string(n) + ")");
  }
  if (!saturated.is_none()) {
    sat = saturated.cast<Array>();
    if (sat.ndim() != 1 || sat.shape(0) != n)
      throw InputError("summarize: saturated must have one value per time (" +
                       std::to_string(n) + ")");
  }
  if (n == 0) throw InputError("summarize: the log holds no sample");
  MeasureSettings ms;
  for (auto item : settings) {
    const std::string key = py::str(item.first);
    const double v = item.second.cast<double>();
    if (key == "position_tolerance_m") ms.position_tolerance_m = v;
    else if (key == "tilt_tolerance_deg") ms.tilt_tolerance_deg = v;
    else if (key == "bound_m") ms.bound_m = v;
    else if (key == "startup_s") ms.startup_s = v;
    else if (key == "tube_m") ms.tube_m = v;
    else throw InputError("summarize: unknown setting '" + key + "'; the settings are: "
                          "position_tolerance_m, tilt_tolerance_deg, bound_m, startup_s, tube_m");
    if (!std::isfinite(v) || v < 0)
      throw InputError("summarize: " + key + " must be finite and >= 0, got " + FormatNumber(v));
  }
  const double* t = time.data();
  const double* p = p_W.data();
  const double* r = p_ref_W.data();
  const Eigen::Vector3d goal_W = moving ? Eigen::Vector3d(r[3 * (n - 1)], r[3 * (n - 1) + 1],
                                                          r[3 * (n - 1) + 2])
                                        : Eigen::Vector3d(r[0], r[1], r[2]);
  MeasureAccumulator acc(ms, goal_W, yaw_rad);
  for (py::ssize_t i = 0; i < n; ++i) {
    if (i > 0 && !(t[i] > t[i - 1]))
      throw InputError("summarize: time must increase, but time[" + std::to_string(i) + "] = " +
                       FormatNumber(t[i]) + " after " + FormatNumber(t[i - 1]));
    MeasureSample s;
    s.t = t[i];
    s.p_W = Eigen::Vector3d(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
    s.R_WB = B.At(static_cast<size_t>(i));
    s.R_WD = D.At(static_cast<size_t>(i));
    s.p_ref_W = moving ? Eigen::Vector3d(r[3 * i], r[3 * i + 1], r[3 * i + 2]) : goal_W;
    s.thrust_N = thrust_N.is_none() ? 0.0 : thrust.data()[i];
    s.saturated = saturated.is_none() ? false : sat.data()[i] != 0.0;
    if (!acc.Add(s)) break;
  }
  const RunMeasures m = acc.Finish();
  py::dict out;
  for (const RunMeasures::Field& f : RunMeasures::Fields()) {
    if (f.flag != nullptr) {
      out[f.name] = m.*f.flag;
    } else if (f.number != nullptr) {
      out[f.name] = m.*f.number;
    } else {
      out[f.name] = m.*f.text;
    }
  }
  return out;
}

}  // namespace
}  // namespace roterr

PYBIND11_MODULE(_core, m) {
  using namespace roterr;
  m.doc() = "roterr's compiled core; use the package `roterr`.";
  m.attr("__version__") = ROTERR_VERSION;
  m.attr("git_revision") = ROTERR_GIT_REVISION;
  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  static py::exception<SimulationError> simulation_error(m, "SimulationError",
                                                         PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const PythonKeyboardInterrupt&) {
      PyErr_SetNone(PyExc_KeyboardInterrupt);
    } catch (const DiagramError& e) {
      py::object exc = py::handle(input_error.ptr())(e.what());
      exc.attr("file") = e.file();
      exc.attr("where") = e.where();
      exc.attr("detail") = e.detail();
      PyErr_SetObject(input_error.ptr(), exc.ptr());
    } catch (const InputError& e) {
      py::object exc = py::handle(input_error.ptr())(e.what());
      exc.attr("file") = py::none();
      exc.attr("where") = py::none();
      exc.attr("detail") = e.what();
      PyErr_SetObject(input_error.ptr(), exc.ptr());
    } catch (const SimulationError& e) {
      PyErr_SetString(simulation_error.ptr(), e.what());
    }
  });

  m.def("metric_names", [] {
    std::vector<std::string> names;
    for (MetricId id : kAllMetricIds) names.emplace_back(MetricLetter(id));
    return names;
  });
  m.def("metric_long_name", [](const std::string& name) {
    return std::string(MetricName(MetricFromName(name)));
  });
  m.def("metric_error", &MetricError, py::arg("name"), py::arg("R_WB"), py::arg("R_WD"),
        py::arg("a_yaw") = 0.5, py::arg("d_yaw") = "sin");

  py::class_<PyDiagram, std::shared_ptr<PyDiagram>>(m, "Diagram")
      .def("to_json", [](const PyDiagram& d) { return SaveDiagramJson(d.spec); })
      .def("dot", [](const PyDiagram& d) { return ToDot(*d.built.diagram); })
      .def_property_readonly("file", [](const PyDiagram& d) { return d.spec.file; })
      .def_property_readonly("description", [](const PyDiagram& d) { return d.spec.description; })
      .def_property_readonly("blocks", [](const PyDiagram& d) { return d.spec.block_names(); })
      .def_property_readonly("duration_s",
                             [](const PyDiagram& d) { return d.spec.simulation.duration_s; })
      .def_property_readonly("log_columns", [](const PyDiagram& d) {
        std::vector<std::string> c = {"time"};
        if (d.built.log != nullptr)
          for (const std::string& n : d.built.log->column_names()) c.push_back(n);
        return c;
      });
  m.def("load_diagram", [](const std::string& path, const std::vector<std::string>& sets) {
    LoadOptions o;
    o.overrides = Overrides(sets);
    return Build(LoadDiagramFile(path, o));
  });
  m.def("load_diagram_string", [](const std::string& text, const std::string& name,
                                  const std::vector<std::string>& sets) {
    LoadOptions o;
    o.overrides = Overrides(sets);
    return Build(LoadDiagramString(text, name, o));
  });
  m.def(
      "linearize",
      [](const PyDiagram& d, const std::string& about, std::optional<double> at,
         const std::string& holds, bool taylor, const std::vector<std::string>& outputs) {
        const Diagram& diagram = *d.built.diagram;
        LinearizeOptions lo;
        if (holds == "sampled") lo.holds = HoldsMode::kSampled;
        else if (holds == "passthrough") lo.holds = HoldsMode::kPassthrough;
        else throw InputError("linearize: holds='" + holds + "' is not one of: sampled, passthrough");
        lo.taylor = taylor;
        lo.simulator = d.spec.simulation.options();
        std::unique_ptr<Context> context;
        if (about == "hover") {
          if (at) throw InputError("linearize: give at= or about='hover', not both");
          context = diagram.CreateDefaultContext();
          SetHoverAtGoal(diagram, context.get(), d.spec.simulation.duration_s);
        } else if (about.empty()) {
          const double t = at.value_or(0.0);
          if (!std::isfinite(t) || t < 0)
            throw InputError("linearize: at=" + FormatParamValue(t) + " must be finite and >= 0");
          if (t > d.spec.simulation.duration_s)
            throw InputError("linearize: at=" + FormatParamValue(t) + " is beyond the run's duration (" +
                             FormatParamValue(d.spec.simulation.duration_s) +
                             " s); raise simulation.duration_s to go further");
          py::gil_scoped_release release;
          Simulator sim(diagram, nullptr, d.spec.simulation.options());
          sim.AdvanceTo(t);
          context = sim.context().Clone();
        } else {
          throw InputError("linearize: about='" + about + "': the one named point is 'hover'");
        }
        std::vector<const OutputPort*> ports;
        for (const std::string& name : outputs) {
          const size_t dot = name.rfind('.');
          if (dot == std::string::npos)
            throw InputError("linearize: output '" + name + "': expected 'block.port'");
          ports.push_back(&diagram.GetSubsystemByPath(name.substr(0, dot))
                               .GetOutputPort(name.substr(dot + 1)));
        }
        LinearModel m;
        {
          py::gil_scoped_release release;
          m = Linearize(diagram, *context, {}, ports, lo);
        }
        const std::vector<Pole> poles = Poles(m);
        py::array_t<std::complex<double>> s(static_cast<py::ssize_t>(poles.size())),
            z(static_cast<py::ssize_t>(poles.size()));
        py::array_t<double> wn(static_cast<py::ssize_t>(poles.size())),
            zeta(static_cast<py::ssize_t>(poles.size()));
        for (size_t i = 0; i < poles.size(); ++i) {
          s.mutable_at(i) = poles[i].s;
          z.mutable_at(i) = poles[i].z;
          wn.mutable_at(i) = poles[i].natural_frequency_radps;
          zeta.mutable_at(i) = poles[i].damping_ratio;
        }
        py::dict out;
        out["A"] = py::cast(m.A);
        out["C"] = py::cast(m.C);
        out["f0"] = py::cast(m.f0);
        out["y0"] = py::cast(m.y0);
        out["state_names"] = m.state_names;
        out["output_names"] = m.output_names;
        out["period_s"] = m.period_s;
        out["time_s"] = m.time_s;
        out["error_estimate"] = m.error_estimate;
        out["poles"] = s;
        out["z"] = z;
        out["natural_frequency_radps"] = wn;
        out["damping_ratio"] = zeta;
        return out;
      },
      py::arg("diagram"), py::arg("about"), py::arg("at"), py::arg("holds"), py::arg("taylor"),
      py::arg("outputs"));
  m.def(
      "lqr",
      [](const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
         const Eigen::MatrixXd& R, bool discrete) {
        const LqrResult r = discrete ? DiscreteLqr(A, B, Q, R) : Lqr(A, B, Q, R);
        return py::make_tuple(r.K, r.S);
      },
      py::arg("A"), py::arg("B"), py::arg("Q"), py::arg("R"), py::arg("discrete"));
  m.def("simulate", &Simulate, py::arg("diagram"), py::arg("t_end") = py::none());
  m.def("sweep_csv", &SweepCsv, py::arg("path"), py::arg("sets"), py::arg("jobs"),
        py::arg("limit"));
  m.def("reproduce", &Reproduce, py::arg("plant"), py::arg("jobs"), py::arg("controllers"),
        py::arg("metrics"));
  m.def("load_plugin", [](const std::string& path) { return PluginDict(LoadPlugin(path)); },
        py::arg("path"));
  m.def("loaded_plugins", [] {
    py::list l;
    for (const PluginInfo& p : LoadedPlugins()) l.append(PluginDict(p));
    return l;
  });
  m.def("summarize", &SummarizeSamples, py::arg("time"), py::arg("p_W"), py::arg("R_WB"),
        py::arg("R_WD"), py::arg("p_ref_W"), py::arg("thrust_N"), py::arg("saturated"),
        py::arg("yaw_rad"), py::arg("settings"));
  m.def("measure_settings", [] {
    const MeasureSettings d;
    py::dict s;
    s["position_tolerance_m"] = d.position_tolerance_m;
    s["tilt_tolerance_deg"] = d.tilt_tolerance_deg;
    s["bound_m"] = d.bound_m;
    s["startup_s"] = d.startup_s;
    s["tube_m"] = d.tube_m;
    return s;
  });
  BindPythonBlocks(m);
}
