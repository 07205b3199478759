#include "roterr/diagrams/paper_diagrams.h"

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "roterr/blocks/attitude_command.h"
#include "roterr/blocks/attitude_controller.h"
#include "roterr/blocks/position_controller.h"
#include "roterr/diagrams/block_types.h"
#include "roterr/diagrams/diagram_loader.h"
#include "roterr/diagrams/plugins.h"

namespace roterr {
namespace {

const BlockSpec& Block(const DiagramSpec& spec, const std::string& name,
                       const std::vector<std::string>& types) {
  const BlockSpec& b = spec.GetBlock(name);
  if (std::find(types.begin(), types.end(), b.type->name) == types.end())
    spec.Fail(b.path + "/type", "a cascade's block '" + name + "' must be of type " +
                                    JoinNames(types) + ", not " + b.type->name);
  return b;
}

std::vector<double> ToStd(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

}  // namespace

namespace internal {
const char* PaperDiagramText(const std::string& key);  // paper_files.cc
}

namespace {
DiagramOverride PlantOverride(PlantType plant) {
  return {"plant", "type",
          plant == PlantType::kSimbody ? "simbody_quadrotor_plant" : "rigid_body_quadrotor_plant"};
}

DiagramSpec LoadBuiltIn(const std::string& key, const LoadOptions& options) {
  const char* text = internal::PaperDiagramText(key);
  if (text == nullptr)
    throw InputError("no built-in paper experiment file '" + key +
                     ".json'; they are: exp1_direction_change, exp2_yaw_step, exp3_diagonal");
  return LoadDiagramString(text, "<built-in diagrams/paper/" + key + ".json>", options);
}
}  // namespace

DiagramSpec LoadBuiltInPaperDiagram(const std::string& key) { return LoadBuiltIn(key, {}); }

DiagramSpec LoadBuiltInPaperDiagram(const std::string& key, MetricId metric, PlantType plant,
                                    const std::string& controller) {
  LoadOptions options;
  options.overrides = {{"metric", "type", MetricBlockTypeName(metric)}, PlantOverride(plant)};
  if (controller != "paper") options.overrides.push_back({"controller", "type", controller});
  return LoadBuiltIn(key, options);
}

DiagramSpec LoadBuiltInPaperDiagram(const std::string& key, const std::string& metric_type,
                                    PlantType plant) {
  LoadOptions options;
  options.overrides = {{"metric", "type", metric_type}, PlantOverride(plant)};
  return LoadBuiltIn(key, options);
}

std::string PaperDiagramPath(const std::string& dir, const ExperimentSpec& e) {
  return dir + "/" + e.key + ".json";
}

DiagramSpec LoadPaperDiagram(const std::string& dir, const ExperimentSpec& e,
                             MetricId metric, const MetricParams& metric_params,
                             PlantType plant, const std::string& controller) {
  char a_yaw[40];
  std::snprintf(a_yaw, sizeof(a_yaw), "%.17g", metric_params.a_yaw);
  LoadOptions options;
  options.overrides = {
      {"metric", "type", MetricBlockTypeName(metric)},
      {"metric", "a_yaw", a_yaw},
      {"metric", "d_yaw", metric_params.d_yaw == DYawTerm::kSin ? "sin" : "none"},
      PlantOverride(plant)};
  if (controller != "paper") options.overrides.push_back({"controller", "type", controller});
  return LoadDiagramFile(PaperDiagramPath(dir, e), options);
}

DiagramSpec LoadPaperDiagram(const std::string& dir, const ExperimentSpec& e,
                             const std::string& metric_type, PlantType plant) {
  LoadOptions options;
  options.overrides = {{"metric", "type", metric_type}, PlantOverride(plant)};
  return LoadDiagramFile(PaperDiagramPath(dir, e), options);
}

PaperMetricChoice ResolvePaperMetric(const std::string& name, const std::string& what,
                                     const std::string& how_to_load) {
  const BlockType* type = ProjectBlocks().Find(name);
  for (MetricId id : PaperMetrics())
    if ((type != nullptr && type->name == MetricBlockTypeName(id)) || name == MetricLetter(id) ||
        name == MetricName(id))
      return {id, ""};
  if (type != nullptr) return {std::nullopt, type->name};
  std::vector<std::string> own;
  for (const std::string& n : ProjectBlocks().type_names())
    if (PluginOfType(n) != nullptr) own.push_back(n);
  throw InputError(what + ": '" + name + "' is neither a metric of Table I (A, B, C, D, E, F, G, "
                   "ZYX, or their names) nor a block type" +
                   (own.empty() ? " (no plugin is loaded: " + how_to_load + ")"
                                : "; the plugins' types are: " + JoinNames(own)));
}

CascadeConfig CascadeConfigOf(const DiagramSpec& spec) {
  CascadeConfig c;
  const BlockSpec& metric = spec.GetBlock("metric");
  bool catalogue = false;
  for (MetricId id : kAllMetricIds) {
    if (MetricBlockTypeName(id) == metric.type->name) {
      c.metric = std::string(MetricLetter(id));
      catalogue = true;
    }
  }
  if (catalogue) {
    c.metric_params = metric.params.get<MetricParams>();
  } else {
    // A type of the caller's own registry (docs/own_metric.md): the run
    // makes it from the file's parameters, like BuildDiagram does.
    c.metric = metric.type->name;
    const BlockType* type = metric.type;
    const BlockParams params = metric.params;
    c.custom_metric = [type, params]() -> std::unique_ptr<System> {
      return type->Make(params);
    };
  }
  c.position = Block(spec, "position_controller", {"position_controller"})
                   .params.get<PositionControllerParams>();
  c.command = Block(spec, "attitude_command", {"attitude_command"})
                  .params.get<AttitudeCommandParams>();
  const BlockSpec& attitude = spec.GetBlock("attitude_controller");
  const std::vector<std::string> firmware = {
      "px4_attitude_controller", "mellinger_attitude_controller",
      "brescianini_attitude_controller", "lee_attitude_controller"};
  if (attitude.type->name == "attitude_controller") {
    c.attitude = attitude.params.get<AttitudeControllerParams>();
  } else if (std::find(firmware.begin(), firmware.end(), attitude.type->name) != firmware.end()) {
    // px4_attitude_controller -> px4, and so on (controller.type's names).
    c.controller = attitude.type->name.substr(0, attitude.type->name.find('_'));
  } else {
    // A controller of one's own in the paper controller's place (a
    // plugin's, a Python block's): named by its type.
    c.controller = attitude.type->name;
  }
  const BlockSpec& plant =
      Block(spec, "plant", {"simbody_quadrotor_plant", "rigid_body_quadrotor_plant"});
  const auto& pp = plant.params.get<QuadrotorPlantBlockParams>();
  c.vehicle = pp.vehicle;
  c.plant = plant.type->name == "simbody_quadrotor_plant" ? PlantType::kSimbody
                                                           : PlantType::kRigidBody;
  c.rotor_model = pp.rotor_model;
  c.initial = pp.initial;
  c.mixer_mode = Block(spec, "mixer", {"mixer"}).params.get<MixerBlockParams>().mode;
  c.control_rate_hz =
      1.0 / Block(spec, "thrust_hold", {"zero_order_hold"})
                .params.get<ZeroOrderHoldBlockParams>()
                .period_s;
  c.simulator = spec.simulation.options();
  c.duration_s = spec.simulation.duration_s;
  c.log_period_s = spec.log.period_s;
  const BlockSpec& ref = Block(spec, "reference",
                               {"setpoint_reference", "step_reference", "minimum_jerk_trajectory"});
  if (ref.type->name == "setpoint_reference") {
    const auto& r = ref.params.get<SetpointReferenceParams>();
    c.reference.kind = ReferenceConfig::Kind::kSetpoint;
    c.reference.p_W = r.p_W;
    c.reference.yaw_rad = r.yaw_rad;
  } else if (ref.type->name == "step_reference") {
    const auto& r = ref.params.get<StepReferenceParams>();
    c.reference.kind = ReferenceConfig::Kind::kStep;
    c.reference.p_before_W = r.p_before_W;
    c.reference.yaw_before_rad = r.yaw_before_rad;
    c.reference.p_W = r.p_after_W;
    c.reference.yaw_rad = r.yaw_after_rad;
    c.reference.t_step_s = r.t_step_s;
  } else {
    const auto& r = ref.params.get<MinimumJerkTrajectoryParams>();
    c.reference.kind = ReferenceConfig::Kind::kMinimumJerk;
    c.reference.times_s = ToStd(r.times_s);
    c.reference.positions_W = r.positions();
    c.reference.yaws_rad = ToStd(r.yaws_rad);
  }
  return c;
}

CascadeRun RunCascadeDiagram(const DiagramSpec& spec) {
  CascadeRun run;
  run.config = CascadeConfigOf(spec);
  BuiltDiagram built = BuildDiagram(spec);
  if (built.log == nullptr) spec.Fail("/log", "a cascade run needs a \"log\" section");
  CheckRunSize(spec, *built.diagram, spec.simulation.duration_s);
  run.columns = built.log->column_names();
  const auto t0 = std::chrono::steady_clock::now();
  Simulator sim(*built.diagram, nullptr, spec.simulation.options());
  try {
    sim.AdvanceTo(spec.simulation.duration_s);
  } catch (const SimulationError& e) {
    // Among many runs in parallel, say which one: the file and the types
    // of its metric and plant (what reproduce and sweeps switch).
    std::string which = spec.file;
    for (const char* name : {"metric", "attitude_controller", "plant"})
      if (const BlockSpec* b = spec.FindBlock(name))
        which += std::string(which == spec.file ? " (" : ", ") + name + " " + b->type->name;
    if (which != spec.file) which += ")";
    throw SimulationError(which + ": " + e.what());
  }
  run.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  run.steps = sim.num_steps();
  run.log = built.log->log(sim.context());
  return run;
}

std::vector<CascadeRun> RunAllCascadeDiagrams(const std::vector<DiagramSpec>& specs,
                                              int jobs) {
  std::vector<CascadeRun> runs(specs.size());
  ParallelFor(specs.size(), jobs, [&](size_t i) { runs[i] = RunCascadeDiagram(specs[i]); });
  return runs;
}

}  // namespace roterr
