#include "roterr/sweep/cascade_probe.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "roterr/diagrams/block_types.h"
#include "roterr/framework/leaf_system.h"
#include "roterr/framework/parameters.h"
#include "roterr/plants/quadrotor_plant.h"

namespace roterr {
namespace {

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

}  // namespace

CascadeProbe::CascadeProbe(const DiagramSpec& d, const Diagram& diagram, const Context& context) {
  auto index_of = [&](const std::string& block, const char* port) {
    return context.OutputIndex(diagram.GetSubsystem(block).GetOutputPort(port));
  };
  // The reference, whatever block gives it: what is wired into the
  // position controller's p_des_W and the attitude command's yaw_des. Its
  // value at the end of the run is the goal (for a set point, its p_W).
  attitude_command_ = BlockOfType(d, {"attitude_command"}, "attitude command").name;
  const std::string position_controller =
      BlockOfType(d, {"position_controller"}, "position controller").name;
  auto source_of = [&](const std::string& input) -> std::string {
    for (const ConnectionSpec& c : d.connections)
      if (c.to == input) return c.from;
    throw InputError(d.file + ": the sweep measures read the reference wired into " + input +
                     ", which is not connected");
  };
  auto output_index = [&](const std::string& block_port) {
    const size_t dot = block_port.find('.');
    return index_of(block_port.substr(0, dot), block_port.substr(dot + 1).c_str());
  };
  const std::string p_ref = source_of(position_controller + ".p_des_W");
  p_ref_i_ = output_index(p_ref);
  // A reference that does not change with time (a set point) is its goal
  // at every sample: read once, not per sample.
  const auto* ref_leaf =
      dynamic_cast<const LeafSystem*>(&diagram.GetSubsystem(p_ref.substr(0, p_ref.find('.'))));
  constant_reference_ = ref_leaf != nullptr && ref_leaf->time_independent() &&
                         ref_leaf->num_input_ports() == 0;
  const std::string yaw_source = source_of(attitude_command_ + ".yaw_des");
  yaw_i_ = output_index(yaw_source);
  const auto* yaw_leaf = dynamic_cast<const LeafSystem*>(
      &diagram.GetSubsystem(yaw_source.substr(0, yaw_source.find('.'))));
  constant_yaw_ = yaw_leaf != nullptr && yaw_leaf->time_independent() &&
                  yaw_leaf->num_input_ports() == 0;
  file_ = d.file;
  // The plant by what it is (a QuadrotorPlant), not by its type's name,
  // so a plant of one's own registry is measured as the shipped ones are.
  const QuadrotorPlant* plant = nullptr;
  for (const BlockSpec& b : d.blocks) {
    const auto* q = dynamic_cast<const QuadrotorPlant*>(&diagram.GetSubsystem(b.name));
    if (q == nullptr) continue;
    if (plant != nullptr)
      throw InputError(d.file + ": the sweep measures read one plant, but blocks '" + plant_ +
                       "' and '" + b.name + "' are both quadrotor plants");
    plant = q;
    plant_ = b.name;
  }
  if (plant == nullptr)
    throw InputError(d.file + ": the sweep measures need a quadrotor plant (a block such as "
                              "rigid_body_quadrotor_plant or simbody_quadrotor_plant); the "
                              "diagram has none");
  // The block whose torque goes to the mixer: the paper's attitude
  // controller, a firmware controller in its place, or PX4's rate loop.
  attitude_controller_ = BlockOfType(d,
                                     {"attitude_controller", "mellinger_attitude_controller",
                                      "brescianini_attitude_controller",
                                      "lee_attitude_controller", "rate_controller"},
                                     "attitude controller")
                             .name;
  const BlockSpec& mixer = BlockOfType(d, {"mixer"}, "mixer");
  p_i_ = index_of(plant_, "position_W");
  R_i_ = index_of(plant_, "R_WB");
  // The commanded attitude is what the metric compares with: the R_WD
  // wired into the block whose error feeds the attitude controller (the
  // attitude command's, or a manoeuvre's between them, such as a flip);
  // the commanded thrust is that block's thrust_N.
  std::string R_WD = attitude_command_ + ".R_WD";
  // A controller that compares the attitudes itself (docs/controllers.md)
  // is wired to R_WD directly.
  for (const ConnectionSpec& c : d.connections) {
    const BlockSpec* to = d.FindBlock(c.to.substr(0, c.to.find('.')));
    if (to != nullptr && c.to.substr(c.to.find('.') + 1) == "R_WD" &&
        (to->type->name == "px4_attitude_controller" ||
         to->type->name == "mellinger_attitude_controller" ||
         to->type->name == "brescianini_attitude_controller" ||
         to->type->name == "lee_attitude_controller"))
      R_WD = c.from;
  }
  for (const ConnectionSpec& c : d.connections)
    if (c.to == attitude_controller_ + ".e_R_B") {
      const std::string metric = c.from.substr(0, c.from.find('.'));
      for (const ConnectionSpec& m : d.connections)
        if (m.to == metric + ".R_WD") R_WD = m.from;
    }
  std::string commander = R_WD.substr(0, R_WD.find('.'));
  if (!diagram.GetSubsystem(commander).HasOutputPort("thrust_N")) commander = attitude_command_;
  Rd_i_ = output_index(R_WD);
  thrust_i_ = index_of(commander, "thrust_N");
  torque_i_ = index_of(attitude_controller_, "torque_Nm_B");
  // The mixer's rotor commands: thrusts, or speeds (rotor-speed motors).
  const OutputPort& rotors = diagram.GetSubsystem(mixer.name).get_output_port(0);
  rotors_i_ = context.OutputIndex(rotors);
  speeds_ = rotors.name() == "rotor_speed_cmd_radps";
  const MixerBlockParams& mp = mixer.params.get<MixerBlockParams>();
  // Rotor commands beyond the rotors' limits are cut: by a saturating
  // mixer, or by rotor-speed motors, whose speeds stay within the limits.
  const QuadrotorParams& plant_vehicle = plant->params();
  mixer_saturates_ = mp.mode == MixerParams::Mode::kSaturated ||
                      (plant_vehicle.motor_model == MotorModel::kRotorSpeed &&
                       plant_vehicle.motor_time_constant_s > 0);
  rotor_min_N_ = std::max(mp.vehicle.rotor_thrust_min_N,
                           mp.mode == MixerParams::Mode::kSaturated ? -INFINITY : 0.0);
  rotor_max_N_ = mp.vehicle.RotorThrustMaxN();
  rotor_k_ = mp.vehicle.rotor_thrust_coefficient;
}

CascadeProbe::Limits CascadeProbe::LimitsIn(const Context& context, double duration_s) const {
  const Diagram& diagram = static_cast<const Diagram&>(context.system());
  auto param = [&](const std::string& block, const char* name) {
    const ParamValue v = context.leaf(diagram.GetSubsystem(block)).GetParam(name);
    if (const double* d = std::get_if<double>(&v)) return *d;
    return static_cast<double>(std::get<int>(v));
  };
  Limits l;
  l.thrust_min_N = param(attitude_command_, "thrust_min_N");
  l.thrust_max_N = param(attitude_command_, "thrust_max_N");
  l.max_torque_Nm = param(attitude_controller_, "max_torque_norm_Nm");
  // The reference at the end of the run, from this run's context: read
  // as it is when the sources do not change with time (a set point: no
  // copy of the context per run), else from a copy at the end time.
  std::unique_ptr<Context> at_end;
  if (!constant_reference_ || !constant_yaw_) {
    at_end = context.Clone();
    at_end->SetTime(duration_s);
  }
  const Context& end = at_end ? *at_end : context;
  l.goal_W = Eigen::Map<const Eigen::Vector3d>(end.EvalGlobalOutput(p_ref_i_));
  l.goal_yaw = *end.EvalGlobalOutput(yaw_i_);
  if (!l.goal_W.allFinite() || !std::isfinite(l.goal_yaw))
    throw InputError(file_ + ": the reference at the end of the run (t = " +
                     FormatNumber(duration_s) + " s) is not finite");
  return l;
}

void CascadeProbe::Read(const Context& c, const Limits& limits, MeasureSample* s) const {
  s->t = c.time();
  s->p_W = Eigen::Map<const Eigen::Vector3d>(c.EvalGlobalOutput(p_i_));
  s->R_WB = Eigen::Map<const Eigen::Matrix3d>(c.EvalGlobalOutput(R_i_));
  s->R_WD = Eigen::Map<const Eigen::Matrix3d>(c.EvalGlobalOutput(Rd_i_));
  // A constant reference (a set point) is its goal at every sample.
  s->p_ref_W = constant_reference_
                   ? limits.goal_W
                   : Eigen::Vector3d(Eigen::Map<const Eigen::Vector3d>(c.EvalGlobalOutput(p_ref_i_)));
  const double thrust = *c.EvalGlobalOutput(thrust_i_);
  s->thrust_N = thrust;
  const double torque = Eigen::Map<const Eigen::Vector3d>(c.EvalGlobalOutput(torque_i_)).norm();
  bool saturated = thrust <= limits.thrust_min_N || thrust >= limits.thrust_max_N ||
                   torque >= limits.max_torque_Nm * (1 - 1e-12);
  if (mixer_saturates_) {
    Eigen::Vector4d r = Eigen::Map<const Eigen::Vector4d>(c.EvalGlobalOutput(rotors_i_));
    if (speeds_) r = rotor_k_ * r.cwiseProduct(r);
    saturated = saturated || r.minCoeff() <= rotor_min_N_ + 1e-9 ||
                r.maxCoeff() >= rotor_max_N_ * (1 - 1e-12) - 1e-9;
  }
  s->saturated = saturated;
}

void CascadeProbe::AddBandWitnesses(Simulator* sim, const Limits& limits,
                                    const MeasureSettings& settings,
                                    std::function<void(const MeasureSample&)> add) const {
  // The four band values from the four outputs they need (the position,
  // R_WB, R_WD and the reference), computed once per state the witnesses
  // look at: kept while time and continuous state stay the same (the
  // events between steps change discrete state only). Those outputs are
  // the derivatives' own, so the next step reuses them. Should one of them
  // read discrete state (an estimator behind a hold), its jump at an
  // event is seen in the next step as a crossing at the step's start,
  // which is where it happened.
  struct Cache {
    uint64_t epoch = 0;
    double t = NAN;
    double v[4] = {0, 0, 0, 0};
  };
  auto cache = std::make_shared<Cache>();
  const double cos_tol = std::cos(settings.tilt_tolerance_deg * M_PI / 180.0);
  const double pos2 = settings.position_tolerance_m * settings.position_tolerance_m;
  const double tube2 = settings.tube_m * settings.tube_m;
  const Eigen::Vector3d goal = limits.goal_W;
  auto band = [this, cache, cos_tol, pos2, tube2, goal](const Context& c, int k) {
    if (cache->epoch != c.continuous_epoch() || cache->t != c.time()) {
      const Eigen::Map<const Eigen::Vector3d> p(c.EvalGlobalOutput(p_i_));
      const Eigen::Map<const Eigen::Matrix3d> R(c.EvalGlobalOutput(R_i_));
      const Eigen::Map<const Eigen::Matrix3d> Rd(c.EvalGlobalOutput(Rd_i_));
      const Eigen::Vector3d p_ref =
          constant_reference_ ? goal
                              : Eigen::Vector3d(Eigen::Map<const Eigen::Vector3d>(
                                    c.EvalGlobalOutput(p_ref_i_)));
      cache->v[0] = pos2 - (p - goal).squaredNorm();
      cache->v[1] = Rd.col(2).dot(R.col(2)) - cos_tol;
      cache->v[2] = R(2, 2) - cos_tol;
      cache->v[3] = tube2 - (p - p_ref).squaredNorm();
      cache->epoch = c.continuous_epoch();
      cache->t = c.time();
    }
    return cache->v[k];
  };
  auto sample_here = [this, limits, add](double, const Context& c) {
    MeasureSample s;
    Read(c, limits, &s);
    add(s);
  };
  const char* names[] = {"position_band", "tilt_band", "level_band", "tube"};
  for (int k = 0; k < 4; ++k)
    sim->AddWitness(names[k], WitnessDirection::kBoth,
                    [band, k](const Context& c) { return band(c, k); }, sample_here);
}

}  // namespace roterr
