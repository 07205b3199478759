// An outside program using the installed roterr: x' = -x, x(0) = 1.
#include <cstdio>
#include <memory>

#include "roterr/framework/diagram_builder.h"
#include "roterr/framework/primitives/gain.h"
#include "roterr/framework/primitives/integrator.h"
#include "roterr/framework/simulator.h"

int main() {
  roterr::DiagramBuilder b;
  auto* x = b.AddSystem("x", std::make_unique<roterr::Integrator>(
                                 1, Eigen::VectorXd::Ones(1)));
  auto* k = b.AddSystem("k", std::make_unique<roterr::Gain>(1, -1.0));
  b.Connect(x->y(), k->u());
  b.Connect(k->y(), x->u());
  auto diagram = b.Build();
  roterr::Simulator sim(*diagram);
  sim.AdvanceTo(1.0);
  std::printf("x(1) = %.6f\n", sim.context().continuous_state()[0]);
  return 0;
}
