// Your own rotational error metric in the paper's experiments, next to the
// catalogue's metrics, in two ways:
//
//   1. C++: CascadeConfig::custom_metric makes the cascade's metric block.
//   2. Diagram files: a block type of your own in a registry that also has
//      the project's types, so the paper's files load with
//      metric.type = your type.
//
// The metric here is the rotation vector of R_e = R_WD^T R_WB (metric C)
// with its body-z component scaled by yaw_weight: a "soft yaw" rotation
// vector, with a parameter struct of its own (SoftYawParams). The same
// block as a plugin, for `roterr` itself: soft_yaw_plugin.cc.
// Built with the project and run by ctest (docs_example_own_metric), so it
// cannot rot. See docs/own_metric.md.
//
// Run: build/release/tests/docs_example_own_metric diagrams/paper

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "roterr/blocks/metric_block.h"
#include "roterr/diagrams/block_types.h"
#include "roterr/diagrams/diagram_loader.h"
#include "roterr/diagrams/paper_diagrams.h"
#include "roterr/diagrams/paper_experiments.h"
#include "soft_yaw_metric.h"

namespace {

using namespace roterr;
using roterr_examples::SoftYawParams;
using roterr_examples::SoftYawRotationVector;

void PrintRow(const std::string& what, const RunSummary& s) {
  std::printf("%-34s %9.3f %10.3f %10.2g %12.2g\n", what.c_str(),
              s.experiment == 2 ? s.max_abs_x_m : s.max_line_deviation_m,
              s.time_to_0p1m_s, s.final_position_error_m, s.final_yaw_error_deg);
}

}  // namespace

int main(int argc, char** argv) {
  const std::string paper_dir = argc > 1 ? argv[1] : "diagrams/paper";
  const std::vector<ExperimentSpec> experiments = PaperExperiments();
  SoftYawParams soft;
  soft.yaw_weight = 0.2;

  std::printf("%-34s %9s %10s %10s %12s\n", "experiment / metric", "path (m)",
              "to 0.1 m", "final (m)", "yaw (deg)");
  bool ok = true;
  for (int number : {2, 3}) {
    const ExperimentSpec& e = experiments.at(number - 1);
    // 1. C++: the paper's configuration with the metric block replaced.
    CascadeConfig own = PaperConfig(e, MetricId::kC, PlantType::kSimbody);
    own.metric = "soft_yaw";
    own.custom_metric = [soft] { return std::make_unique<SoftYawRotationVector>(soft); };
    const RunSummary mine = Summarize(e, RunCascade(own));
    for (MetricId id : {MetricId::kC, MetricId::kE}) {
      const RunSummary s = Summarize(e, RunCascade(PaperConfig(e, id, PlantType::kSimbody)));
      PrintRow(e.key + " " + std::string(MetricLetter(id)), s);
    }
    PrintRow(e.key + " soft_yaw (C++)", mine);

    // 2. Diagram files: the project's block types plus this one.
    BlockRegistry registry;
    AddProjectBlocks(&registry);
    registry.Add<SoftYawParams>(
        "soft_yaw", "rotation vector with its body-z part scaled by yaw_weight",
        [](const SoftYawParams& p) { return std::make_unique<SoftYawRotationVector>(p); });
    LoadOptions options;
    options.registry = &registry;
    // The file's metric parameters (a_yaw, d_yaw) are the catalogue's:
    // with the type changed to one with other parameters they are left out.
    options.overrides = {{"metric", "type", "soft_yaw"}, {"metric", "yaw_weight", "0.2"}};
    const DiagramSpec spec = LoadDiagramFile(PaperDiagramPath(paper_dir, e), options);
    const RunSummary from_file = Summarize(e, RunCascadeDiagram(spec));
    PrintRow(e.key + " soft_yaw (file)", from_file);

    // Both ways build the same loop, so they give the same run; and the
    // metric must bring the vehicle to its goal.
    if (from_file.max_abs_x_m != mine.max_abs_x_m ||
        from_file.final_position_error_m != mine.final_position_error_m) {
      std::fprintf(stderr, "%s: the file and the C++ config gave different runs\n",
                   e.key.c_str());
      ok = false;
    }
    if (!(mine.final_position_error_m < 0.01)) {
      std::fprintf(stderr, "%s: soft_yaw ends %g m from the goal\n", e.key.c_str(),
                   mine.final_position_error_m);
      ok = false;
    }
  }
  return ok ? 0 : 1;
}
