#pragma once

#include <optional>
#include <string>
#include <vector>

#include "roterr/blocks/metric_block.h"
#include "roterr/diagrams/cascade.h"
#include "roterr/diagrams/diagram_spec.h"
#include "roterr/diagrams/paper_experiments.h"

namespace roterr {

/// The file of experiment `e` in `dir`: `<dir>/<e.key>.json`
/// (diagrams/paper/ in the source tree, share/roterr/paper installed).
std::string PaperDiagramPath(const std::string& dir, const ExperimentSpec& e);

/// Loads experiment `e`'s file as `roterr reproduce` runs it: the block
/// "metric" gets the type of `metric` and `metric_params`, the block
/// "plant" the type of `plant` (both through load overrides, exactly like
/// `--set metric.type=... --set plant.type=...`).
/// With `controller` other than "paper", also --set controller.type=
/// `controller` (docs/controllers.md): the metric then only observes.
DiagramSpec LoadPaperDiagram(const std::string& dir, const ExperimentSpec& e,
                             MetricId metric, const MetricParams& metric_params,
                             PlantType plant, const std::string& controller = "paper");

/// The same with the block "metric" of type `metric_type`, any registered
/// type (a plugin's, docs/plugins.md): the file's metric parameters that
/// the type does not have are left out (BlockSpec::left_out).
DiagramSpec LoadPaperDiagram(const std::string& dir, const ExperimentSpec& e,
                             const std::string& metric_type, PlantType plant);

/// What a name in `roterr reproduce --metrics` (and Python's
/// reproduce(metrics=...)) means: a metric of Table I (its letter, name or
/// block type name, e.g. "E", "decomposed_half_angle", "metric_E"), or
/// else the name of any type of ProjectBlocks() (a plugin's, a Python
/// block's), flown in the metric block's place.
struct PaperMetricChoice {
  std::optional<MetricId> id;  ///< a catalogue metric
  std::string type;            ///< the block type otherwise
};
/// Throws InputError, naming `what` (the option) and the plugins' types,
/// or saying `how_to_load` them when none is loaded, for a name that is
/// neither.
PaperMetricChoice ResolvePaperMetric(const std::string& name, const std::string& what,
                                     const std::string& how_to_load);

/// The library's built-in copy of the experiment file `<key>.json` (built
/// from diagrams/paper/ with the library), as it is; with `metric` and
/// `plant`, switched like LoadPaperDiagram does, the metric keeping the
/// file's parameters. PaperExperiments() and PaperConfig() are read from
/// these, so the files are the one definition of the paper's runs. Throws
/// InputError for a key that is not one of PaperExperiments()'.
DiagramSpec LoadBuiltInPaperDiagram(const std::string& key);
DiagramSpec LoadBuiltInPaperDiagram(const std::string& key, MetricId metric,
                                    PlantType plant, const std::string& controller = "paper");
/// The same with the block "metric" of type `metric_type`, any type of
/// ProjectBlocks() (a plugin's, a Python block's): the file's metric
/// parameters the type does not have are left out.
DiagramSpec LoadBuiltInPaperDiagram(const std::string& key, const std::string& metric_type,
                                    PlantType plant);

/// What a diagram wired like BuildCascade's says, in CascadeConfig's terms:
/// it reads the blocks reference, position_controller, attitude_command,
/// metric, attitude_controller, thrust_hold, mixer and plant, and the
/// simulation and log settings. Used for summaries and run.json, so they
/// report the values the run used. Throws DiagramError naming a missing
/// block or a block of a type that does not fit.
CascadeConfig CascadeConfigOf(const DiagramSpec& spec);

/// Builds `spec` and simulates it for simulation.duration_s; the record is
/// the "log" section's, the config CascadeConfigOf(spec).
CascadeRun RunCascadeDiagram(const DiagramSpec& spec);

/// RunCascadeDiagram for every spec, `jobs` at a time (each run builds its
/// own diagram and plant); results in the order of `specs`. The first error
/// of any run is rethrown after all threads have stopped.
std::vector<CascadeRun> RunAllCascadeDiagrams(const std::vector<DiagramSpec>& specs,
                                              int jobs);

}  // namespace roterr
