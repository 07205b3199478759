// Every parameter a context holds either takes effect or is refused. For
// every registered block type with context parameters and every field of
// them: a tunable field set on a context (LeafContext::SetParam) gives the
// same outputs and state, bit for bit, as a block built with that value,
// and different ones from the defaults; a structural field is refused with
// an error that says so, and the context keeps its value.
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "roterr/diagrams/block_types.h"
#include "roterr/framework/context.h"
#include "roterr/framework/simulator.h"

namespace roterr {
namespace {

// Values to try for a field, in order; the first one the schema, the
// struct's rules and the block accept is used.
std::vector<ParamValue> Candidates(const ParamField& f, const ParamValue& v) {
  std::vector<ParamValue> out;
  switch (f.kind) {
    case ParamKind::kReal: {
      const double x = std::get<double>(v);
      // Small and large ones too, so that a limit comes into play.
      for (double c : {x * 1.37 + 0.11, x * 0.61, x + 1, 0.5, x - 0.3, x * 0.01, x * 100 + 10,
                       x * 1e-4})
        out.push_back(c);
      break;
    }
    case ParamKind::kInt: {
      const int n = std::get<int>(v);
      for (int c : {n + 3, n + 1, n - 1}) out.push_back(c);
      break;
    }
    case ParamKind::kBool: out.push_back(!std::get<bool>(v)); break;
    case ParamKind::kChoice:
      for (const auto& c : f.choices)
        if (c != std::get<std::string>(v)) out.push_back(c);
      break;
    case ParamKind::kString: out.push_back(std::get<std::string>(v) + "x"); break;
    case ParamKind::kVector: {
      const Eigen::VectorXd x = std::get<Eigen::VectorXd>(v);
      Eigen::VectorXd a = x * 1.3, b = x;
      for (Eigen::Index i = 0; i < x.size(); ++i) {
        a[i] += 0.05 * (i + 1);
        b[i] = 0.7 * x[i] + 0.2;
      }
      out.push_back(a);
      out.push_back(b);
      out.push_back(Eigen::VectorXd(x * 0.01));  // a limit that comes into play
      break;
    }
    case ParamKind::kMatrix: {
      // Scaling keeps a symmetric positive definite matrix one.
      const Eigen::MatrixXd x = std::get<Eigen::MatrixXd>(v);
      out.push_back(Eigen::MatrixXd(x * 1.25));
      break;
    }
  }
  return out;
}

// Fixes every input of `block` to a value that depends on the port and
// the element, so that no parameter's effect is hidden by zeros.
void FixInputs(const LeafSystem& block, Context* context) {
  for (int i = 0; i < block.num_input_ports(); ++i) {
    const InputPort& port = block.get_input_port(i);
    if (port.type() == PortType::kRotation) {
      const Eigen::Matrix3d R =
          Eigen::AngleAxisd(0.7 + 0.1 * i, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
      context->FixInput(port, Eigen::Map<const Eigen::VectorXd>(R.data(), 9));
    } else if (port.type() != PortType::kAbstract) {
      Eigen::VectorXd u(port.size());
      for (int k = 0; k < port.size(); ++k) u[k] = 0.4 + 0.3 * k - 0.25 * i + 0.05 * k * i;
      context->FixInput(port, u);
    }
  }
}

// Every numeric output at t = 0 and after a short run (periodic updates
// fire), then the final state.
std::vector<double> Trace(const LeafSystem& block, std::unique_ptr<Context> context) {
  std::vector<double> out;
  auto outputs = [&](const Context& c) {
    for (int k = 0; k < block.num_output_ports(); ++k) {
      const OutputPort& port = block.get_output_port(k);
      if (port.type() == PortType::kAbstract) continue;
      const double* y = c.EvalOutput(port);
      out.insert(out.end(), y, y + port.size());
    }
  };
  outputs(*context);
  Simulator sim(block, std::move(context));
  sim.AdvanceTo(0.05);
  outputs(sim.context());
  const Eigen::VectorXd& xc = sim.context().continuous_state();
  const Eigen::VectorXd& xd = sim.context().discrete_state();
  out.insert(out.end(), xc.data(), xc.data() + xc.size());
  out.insert(out.end(), xd.data(), xd.data() + xd.size());
  return out;
}

bool Accepted(const BlockType& type, const ParamField& f, const ParamValue& value) {
  try {
    BlockParams p = type.defaults;
    p.Set(f.name, value);
    p.Validate();
    type.Make(p);
    return true;
  } catch (const InputError&) {
    return false;
  }
}

bool SameBits(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (!(a[i] == b[i] || (std::isnan(a[i]) && std::isnan(b[i])))) return false;
  return true;
}

TEST(ParamEffectTest, EveryTunableParameterTakesEffectAndEveryStructuralOneIsRefused) {
  const BlockRegistry& registry = ProjectBlocks();
  // (type, field) pairs whose change leaves these outputs alone, with the
  // reason; anything else that changes nothing fails. The metric blocks
  // share MetricParams, and each metric reads only the options it has:
  // a_yaw (the yaw weight) only the mixed-angle metric F, d_yaw only the
  // tilt-prioritized metric D.
  std::set<std::string> no_visible_effect;
  for (const char* metric : {"so3_sin", "quat_half_angle", "rotation_vector",
                             "decomposed_half_angle", "decomposed_angle", "euler_zyx"}) {
    no_visible_effect.insert(std::string("metric_") + metric + ".a_yaw");
    no_visible_effect.insert(std::string("metric_") + metric + ".d_yaw");
  }
  no_visible_effect.insert("metric_mixed_angle.d_yaw");
  // The flip reads these only to check that the rotors can turn it.
  for (const char* f : {"inertia_kgm2", "arm_length_m", "arm_angle_rad", "rotor_thrust_max_N"})
    no_visible_effect.insert(std::string("flip_maneuver.") + f);
  no_visible_effect.insert("metric_tilt_prioritized_sin.a_yaw");
  // The rate loop's (and Mellinger's) integral and derivative gains are zero by default (the
  // tuning rule matches the PD part), so their limit and filter show only
  // with them on; constant inputs give no derivative. The Brescianini
  // heuristic is off by default and acts only above 12 rad/s.
  // firmware_controllers_test covers each of them.
  for (const char* f : {"kd", "d_cutoff_hz", "integrator_limit_radps2"})
    no_visible_effect.insert(std::string("rate_controller.") + f);
  no_visible_effect.insert("mellinger_attitude_controller.integral_limit_s");
  for (const char* f : {"large_rotation_heuristic", "heuristic_rate_radps"})
    no_visible_effect.insert(std::string("brescianini_attitude_controller.") + f);
  // The ground has no outputs: its parameters act through its witness
  // function, on the run (ground_test and witness_cli cover each).
  for (const char* f : {"height_m", "restitution", "min_bounce_speed_mps"})
    no_visible_effect.insert(std::string("ground.") + f);
  int tunable = 0, structural = 0, blocks = 0;
  std::set<std::string> unchanged;
  for (int t = 0; t < registry.size(); ++t) {
    const BlockType& type = registry.at(t);
    const std::unique_ptr<LeafSystem> base = type.MakeDefault();
    const ParamSchema* schema = base->param_schema();
    if (schema == nullptr) continue;
    ++blocks;
    auto fresh_context = [&](const LeafSystem& block) {
      auto c = block.CreateDefaultContext();
      FixInputs(block, c.get());
      return c;
    };
    const std::vector<double> defaults = Trace(*base, fresh_context(*base));
    for (const ParamField& f : schema->fields()) {
      SCOPED_TRACE(type.name + "." + f.name);
      // Every context parameter is also a construction parameter of the
      // same name, so that a diagram file can set it.
      ASSERT_TRUE(type.schema().has_field(f.name));
      const ParamValue now = f.get(base->default_params()->data());
      std::vector<ParamValue> values;
      for (const ParamValue& c : Candidates(f, now))
        if (Accepted(type, f, c)) values.push_back(c);
      ASSERT_FALSE(values.empty()) << "no other value of " << f.name << " is accepted";
      if (f.structural) {
        ++structural;
        auto context = fresh_context(*base);
        LeafContext& leaf = context->leaf(*base);
        try {
          leaf.SetParam(f.name, values.front());
          ADD_FAILURE() << "a structural field was changed on a context";
        } catch (const InputError& e) {
          EXPECT_NE(std::string(e.what()).find(f.name + " is structural"), std::string::npos)
              << e.what();
        }
        EXPECT_TRUE(SameParamValue(leaf.GetParam(f.name), now));
        continue;
      }
      ++tunable;
      bool changed = false;
      for (const ParamValue& value : values) {
        auto context = fresh_context(*base);
        context->leaf(*base).SetParam(f.name, value);
        BlockParams p = type.defaults;
        p.Set(f.name, value);
        const std::unique_ptr<LeafSystem> built = type.Make(p);
        const std::vector<double> on_context = Trace(*base, std::move(context));
        const std::vector<double> from_build = Trace(*built, fresh_context(*built));
        EXPECT_TRUE(SameBits(on_context, from_build))
            << "setting " << f.name << " to " << FormatParamValue(value)
            << " on a context differs from building the block with it";
        changed = changed || !SameBits(on_context, defaults);
      }
      if (!changed) unchanged.insert(type.name + "." + f.name);
    }
  }
  std::set<std::string> unexplained;
  for (const std::string& u : unchanged)
    if (no_visible_effect.count(u) == 0) unexplained.insert(u);
  std::string list;
  for (const std::string& u : unexplained) list += " " + u;
  EXPECT_TRUE(unexplained.empty()) << "changing these changed nothing:" << list;
  EXPECT_GE(blocks, 10);
  EXPECT_GE(tunable, 30);
  EXPECT_GE(structural, 3);
}

TEST(ParamEffectTest, AContextKeepsTheSizesTheBlockWasBuiltWith) {
  const BlockRegistry& registry = ProjectBlocks();
  {
    const std::unique_ptr<LeafSystem> constant = registry.Get("constant").MakeDefault();
    auto context = constant->CreateDefaultContext();
    const Eigen::VectorXd longer = Eigen::VectorXd::Ones(constant->get_output_port(0).size() + 1);
    try {
      context->leaf(*constant).SetParam("value", longer);
      ADD_FAILURE() << "a constant's size changed on a context";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("must keep the size"), std::string::npos) << e.what();
    }
  }
  {
    const std::unique_ptr<LeafSystem> gain = registry.Get("gain").MakeDefault();
    auto context = gain->CreateDefaultContext();
    const int n = gain->get_input_port(0).size();
    try {
      context->leaf(*gain).SetParam("k", Eigen::VectorXd(Eigen::VectorXd::Ones(n + 1)));
      ADD_FAILURE() << "a gain's size changed on a context";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("must have size 1 or " + std::to_string(n)),
                std::string::npos)
          << e.what();
    }
    context->leaf(*gain).SetParam("k", Eigen::VectorXd(Eigen::VectorXd::Constant(1, 2.0)));
  }
}

}  // namespace
}  // namespace roterr
