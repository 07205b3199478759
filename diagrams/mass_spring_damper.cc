#include "roterr/diagrams/mass_spring_damper.h"

#include <cmath>

#include "roterr/framework/diagram_builder.h"
#include "roterr/framework/errors.h"
#include "roterr/framework/parameters.h"
#include "roterr/framework/primitives/adder.h"
#include "roterr/framework/primitives/constant.h"
#include "roterr/framework/primitives/gain.h"
#include "roterr/framework/primitives/integrator.h"

namespace roterr {

void MassSpringDamperParams::Validate() const {
  auto require = [](bool ok, const char* field, double v, const char* rule) {
    if (!ok)
      throw ParamErrorOf("MassSpringDamperParams", field, v, rule);
  };
  require(std::isfinite(mass_kg) && mass_kg > 0, "mass_kg", mass_kg,
          "must be finite and > 0");
  require(std::isfinite(stiffness_N_per_m) && stiffness_N_per_m > 0,
          "stiffness_N_per_m", stiffness_N_per_m, "must be finite and > 0");
  require(std::isfinite(damping_Ns_per_m) && damping_Ns_per_m >= 0,
          "damping_Ns_per_m", damping_Ns_per_m, "must be finite and >= 0");
  require(std::isfinite(force_N), "force_N", force_N, "must be finite");
  require(std::isfinite(x0_m), "x0_m", x0_m, "must be finite");
  require(std::isfinite(v0_mps), "v0_mps", v0_mps, "must be finite");
  require(std::isfinite(log_period_s) && log_period_s > 0, "log_period_s",
          log_period_s, "must be finite and > 0");
}

double MassSpringDamperParams::ExactPosition(double t) const {
  const double m = mass_kg, k = stiffness_N_per_m, c = damping_Ns_per_m;
  const double x_eq = force_N / k;
  const double y0 = x0_m - x_eq;  // deviation from equilibrium
  const double wn = std::sqrt(k / m);
  const double zeta = c / (2 * std::sqrt(k * m));
  if (zeta < 1) {
    const double wd = wn * std::sqrt(1 - zeta * zeta);
    const double a = y0, b = (v0_mps + zeta * wn * y0) / wd;
    return x_eq + std::exp(-zeta * wn * t) * (a * std::cos(wd * t) +
                                              b * std::sin(wd * t));
  }
  if (zeta == 1) {
    return x_eq + std::exp(-wn * t) * (y0 + (v0_mps + wn * y0) * t);
  }
  const double s = wn * std::sqrt(zeta * zeta - 1);
  const double r1 = -zeta * wn + s, r2 = -zeta * wn - s;
  const double c2 = (v0_mps - r1 * y0) / (r2 - r1);
  const double c1 = y0 - c2;
  return x_eq + c1 * std::exp(r1 * t) + c2 * std::exp(r2 * t);
}

MassSpringDamper BuildMassSpringDamper(const MassSpringDamperParams& p) {
  p.Validate();
  DiagramBuilder b;
  auto* force = b.AddSystem(
      "force", std::make_unique<Constant>(Eigen::VectorXd::Constant(1, p.force_N)));
  auto* adder = b.AddSystem("adder", std::make_unique<Adder>(3, 1));
  auto* accel = b.AddSystem("accel", std::make_unique<Gain>(1, 1.0 / p.mass_kg));
  auto* int_v = b.AddSystem(
      "int_v", std::make_unique<Integrator>(1, Eigen::VectorXd::Constant(1, p.v0_mps)));
  auto* int_x = b.AddSystem(
      "int_x", std::make_unique<Integrator>(1, Eigen::VectorXd::Constant(1, p.x0_m)));
  auto* spring =
      b.AddSystem("spring", std::make_unique<Gain>(1, -p.stiffness_N_per_m));
  auto* damper =
      b.AddSystem("damper", std::make_unique<Gain>(1, -p.damping_Ns_per_m));
  LogChannel x{"position_m", PortType::kVector, 1, {}};
  LogChannel v{"velocity_mps", PortType::kVector, 1, {}};
  auto* logger =
      b.AddSystem("logger", std::make_unique<Logger>(
                                std::vector<LogChannel>{x, v}, p.log_period_s));
  b.Connect(force->y(), adder->get_input_port(0));
  b.Connect(spring->y(), adder->get_input_port(1));
  b.Connect(damper->y(), adder->get_input_port(2));
  b.Connect(adder->y(), accel->u());
  b.Connect(accel->y(), int_v->u());
  b.Connect(int_v->y(), int_x->u());
  b.Connect(int_x->y(), spring->u());
  b.Connect(int_v->y(), damper->u());
  b.Connect("int_x.y", "logger.position_m");
  b.Connect("int_v.y", "logger.velocity_mps");
  MassSpringDamper out;
  out.logger = logger;
  out.diagram = b.Build("mass_spring_damper");
  return out;
}

}  // namespace roterr
