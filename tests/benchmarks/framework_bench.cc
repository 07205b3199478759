// Framework overhead: a chain of N blocks (alternating gain and integrator)
// and the mass-spring-damper, stepped with fixed-step RK4. Reported as
// nanoseconds per block per step (counter "ns_per_block_step"). And the
// cost of a witness function that never crosses: a hovering rigid-body
// plant with (Arg 1) and without (Arg 0) a ground block 100 m below.
#include <memory>

#include <benchmark/benchmark.h>

#include "roterr/diagrams/mass_spring_damper.h"
#include "roterr/framework/diagram_builder.h"
#include "roterr/framework/primitives/gain.h"
#include "roterr/framework/primitives/integrator.h"
#include "roterr/framework/simulator.h"
#include "roterr/plants/ground.h"
#include "roterr/plants/quadrotor_plant.h"

namespace roterr {
namespace {

// integ0 -> gain1 -> integ2 -> gain3 -> ... ; the last output feeds integ0,
// so the chain is a closed loop through integrators (not algebraic).
std::unique_ptr<Diagram> BuildChain(int n_blocks) {
  DiagramBuilder b;
  std::vector<System*> blocks;
  for (int i = 0; i < n_blocks; ++i) {
    const std::string name = "b" + std::to_string(i);
    if (i % 2 == 0) {
      blocks.push_back(b.AddSystem(
          name, std::make_unique<Integrator>(1, Eigen::VectorXd::Ones(1))));
    } else {
      blocks.push_back(b.AddSystem(name, std::make_unique<Gain>(1, -0.5)));
    }
  }
  for (int i = 0; i < n_blocks; ++i)
    b.Connect(blocks[i]->get_output_port(0),
              blocks[(i + 1) % n_blocks]->get_input_port(0));
  return b.Build("chain");
}

void BM_Chain(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  auto diagram = BuildChain(n);
  SimulatorOptions opt;
  opt.max_steps = 0;  // one simulator for every iteration: no step budget
  opt.step_s = 1e-3;
  Simulator sim(*diagram, nullptr, opt);
  sim.AdvanceTo(0.001);
  double t = 0.001;
  const Eigen::VectorXd x0 = sim.context().continuous_state();
  const int64_t steps_before = sim.num_steps();
  for (auto _ : state) {
    // The chain decays; left alone its state becomes subnormal after some
    // 1,400 s, and subnormal arithmetic (very slow on Intel cores) would be
    // measured instead of the framework. Each iteration starts from x0.
    sim.context().SetTimeAndContinuousState(t, x0);
    t += 1.0;  // 1000 steps per iteration
    sim.AdvanceTo(t);
  }
  const double steps = static_cast<double>(sim.num_steps() - steps_before);
  state.counters["steps_per_s"] =
      benchmark::Counter(steps, benchmark::Counter::kIsRate);
  state.counters["ns_per_block_step"] = benchmark::Counter(
      steps * n, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  benchmark::DoNotOptimize(sim.context().continuous_state().data());
}
BENCHMARK(BM_Chain)->Arg(2)->Arg(10)->Arg(50)->Unit(benchmark::kMicrosecond);

void BM_MassSpringDamper(benchmark::State& state) {
  MassSpringDamperParams p;
  p.log_period_s = 1e9;  // measure stepping, not logging
  MassSpringDamper msd = BuildMassSpringDamper(p);
  SimulatorOptions opt;
  opt.max_steps = 0;  // one simulator for every iteration: no step budget
  opt.step_s = 1e-3;
  Simulator sim(*msd.diagram, nullptr, opt);
  sim.AdvanceTo(0.001);
  double t = 0.001;
  const Eigen::VectorXd x0 = sim.context().continuous_state();
  const int64_t steps_before = sim.num_steps();
  for (auto _ : state) {
    sim.context().SetTimeAndContinuousState(t, x0);  // no subnormals (above)
    t += 1.0;
    sim.AdvanceTo(t);
  }
  const double steps = static_cast<double>(sim.num_steps() - steps_before);
  const int n_blocks = msd.diagram->num_subsystems();
  state.counters["steps_per_s"] =
      benchmark::Counter(steps, benchmark::Counter::kIsRate);
  state.counters["ns_per_block_step"] = benchmark::Counter(
      steps * n_blocks,
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_MassSpringDamper)->Unit(benchmark::kMicrosecond);

void BM_WitnessNeverCrosses(benchmark::State& state) {
  QuadrotorParams p;
  p.motor_time_constant_s = 0;
  DiagramBuilder b;
  b.AddSystem("plant", std::make_unique<RigidBodyQuadrotorPlant>(p));
  if (state.range(0) == 1) {
    GroundParams g;
    g.height_m = -100;
    b.AddSystem("ground", std::make_unique<Ground>(g));
    b.Connect("plant.position_W", "ground.position_W");
  }
  b.ExportInput(b.GetSystem("plant").GetInputPort("rotor_thrust_cmd_N"), "cmd");
  auto d = b.Build("hover");
  SimulatorOptions opt;
  opt.max_steps = 0;
  Simulator sim(*d, nullptr, opt);
  sim.context().FixInput(d->GetInputPort("cmd"),
                         Eigen::Vector4d::Constant(p.mass_kg * p.gravity_mps2 / 4));
  const Eigen::VectorXd x0 = sim.context().continuous_state();
  double t = 0;
  const int64_t steps_before = sim.num_steps();
  for (auto _ : state) {
    sim.context().SetTimeAndContinuousState(t, x0);
    t += 1.0;
    sim.AdvanceTo(t);
  }
  if (sim.num_witness_crossings() != 0) state.SkipWithError("the ground was reached");
  state.counters["ns_per_step"] = benchmark::Counter(
      static_cast<double>(sim.num_steps() - steps_before),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_WitnessNeverCrosses)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace roterr

BENCHMARK_MAIN();
