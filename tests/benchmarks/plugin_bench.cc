// What a block from a plugin costs against the same block linked in and
// against a built-in metric: one evaluation of the metric's output (the
// inputs changed before each, so nothing is cached), and one whole run of
// the paper's experiment 2 on the rigid-body plant.
//   build/release/tests/benchmarks/plugin_bench
// Time: per evaluation (BM_MetricCall) and per run (BM_PaperRun).
#include <memory>
#include <string>

#include <Eigen/Geometry>
#include <benchmark/benchmark.h>

#include "roterr/diagrams/block_types.h"
#include "roterr/diagrams/cascade.h"
#include "roterr/diagrams/paper_diagrams.h"
#include "roterr/diagrams/paper_experiments.h"
#include "roterr/diagrams/plugins.h"
#include "roterr/framework/context.h"
#include "soft_yaw_metric.h"

namespace roterr {
namespace {

enum Kind { kBuiltIn = 0, kLinked = 1, kPlugin = 2 };
const char* kLabels[] = {"built-in metric C", "soft_yaw linked in", "soft_yaw from the plugin"};

std::unique_ptr<LeafSystem> MakeMetric(Kind kind) {
  if (kind == kLinked)
    return std::make_unique<roterr_examples::SoftYawRotationVector>(
        roterr_examples::SoftYawParams{});
  if (kind == kPlugin) LoadPlugin(SOFT_YAW_PLUGIN);
  return ProjectBlocks().Get(kind == kBuiltIn ? "metric_rotation_vector" : "soft_yaw")
      .MakeDefault();
}

Eigen::VectorXd Flat(const Eigen::Matrix3d& R) {
  return Eigen::Map<const Eigen::VectorXd>(R.data(), 9);
}

void BM_MetricCall(benchmark::State& state) {
  const Kind kind = static_cast<Kind>(state.range(0));
  state.SetLabel(kLabels[kind]);
  const auto metric = MakeMetric(kind);
  auto context = metric->CreateDefaultContext();
  const InputPort& R_WB = metric->get_input_port(0);
  const InputPort& R_WD = metric->get_input_port(1);
  const OutputPort& e_R_B = metric->get_output_port(0);
  const Eigen::VectorXd R_WD_flat =
      Flat(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix());
  const Eigen::VectorXd R_a =
      Flat(Eigen::AngleAxisd(1.1, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix());
  const Eigen::VectorXd R_b =
      Flat(Eigen::AngleAxisd(2.7, Eigen::Vector3d(-3, 1, 2).normalized()).toRotationMatrix());
  context->FixInput(R_WD, R_WD_flat);
  bool flip = false;
  for (auto _ : state) {
    context->FixInput(R_WB, flip ? R_a : R_b);
    flip = !flip;
    benchmark::DoNotOptimize(e_R_B.Eval(*context).data());
  }
}
BENCHMARK(BM_MetricCall)->Arg(kBuiltIn)->Arg(kLinked)->Arg(kPlugin);

void BM_PaperRun(benchmark::State& state) {
  const Kind kind = static_cast<Kind>(state.range(0));
  state.SetLabel(kLabels[kind]);
  const ExperimentSpec e = PaperExperiments().at(1);
  CascadeConfig config = PaperConfig(e, MetricId::kC, PlantType::kRigidBody);
  if (kind != kBuiltIn) {
    config.metric = "soft_yaw";
    MakeMetric(kind);  // loads the plugin once
    config.custom_metric = [kind]() -> std::unique_ptr<System> { return MakeMetric(kind); };
  }
  for (auto _ : state) benchmark::DoNotOptimize(RunCascade(config).log.values.data());
}
BENCHMARK(BM_PaperRun)->Arg(kBuiltIn)->Arg(kLinked)->Arg(kPlugin)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace roterr

BENCHMARK_MAIN();
