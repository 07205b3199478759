// Every diagram file the project ships runs the same with the context's
// cache switched off (Context::DisableCaching: every value computed again
// after any change) as with it on, bit for bit. A block whose output reads
// an input its PortDeps do not name, or that reads time after declaring
// itself time-independent, keeps a stale value in the cached run and fails
// here in any build (checked builds refuse the read itself).
#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "roterr/diagrams/diagram_loader.h"
#include "roterr/diagrams/diagram_spec.h"
#include "roterr/framework/simulator.h"

namespace roterr {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> ShippedDiagrams() {
  std::vector<std::string> files;
  for (const char* dir : {"paper", "examples", "studies"})
    for (const auto& e : fs::directory_iterator(std::string(ROTERR_SOURCE_DIR) + "/diagrams/" + dir))
      if (e.path().extension() == ".json") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

struct Outcome {
  std::vector<LogData> logs;
  Eigen::VectorXd xc, xd;
  int64_t steps = 0;
};

Outcome RunFile(const std::string& file, bool cached) {
  LoadOptions options;
  options.overrides.push_back(DiagramOverride::Parse("simulation.duration_s=2"));
  const DiagramSpec spec = LoadDiagramFile(file, options);
  BuiltDiagram built = BuildDiagram(spec);
  auto context = built.diagram->CreateDefaultContext();
  if (!cached) context->DisableCaching();
  Simulator sim(*built.diagram, std::move(context), spec.simulation.options());
  sim.AdvanceTo(spec.simulation.duration_s);
  Outcome o;
  if (built.log != nullptr) o.logs.push_back(built.log->log(sim.context()));
  for (const auto& [name, logger] : built.logger_blocks) o.logs.push_back(logger->log(sim.context()));
  o.xc = sim.context().continuous_state();
  o.xd = sim.context().discrete_state();
  o.steps = sim.num_steps();
  return o;
}

TEST(CachingTest, EveryShippedDiagramRunsTheSameWithTheCacheOff) {
  const std::vector<std::string> files = ShippedDiagrams();
  ASSERT_GE(files.size(), 20u);
  for (const std::string& file : files) {
    SCOPED_TRACE(file);
    const Outcome a = RunFile(file, true), b = RunFile(file, false);
    EXPECT_EQ(a.steps, b.steps);
    ASSERT_EQ(a.xc.size(), b.xc.size());
    for (Eigen::Index i = 0; i < a.xc.size(); ++i) ASSERT_EQ(a.xc[i], b.xc[i]) << "state " << i;
    ASSERT_EQ(a.xd.size(), b.xd.size());
    for (Eigen::Index i = 0; i < a.xd.size(); ++i) ASSERT_EQ(a.xd[i], b.xd[i]) << "discrete " << i;
    ASSERT_EQ(a.logs.size(), b.logs.size());
    int logged = 0;
    for (size_t k = 0; k < a.logs.size(); ++k) {
      ASSERT_EQ(a.logs[k].times, b.logs[k].times);
      ASSERT_EQ(a.logs[k].values.size(), b.logs[k].values.size());
      for (size_t i = 0; i < a.logs[k].values.size(); ++i)
        ASSERT_EQ(a.logs[k].values[i], b.logs[k].values[i])
            << "log " << k << " sample " << i / a.logs[k].row_size << " column "
            << i % a.logs[k].row_size;
      logged += a.logs[k].num_samples();
    }
    // Something was compared beyond the final state.
    EXPECT_GT(logged + a.xd.size(), 0) << "nothing logged";
  }
}

}  // namespace
}  // namespace roterr
