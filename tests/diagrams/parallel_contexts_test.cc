// Two contexts of one diagram, simulated in two threads at once, give the
// same trajectories bit for bit as the same contexts simulated one after
// the other. Before the Simbody plant kept its Simbody System and State
// per context (scratch), both threads wrote the plant's one State and the
// runs interfered. Also run under ThreadSanitizer (the tsan preset).
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "roterr/diagrams/cascade.h"
#include "roterr/diagrams/paper_experiments.h"
#include "roterr/framework/simulator.h"

namespace roterr {
namespace {

std::vector<double> Simulate(const Cascade& cascade, const CascadeConfig& config,
                             const PlantInitialState& initial, double t_end) {
  auto context = cascade.diagram->CreateDefaultContext();
  cascade.plant->SetInitialState(context->leaf(*cascade.plant), initial);
  Simulator sim(*cascade.diagram, std::move(context), config.simulator);
  sim.AdvanceTo(t_end);
  return cascade.logger->log(sim.context()).values;
}

class ParallelContextsTest : public ::testing::TestWithParam<PlantType> {};

TEST_P(ParallelContextsTest, TwoThreadsGiveTheSerialRuns) {
  const ExperimentSpec exp2 = PaperExperiments().at(1);
  const CascadeConfig config = PaperConfig(exp2, MetricId::kE, GetParam());
  const Cascade cascade = BuildCascade(config);
  // Two different runs of the one diagram: exp. 2's start, and a start
  // rolled 60 deg and moving, so that any shared scratch shows.
  PlantInitialState a = config.initial;
  PlantInitialState b = config.initial;
  b.R_WB = PlantInitialState::FromRollPitchYaw(1.047, -0.3, 0.5);
  b.v_W << 1.0, -2.0, 0.5;
  const double t_end = 0.5;

  const std::vector<double> serial_a = Simulate(cascade, config, a, t_end);
  const std::vector<double> serial_b = Simulate(cascade, config, b, t_end);
  ASSERT_NE(serial_a, serial_b);

  for (int repeat = 0; repeat < 3; ++repeat) {
    std::vector<double> parallel_a, parallel_b;
    std::thread ta([&] { parallel_a = Simulate(cascade, config, a, t_end); });
    std::thread tb([&] { parallel_b = Simulate(cascade, config, b, t_end); });
    ta.join();
    tb.join();
    EXPECT_EQ(parallel_a, serial_a) << "repeat " << repeat;
    EXPECT_EQ(parallel_b, serial_b) << "repeat " << repeat;
  }
}

INSTANTIATE_TEST_SUITE_P(BothPlants, ParallelContextsTest,
                         ::testing::Values(PlantType::kSimbody, PlantType::kRigidBody),
                         [](const auto& info) {
                           return info.param == PlantType::kSimbody ? "Simbody"
                                                                    : "RigidBody";
                         });

}  // namespace
}  // namespace roterr
