// The compiled part of the Python module `roterr` (python/roterr/__init__.py
// wraps it): metrics over NumPy arrays, diagram files, runs and sweeps.
// Simulations release the GIL, so Python threads can run several at once.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <map>
#include <thread>
#include <memory>
#include <string>
#include <vector>

#include "roterr/roterr.h"

namespace py = pybind11;

namespace roterr {
namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// A diagram loaded from a file or text, built, ready to simulate (each
// simulation has its own context).
struct PyDiagram {
  std::shared_ptr<BlockRegistry> registry;  // set for diagrams with Python blocks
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

// KeyboardInterrupt inside Python code the simulator called: a
// SimulationError so that the simulator passes it on untouched, turned back
// into KeyboardInterrupt at the module's edge.
struct PythonKeyboardInterrupt : SimulationError {
  PythonKeyboardInterrupt() : SimulationError("KeyboardInterrupt") {}
};

// A metric written in Python: e_R_B = f(R_WB, R_WD), 3x3 NumPy arrays in,
// three numbers out. Each evaluation takes the GIL, so it is slow (docs/
// python.md measures it); for prototyping a metric before writing it in C++.
class PythonMetric final : public LeafSystem {
 public:
  explicit PythonMetric(py::object f) : f_(std::move(f)) {
    R_WB_ = &DeclareRotationInputPort("R_WB");
    R_WD_ = &DeclareRotationInputPort("R_WD");
    DeclareVectorOutputPort("e_R_B", 3, &PythonMetric::Calc, PortDeps::All(), {"x", "y", "z"});
  }
  ~PythonMetric() override {
    py::gil_scoped_acquire gil;
    f_ = py::object();
  }
  std::string type_name() const override { return "python_metric"; }

 private:
  void Calc(const LeafContext& c, VectorOut e) const {
    const Eigen::Matrix3d B = R_WB_->EvalRotation(c), D = R_WD_->EvalRotation(c);
    py::gil_scoped_acquire gil;
    auto to_numpy = [](const Eigen::Matrix3d& M) {
      py::array_t<double> a({3, 3});
      double* p = a.mutable_data();
      for (int r = 0; r < 3; ++r)
        for (int col = 0; col < 3; ++col) p[3 * r + col] = M(r, col);
      return a;
    };
    py::object out;
    try {
      out = f_(to_numpy(B), to_numpy(D));
    } catch (py::error_already_set& err) {
      // Ctrl-C stays Ctrl-C: raised again as KeyboardInterrupt, not a
      // failed run.
      if (err.matches(PyExc_KeyboardInterrupt)) throw PythonKeyboardInterrupt();
      throw SimulationError("block '" + PathName() + "': the Python metric raised " +
                            std::string(err.what()));
    }
    Array v;
    try {
      v = out.cast<Array>();
    } catch (const py::cast_error&) {
      throw SimulationError("block '" + PathName() +
                            "': the Python metric must return 3 numbers, got " +
                            std::string(py::str(py::type::of(out).attr("__name__"))));
    }
    if (v.size() != 3)
      throw SimulationError("block '" + PathName() +
                            "': the Python metric must return 3 numbers, got " +
                            std::to_string(v.size()));
    for (int i = 0; i < 3; ++i) e[i] = v.data()[i];
  }
  py::object f_;
  const InputPort *R_WB_, *R_WD_;
};

// A diagram whose metric block (any block of a metric type, or `block`) is
// the Python callable `f`.
std::shared_ptr<PyDiagram> LoadWithPythonMetric(const std::string& path,
                                                std::vector<std::string> sets, py::object f,
                                                const std::string& block) {
  if (!PyCallable_Check(f.ptr()))
    throw InputError("metric: expected a callable f(R_WB, R_WD) -> e_R_B, got " +
                     std::string(py::str(py::type::of(f).attr("__name__"))));
  auto registry = std::make_shared<BlockRegistry>();
  AddProjectBlocks(registry.get());
  registry->Add<MetricParams>(
      "python_metric",
      "A metric written in Python (roterr.load_diagram(..., metric=f)): e_R_B = f(R_WB, R_WD).",
      [f](const MetricParams&) { return std::make_unique<PythonMetric>(f); });
  sets.push_back(block + ".type=python_metric");
  LoadOptions o;
  o.overrides = Overrides(sets);
  o.registry = registry.get();
  auto d = Build(LoadDiagramFile(path, o));
  d->registry = registry;  // the blocks' type descriptions outlive the load
  return d;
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

// The sweep's rows as CSV text (the bytes `roterr sweep` writes).
std::string SweepCsv(const std::string& path, const std::vector<std::string>& sets, int jobs,
                     int64_t limit) {
  CheckJobs(jobs);
  if (limit < 0) throw InputError("limit: must be 0 (every run) or more, got " +
                                  std::to_string(limit));
  const SweepSpec spec = LoadSweepFile(path, Overrides(sets));
  const SweepRunner runner(spec);
  const int64_t n = limit > 0 ? std::min(limit, spec.num_runs) : spec.num_runs;
  std::vector<int64_t> indices(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) indices[static_cast<size_t>(i)] = i;
  std::map<int64_t, std::string> lines;
  {
    py::gil_scoped_release release;
    RunParallel(runner, indices, jobs > 0 ? jobs : static_cast<int>(std::max(
                                                      1u, std::thread::hardware_concurrency())),
                nullptr, [&](int64_t i, const RunMeasures& m) { lines[i] = runner.RowLine(i, m); });
  }
  std::string text = runner.HeaderLine();
  for (const auto& [i, l] : lines) text += l;
  return text;
}

py::list Reproduce(const std::string& plant_name, int jobs,
                   const std::vector<std::string>& controllers) {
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
  std::vector<CascadeConfig> configs;
  std::vector<std::pair<const ExperimentSpec*, MetricId>> which;
  for (const ExperimentSpec& e : experiments)
    for (MetricId m : PaperMetrics()) {
      configs.push_back(PaperConfig(e, m, plant));
      which.push_back({&e, m});
    }
  // Other controllers (docs/controllers.md): the built-in files with
  // controller.type set, the file's metric E observing.
  std::vector<DiagramSpec> specs;
  std::vector<std::pair<const ExperimentSpec*, std::string>> others;
  for (size_t k = 0; k < controllers.size(); ++k) {
    const std::string& c = controllers[k];
    const auto& names = ControllerNames();
    if (std::find(names.begin(), names.end(), c) == names.end())
      throw InputError("controllers: '" + c + "' is not a controller; they are: " +
                       JoinNames(names));
    if (std::find(controllers.begin(), controllers.begin() + k, c) != controllers.begin() + k)
      throw InputError("controllers: '" + c + "' is listed twice");
    if (c == "paper") continue;
    for (const ExperimentSpec& e : experiments) {
      specs.push_back(LoadBuiltInPaperDiagram(e.key, MetricId::kE, plant, c));
      others.push_back({&e, c});
    }
  }
  std::vector<CascadeRun> runs, other_runs;
  {
    py::gil_scoped_release release;
    runs = RunAll(configs, jobs > 0 ? jobs : 2);
    other_runs = RunAllCascadeDiagrams(specs, jobs > 0 ? jobs : 2);
  }
  for (size_t i = 0; i < other_runs.size(); ++i) {
    runs.push_back(std::move(other_runs[i]));
    which.push_back({others[i].first, MetricId::kE});
  }
  py::list rows;
  for (size_t i = 0; i < runs.size(); ++i) {
    const RunSummary s = Summarize(*which[i].first, runs[i]);
    const bool paper = i < configs.size();
    py::dict r;
    r["experiment"] = s.experiment;
    r["controller"] = paper ? std::string("paper") : others[i - configs.size()].second;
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
  m.def("load_diagram_with_python_metric", &LoadWithPythonMetric, py::arg("path"),
        py::arg("sets"), py::arg("metric"), py::arg("block"));
  m.def("simulate", &Simulate, py::arg("diagram"), py::arg("t_end") = py::none());
  m.def("sweep_csv", &SweepCsv, py::arg("path"), py::arg("sets"), py::arg("jobs"),
        py::arg("limit"));
  m.def("reproduce", &Reproduce, py::arg("plant"), py::arg("jobs"), py::arg("controllers"));
}
