// Plant speed: steps per second of each plant inside a diagram (hover
// thrust from a constant block) at 1 kHz with RK4, and of a raw Simbody
// loop written here with Simbody's API (set q and u, realize Acceleration,
// read qdot and udot, hand-written RK4), the baseline the framework's
// overhead is measured against. Counter "steps_per_s".
#include <memory>

#include <Simbody.h>
#include <benchmark/benchmark.h>

#include "roterr/diagrams/cascade.h"
#include "roterr/diagrams/paper_experiments.h"
#include "roterr/framework/diagram_builder.h"
#include "roterr/framework/primitives/constant.h"
#include "roterr/framework/simulator.h"
#include "roterr/plants/quadrotor_plant.h"

namespace roterr {
namespace {

QuadrotorParams IdealMotors() {
  QuadrotorParams p;
  p.motor_time_constant_s = 0;
  return p;
}

void RunDiagram(benchmark::State& state, std::unique_ptr<QuadrotorPlant> plant) {
  const QuadrotorParams p = plant->params();
  DiagramBuilder b;
  b.AddSystem("plant", std::move(plant));
  b.AddSystem("cmd", std::make_unique<Constant>(
                         Eigen::VectorXd::Constant(4, p.mass_kg * p.gravity_mps2 / 4)));
  b.Connect("cmd.y", "plant.rotor_thrust_cmd_N");
  auto d = b.Build();
  SimulatorOptions opt;
  opt.max_steps = 0;  // one simulator for every iteration: no step budget
  Simulator sim(*d, nullptr, opt);
  sim.AdvanceTo(0.001);
  double t = 0.001;
  const int64_t before = sim.num_steps();
  for (auto _ : state) {
    t += 0.1;  // 100 steps
    sim.AdvanceTo(t);
  }
  state.counters["steps_per_s"] = benchmark::Counter(
      static_cast<double>(sim.num_steps() - before), benchmark::Counter::kIsRate);
}

void BM_RigidBodyPlant(benchmark::State& state) {
  RunDiagram(state, std::make_unique<RigidBodyQuadrotorPlant>(IdealMotors()));
}
BENCHMARK(BM_RigidBodyPlant);

void BM_SimbodyPlantForces(benchmark::State& state) {
  RunDiagram(state, std::make_unique<SimbodyQuadrotorPlant>(IdealMotors(), RotorModel::kForces));
}
BENCHMARK(BM_SimbodyPlantForces);

void BM_SimbodyPlantBodies(benchmark::State& state) {
  RunDiagram(state, std::make_unique<SimbodyQuadrotorPlant>(IdealMotors(), RotorModel::kBodies));
}
BENCHMARK(BM_SimbodyPlantBodies);

// The same free body with a constant upward force equal to its weight,
// written directly against Simbody: what any framework around it must beat.
void BM_RawSimbodyLoop(benchmark::State& state) {
  using namespace SimTK;
  const QuadrotorParams p = IdealMotors();
  MultibodySystem system;
  SimbodyMatterSubsystem matter(system);
  GeneralForceSubsystem forces(system);
  Force::Gravity gravity(forces, matter, Vec3(0, 0, -p.gravity_mps2));
  Body::Rigid body(MassProperties(p.mass_kg, Vec3(0),
                                  Inertia(p.inertia_kgm2(0, 0), p.inertia_kgm2(1, 1),
                                          p.inertia_kgm2(2, 2))));
  MobilizedBody::Free frame(matter.Ground(), body);
  Force::ConstantForce lift(forces, frame, Vec3(0), Vec3(0, 0, p.mass_kg * p.gravity_mps2));
  State s = system.realizeTopology();
  system.realize(s, Stage::Model);
  const int nq = s.getNQ(), nu = s.getNU(), n = nq + nu;
  Vector x(n), x0(n), xt(n), k1(n), k2(n), k3(n), k4(n);
  for (int i = 0; i < nq; ++i) x[i] = s.getQ()[i];
  for (int i = 0; i < nu; ++i) x[nq + i] = s.getU()[i];
  auto f = [&](const Vector& xin, Vector& out) {
    for (int i = 0; i < nq; ++i) s.updQ()[i] = xin[i];
    for (int i = 0; i < nu; ++i) s.updU()[i] = xin[nq + i];
    system.realize(s, Stage::Acceleration);
    const Vector& qdot = s.getQDot();
    const Vector& udot = s.getUDot();
    for (int i = 0; i < nq; ++i) out[i] = qdot[i];
    for (int i = 0; i < nu; ++i) out[nq + i] = udot[i];
  };
  const double h = 1e-3;
  int64_t steps = 0;
  for (auto _ : state) {
    for (int k = 0; k < 100; ++k) {
      x0 = x;
      f(x0, k1);
      for (int i = 0; i < n; ++i) xt[i] = x0[i] + 0.5 * h * k1[i];
      f(xt, k2);
      for (int i = 0; i < n; ++i) xt[i] = x0[i] + 0.5 * h * k2[i];
      f(xt, k3);
      for (int i = 0; i < n; ++i) xt[i] = x0[i] + h * k3[i];
      f(xt, k4);
      for (int i = 0; i < n; ++i) x[i] = x0[i] + h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
      ++steps;
    }
  }
  state.counters["steps_per_s"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
  benchmark::DoNotOptimize(x[nq]);
}
BENCHMARK(BM_RawSimbodyLoop);

// The whole cascade (experiment 3, metric E) for 1 s, per plant.
void BM_Cascade(benchmark::State& state) {
  const auto e = PaperExperiments()[2];
  const PlantType plant = state.range(0) ? PlantType::kSimbody : PlantType::kRigidBody;
  CascadeConfig c = PaperConfig(e, MetricId::kE, plant);
  c.duration_s = 1.0;
  int64_t steps = 0;
  for (auto _ : state) steps += RunCascade(c).steps;
  state.counters["steps_per_s"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
  state.SetLabel(state.range(0) ? "simbody" : "rigid_body");
}
BENCHMARK(BM_Cascade)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace roterr

BENCHMARK_MAIN();
