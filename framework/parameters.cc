#include "roterr/framework/parameters.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace roterr {
namespace {

bool AllFinite(const ParamValue& v) {
  if (auto* d = std::get_if<double>(&v)) return std::isfinite(*d);
  if (auto* vec = std::get_if<Eigen::VectorXd>(&v)) return vec->allFinite();
  if (auto* mat = std::get_if<Eigen::MatrixXd>(&v)) return mat->allFinite();
  return true;
}

// Applies `pred` to every real number in the value.
template <typename Pred>
bool AllReals(const ParamValue& v, Pred pred) {
  if (auto* d = std::get_if<double>(&v)) return pred(*d);
  if (auto* vec = std::get_if<Eigen::VectorXd>(&v)) {
    for (int i = 0; i < vec->size(); ++i)
      if (!pred((*vec)[i])) return false;
    return true;
  }
  if (auto* mat = std::get_if<Eigen::MatrixXd>(&v)) {
    for (int i = 0; i < mat->size(); ++i)
      if (!pred(mat->data()[i])) return false;
    return true;
  }
  if (auto* n = std::get_if<int>(&v)) return pred(static_cast<double>(*n));
  return true;
}

std::string ValueKindName(const ParamValue& v) {
  switch (v.index()) {
    case 0: return "a real number";
    case 1: return "an integer";
    case 2: return "a boolean";
    case 3: return "a string";
    case 4:
      return "a vector of size " +
             std::to_string(std::get<Eigen::VectorXd>(v).size());
    case 5: {
      const auto& m = std::get<Eigen::MatrixXd>(v);
      return "a " + std::to_string(m.rows()) + "x" + std::to_string(m.cols()) +
             " matrix";
    }
  }
  return "?";
}

}  // namespace

std::string FormatNumber(double v) {
  if (v == 0) return "0";  // also -0.0: one text for zero
  char buffer[64];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, r.ptr);
}

bool SameParamValue(const ParamValue& a, const ParamValue& b) {
  if (a.index() != b.index()) return false;
  if (auto* x = std::get_if<Eigen::VectorXd>(&a)) {
    const auto& y = std::get<Eigen::VectorXd>(b);
    return x->size() == y.size() && (x->array() == y.array()).all();
  }
  if (auto* x = std::get_if<Eigen::MatrixXd>(&a)) {
    const auto& y = std::get<Eigen::MatrixXd>(b);
    return x->rows() == y.rows() && x->cols() == y.cols() && (x->array() == y.array()).all();
  }
  return a == b;
}

std::string KindName(ParamKind kind, int rows, int cols) {
  switch (kind) {
    case ParamKind::kReal: return "real";
    case ParamKind::kInt: return "integer";
    case ParamKind::kBool: return "boolean";
    case ParamKind::kChoice: return "choice";
    case ParamKind::kString: return "string";
    case ParamKind::kVector:
      return rows < 0 ? "vector" : "vector(" + std::to_string(rows) + ")";
    case ParamKind::kMatrix:
      return "matrix(" + std::to_string(rows) + "x" + std::to_string(cols) +
             ")";
  }
  return "?";
}

std::string FormatParamValue(const ParamValue& value) {
  std::ostringstream os;
  switch (value.index()) {
    case 0: return FormatNumber(std::get<double>(value));
    case 1: return std::to_string(std::get<int>(value));
    case 2: return std::get<bool>(value) ? "true" : "false";
    case 3: return "\"" + std::get<std::string>(value) + "\"";
    case 4: {
      const auto& v = std::get<Eigen::VectorXd>(value);
      os << "[";
      for (int i = 0; i < v.size(); ++i)
        os << (i ? ", " : "") << FormatNumber(v[i]);
      os << "]";
      return os.str();
    }
    case 5: {
      const auto& m = std::get<Eigen::MatrixXd>(value);
      os << "[";
      for (int r = 0; r < m.rows(); ++r) {
        os << (r ? ", " : "") << "[";
        for (int c = 0; c < m.cols(); ++c)
          os << (c ? ", " : "") << FormatNumber(m(r, c));
        os << "]";
      }
      os << "]";
      return os.str();
    }
  }
  return "?";
}

ParamCheck Finite() {
  return [](const ParamValue& v) {
    return AllFinite(v) ? std::string() : std::string("must be finite");
  };
}

ParamCheck Positive() {
  return [](const ParamValue& v) {
    bool ok = AllReals(v, [](double x) { return std::isfinite(x) && x > 0; });
    return ok ? std::string() : std::string("must be finite and > 0");
  };
}

ParamCheck NonNegative() {
  return [](const ParamValue& v) {
    bool ok = AllReals(v, [](double x) { return std::isfinite(x) && x >= 0; });
    return ok ? std::string() : std::string("must be finite and >= 0");
  };
}

ParamCheck InRange(double lo, double hi) {
  return [lo, hi](const ParamValue& v) {
    bool ok = AllReals(
        v, [lo, hi](double x) { return std::isfinite(x) && x >= lo && x <= hi; });
    return ok ? std::string()
              : "must be in [" + FormatNumber(lo) + ", " + FormatNumber(hi) + "]";
  };
}

std::string ParamErrorMessage(const std::string& struct_name,
                              const std::string& field, const ParamValue& value,
                              const std::string& rule) {
  return struct_name + ": " + field + " (" + FormatParamValue(value) + ") " +
         rule;
}

ParamError ParamErrorOf(const std::string& struct_name, const std::string& field,
                        const ParamValue& value, const std::string& rule) {
  return ParamError(field, ParamErrorMessage(struct_name, field, value, rule));
}

ParamSchema::ParamSchema(std::string struct_name, std::vector<ParamField> fields,
                         std::function<void(const void*)> extra_validation)
    : struct_name_(std::move(struct_name)),
      fields_(std::move(fields)),
      extra_(std::move(extra_validation)) {}

bool ParamSchema::has_field(const std::string& name) const {
  for (const auto& f : fields_)
    if (f.name == name) return true;
  return false;
}

std::vector<std::string> ParamSchema::field_names() const {
  std::vector<std::string> names;
  for (const auto& f : fields_) names.push_back(f.name);
  return names;
}

const ParamField& ParamSchema::field(const std::string& name) const {
  for (const auto& f : fields_)
    if (f.name == name) return f;
  throw InputError(struct_name_ + ": no parameter '" + name +
                   "'; valid parameters are: " + JoinNames(field_names()));
}

void ParamSchema::Validate(const void* params) const {
  for (const auto& f : fields_) {
    if (!f.check) continue;
    ParamValue v = f.get(params);
    std::string rule = f.check(v);
    if (!rule.empty())
      throw ParamErrorOf(struct_name_, f.name, v, rule);
  }
  if (extra_) extra_(params);
}

ParamValue ParamSchema::Get(const void* params, const std::string& name) const {
  return field(name).get(params);
}

void ParamSchema::Set(void* params, const std::string& name,
                      const ParamValue& in) const {
  const ParamField& f = field(name);
  ParamValue v = in;
  auto expected = [&]() {
    return struct_name_ + ": " + name + " expects " +
           KindName(f.kind, f.rows, f.cols) + ", got " + ValueKindName(in) +
           " (" + FormatParamValue(in) + ")";
  };
  switch (f.kind) {
    case ParamKind::kReal:
      if (auto* n = std::get_if<int>(&v)) v = static_cast<double>(*n);
      if (!std::holds_alternative<double>(v)) throw ParamError(name, expected());
      break;
    case ParamKind::kInt:
      if (auto* d = std::get_if<double>(&v)) {
        if (std::floor(*d) != *d || std::abs(*d) > 2e9)
          throw ParamError(name, expected());
        v = static_cast<int>(*d);
      }
      if (!std::holds_alternative<int>(v)) throw ParamError(name, expected());
      break;
    case ParamKind::kBool:
      if (!std::holds_alternative<bool>(v)) throw ParamError(name, expected());
      break;
    case ParamKind::kString:
      if (!std::holds_alternative<std::string>(v)) throw ParamError(name, expected());
      break;
    case ParamKind::kChoice: {
      if (!std::holds_alternative<std::string>(v)) throw ParamError(name, expected());
      const auto& s = std::get<std::string>(v);
      bool ok = false;
      for (const auto& c : f.choices) ok = ok || c == s;
      if (!ok)
        throw ParamError(name, struct_name_ + ": " + name + " (\"" + s +
                         "\") must be one of: " + JoinNames(f.choices));
      break;
    }
    case ParamKind::kVector: {
      // A vector is a flat list; a list of one-element rows is a matrix
      // and almost always a slip, so it is refused with the right form.
      if (std::holds_alternative<Eigen::MatrixXd>(v))
        throw ParamError(name, expected() + "; write a vector as a flat list [a, b, c]");
      // A single number is a vector of one, where one number may do.
      if (auto* n = std::get_if<int>(&v)) v = static_cast<double>(*n);
      if (auto* d = std::get_if<double>(&v); d && (f.rows == 1 || f.rows < 0))
        v = Eigen::VectorXd(Eigen::VectorXd::Constant(1, *d));
      auto* vec = std::get_if<Eigen::VectorXd>(&v);
      if (!vec || (f.rows >= 0 && vec->size() != f.rows))
        throw ParamError(name, expected());
      break;
    }
    case ParamKind::kMatrix: {
      auto* m = std::get_if<Eigen::MatrixXd>(&v);
      if (!m || m->rows() != f.rows || m->cols() != f.cols)
        throw ParamError(name, expected());
      break;
    }
  }
  if (f.check) {
    std::string rule = f.check(v);
    if (!rule.empty())
      throw ParamErrorOf(struct_name_, name, v, rule);
  }
  f.set(params, v);
}

}  // namespace roterr
