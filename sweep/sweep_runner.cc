#include "roterr/sweep/sweep_runner.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <filesystem>
#include <mutex>

#include <nlohmann/json.hpp>

#include "roterr/diagrams/block_types.h"
#include "roterr/diagrams/diagram_spec.h"
#include "roterr/framework/csv_writer.h"
#include "roterr/framework/parallel_for.h"
#include "roterr/framework/simulator.h"

namespace roterr {
namespace {

// Thrown by the step monitor to end a run that left the bound.
struct StopRun {};

const BlockSpec& BlockOfType(const DiagramSpec& d, const std::vector<std::string>& types,
                             const std::string& what) {
  const BlockSpec* found = nullptr;
  for (const BlockSpec& b : d.blocks)
    if (std::find(types.begin(), types.end(), b.type->name) != types.end()) {
      if (found != nullptr)
        throw InputError(d.file + ": the sweep measures read one " + what + ", but blocks '" +
                         found->name + "' and '" + b.name + "' are both of type " +
                         JoinNames(types));
      found = &b;
    }
  if (found == nullptr)
    throw InputError(d.file + ": the sweep measures need a block of type " + JoinNames(types) +
                     " (the " + what + "); the diagram has none");
  return *found;
}

double Real(const BlockSpec& b, const std::string& name) {
  const ParamValue v = b.params.Get(name);
  if (const double* d = std::get_if<double>(&v)) return *d;
  if (const int* i = std::get_if<int>(&v)) return *i;
  throw InputError("block '" + b.name + "': parameter " + name + " is not a number");
}

std::string FirstLine(const std::string& s) { return s.substr(0, s.find('\n')); }

DiagramSpec LoadRun(const SweepSpec& spec, int64_t index) {
  LoadOptions options;
  options.overrides = spec.Overrides(index);
  try {
    return LoadDiagramString(spec.base_text, spec.base_file, options);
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

SweepRunner::SweepRunner(const SweepSpec& spec) : spec_(spec) {
  const DiagramSpec d = LoadRun(spec, 0);
  const BlockSpec& reference = BlockOfType(d, {"setpoint_reference"}, "set-point reference");
  (void)reference;
  plant_ = BlockOfType(d, {"rigid_body_quadrotor_plant", "simbody_quadrotor_plant"}, "plant").name;
  const BlockSpec& command = BlockOfType(d, {"attitude_command"}, "attitude command");
  attitude_command_ = command.name;
  thrust_min_N_ = Real(command, "thrust_min_N");
  thrust_max_N_ = Real(command, "thrust_max_N");
  const BlockSpec& controller = BlockOfType(d, {"attitude_controller"}, "attitude controller");
  attitude_controller_ = controller.name;
  max_torque_Nm_ = Real(controller, "max_torque_norm_Nm");
  const BlockSpec& mixer = BlockOfType(d, {"mixer"}, "mixer");
  mixer_ = mixer.name;
  const MixerBlockParams& mp = mixer.params.get<MixerBlockParams>();
  // Rotor commands beyond the rotors' limits are cut: by a saturating
  // mixer, or by rotor-speed motors, whose speeds stay within the limits.
  const QuadrotorParams& plant_vehicle =
      BlockOfType(d, {"rigid_body_quadrotor_plant", "simbody_quadrotor_plant"}, "plant")
          .params.get<QuadrotorPlantBlockParams>()
          .vehicle;
  mixer_saturates_ = mp.mode == MixerParams::Mode::kSaturated ||
                     (plant_vehicle.motor_model == MotorModel::kRotorSpeed &&
                      plant_vehicle.motor_time_constant_s > 0);
  rotor_min_N_ = std::max(mp.vehicle.rotor_thrust_min_N,
                          mp.mode == MixerParams::Mode::kSaturated ? -INFINITY : 0.0);
  rotor_max_N_ = mp.vehicle.RotorThrustMaxN();
  rotor_k_ = mp.vehicle.rotor_thrust_coefficient;
  steps_per_run_ = std::llround(d.simulation.duration_s / d.simulation.step_s);
}

RunMeasures SweepRunner::Run(int64_t index) const { return RunImpl(index, ""); }

RunMeasures SweepRunner::RunLogged(int64_t index, const std::string& dir) const {
  std::filesystem::create_directories(dir);
  return RunImpl(index, dir);
}

RunMeasures SweepRunner::RunImpl(int64_t index, const std::string& log_dir) const {
  DiagramSpec d = LoadRun(spec_, index);
  const bool logged = !log_dir.empty();
  if (!logged) d.log_signals.clear();
  BuiltDiagram built;
  try {
    built = BuildDiagram(d);
  } catch (const DiagramError& e) {
    throw InputError(spec_.file + ": run " + std::to_string(index) + ": " + e.what());
  }
  const Diagram& diagram = *built.diagram;
  // The goal from the set-point reference's parameters (as the reference
  // outputs them).
  const BlockSpec& reference = BlockOfType(d, {"setpoint_reference"}, "set-point reference");
  const ParamValue p = reference.params.Get("p_W");
  const Eigen::Vector3d goal_W = std::get<Eigen::VectorXd>(p);
  const double goal_yaw = Real(reference, "yaw_rad");

  Simulator sim(diagram, nullptr, d.simulation.options());
  const Context& context = sim.context();
  auto index_of = [&](const std::string& block, const char* port) {
    return context.OutputIndex(diagram.GetSubsystem(block).GetOutputPort(port));
  };
  const int p_i = index_of(plant_, "position_W"), R_i = index_of(plant_, "R_WB");
  const int Rd_i = index_of(attitude_command_, "R_WD");
  const int thrust_i = index_of(attitude_command_, "thrust_N");
  const int torque_i = index_of(attitude_controller_, "torque_Nm_B");
  // The mixer's rotor commands: thrusts, or speeds (rotor-speed motors).
  const int rotors_i =
      context.OutputIndex(diagram.GetSubsystem(mixer_).get_output_port(0));
  const bool speeds = diagram.GetSubsystem(mixer_).get_output_port(0).name() ==
                      "rotor_speed_cmd_radps";

  MeasureAccumulator acc(spec_.measures, goal_W, goal_yaw);
  MeasureSample s;
  auto sample = [&](const Simulator& sm) {
    const Context& c = sm.context();
    s.t = c.time();
    s.p_W = Eigen::Map<const Eigen::Vector3d>(c.EvalGlobalOutput(p_i));
    s.R_WB = Eigen::Map<const Eigen::Matrix3d>(c.EvalGlobalOutput(R_i));
    s.R_WD = Eigen::Map<const Eigen::Matrix3d>(c.EvalGlobalOutput(Rd_i));
    const double thrust = *c.EvalGlobalOutput(thrust_i);
    const double torque = Eigen::Map<const Eigen::Vector3d>(c.EvalGlobalOutput(torque_i)).norm();
    bool saturated = thrust <= thrust_min_N_ || thrust >= thrust_max_N_ ||
                     torque >= max_torque_Nm_ * (1 - 1e-12);
    if (mixer_saturates_) {
      Eigen::Vector4d r = Eigen::Map<const Eigen::Vector4d>(c.EvalGlobalOutput(rotors_i));
      if (speeds) r = rotor_k_ * r.cwiseProduct(r);
      saturated = saturated || r.minCoeff() <= rotor_min_N_ + 1e-9 ||
                  r.maxCoeff() >= rotor_max_N_ * (1 - 1e-12) - 1e-9;
    }
    s.saturated = saturated;
    if (!acc.Add(s)) throw StopRun{};
  };
  try {
    // The monitor runs once per accepted state, before the step from it
    // (after the events at its time): samples at the start and at every
    // accepted step's end but the last; the one at T follows the run.
    // Steps shortened to land on events make the spacing uneven, so the
    // time-weighted measures weigh by the time between samples.
    sim.set_monitor(sample, 1);
    sim.AdvanceTo(d.simulation.duration_s);
    sample(sim);
  } catch (const StopRun&) {
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    // A numerical failure (a value not finite, a plant's own error) is a
    // result, not the end of the sweep.
    acc.Diverge(FirstLine(e.what()));
  }
  const RunMeasures m = acc.Finish();
  if (logged) {
    if (built.log != nullptr)
      WriteLogCsv(log_dir + "/log.csv", *built.log, built.log->log(sim.context()));
    nlohmann::ordered_json j;
    j["run"] = index;
    const std::vector<std::string> axes = spec_.AxisColumns(), cells = spec_.AxisCells(index);
    for (size_t i = 0; i < axes.size(); ++i) j["axes"][axes[i]] = cells[i];
    auto number = [](double v) {
      return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
    };
    j["measures"] = {{"converged", m.converged},
                     {"settling_time_s", number(m.settling_time_s)},
                     {"tilt_settling_time_s", number(m.tilt_settling_time_s)},
                     {"level_time_s", number(m.level_time_s)},
                     {"max_attitude_error_deg", number(m.max_attitude_error_deg)},
                     {"max_tilt_error_deg", number(m.max_tilt_error_deg)},
                     {"max_path_error_m", number(m.max_path_error_m)},
                     {"max_horizontal_path_error_m", number(m.max_horizontal_path_error_m)},
                     {"min_altitude_m", number(m.min_altitude_m)},
                     {"final_position_error_m", number(m.final_position_error_m)},
                     {"final_yaw_error_deg", number(m.final_yaw_error_deg)},
                     {"saturated_fraction", number(m.saturated_fraction)},
                     {"diverged", m.diverged},
                     {"diverged_time_s", number(m.diverged_time_s)},
                     {"diverged_reason", m.diverged_reason},
                     {"initial_attitude_error_deg", number(m.initial_attitude_error_deg)},
                     {"initial_tilt_error_deg", number(m.initial_tilt_error_deg)},
                     {"initial_yaw_error_deg", number(m.initial_yaw_error_deg)}};
    j["overrides"] = nlohmann::json::array();
    for (const DiagramOverride& o : spec_.Overrides(index))
      j["overrides"].push_back(o.block + "." + o.key + "=" + o.value);
    WriteFileAtomically(log_dir + "/measures.json", j.dump(2) + "\n");
  }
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
