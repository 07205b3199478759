// Plant and cascade speed, each against a baseline measured in the same
// run, so that the ratios hold on any machine:
// - each plant inside a diagram (hover thrust from a constant block) at
//   1 kHz with RK4, and a raw Simbody loop written here with Simbody's API
//   (set q and u, realize Acceleration, read qdot and udot, hand-written
//   RK4). Counter "steps_per_s".
// - the paper's cascade in the framework against the same math written as
//   one plain loop (hand_written.h), and against a much simpler hover loop.
//   Each iteration runs the baseline and the framework back to back, so
//   the ratio counters compare runs made under the same load.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

#include <Simbody.h>
#include <benchmark/benchmark.h>

#include "hand_written.h"
#include "roterr/diagrams/cascade.h"
#include "roterr/diagrams/paper_experiments.h"
#include "roterr/framework/diagram_builder.h"
#include "roterr/framework/primitives/constant.h"
#include "roterr/framework/simulator.h"
#include "roterr/plants/quadrotor_plant.h"

namespace roterr {
namespace {

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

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

// The two ways of asking Simbody for accelerations, side by side on the
// hover diagram (rotors as forces): steps per second of each and the
// speedup of the default (operators) over realizing Stage::Acceleration.
void BM_SimbodyDerivativePaths(benchmark::State& state) {
  auto build = [](SimbodyDerivatives path) {
    const QuadrotorParams p = IdealMotors();
    DiagramBuilder b;
    b.AddSystem("plant", std::make_unique<SimbodyQuadrotorPlant>(p, RotorModel::kForces,
                                                                 PlantInitialState{}, path));
    b.AddSystem("cmd", std::make_unique<Constant>(
                           Eigen::VectorXd::Constant(4, p.mass_kg * p.gravity_mps2 / 4)));
    b.Connect("cmd.y", "plant.rotor_thrust_cmd_N");
    return b.Build();
  };
  const auto fast = build(SimbodyDerivatives::kOperators);
  const auto reference = build(SimbodyDerivatives::kRealizeAcceleration);
  SimulatorOptions opt;
  opt.max_steps = 0;
  Simulator sim_fast(*fast, nullptr, opt), sim_reference(*reference, nullptr, opt);
  double t = 0, t_fast = 0, t_reference = 0;
  for (auto _ : state) {
    t += 0.1;  // 100 steps each
    auto t0 = std::chrono::steady_clock::now();
    sim_fast.AdvanceTo(t);
    t_fast += Seconds(t0);
    t0 = std::chrono::steady_clock::now();
    sim_reference.AdvanceTo(t);
    t_reference += Seconds(t0);
  }
  state.counters["operators_steps_per_s"] = static_cast<double>(sim_fast.num_steps()) / t_fast;
  state.counters["realize_steps_per_s"] =
      static_cast<double>(sim_reference.num_steps()) / t_reference;
  state.counters["speedup"] = t_reference / t_fast;
}
BENCHMARK(BM_SimbodyDerivativePaths);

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

// ------------------------------------------------------------------------
// The cascade against hand-written code.

// Experiment 3 (diagonal step, metric E) on the rigid-body plant for 5 s:
// the paper's longest travel, and the hand-written loop's configuration.
CascadeConfig LongRun(bool log) {
  CascadeConfig c = PaperConfig(PaperExperiments()[2], MetricId::kE, PlantType::kRigidBody);
  c.duration_s = 5.0;
  c.log_period_s = log ? 0.001 : 0.0;
  return c;
}

// What a sweep keeps of a run instead of its trajectory, updated every step
// by a simulator monitor: largest tilt, lowest altitude, largest distance
// from the start-to-goal line, final distance to the goal. The monitor
// keeps monotonic stand-ins (cos of the tilt, squared distances) and
// Finish() converts them once.
struct SweepMeasures {
  double min_cos_tilt = 1;
  double min_z_m = INFINITY;
  double max_line_distance2_m2 = 0;
  double final_error_m = 0;
  double max_tilt_rad = 0, max_line_distance_m = 0;
  void Finish() {
    max_tilt_rad = std::acos(std::clamp(min_cos_tilt, -1.0, 1.0));
    max_line_distance_m = std::sqrt(max_line_distance2_m2);
  }
};

// Runs the built cascade once for config.duration_s in a fresh context
// with the measures' monitor; returns the steps taken.
int64_t RunBuilt(const Cascade& cascade, const CascadeConfig& config, SweepMeasures* m) {
  Simulator sim(*cascade.diagram, nullptr, config.simulator);
  const Context& context = sim.context();
  const int p_index = context.OutputIndex(cascade.plant->position_output());
  const int R_index = context.OutputIndex(cascade.plant->attitude_output());
  const Eigen::Vector3d start_W = config.initial.p_W;
  const Eigen::Vector3d goal_W = config.reference.p_W;
  const Eigen::Vector3d line_W = (goal_W - start_W).normalized();
  *m = SweepMeasures{};
  sim.set_monitor(
      [&](const Simulator& s) {
        const Eigen::Map<const Eigen::Vector3d> p_W(s.context().EvalGlobalOutput(p_index));
        // R_WB(2, 2) = z_B . z_W is the cosine of the tilt.
        const double cos_tilt = s.context().EvalGlobalOutput(R_index)[8];
        m->min_cos_tilt = std::min(m->min_cos_tilt, cos_tilt);
        m->min_z_m = std::min(m->min_z_m, p_W.z());
        const Eigen::Vector3d d_W = p_W - start_W;
        m->max_line_distance2_m2 =
            std::max(m->max_line_distance2_m2, (d_W - d_W.dot(line_W) * line_W).squaredNorm());
      },
      1);
  sim.AdvanceTo(config.duration_s);
  m->final_error_m =
      (Eigen::Map<const Eigen::Vector3d>(context.EvalGlobalOutput(p_index)) - goal_W).norm();
  m->Finish();
  return sim.num_steps();
}

// Building the diagram and its first context: paid once per sweep, not per
// run.
void BM_CascadeBuild(benchmark::State& state) {
  const CascadeConfig c = LongRun(false);
  for (auto _ : state) {
    Cascade cascade = BuildCascade(c);
    benchmark::DoNotOptimize(cascade.diagram->CreateDefaultContext());
  }
}
BENCHMARK(BM_CascadeBuild)->Unit(benchmark::kMicrosecond);

// Framework / hand-written time for the same 5 s run (diagram built once,
// outside the timing). Arg 0: no logger, the sweep measures' monitor every
// step (goal: ratio <= 1.5). Arg 1: the logger recording every 1 ms
// (goal: ratio <= 2.5). Arg 2: as 0 with the finite check off, which shows
// what that check costs. Counters: steps per second of both, and the ratio.
void BM_CascadeVsHandWritten(benchmark::State& state) {
  const bool log = state.range(0) == 1;
  CascadeConfig c = LongRun(log);
  if (state.range(0) == 2) c.simulator.check_finite = false;
  const Cascade cascade = BuildCascade(c);
  double t_framework = 0, t_hand = 0;
  int64_t steps = 0;
  SweepMeasures m;
  for (auto _ : state) {
    auto t0 = std::chrono::steady_clock::now();
    const bench::HandWrittenRun hand = bench::HandWrittenCascade(c);
    t_hand += Seconds(t0);
    benchmark::DoNotOptimize(hand.x_final.data());
    t0 = std::chrono::steady_clock::now();
    if (log) {
      Simulator sim(*cascade.diagram, nullptr, c.simulator);
      sim.AdvanceTo(c.duration_s);
      benchmark::DoNotOptimize(cascade.logger->log(sim.context()).values.data());
      steps += sim.num_steps();
    } else {
      steps += RunBuilt(cascade, c, &m);
    }
    t_framework += Seconds(t0);
  }
  state.counters["framework_steps_per_s"] = static_cast<double>(steps) / t_framework;
  state.counters["hand_steps_per_s"] = static_cast<double>(steps) / t_hand;
  state.counters["ratio"] = t_framework / t_hand;
  state.SetLabel(log ? "logger every 1 ms"
                     : c.simulator.check_finite ? "no logger, monitor every step"
                                                : "no logger, monitor every step, no finite check");
}
BENCHMARK(BM_CascadeVsHandWritten)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

// The speed of the full cascade (framework, no logger, monitor) and of the
// hand-written cascade as fractions of the simple hover loop's speed
// (goal: cascade_vs_hover >= 0.4).
void BM_CascadeVsHover(benchmark::State& state) {
  const CascadeConfig c = LongRun(false);
  const Cascade cascade = BuildCascade(c);
  double t_framework = 0, t_hand = 0, t_hover = 0;
  int64_t steps = 0, hover_steps = 0;
  SweepMeasures m;
  for (auto _ : state) {
    auto t0 = std::chrono::steady_clock::now();
    const bench::HandWrittenRun hover = bench::HoverLoop(c.vehicle, c.duration_s, 1e-3);
    t_hover += Seconds(t0);
    hover_steps += hover.steps;
    benchmark::DoNotOptimize(hover.x_final.data());
    t0 = std::chrono::steady_clock::now();
    const bench::HandWrittenRun hand = bench::HandWrittenCascade(c);
    t_hand += Seconds(t0);
    benchmark::DoNotOptimize(hand.x_final.data());
    t0 = std::chrono::steady_clock::now();
    steps += RunBuilt(cascade, c, &m);
    t_framework += Seconds(t0);
  }
  const double hover_rate = static_cast<double>(hover_steps) / t_hover;
  state.counters["hover_steps_per_s"] = hover_rate;
  state.counters["cascade_vs_hover"] = static_cast<double>(steps) / t_framework / hover_rate;
  state.counters["hand_vs_hover"] = static_cast<double>(steps) / t_hand / hover_rate;
}
BENCHMARK(BM_CascadeVsHover)->Unit(benchmark::kMillisecond);


}  // namespace
}  // namespace roterr

BENCHMARK_MAIN();
