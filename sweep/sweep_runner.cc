#include "roterr/sweep/sweep_runner.h"

#include "roterr/sweep/cascade_probe.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>

#include <nlohmann/json.hpp>

#include "roterr/diagrams/block_types.h"
#include "roterr/diagrams/diagram_spec.h"
#include "roterr/framework/csv_writer.h"
#include "roterr/framework/parallel_for.h"
#include "roterr/framework/simulator.h"
#include "roterr/plants/quadrotor_plant.h"

namespace roterr {
namespace {

// Thrown by the step monitor to end a run that left the bound.
struct StopRun {};


std::string FirstLine(const std::string& s) { return s.substr(0, s.find('\n')); }

DiagramSpec LoadRun(const SweepSpec& spec, int64_t index) {
  LoadOptions options;
  options.overrides = spec.Overrides(index);
  options.registry = spec.registry;
  try {
    const size_t b = spec.BaseIndex(index);
    return LoadDiagramString(spec.base_texts[b], spec.base_files[b], options);
  } catch (const DiagramError& e) {
    throw InputError(spec.file + ": run " + std::to_string(index) + ": " + e.what());
  }
}

}  // namespace

std::string CsvLine(const std::vector<std::string>& cells) {
  std::string line;
  for (size_t i = 0; i < cells.size(); ++i) {
    if (i > 0) line += ',';
    const std::string& c = cells[i];
    if (c.find_first_of(",\"\n\r") == std::string::npos) {
      line += c;
      continue;
    }
    line += '"';
    for (char ch : c) {
      if (ch == '"') line += '"';
      line += ch == '\n' || ch == '\r' ? ' ' : ch;
    }
    line += '"';
  }
  return line + '\n';
}

// One build: the run's diagram spec (with the overrides that need a build),
// the diagram, and a context whose clones start every run of it.
struct SweepRunner::Prototype {
  DiagramSpec spec;
  BuiltDiagram built;
  std::unique_ptr<Context> context;
  std::unique_ptr<CascadeProbe> probe;
};

// One thread's builds, by the text of the overrides they were built with.
struct SweepRunner::Workspace {
  std::map<std::string, std::unique_ptr<Prototype>> builds;
};

namespace {

// A plant's initial state: the "initial_*" fields of a plant block's
// QuadrotorPlantBlockParams (its PlantInitialState), which a context sets
// directly (QuadrotorPlant::SetInitialState).
bool IsInitialStateField(const std::string& key) { return key.rfind("initial_", 0) == 0; }

// Builds kept per thread before they are dropped (an axis that rebuilds
// every run would otherwise keep every build).
constexpr size_t kMaxBuildsPerThread = 32;

}  // namespace


SweepRunner::SweepRunner(const SweepSpec& spec, bool fresh_builds)
    : spec_(spec), fresh_builds_(fresh_builds) {
  // The first run of each base is built and probed: the blocks the
  // measures read are in every base, and a path is set on a clone only
  // where it can be in every base.
  std::vector<bool> on_context_everywhere;
  steps_per_run_ = 0;
  for (size_t base = 0; base < spec.base_files.size(); ++base) {
    const int64_t first = spec.FirstRunOfBase(base);
    DiagramSpec d = LoadRun(spec, first);
    d.log_signals.clear();
    BuiltDiagram built;
    try {
      built = BuildDiagram(d);
      // The limits `roterr run` checks up front (steps, max_steps, events):
      // a 1e300 s run is refused here, not counted in garbage steps/s.
      CheckRunSize(d, *built.diagram, d.simulation.duration_s);
    } catch (const DiagramError& e) {
      throw InputError(spec.file + ": run " + std::to_string(first) + ": " + e.what());
    }
    const auto context = built.diagram->CreateDefaultContext();
    // The blocks the measures read are there, and the goal is finite.
    (void)CascadeProbe(d, *built.diagram, *context).LimitsIn(*context, d.simulation.duration_s);
    // Steps per run as the bases' mean (for steps/s; exact with one base).
    steps_per_run_ += std::llround(d.simulation.duration_s / d.simulation.step_s);
    AnalyzePaths(d, built);
    if (base == 0) {
      on_context_everywhere = on_context_;
    } else {
      for (size_t i = 0; i < on_context_.size(); ++i)
        on_context_everywhere[i] = on_context_everywhere[i] && on_context_[i];
    }
  }
  steps_per_run_ /= static_cast<int64_t>(spec.base_files.size());
  on_context_ = on_context_everywhere;
  rebuild_paths_.clear();
  size_t i = 0;
  for (const SweepAxis& a : spec.axes) {
    if (a.kind == "base") rebuild_paths_.push_back("base");
    for (const std::string& path : a.paths)
      if (!on_context_[i++]) rebuild_paths_.push_back(path);
  }
}

void SweepRunner::AnalyzePaths(const DiagramSpec& d, const BuiltDiagram& built) {
  const SweepSpec& spec = spec_;
  on_context_.clear();

  // Which axis paths a clone of one build's context can take: a tunable
  // parameter (one the block reads from its context), or a plant's initial
  // state. The rest (a block's type, a structural parameter, any parameter
  // of a block whose type varies, the vehicle, simulation and log
  // settings) need a build of their own.
  std::set<std::string> typed;
  for (const SweepAxis& a : spec.axes)
    for (const std::string& path : a.paths)
      if (path.size() > 5 && path.compare(path.size() - 5, 5, ".type") == 0)
        typed.insert(path.substr(0, path.size() - 5));
  // controller.type replaces the attitude controller's block (and adds
  // PX4's rate loop): their parameters vary with it.
  if (typed.count(kControllerName)) {
    typed.insert("attitude_controller");
    typed.insert("rate_controller");
  }
  for (const SweepAxis& a : spec.axes)
    for (const std::string& path : a.paths) {
      const size_t dot = path.find('.');
      const std::string block = path.substr(0, dot), key = path.substr(dot + 1);
      bool on_context = false;
      const bool in_diagram = std::any_of(d.blocks.begin(), d.blocks.end(),
                                          [&](const BlockSpec& b) { return b.name == block; });
      if (key != "type" && typed.count(block) == 0 && in_diagram) {
        const auto* leaf = dynamic_cast<const LeafSystem*>(&built.diagram->GetSubsystem(block));
        const ParamSchema* schema = leaf != nullptr ? leaf->param_schema() : nullptr;
        const ParamSchema& given = d.GetBlock(block).params.schema();
        if (IsInitialStateField(key)) {
          // A shipped plant's block: its initial state is the block's
          // PlantInitialState (QuadrotorPlantBlockParams::initial).
          on_context = dynamic_cast<const QuadrotorPlant*>(leaf) != nullptr &&
                       d.GetBlock(block).params.type() == typeid(QuadrotorPlantBlockParams);
        } else if (schema != nullptr && schema->has_field(key) && given.has_field(key)) {
          const ParamField& f = schema->field(key);
          on_context = !f.structural && f.kind == given.field(key).kind;
        }
      }
      on_context_.push_back(on_context);
    }
}

SweepRunner::~SweepRunner() = default;

RunMeasures SweepRunner::Run(int64_t index) const {
  if (fresh_builds_) return RunFresh(index, "");
  std::unique_ptr<Workspace> ws;
  {
    std::lock_guard<std::mutex> lock(pool_mutex_);
    if (!pool_.empty()) {
      ws = std::move(pool_.back());
      pool_.pop_back();
    }
  }
  if (!ws) ws = std::make_unique<Workspace>();
  struct GiveBack {
    const SweepRunner* runner;
    std::unique_ptr<Workspace>* ws;
    ~GiveBack() {
      std::lock_guard<std::mutex> lock(runner->pool_mutex_);
      runner->pool_.push_back(std::move(*ws));
    }
  } give_back{this, &ws};
  return RunOnClone(*ws, index);
}

RunMeasures SweepRunner::RunOnClone(Workspace& ws, int64_t index) const {
  const std::vector<DiagramOverride> all = spec_.Overrides(index);
  const size_t fixed = spec_.fixed.size();
  std::vector<DiagramOverride> rebuild(all.begin(), all.begin() + static_cast<long>(fixed));
  std::map<std::string, std::vector<DiagramOverride>> on_context;  // by block
  for (size_t i = fixed; i < all.size(); ++i) {
    if (on_context_[i - fixed]) {
      on_context[all[i].block].push_back(all[i]);
    } else {
      rebuild.push_back(all[i]);
    }
  }
  const size_t base = spec_.BaseIndex(index);
  std::string key = "base " + std::to_string(base) + "\n";
  for (const DiagramOverride& o : rebuild) key += o.block + "." + o.key + "=" + o.value + "\n";
  auto found = ws.builds.find(key);
  if (found == ws.builds.end()) {
    if (ws.builds.size() >= kMaxBuildsPerThread) ws.builds.clear();
    auto proto = std::make_unique<Prototype>();
    LoadOptions options;
    options.overrides = rebuild;
    options.registry = spec_.registry;
    try {
      proto->spec = LoadDiagramString(spec_.base_texts[base], spec_.base_files[base], options);
      proto->spec.log_signals.clear();
      proto->built = BuildDiagram(proto->spec);
      CheckRunSize(proto->spec, *proto->built.diagram, proto->spec.simulation.duration_s);
    } catch (const DiagramError& e) {
      throw InputError(spec_.file + ": run " + std::to_string(index) + ": " + e.what());
    }
    proto->context = proto->built.diagram->CreateDefaultContext();
    proto->probe = std::make_unique<CascadeProbe>(proto->spec, *proto->built.diagram, *proto->context);
    found = ws.builds.emplace(key, std::move(proto)).first;
  }
  const Prototype& proto = *found->second;
  const Diagram& diagram = *proto.built.diagram;
  std::unique_ptr<Context> context = proto.context->Clone();
  for (const auto& [block, overrides] : on_context) {
    const BlockSpec& b = proto.spec.GetBlock(block);
    BlockParams params = b.params;
    try {
      ApplyParamOverrides(overrides, block, *b.type, &params, spec_.base_files[base]);
    } catch (const DiagramError& e) {
      throw InputError(spec_.file + ": run " + std::to_string(index) + ": " + e.what());
    }
    const System& system = diagram.GetSubsystem(block);
    LeafContext& leaf = context->leaf(system);
    // The constructor let initial_* fields here only for a plant whose
    // block holds QuadrotorPlantBlockParams; any other block's are tunable.
    const auto* plant = dynamic_cast<const QuadrotorPlant*>(&system);
    const bool plant_block = plant != nullptr && params.type() == typeid(QuadrotorPlantBlockParams);
    bool initial = false;
    for (const DiagramOverride& o : overrides) {
      if (plant_block && IsInitialStateField(o.key)) {
        initial = true;
      } else {
        try {
          leaf.SetParam(o.key, params.Get(o.key));
        } catch (const InputError& e) {
          throw InputError(spec_.file + ": run " + std::to_string(index) + ": " + o.origin() +
                           ": " + e.what());
        }
      }
    }
    if (initial) plant->SetInitialState(leaf, params.get<QuadrotorPlantBlockParams>().initial);
  }
  Simulator sim(diagram, std::move(context), proto.spec.simulation.options());
  return Measure(&sim, *proto.probe, proto.spec.simulation.duration_s);
}

RunMeasures SweepRunner::Measure(Simulator* simulator, const CascadeProbe& probe,
                                 double duration_s) const {
  Simulator& sim = *simulator;
  const CascadeProbe::Limits limits = probe.LimitsIn(sim.context(), duration_s);
  MeasureAccumulator acc(spec_.measures, limits.goal_W, limits.goal_yaw);
  MeasureSample s;
  auto sample = [&](const Simulator& sm) {
    probe.Read(sm.context(), limits, &s);
    if (!acc.Add(s)) throw StopRun{};
  };
  try {
    // The monitor runs once per accepted state, before the step from it
    // (after the events at its time): samples at the start and at every
    // accepted step's end but the last; the one at T follows the run.
    // Steps shortened to land on events make the spacing uneven, so the
    // time-weighted measures weigh by the time between samples.
    sim.set_monitor(sample, 1);
    // A sample at each crossing of a band the measures time: exact times.
    probe.AddBandWitnesses(&sim, limits, spec_.measures, [&](const MeasureSample& c) {
      if (!acc.Add(c)) throw StopRun{};
    });
    sim.AdvanceTo(duration_s);
    sample(sim);
  } catch (const StopRun&) {
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    // A numerical failure (a value not finite, a plant's own error) is a
    // result, not the end of the sweep.
    acc.Diverge(FirstLine(e.what()));
  }
  return acc.Finish();
}

RunMeasures SweepRunner::RunLogged(int64_t index, const std::string& dir) const {
  std::filesystem::create_directories(dir);
  return RunFresh(index, dir);
}

RunMeasures SweepRunner::RunFresh(int64_t index, const std::string& dir) const {
  // Loaded and built afresh with every override, the way `roterr run` would
  // run it, with the base diagram's log when there is a folder for it.
  DiagramSpec d = LoadRun(spec_, index);
  const bool logged = !dir.empty();
  if (!logged) d.log_signals.clear();
  BuiltDiagram built;
  try {
    built = BuildDiagram(d);
    CheckRunSize(d, *built.diagram, d.simulation.duration_s);
  } catch (const DiagramError& e) {
    throw InputError(spec_.file + ": run " + std::to_string(index) + ": " + e.what());
  }
  auto context = built.diagram->CreateDefaultContext();
  const CascadeProbe probe(d, *built.diagram, *context);
  Simulator sim(*built.diagram, std::move(context), d.simulation.options());
  const RunMeasures m = Measure(&sim, probe, d.simulation.duration_s);
  if (!logged) return m;
  if (built.log != nullptr)
    WriteLogCsv(dir + "/log.csv", *built.log, built.log->log(sim.context()));
  nlohmann::ordered_json j;
  j["run"] = index;
  const std::vector<std::string> axes = spec_.AxisColumns(), cells = spec_.AxisCells(index);
  for (size_t i = 0; i < axes.size(); ++i) j["axes"][axes[i]] = cells[i];
  auto number = [](double v) {
    return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
  };
  for (const RunMeasures::Field& f : RunMeasures::Fields()) {
    if (f.flag != nullptr) {
      j["measures"][f.name] = m.*f.flag;
    } else if (f.number != nullptr) {
      j["measures"][f.name] = number(m.*f.number);
    } else {
      j["measures"][f.name] = m.*f.text;
    }
  }
  j["overrides"] = nlohmann::json::array();
  for (const DiagramOverride& o : spec_.Overrides(index))
    j["overrides"].push_back(o.block + "." + o.key + "=" + o.value);
  WriteFileAtomically(dir + "/measures.json", j.dump(2) + "\n");
  return m;
}

std::string SweepRunner::HeaderLine() const {
  std::vector<std::string> cells = {"run"};
  for (const std::string& c : spec_.AxisColumns()) cells.push_back(c);
  for (const std::string& c : RunMeasures::Columns()) cells.push_back(c);
  return CsvLine(cells);
}

std::string SweepRunner::RowLine(int64_t index, const RunMeasures& m) const {
  std::vector<std::string> cells = {std::to_string(index)};
  for (std::string& c : spec_.AxisCells(index)) cells.push_back(std::move(c));
  for (std::string& c : m.Cells()) cells.push_back(std::move(c));
  return CsvLine(cells);
}

void RunParallel(const SweepRunner& runner, const std::vector<int64_t>& indices, int jobs,
                 const std::atomic<bool>* stop,
                 const std::function<void(int64_t, const RunMeasures&)>& on_row) {
  std::mutex mutex;
  ParallelFor(
      indices.size(), jobs,
      [&](size_t i) {
        const RunMeasures m = runner.Run(indices[i]);
        std::lock_guard<std::mutex> lock(mutex);
        on_row(indices[i], m);
      },
      stop, /*chunk=*/4);
}

std::vector<int64_t> ShardIndices(int64_t num_runs, int k, int n) {
  std::vector<int64_t> v;
  for (int64_t c = k; c * kSweepChunk < num_runs; c += n)
    for (int64_t i = c * kSweepChunk; i < std::min(num_runs, (c + 1) * kSweepChunk); ++i)
      v.push_back(i);
  return v;
}

}  // namespace roterr
