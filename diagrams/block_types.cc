#include "roterr/diagrams/block_types.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/LU>

#include "roterr/blocks/attitude_command.h"
#include "roterr/blocks/attitude_controller.h"
#include "roterr/blocks/metric_block.h"
#include "roterr/blocks/mixer.h"
#include "roterr/blocks/position_controller.h"
#include "roterr/blocks/reference_sources.h"
#include "roterr/blocks/trajectories.h"
#include "roterr/blocks/firmware_controllers.h"
#include "roterr/blocks/flip_maneuver.h"
#include "roterr/blocks/rotation_metrics.h"
#include "roterr/framework/errors.h"
#include "roterr/framework/primitives/adder.h"
#include "roterr/framework/primitives/constant.h"
#include "roterr/framework/primitives/gain.h"
#include "roterr/blocks/environment.h"
#include "roterr/framework/primitives/discrete_delay.h"
#include "roterr/framework/primitives/first_order_lag.h"
#include "roterr/framework/primitives/mux.h"
#include "roterr/framework/primitives/random_source.h"
#include "roterr/framework/primitives/saturation.h"
#include "roterr/framework/primitives/integrator.h"
#include "roterr/framework/primitives/logger.h"
#include "roterr/framework/primitives/zero_order_hold.h"
#include "roterr/plants/ground.h"

namespace roterr {
namespace {

// Port sizes and input counts are capped so that no file can ask for
// gigabytes of state; the caps are far above any real diagram.
constexpr int kMaxPortSize = 10000;
constexpr int kMaxInputs = 1000;
constexpr int kMaxWaypoints = 10000;

ParamCheck PortSize() { return InRange(1, kMaxPortSize); }

// Each of v's entries is +1 or -1.
ParamCheck Signs() {
  return [](const ParamValue& v) {
    const auto& s = std::get<Eigen::VectorXd>(v);
    for (int i = 0; i < s.size(); ++i)
      if (s[i] != 1.0 && s[i] != -1.0) return std::string("must each be +1 or -1");
    return std::string();
  };
}

// A vector that is "one value per component, or one for all".
void CheckBroadcast(const char* who, const char* field, const Eigen::VectorXd& v,
                    int size) {
  if (v.size() != 1 && v.size() != size)
    throw ParamErrorOf(who, field, v,
                                       "must have size 1 or size (" +
                                           std::to_string(size) + ")");
}

Eigen::VectorXd Broadcast(const Eigen::VectorXd& v, int size) {
  return v.size() == 1 ? Eigen::VectorXd::Constant(size, v[0]) : v;
}

// The fields of `inner` as fields of Outer, reached through `member`: the
// nested struct's names are used as they are.
template <typename Outer, typename Inner>
std::vector<ParamField> LiftFields(const ParamSchema& inner, Inner Outer::*member) {
  std::vector<ParamField> out;
  for (const ParamField& f : inner.fields()) {
    ParamField g = f;
    auto get = f.get;
    auto set = f.set;
    g.get = [get, member](const void* p) {
      return get(&(static_cast<const Outer*>(p)->*member));
    };
    g.set = [set, member](void* p, const ParamValue& v) {
      set(&(static_cast<Outer*>(p)->*member), v);
    };
    out.push_back(std::move(g));
  }
  return out;
}

// A schema made of the vehicle's fields followed by `own`'s, validating
// both.
template <typename Outer>
ParamSchema WithVehicle(const ParamSchema& own) {
  std::vector<ParamField> fields =
      LiftFields<Outer, QuadrotorParams>(QuadrotorParams::Schema(), &Outer::vehicle);
  for (ParamField& f : fields) f.from_vehicle = true;
  for (const ParamField& f : own.fields()) fields.push_back(f);
  const ParamSchema* own_ptr = &own;
  return ParamSchema(own.struct_name(), fields, [own_ptr](const void* p) {
    static_cast<const Outer*>(p)->vehicle.Validate();
    own_ptr->Validate(p);
  });
}

// Setting the arms without the rotor positions moves the rotors with them.
template <typename Outer>
void ResolveArms(BlockParams* params, const std::vector<std::string>& given) {
  static_cast<Outer*>(params->mutable_data())->vehicle.ResolveGivenArms(given);
}

}  // namespace

const ParamSchema& GainBlockParams::Schema() {
  using P = GainBlockParams;
  static const ParamSchema s =
      ParamSchemaBuilder<P>("GainBlockParams")
          .Int("size", &P::size, "-", "number of components of u and y", PortSize())
          .Vector("k", &P::k, "-", "gain per component, or one gain for all (size 1)")
          .Rule([](const P& p) { CheckBroadcast("GainBlockParams", "k", p.k, p.size); })
          .Build();
  return s;
}

const ParamSchema& SaturationBlockParams::Schema() {
  using P = SaturationBlockParams;
  static const ParamSchema s =
      ParamSchemaBuilder<P>("SaturationBlockParams")
          .Int("size", &P::size, "-", "number of components of u and y", PortSize())
          .Vector("lower", &P::lower, "-", "lower limit per component, or one for all (size 1)",
                  Finite())
          .Vector("upper", &P::upper, "-", "upper limit per component, or one for all (size 1)",
                  Finite())
          .Rule([](const P& p) {
            CheckBroadcast("SaturationBlockParams", "lower", p.lower, p.size);
            CheckBroadcast("SaturationBlockParams", "upper", p.upper, p.size);
            const Eigen::VectorXd lo = Broadcast(p.lower, p.size), hi = Broadcast(p.upper, p.size);
            for (int i = 0; i < p.size; ++i)
              if (lo[i] > hi[i])
                throw ParamErrorOf(
                    "SaturationBlockParams", "upper", p.upper,
                    "must be >= lower in every component (component " + std::to_string(i) +
                        ": lower " + FormatParamValue(lo[i]) + ", upper " + FormatParamValue(hi[i]) +
                        ")");
          })
          .Build();
  return s;
}

const ParamSchema& FirstOrderLagBlockParams::Schema() {
  using P = FirstOrderLagBlockParams;
  static const ParamSchema s =
      ParamSchemaBuilder<P>("FirstOrderLagBlockParams")
          .Int("size", &P::size, "-", "number of components of u and y", PortSize())
          .Real("time_constant_s", &P::time_constant_s, "s", "tau in tau y' = u - y", Positive())
          .Vector("initial_value", &P::initial_value, "-",
                  "y(0): per component, or one for all (size 1)")
          .Rule([](const P& p) {
            CheckBroadcast("FirstOrderLagBlockParams", "initial_value", p.initial_value, p.size);
          })
          .Build();
  return s;
}

const ParamSchema& DiscreteDelayBlockParams::Schema() {
  using P = DiscreteDelayBlockParams;
  static const ParamSchema s =
      ParamSchemaBuilder<P>("DiscreteDelayBlockParams")
          .Int("size", &P::size, "-", "number of components of u and y", PortSize())
          .Real("period_s", &P::period_s, "s", "sample period", Positive())
          .Int("delay_steps", &P::delay_steps, "-",
               "samples between taking u and putting it out (0: a zero-order hold)",
               InRange(0, 1000000))
          .Real("offset_s", &P::offset_s, "s", "time of the first sample", NonNegative())
          .Vector("initial_value", &P::initial_value, "-",
                  "y until the first sample comes out: per component or one for all")
          .Rule([](const P& p) {
            CheckBroadcast("DiscreteDelayBlockParams", "initial_value", p.initial_value, p.size);
            if (static_cast<double>(p.delay_steps + 1) * p.size > 1e6)
              throw ParamErrorOf(
                  "DiscreteDelayBlockParams", "delay_steps", p.delay_steps,
                  "makes (delay_steps + 1) * size above 1e6 numbers of state");
          })
          .Build();
  return s;
}

const ParamSchema& MuxBlockParams::Schema() {
  using P = MuxBlockParams;
  static const ParamSchema s =
      ParamSchemaBuilder<P>("MuxBlockParams")
          .Vector("sizes", &P::sizes, "-", "size of each part, in order",
                  [](const ParamValue& v) {
                    const auto& x = std::get<Eigen::VectorXd>(v);
                    if (x.size() < 1 || x.size() > Demux::kMaxParts)
                      return "must have 1 to " + std::to_string(Demux::kMaxParts) + " entries";
                    for (int i = 0; i < x.size(); ++i)
                      if (x[i] != std::floor(x[i]) || x[i] < 1 || x[i] > kMaxPortSize)
                        return std::string("must be whole numbers from 1 to ") +
                               std::to_string(kMaxPortSize);
                    return std::string();
                  })
          .Build();
  return s;
}

const ParamSchema& RandomSourceBlockParams::Schema() {
  using P = RandomSourceBlockParams;
  static const ParamSchema s =
      ParamSchemaBuilder<P>("RandomSourceBlockParams")
          .Int("size", &P::size, "-", "number of components of y", PortSize())
          .Choice("distribution", &P::distribution,
                  {{"gaussian", RandomDistribution::kGaussian},
                   {"uniform", RandomDistribution::kUniform}},
                  "gaussian: mean + stddev N(0, 1); uniform: in [low, high)")
          .Real("mean", &P::mean, "-", "gaussian mean")
          .Real("stddev", &P::stddev, "-", "gaussian standard deviation", NonNegative())
          .Real("low", &P::low, "-", "uniform lower bound")
          .Real("high", &P::high, "-", "uniform upper bound")
          .Int("seed", &P::seed, "-", "seed: the same seed gives the same numbers in every run",
               InRange(0, 2147483647))
          .Real("period_s", &P::period_s, "s", "a new sample every period_s", Positive())
          .Real("offset_s", &P::offset_s, "s", "time of the first sample", NonNegative())
          .Rule([](const P& p) {
            if (p.distribution == RandomDistribution::kUniform && !(p.low < p.high))
              throw ParamErrorOf("RandomSourceBlockParams", "high", p.high,
                                                 "must be above low (" + FormatParamValue(p.low) +
                                                     ")");
          })
          .Build();
  return s;
}

const ParamSchema& AdderBlockParams::Schema() {
  using P = AdderBlockParams;
  static const ParamSchema s =
      ParamSchemaBuilder<P>("AdderBlockParams")
          .Int("size", &P::size, "-", "number of components of each input and y",
               PortSize())
          .Vector("signs", &P::signs, "-",
                  "one input u0, u1, ... per sign; +1 adds, -1 subtracts", Signs())
          .Rule([](const P& p) {
            if (p.signs.size() < 1 || p.signs.size() > kMaxInputs)
              throw ParamErrorOf(
                  "AdderBlockParams", "signs", p.signs,
                  "must have 1 to " + std::to_string(kMaxInputs) + " entries");
          })
          .Build();
  return s;
}

const ParamSchema& IntegratorBlockParams::Schema() {
  using P = IntegratorBlockParams;
  static const ParamSchema s =
      ParamSchemaBuilder<P>("IntegratorBlockParams")
          .Int("size", &P::size, "-", "number of components of u, x and y", PortSize())
          .Vector("initial_value", &P::initial_value, "-",
                  "x(0): one value per component, or one for all (size 1)")
          .Rule([](const P& p) {
            CheckBroadcast("IntegratorBlockParams", "initial_value", p.initial_value,
                           p.size);
          })
          .Build();
  return s;
}

const ParamSchema& ZeroOrderHoldBlockParams::Schema() {
  using P = ZeroOrderHoldBlockParams;
  static const ParamSchema s =
      ParamSchemaBuilder<P>("ZeroOrderHoldBlockParams")
          .Int("size", &P::size, "-", "number of components of u and y", PortSize())
          .Real("period_s", &P::period_s, "s",
                "sampling period (a controller at 1 kHz: 0.001)", Positive())
          .Real("offset_s", &P::offset_s, "s", "time of the first sample",
                NonNegative())
          .Vector("initial_value", &P::initial_value, "-",
                  "held value before the first sample: per component, or one "
                  "for all (size 1)")
          .Rule([](const P& p) {
            CheckBroadcast("ZeroOrderHoldBlockParams", "initial_value",
                           p.initial_value, p.size);
          })
          .Build();
  return s;
}

const ParamSchema& LoggerBlockParams::Schema() {
  using P = LoggerBlockParams;
  static const ParamSchema s =
      ParamSchemaBuilder<P>("LoggerBlockParams")
          .Int("num_inputs", &P::num_inputs, "-", "number of inputs u0, u1, ...",
               InRange(1, kMaxInputs))
          .Int("size", &P::size, "-", "number of components of each input",
               PortSize())
          .Real("period_s", &P::period_s, "s", "recording period", Positive())
          .Build();
  return s;
}

const ParamSchema& SetpointReferenceParams::Schema() {
  using P = SetpointReferenceParams;
  static const ParamSchema s = ParamSchemaBuilder<P>("SetpointReferenceParams")
                                   .Vector("p_W", &P::p_W, "m", "goal position")
                                   .Real("yaw_rad", &P::yaw_rad, "rad", "goal yaw")
                                   .Build();
  return s;
}

const ParamSchema& StepReferenceParams::Schema() {
  using P = StepReferenceParams;
  static const ParamSchema s =
      ParamSchemaBuilder<P>("StepReferenceParams")
          .Vector("p_before_W", &P::p_before_W, "m", "position before t_step_s")
          .Real("yaw_before_rad", &P::yaw_before_rad, "rad", "yaw before t_step_s")
          .Vector("p_after_W", &P::p_after_W, "m", "position from t_step_s on")
          .Real("yaw_after_rad", &P::yaw_after_rad, "rad", "yaw from t_step_s on")
          .Real("t_step_s", &P::t_step_s, "s", "time of the step")
          .Build();
  return s;
}

std::vector<Eigen::Vector3d> MinimumJerkTrajectoryParams::positions() const {
  return WaypointPositions(positions_W);
}

const ParamSchema& MinimumJerkTrajectoryParams::Schema() {
  using P = MinimumJerkTrajectoryParams;
  static const ParamSchema s =
      ParamSchemaBuilder<P>("MinimumJerkTrajectoryParams")
          .Vector("times_s", &P::times_s, "s",
                  "waypoint times, strictly increasing (at least two)")
          .Vector("positions_W", &P::positions_W, "m",
                  "waypoint positions, flat: x0, y0, z0, x1, y1, z1, ...")
          .Vector("yaws_rad", &P::yaws_rad, "rad", "waypoint yaws")
          .Rule([](const P& p) {
            const auto n = p.times_s.size();
            if (n < 2 || n > kMaxWaypoints)
              throw ParamErrorOf(
                  "MinimumJerkTrajectoryParams", "times_s", p.times_s,
                  "must have 2 to " + std::to_string(kMaxWaypoints) + " entries");
            if (p.positions_W.size() != 3 * n)
              throw ParamErrorOf(
                  "MinimumJerkTrajectoryParams", "positions_W", p.positions_W,
                  "must have 3 entries per waypoint (" + std::to_string(3 * n) + ")");
            if (p.yaws_rad.size() != n)
              throw ParamErrorOf(
                  "MinimumJerkTrajectoryParams", "yaws_rad", p.yaws_rad,
                  "must have one entry per waypoint (" + std::to_string(n) + ")");
          })
          .Build();
  return s;
}

const ParamSchema& MixerBlockParams::Schema() {
  using P = MixerBlockParams;
  static const ParamSchema own =
      ParamSchemaBuilder<P>("MixerBlockParams")
          .Choice("mode", &P::mode,
                  {{"ideal", MixerParams::Mode::kIdeal},
                   {"saturated", MixerParams::Mode::kSaturated}},
                  "ideal: exact inverse, thrusts may leave the limits; saturated: "
                  "every rotor within [rotor_thrust_min_N, rotor_thrust_max_N], "
                  "yaw given up first")
          .Build();
  static const ParamSchema s = WithVehicle<P>(own);
  return s;
}

namespace {
// The plant's initial state as "initial_*" parameters.
const ParamSchema& InitialStateSchema() {
  using S = PlantInitialState;
  static const ParamSchema s =
      ParamSchemaBuilder<S>("PlantInitialState")
          .Vector("initial_p_W", &S::p_W, "m", "initial position")
          .Vector("initial_v_W", &S::v_W, "m/s", "initial velocity")
          .Matrix("initial_R_WB", &S::R_WB, "-", "initial attitude, body to world (a rotation)")
          .Vector("initial_w_B", &S::w_B, "rad/s", "initial body rate")
          .Vector("initial_rotor_thrust_N", &S::rotor_thrust_N, "N",
                  "initial actual rotor thrusts (motor state); negative: hover")
          .Build();
  return s;
}
}  // namespace

const ParamSchema& QuadrotorPlantBlockParams::Schema() {
  using P = QuadrotorPlantBlockParams;
  static const ParamSchema rotor =
      ParamSchemaBuilder<P>("QuadrotorPlantBlockParams")
          .Choice("rotor_model", &P::rotor_model,
                  {{"forces", RotorModel::kForces}, {"bodies", RotorModel::kBodies}},
                  "Simbody plant only: rotors as forces, or as four bodies on pin "
                  "joints (gyroscopic effects); the rigid-body plant ignores it")
          .Rule([](const P& p) {
            const Eigen::Matrix3d& R = p.initial.R_WB;
            if (const std::string problem = RotationProblem(R); !problem.empty())
              throw ParamErrorOf(
                  "QuadrotorPlantBlockParams", "initial_R_WB", Eigen::MatrixXd(R),
                  "must be a rotation (" + problem + ")");
          })
          .Build();
  static const ParamSchema own = [] {
    std::vector<ParamField> fields = rotor.fields();
    for (ParamField& f : LiftFields<P, PlantInitialState>(InitialStateSchema(), &P::initial))
      fields.push_back(std::move(f));
    const ParamSchema* rules = &rotor;
    return ParamSchema(rotor.struct_name(), fields,
                       [rules](const void* p) { rules->Validate(p); });
  }();
  static const ParamSchema s = WithVehicle<P>(own);
  return s;
}

namespace {

void AddPrimitives(BlockRegistry& r) {
  r.Add<ConstantParams>(
      "constant", "A constant vector y = value; its size sets the output's.",
      [](const ConstantParams& p) { return std::make_unique<Constant>(p); });
  r.AddAlias("constant", "Constant");
  r.Add<GainBlockParams>(
      "gain", "y = k .* u, component by component (one k for all, or one per component).",
      [](const GainBlockParams& p) {
        return std::make_unique<Gain>(p.size, GainParams{p.k});
      });
  r.AddAlias("gain", "Gain");
  r.Add<AdderBlockParams>(
      "adder", "y = sum_i signs[i] * u<i>: one input per sign.",
      [](const AdderBlockParams& p) {
        return std::make_unique<Adder>(
            std::vector<double>(p.signs.data(), p.signs.data() + p.signs.size()),
            p.size);
      });
  r.AddAlias("adder", "Adder");
  r.Add<IntegratorBlockParams>(
      "integrator",
      "xdot = u, y = x. y depends on the state only, so feedback loops through an "
      "integrator are not algebraic.",
      [](const IntegratorBlockParams& p) {
        return std::make_unique<Integrator>(p.size, Broadcast(p.initial_value, p.size));
      });
  r.AddAlias("integrator", "Integrator");
  r.Add<ZeroOrderHoldBlockParams>(
      "zero_order_hold",
      "Samples u at t = offset_s + k period_s and holds it: a controller at a fixed "
      "rate. y depends on the held value only.",
      [](const ZeroOrderHoldBlockParams& p) {
        return std::make_unique<ZeroOrderHold>(p.size, p.period_s, p.offset_s,
                                               Broadcast(p.initial_value, p.size));
      });
  r.AddAlias("zero_order_hold", "ZeroOrderHold");
  r.Add<SaturationBlockParams>(
      "saturation", "y = min(max(u, lower), upper), component by component.",
      [](const SaturationBlockParams& p) {
        return std::make_unique<Saturation>(Broadcast(p.lower, p.size), Broadcast(p.upper, p.size));
      });
  r.AddAlias("saturation", "Saturation");
  r.Add<FirstOrderLagBlockParams>(
      "first_order_lag",
      "tau y' = u - y: a unit-gain low-pass with time constant tau. y depends on the state "
      "only.",
      [](const FirstOrderLagBlockParams& p) {
        return std::make_unique<FirstOrderLag>(p.time_constant_s,
                                               Broadcast(p.initial_value, p.size));
      });
  r.AddAlias("first_order_lag", "FirstOrderLag");
  r.Add<DiscreteDelayBlockParams>(
      "discrete_delay",
      "u sampled every period_s and put out delay_steps samples later (a transport delay "
      "of delay_steps * period_s). y depends on the state only.",
      [](const DiscreteDelayBlockParams& p) {
        return std::make_unique<DiscreteDelay>(p.period_s, p.delay_steps,
                                               Broadcast(p.initial_value, p.size), p.offset_s);
      });
  r.AddAlias("discrete_delay", "DiscreteDelay");
  auto sizes_of = [](const MuxBlockParams& p) {
    std::vector<int> v;
    for (int i = 0; i < p.sizes.size(); ++i) v.push_back(static_cast<int>(p.sizes[i]));
    return v;
  };
  r.Add<MuxBlockParams>(
      "mux", "Stacks inputs u0, u1, ... (of the given sizes) into one vector y.",
      [sizes_of](const MuxBlockParams& p) { return std::make_unique<Mux>(sizes_of(p)); });
  r.AddAlias("mux", "Mux");
  r.Add<MuxBlockParams>(
      "demux", "Splits u into outputs y0, y1, ... of the given sizes.",
      [sizes_of](const MuxBlockParams& p) { return std::make_unique<Demux>(sizes_of(p)); });
  r.AddAlias("demux", "Demux");
  r.Add<RandomSourceBlockParams>(
      "random_source",
      "Seeded noise held between samples: every period_s a new Gaussian (mean, stddev) or "
      "uniform [low, high) number per component; the same seed gives the same run.",
      [](const RandomSourceBlockParams& p) {
        RandomSource::Options o;
        o.size = p.size;
        o.distribution = p.distribution;
        o.mean = p.mean;
        o.stddev = p.stddev;
        o.low = p.low;
        o.high = p.high;
        o.seed = static_cast<uint64_t>(p.seed);
        o.period_s = p.period_s;
        o.offset_s = p.offset_s;
        return std::make_unique<RandomSource>(o);
      });
  r.AddAlias("random_source", "RandomSource");
  r.Add<LoggerBlockParams>(
      "logger",
      "Records its vector inputs u0, u1, ... every period_s; `roterr run` writes "
      "the record as <block>.csv. The file's \"log\" section is the usual way to "
      "log: it shapes each channel like the port it records.",
      [](const LoggerBlockParams& p) {
        std::vector<LogChannel> channels;
        for (int i = 0; i < p.num_inputs; ++i)
          channels.push_back({"u" + std::to_string(i), PortType::kVector, p.size, {}});
        return std::make_unique<Logger>(channels, p.period_s);
      });
  r.AddAlias("logger", "Logger");
}

void AddMetrics(BlockRegistry& r) {
  for (MetricId id : kAllMetricIds) {
    const std::string type = MetricBlockTypeName(id);
    r.Add<MetricParams>(
        type,
        "Metric " + std::string(MetricLetter(id)) + " (" + std::string(MetricName(id)) +
            ") of Table I: the attitude error e_R_B of R_WB against R_WD, in the "
            "body frame. All metric blocks share MetricParams; switch metric by "
            "changing the block's type (--set metric.type=" +
            std::string(MetricLetter(id)) + ").",
        [id](const MetricParams& p) {
          return std::make_unique<RotationErrorMetric>(id, p);
        });
    r.AddAlias(type, "metric_" + std::string(MetricLetter(id)));
    r.AddAlias(type, std::string(MetricLetter(id)));
  }
}

void AddControllers(BlockRegistry& r) {
  r.Add<PositionControllerParams>(
      "position_controller",
      "PD position control with feedforward: a_des = -K_p (p - p_des) - K_v (v - "
      "v_des) + a_ff. v_des_W and a_ff_W are optional (zero).",
      [](const PositionControllerParams& p) {
        return std::make_unique<PositionController>(p);
      });
  r.AddAlias("position_controller", "PositionController");
  r.Add<AttitudeCommandParams>(
      "attitude_command",
      "Thrust vector f = a_des + g e3 to thrust, desired attitude R_WD (from z_D = "
      "f/|f| and the desired yaw), desired body rate and acceleration. In a diagram "
      "file mass_kg and gravity_mps2 follow the vehicle section.",
      [](const AttitudeCommandParams& p) { return std::make_unique<AttitudeCommand>(p); });
  r.AddAlias("attitude_command", "AttitudeCommand");
  r.Add<AttitudeControllerParams>(
      "attitude_controller",
      "alpha = -K_R e_R - K_w (w - w_des) + alpha_des, tau = J alpha + w x J w, with "
      "e_R from the metric block wired in front. In a diagram file inertia_kgm2 follows "
      "the vehicle section.",
      [](const AttitudeControllerParams& p) {
        return std::make_unique<AttitudeController>(p);
      });
  r.AddAlias("attitude_controller", "AttitudeController");
  r.Add<Px4AttitudeControllerParams>(
      "px4_attitude_controller",
      "PX4's attitude stage (mc_att_control): tilt first, yaw_weight of the yaw, "
      "2 sin(theta/2) quaternion error times per-axis gains, rate limits; puts out the "
      "body-rate set point w_sp_B for a rate_controller. Default gains: the paper's by the "
      "tuning rule (docs/controllers.md).",
      [](const Px4AttitudeControllerParams& p) {
        return std::make_unique<Px4AttitudeController>(p);
      });
  r.AddAlias("px4_attitude_controller", "Px4AttitudeController");
  r.Add<RateControllerParams>(
      "rate_controller",
      "A body-rate PID at its own period (PX4's rate_control): feedforward, derivative on "
      "the measured rate with a low-pass, integral limit and anti-windup; torque J alpha. "
      "In a diagram file inertia_kgm2 follows the vehicle section.",
      [](const RateControllerParams& p) { return std::make_unique<RateController>(p); });
  r.AddAlias("rate_controller", "RateController");
  r.Add<MellingerAttitudeControllerParams>(
      "mellinger_attitude_controller",
      "The Crazyflie's Mellinger controller: e_R = vee(R_d^T R - R^T R_d) (no 1/2), "
      "tau = J (-kR e_R - kw (w - w_des) - ki int e_R), no feedforward.",
      [](const MellingerAttitudeControllerParams& p) {
        return std::make_unique<MellingerAttitudeController>(p);
      });
  r.AddAlias("mellinger_attitude_controller", "MellingerAttitudeController");
  r.Add<BrescianiniAttitudeControllerParams>(
      "brescianini_attitude_controller",
      "Brescianini, Hehn and D'Andrea's quaternion controller: tilt and yaw errors apart "
      "with their own time constants, then a first-order rate loop; the Crazyflie's rate "
      "limits and its large-rotation heuristic (an option).",
      [](const BrescianiniAttitudeControllerParams& p) {
        return std::make_unique<BrescianiniAttitudeController>(p);
      });
  r.AddAlias("brescianini_attitude_controller", "BrescianiniAttitudeController");
  r.Add<LeeAttitudeControllerParams>(
      "lee_attitude_controller",
      "Lee, Leok and McClamroch's geometric attitude control: metric A's error with the "
      "full feedforward, tau = J (-kR e_R - kw e_w - w x w_des + alpha_des) + w x J w.",
      [](const LeeAttitudeControllerParams& p) {
        return std::make_unique<LeeAttitudeController>(p);
      });
  r.AddAlias("lee_attitude_controller", "LeeAttitudeController");
  BlockType& mixer = r.Add<MixerBlockParams>(
      "mixer",
      "Thrust and body torque to the four rotor thrusts through the vehicle's "
      "allocation matrix; achieved_wrench is what the rotor thrusts produce.",
      [](const MixerBlockParams& p) { return std::make_unique<Mixer>(p.vehicle, p.mode); });
  mixer.resolve = &ResolveArms<MixerBlockParams>;
  r.AddAlias("mixer", "Mixer");
}

void AddReferences(BlockRegistry& r) {
  r.Add<SetpointReferenceParams>(
      "setpoint_reference", "A constant position and yaw (derivatives zero).",
      [](const SetpointReferenceParams& p) {
        return std::make_unique<SetpointReference>(p.p_W, p.yaw_rad);
      });
  r.AddAlias("setpoint_reference", "SetpointReference");
  r.Add<StepReferenceParams>(
      "step_reference", "One position and yaw before t_step_s, another from then on.",
      [](const StepReferenceParams& p) {
        return std::make_unique<StepReference>(p.p_before_W, p.yaw_before_rad,
                                               p.p_after_W, p.yaw_after_rad, p.t_step_s);
      });
  r.AddAlias("step_reference", "StepReference");
  r.Add<MinimumJerkTrajectoryParams>(
      "minimum_jerk_trajectory",
      "Minimum-jerk (quintic) segments through waypoints, at rest at each; holds "
      "the first waypoint before its time and the last after.",
      [](const MinimumJerkTrajectoryParams& p) {
        return std::make_unique<MinimumJerkTrajectory>(
            std::vector<double>(p.times_s.data(), p.times_s.data() + p.times_s.size()),
            p.positions(),
            std::vector<double>(p.yaws_rad.data(), p.yaws_rad.data() + p.yaws_rad.size()));
      });
  r.AddAlias("minimum_jerk_trajectory", "MinimumJerkTrajectory");
  r.Add<CircleTrajectoryParams>(
      "circle_trajectory",
      "A horizontal circle (centre, radius, period) with position derivatives up to snap; "
      "heading fixed, along the tangent, or turning with its own period. time_scale flies "
      "it faster or slower.",
      [](const CircleTrajectoryParams& p) { return std::make_unique<CircleTrajectory>(p); });
  r.AddAlias("circle_trajectory", "CircleTrajectory");
  r.Add<LissajousTrajectoryParams>(
      "lissajous_trajectory",
      "centre + amplitude sin(2 pi f t + phase) per axis: the figure-8 (the default) and "
      "its family; heading as circle_trajectory's.",
      [](const LissajousTrajectoryParams& p) {
        return std::make_unique<LissajousTrajectory>(p);
      });
  r.AddAlias("lissajous_trajectory", "LissajousTrajectory");
  r.Add<PolynomialTrajectoryParams>(
      "polynomial_trajectory",
      "Minimum-snap polynomials (degree 7) through waypoints at given times, at rest at "
      "the ends; interior waypoints free (continuous up to the 6th derivative) or at rest.",
      [](const PolynomialTrajectoryParams& p) {
        return std::make_unique<PolynomialTrajectory>(p);
      });
  r.AddAlias("polynomial_trajectory", "PolynomialTrajectory");
  r.Add<YawSpinParams>(
      "yaw_spin",
      "A yaw reference alone (yaw_des): the rate ramps from 0 to rate_radps over ramp_s, "
      "then stays; wire it to the attitude command with any position source.",
      [](const YawSpinParams& p) { return std::make_unique<YawSpin>(p); });
  r.AddAlias("yaw_spin", "YawSpin");
  r.Add<FlipManeuverParams>(
      "flip_maneuver",
      "A roll or pitch flip: between the attitude command and the metric, it passes the "
      "command through, and from t_start_s for duration_s commands the turn (attitude, "
      "body rate and acceleration, and a thrust profile), then hands back. Refuses a "
      "turn too fast for the rotors.",
      [](const FlipManeuverParams& p) { return std::make_unique<FlipManeuver>(p); });
  r.AddAlias("flip_maneuver", "FlipManeuver");
}

void AddEnvironment(BlockRegistry& r) {
  r.Add<RotorDragParams>(
      "rotor_drag",
      "Linear rotor drag in the body frame, F_W = -R_WB diag(d) R_WB^T (v_W - wind_W); "
      "wire force_N_W to the plant's external_force_N_W. wind_W is optional (zero).",
      [](const RotorDragParams& p) { return std::make_unique<RotorDrag>(p); });
  r.AddAlias("rotor_drag", "RotorDrag");
  r.Add<WindParams>(
      "wind",
      "Mean wind plus seeded turbulence, each axis a first-order Gauss-Markov process "
      "(the Dryden spectrum's first-order form) with its standard deviation and length "
      "scale.",
      [](const WindParams& p) { return std::make_unique<Wind>(p); });
  r.AddAlias("wind", "Wind");
  r.Add<StateEstimateParams>(
      "state_estimate",
      "The state the controllers see: position, velocity, attitude and body rate sampled "
      "every period_s with seeded Gaussian noise and put out delay_steps samples later.",
      [](const StateEstimateParams& p) { return std::make_unique<StateEstimate>(p); });
  r.AddAlias("state_estimate", "StateEstimate");
}

void AddPlants(BlockRegistry& r) {
  BlockType& rigid = r.Add<QuadrotorPlantBlockParams>(
      "rigid_body_quadrotor_plant",
      "Newton-Euler quadrotor (unit quaternion) with first-order motors; fast, and "
      "the cross-check of the Simbody plant. state = (p_W, v_W, q_WB wxyz, w_B).",
      [](const QuadrotorPlantBlockParams& p) {
        return std::make_unique<RigidBodyQuadrotorPlant>(p.vehicle, p.initial);
      });
  rigid.rotation_params = {"initial_R_WB"};
  rigid.resolve = &ResolveArms<QuadrotorPlantBlockParams>;
  r.AddAlias("rigid_body_quadrotor_plant", "RigidBodyQuadrotorPlant");
  BlockType& simbody = r.Add<QuadrotorPlantBlockParams>(
      "simbody_quadrotor_plant",
      "The Simbody multibody quadrotor (rotors as forces or as bodies) with "
      "first-order motors. state = (p_W, v_W, q_WB wxyz, w_B).",
      [](const QuadrotorPlantBlockParams& p) {
        return std::make_unique<SimbodyQuadrotorPlant>(p.vehicle, p.rotor_model,
                                                       p.initial);
      });
  simbody.rotation_params = {"initial_R_WB"};
  simbody.resolve = &ResolveArms<QuadrotorPlantBlockParams>;
  r.AddAlias("simbody_quadrotor_plant", "SimbodyQuadrotorPlant");
  r.Add<GroundParams>(
      "ground",
      "The ground plane z = height_m as a witness function on a plant's position_W: at "
      "contact (located to the simulator's witness tolerance) the run stops, or the plant's "
      "vertical velocity reverses times the restitution (docs/analysis.md).",
      [](const GroundParams& p) { return std::make_unique<Ground>(p); });
  r.AddAlias("ground", "Ground");
}

}  // namespace

void AddProjectBlocks(BlockRegistry* registry) {
  AddPrimitives(*registry);
  AddMetrics(*registry);
  AddControllers(*registry);
  AddReferences(*registry);
  AddEnvironment(*registry);
  AddPlants(*registry);
}

namespace internal {
BlockRegistry& MutableProjectBlocks() {
  static BlockRegistry* registry = [] {
    auto* r = new BlockRegistry();
    AddProjectBlocks(r);
    return r;
  }();
  return *registry;
}
}  // namespace internal

const BlockRegistry& ProjectBlocks() { return internal::MutableProjectBlocks(); }

}  // namespace roterr
