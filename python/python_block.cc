#include "python_block.h"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>
#include <map>

#include "roterr/blocks/rotation_metrics.h"
#include "roterr/diagrams/block_types.h"
#include "roterr/diagrams/plugins.h"
#include "roterr/framework/errors.h"

namespace py = pybind11;

namespace roterr {
namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

class PythonBlock;

// What a calc's context argument sees: valid only during that call (a
// Python object may outlive it; reading it afterwards is an error).
struct ContextView {
  const LeafContext* context = nullptr;
  const PythonBlock* block = nullptr;
};

// roterr.BlockContext.
class BlockContext {
 public:
  explicit BlockContext(std::shared_ptr<ContextView> view) : view_(std::move(view)) {}
  const LeafContext& context() const;
  const PythonBlock& block() const;

 private:
  std::shared_ptr<ContextView> view_;
};

std::string ShapeText(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

std::string TypeName(const py::handle& o) {
  return py::str(py::type::of(o).attr("__name__"));
}

// The first line of a Python exception's text (pybind11 appends the
// traceback on later lines).
std::string FirstLine(const std::string& s) { return s.substr(0, s.find('\n')); }

class PythonBlock final : public LeafSystem {
 public:
  PythonBlock(py::object instance, std::shared_ptr<const PythonType> type,
              const PythonBlockParams& params)
      : instance_(std::move(instance)), type_(std::move(type)) {
    const py::object decl_obj = py::getattr(instance_, "_roterr_declarations", py::none());
    if (decl_obj.is_none())
      throw InputError(type_->class_name + ".__init__ must call super().__init__() (it "
                       "declares nothing roterr can see)");
    const py::dict decl = decl_obj.cast<py::dict>();
    DeclareParametersWithSchema(params, type_->schema.get());
    for (const py::handle& h : decl["inputs"].cast<py::list>()) {
      const py::tuple t = h.cast<py::tuple>();
      const std::string kind = t[0].cast<std::string>();
      const std::string name = t[1].cast<std::string>();
      const InputPort* port =
          kind == "rotation"
              ? &DeclareRotationInputPort(name)
              : &DeclareVectorInputPort(name, t[2].cast<int>(),
                                        t[3].cast<std::vector<std::string>>());
      const std::string unit = t[4].cast<std::string>();
      if (!unit.empty()) SetUnit(*port, unit);
      inputs_.push_back(port);
    }
    if (!decl["continuous"].is_none()) {
      const py::tuple t = decl["continuous"].cast<py::tuple>();
      const auto x0 = t[0].cast<std::vector<double>>();
      DeclareContinuousState(Eigen::Map<const Eigen::VectorXd>(x0.data(), x0.size()),
                             t[2].cast<std::vector<std::string>>());
      derivatives_ = t[1];
    }
    if (!decl["discrete"].is_none()) {
      const py::tuple t = decl["discrete"].cast<py::tuple>();
      const auto x0 = t[0].cast<std::vector<double>>();
      const double period = t[2].cast<double>(), offset = t[3].cast<double>();
      if (!(std::isfinite(period) && period > 0) || !(std::isfinite(offset) && offset >= 0))
        throw InputError(type_->class_name + ".declare_discrete_state: period_s (" +
                         FormatNumber(period) + ") must be finite and > 0, offset_s (" +
                         FormatNumber(offset) + ") finite and >= 0");
      DeclareDiscreteState(Eigen::Map<const Eigen::VectorXd>(x0.data(), x0.size()),
                           t[4].cast<std::vector<std::string>>());
      DeclarePeriodicDiscreteUpdate(period, offset, &PythonBlock::Update);
      update_ = t[1];
    }
    for (const py::handle& h : decl["outputs"].cast<py::list>()) {
      const py::tuple t = h.cast<py::tuple>();
      Output out;
      out.rotation = t[0].cast<std::string>() == "rotation";
      out.name = t[1].cast<std::string>();
      out.size = t[2].cast<int>();
      out.calc = t[3];
      PortDeps deps = PortDeps::All();
      if (!t[4].is_none()) {
        deps = PortDeps::On({});
        for (const std::string& n : t[4].cast<std::vector<std::string>>())
          deps.inputs.push_back(InputIndex(n, "output '" + out.name + "': depends_on"));
      }
      const size_t k = outputs_.size();
      outputs_.push_back(out);
      const OutputPort& port = DeclareOutputPortFunction(
          out.name, out.rotation ? PortType::kRotation : PortType::kVector, out.size,
          [this, k](const LeafContext& c, double* y) { CalcOutput(k, c, y); }, deps,
          t[5].cast<std::vector<std::string>>());
      const std::string unit = t[6].cast<std::string>();
      if (!unit.empty()) SetUnit(port, unit);
    }
  }
  ~PythonBlock() override {
    py::gil_scoped_acquire gil;
    instance_ = py::object();
    derivatives_ = py::object();
    update_ = py::object();
    for (Output& o : outputs_) o.calc = py::object();
  }
  std::string type_name() const override { return type_->name; }

  int InputIndex(const std::string& name, const std::string& what) const {
    for (size_t i = 0; i < inputs_.size(); ++i)
      if (inputs_[i]->name() == name) return static_cast<int>(i);
    std::string names;
    for (const InputPort* p : inputs_) names += (names.empty() ? "" : ", ") + p->name();
    throw InputError(Who() + ": " + what + ": no input '" + name + "'; its inputs are: " +
                     (names.empty() ? "(none)" : names));
  }
  const InputPort& input(int i) const { return *inputs_[static_cast<size_t>(i)]; }
  std::string Who() const {
    const std::string path = PathName();
    return "block '" + (path.empty() ? type_->name : path) + "' (Python " + type_->class_name +
           ")";
  }

 private:
  struct Output {
    std::string name;
    int size = 0;
    bool rotation = false;
    py::object calc;
  };

  // Calls f(context) with the GIL; a Python exception becomes an
  // InputError naming the block and `what`.
  py::object Call(const py::object& f, const LeafContext& c, const std::string& what) const {
    auto view = std::make_shared<ContextView>(ContextView{&c, this});
    py::object result;
    try {
      result = f(BlockContext(view));
    } catch (py::error_already_set& e) {
      view->context = nullptr;
      if (e.matches(PyExc_KeyboardInterrupt)) throw PythonKeyboardInterrupt();
      throw InputError(Who() + ": " + what + " raised " + FirstLine(e.what()));
    }
    view->context = nullptr;
    return result;
  }

  // Checks a calc's result (size, shape, finite; a rotation) and writes it.
  void Store(const py::object& r, int size, bool rotation, double* out, const std::string& what,
             const LeafContext& c) const {
    Array a;
    try {
      a = r.cast<Array>();
    } catch (const py::cast_error&) {
      throw InputError(Who() + ": " + what + " must return " +
                       (rotation ? std::string("a 3x3 rotation matrix")
                                 : std::to_string(size) + " numbers") +
                       ", got " + TypeName(r));
    } catch (py::error_already_set& e) {
      throw InputError(Who() + ": " + what + " must return " +
                       (rotation ? std::string("a 3x3 rotation matrix")
                                 : std::to_string(size) + " numbers") +
                       ", got " + TypeName(r) + " (" + FirstLine(e.what()) + ")");
    }
    const bool shape_ok = rotation ? (a.ndim() == 2 && a.shape(0) == 3 && a.shape(1) == 3)
                                   : (a.ndim() <= 1 && a.size() == size);
    if (!shape_ok)
      throw InputError(Who() + ": " + what + " must return " +
                       (rotation ? std::string("a 3x3 rotation matrix")
                                 : std::to_string(size) + " numbers") +
                       ", got an array of shape " + ShapeText(a));
    const double* p = a.data();
    for (int i = 0; i < size; ++i)
      if (!std::isfinite(p[i]))
        throw InputError(Who() + ": " + what + " returned " + FormatNumber(p[i]) +
                         " at index " + std::to_string(i) + " (t = " + FormatNumber(c.time()) +
                         " s); a block's outputs must be finite");
    if (rotation) {
      Eigen::Matrix3d R;
      R << p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8];
      if (const std::string problem = RotationProblem(R); !problem.empty())
        throw InputError(Who() + ": " + what + " returned a matrix that is not a rotation: " +
                         problem);
      std::copy(R.data(), R.data() + 9, out);  // column-major, as the port holds it
    } else {
      std::copy(p, p + size, out);
    }
  }

  void CalcOutput(size_t k, const LeafContext& c, double* y) const {
    const Output& o = outputs_[k];
    py::gil_scoped_acquire gil;
    const std::string what = "output '" + o.name + "'";
    Store(Call(o.calc, c, what), o.size, o.rotation, y, what, c);
  }
  void DoCalcTimeDerivatives(const LeafContext& c, VectorOut xdot) const override {
    if (num_continuous_states() == 0) return;
    py::gil_scoped_acquire gil;
    Store(Call(derivatives_, c, "derivatives"), num_continuous_states(), false, xdot.data(),
          "derivatives", c);
  }
  void Update(const LeafContext& c, VectorOut next) const {
    py::gil_scoped_acquire gil;
    Store(Call(update_, c, "update"), num_discrete_states(), false, next.data(), "update", c);
  }

  py::object instance_;
  std::shared_ptr<const PythonType> type_;
  std::vector<const InputPort*> inputs_;
  std::vector<Output> outputs_;
  py::object derivatives_, update_;
};

const LeafContext& BlockContext::context() const {
  if (view_->context == nullptr)
    throw std::runtime_error(
        "this context was given to a calc that has returned: read it during the call");
  return *view_->context;
}
const PythonBlock& BlockContext::block() const {
  context();
  return *view_->block;
}

py::object ToPython(const ParamValue& v) {
  if (const double* d = std::get_if<double>(&v)) return py::float_(*d);
  if (const int* i = std::get_if<int>(&v)) return py::int_(*i);
  if (const bool* b = std::get_if<bool>(&v)) return py::bool_(*b);
  if (const std::string* s = std::get_if<std::string>(&v)) return py::str(*s);
  if (const Eigen::VectorXd* x = std::get_if<Eigen::VectorXd>(&v)) {
    py::array_t<double> a(x->size());
    std::copy(x->data(), x->data() + x->size(), a.mutable_data());
    return a;
  }
  const Eigen::MatrixXd& m = std::get<Eigen::MatrixXd>(v);
  py::array_t<double> a({m.rows(), m.cols()});
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c) a.mutable_at(r, c) = m(r, c);
  return a;
}

py::array_t<double> VectorToNumpy(const double* p, Eigen::Index n) {
  py::array_t<double> a(n);
  std::copy(p, p + n, a.mutable_data());
  return a;
}

// The registered Python types, the current one for each name, and every
// one ever made (a spec loaded before a re-registration still holds the
// old schema: it stays valid).
std::map<std::string, std::shared_ptr<PythonType>>& CurrentTypes() {
  static auto* m = new std::map<std::string, std::shared_ptr<PythonType>>();
  return *m;
}
std::map<std::string, BlockType*>& RegisteredEntries() {
  static auto* m = new std::map<std::string, BlockType*>();
  return *m;
}
std::vector<std::shared_ptr<PythonType>>& AllTypes() {
  static auto* v = new std::vector<std::shared_ptr<PythonType>>();
  return *v;
}

bool IsTypeName(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  return true;
}

// A ParamField of a Python parameter: its value is values[index].
ParamField Field(size_t index, const py::tuple& t, const std::string& where) {
  ParamField f;
  f.name = t[0].cast<std::string>();
  const std::string kind = t[1].cast<std::string>();
  f.doc = t[3].cast<std::string>();
  f.units = t[4].cast<std::string>();
  if (kind == "bool") {
    f.kind = ParamKind::kBool;
    f.default_value = t[2].cast<bool>();
  } else if (kind == "int") {
    f.kind = ParamKind::kInt;
    f.default_value = t[2].cast<int>();
  } else if (kind == "real") {
    f.kind = ParamKind::kReal;
    f.default_value = t[2].cast<double>();
  } else {
    f.kind = ParamKind::kVector;
    const auto v = t[2].cast<std::vector<double>>();
    f.rows = static_cast<int>(v.size());
    f.default_value = Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(v.data(), v.size()));
  }
  const bool has_low = !t[5].is_none(), has_high = !t[6].is_none();
  if ((has_low || has_high) && f.kind != ParamKind::kReal && f.kind != ParamKind::kVector)
    throw InputError(where + ": parameter '" + f.name + "': low and high are for real numbers");
  const double low = has_low ? t[5].cast<double>() : -std::numeric_limits<double>::infinity();
  const double high = has_high ? t[6].cast<double>() : std::numeric_limits<double>::infinity();
  if (has_low || has_high) {
    if (!(low <= high))
      throw InputError(where + ": parameter '" + f.name + "': low (" + FormatNumber(low) +
                       ") must be <= high (" + FormatNumber(high) + ")");
    f.check = InRange(low, high);
  } else if (f.kind == ParamKind::kReal || f.kind == ParamKind::kVector) {
    f.check = Finite();
  }
  f.get = [index](const void* p) -> ParamValue {
    return static_cast<const PythonBlockParams*>(p)->values[index];
  };
  f.set = [index](void* p, const ParamValue& v) {
    static_cast<PythonBlockParams*>(p)->values[index] = v;
  };
  return f;
}

}  // namespace

std::string RegisterPythonBlock(const std::string& name, py::object cls, const std::string& doc) {
  const py::object base = py::module_::import("roterr.leaf_system").attr("LeafSystem");
  if (!py::isinstance<py::type>(cls) ||
      !PyObject_IsSubclass(cls.ptr(), base.ptr()))
    throw InputError("block type '" + name + "': expected a subclass of roterr.LeafSystem, got " +
                     (py::isinstance<py::type>(cls) ? std::string(py::str(cls.attr("__name__")))
                                                    : TypeName(cls)));
  const std::string class_name = py::str(cls.attr("__qualname__"));
  if (!IsTypeName(name))
    throw InputError("block type '" + name + "' (Python " + class_name +
                     "): a type name is letters, digits and '_', not starting with a digit");
  const bool python_owned = CurrentTypes().count(name) > 0;
  if (!python_owned && ProjectBlocks().Find(name) != nullptr) {
    const PluginInfo* plugin = PluginOfType(name);
    throw InputError("block type '" + name + "' (Python " + class_name + ") is already " +
                     (plugin ? "registered by plugin '" + plugin->name + "'"
                             : std::string("a built-in type")) +
                     "; register the class under another name");
  }
  const std::string where = "block type '" + name + "' (Python " + class_name + ")";
  py::object instance;
  try {
    instance = cls();
  } catch (py::error_already_set& e) {
    throw InputError(where + ": " + class_name + "() raised " + FirstLine(e.what()) +
                     " (a block type is made without arguments: give every argument of "
                     "__init__ a default, and declare parameters for what varies)");
  }
  auto type = std::make_shared<PythonType>();
  type->name = name;
  type->class_name = class_name;
  type->cls = cls;
  std::vector<ParamField> fields;
  const py::object decl = py::getattr(instance, "_roterr_declarations", py::none());
  if (decl.is_none())
    throw InputError(where + ": " + class_name + ".__init__ must call super().__init__()");
  size_t i = 0;
  for (const py::handle& h : decl.cast<py::dict>()["params"].cast<py::list>()) {
    fields.push_back(Field(i++, h.cast<py::tuple>(), where));
    type->defaults.values.push_back(fields.back().default_value);
  }
  for (size_t a = 0; a < fields.size(); ++a)
    for (size_t b = 0; b < a; ++b)
      if (fields[a].name == fields[b].name)
        throw InputError(where + ": parameter '" + fields[a].name + "' is declared twice");
  type->schema = std::make_unique<ParamSchema>(class_name + " parameters", std::move(fields),
                                               nullptr);
  // The declarations are checked by making the block once.
  try {
    PythonBlock probe(instance, type, type->defaults);
  } catch (const std::exception& e) {
    const std::string what = e.what();
    throw InputError(what.rfind("block type '", 0) == 0 ? what : where + ": " + what);
  }
  AllTypes().push_back(type);
  CurrentTypes()[name] = type;

  std::string text = doc;
  if (text.empty()) {
    const py::object d = cls.attr("__doc__");
    if (!d.is_none()) text = FirstLine(py::str(d));
    if (text.empty()) text = "A block written in Python (" + class_name + ").";
  }
  BlockParams defaults = BlockParams::OfWithSchema(type->defaults, type->schema.get());
  auto found = RegisteredEntries().find(name);
  if (found != RegisteredEntries().end()) {
    found->second->doc = text;
    found->second->defaults = std::move(defaults);
    return name;
  }
  auto entry = std::make_unique<BlockType>();
  entry->name = name;
  entry->doc = text;
  entry->defaults = std::move(defaults);
  entry->make = [name](const BlockParams& p) -> std::unique_ptr<LeafSystem> {
    py::gil_scoped_acquire gil;
    const std::shared_ptr<PythonType> t = CurrentTypes().at(name);
    if (&p.schema() != t->schema.get())
      throw InputError("block type '" + name + "' (Python " + t->class_name +
                       ") was registered again after this diagram was loaded: load it again");
    py::object instance;
    try {
      instance = t->cls();
    } catch (py::error_already_set& e) {
      throw InputError("block type '" + name + "' (Python " + t->class_name + "): " +
                       t->class_name + "() raised " + FirstLine(e.what()));
    }
    return std::make_unique<PythonBlock>(std::move(instance), t,
                                         p.get<PythonBlockParams>());
  };
  RegisteredEntries()[name] = &internal::MutableProjectBlocks().AddType(std::move(entry));
  return name;
}

bool IsPythonBlockType(const std::string& type) {
  const BlockType* t = ProjectBlocks().Find(type);
  return t != nullptr && CurrentTypes().count(t->name) > 0;
}

void BindPythonBlocks(py::module_& m) {
  py::class_<BlockContext>(m, "BlockContext",
                           "What a Python block's calc reads: time, inputs, parameters and "
                           "state (valid during the call only).")
      .def_property_readonly("time", [](const BlockContext& c) { return c.context().time(); })
      .def(
          "input",
          [](const BlockContext& c, const std::string& name) -> py::object {
            const PythonBlock& b = c.block();
            const int i = b.InputIndex(name, "context.input");
            const InputPort& port = b.input(i);
            const double* p = c.context().EvalInput(i);
            if (port.type() == PortType::kRotation) {
              py::array_t<double> a({3, 3});
              for (int r = 0; r < 3; ++r)
                for (int col = 0; col < 3; ++col) a.mutable_at(r, col) = p[r + 3 * col];
              return a;
            }
            return VectorToNumpy(p, port.size());
          },
          py::arg("name"), "An input's value: an array of its size, or 3x3 for a rotation.")
      .def(
          "param",
          [](const BlockContext& c, const std::string& name) {
            return ToPython(c.context().GetParam(name));
          },
          py::arg("name"), "A parameter's value (declare_parameter).")
      .def_property_readonly("continuous_state",
                             [](const BlockContext& c) {
                               const VectorIn x = c.context().continuous_state();
                               return VectorToNumpy(x.data(), x.size());
                             })
      .def_property_readonly("discrete_state", [](const BlockContext& c) {
        const VectorIn x = c.context().discrete_state();
        return VectorToNumpy(x.data(), x.size());
      });
  m.def("register_python_block", &RegisterPythonBlock, py::arg("name"), py::arg("cls"),
        py::arg("doc") = "");
}

}  // namespace roterr
