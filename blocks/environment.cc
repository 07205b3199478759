#include "roterr/blocks/environment.h"

#include <cmath>

#include <Eigen/Geometry>

#include "roterr/framework/primitives/random_source.h"

namespace roterr {
namespace {

const std::vector<std::string> kXyz = {"x", "y", "z"};

int64_t SampleIndex(const LeafContext& context, double period_s) {
  return std::llround(context.time() / period_s);
}

}  // namespace

// ------------------------------------------------------------------ drag

const ParamSchema& RotorDragParams::Schema() {
  using P = RotorDragParams;
  static const ParamSchema s =
      ParamSchemaBuilder<P>("RotorDragParams")
          .Vector("drag_Ns_per_m_B", &P::drag_Ns_per_m_B, "N s/m",
                  "drag coefficients along body x, y, z: F_B = -diag(d) v_air_B", NonNegative())
          .Build();
  return s;
}

RotorDrag::RotorDrag(const RotorDragParams& params) {
  DeclareTimeIndependent();
  DeclareParameters(params);
  v_ = &DeclareVectorInputPort("velocity_W", 3, kXyz);
  R_ = &DeclareRotationInputPort("R_WB");
  wind_ = &DeclareVectorInputPort("wind_W", 3, kXyz);
  SetInputDefault(*wind_, Eigen::Vector3d::Zero());
  SetUnit(*v_, units::kMeterPerSecond);
  SetUnit(*wind_, units::kMeterPerSecond);
  SetUnit(DeclareVectorOutputPort("force_N_W", 3, &RotorDrag::CalcForce, PortDeps::All(), kXyz),
          units::kNewton);
}

void RotorDrag::CalcForce(const LeafContext& context, VectorOut f_W) const {
  const Eigen::Matrix3d R_WB = R_->EvalRotation(context);
  const Eigen::Vector3d v_air_W = v_->EvalFixed<3>(context) - wind_->EvalFixed<3>(context);
  const Eigen::Vector3d& d = context.params<RotorDragParams>().drag_Ns_per_m_B;
  const Eigen::Vector3d v_air_B = R_WB.transpose() * v_air_W;
  f_W = -(R_WB * d.cwiseProduct(v_air_B));
}

// ------------------------------------------------------------------ wind

const ParamSchema& WindParams::Schema() {
  using P = WindParams;
  static const ParamSchema s =
      ParamSchemaBuilder<P>("WindParams")
          .Vector("mean_W", &P::mean_W, "m/s", "mean wind in W")
          .Vector("turbulence_stddev_mps", &P::turbulence_stddev_mps, "m/s",
                  "turbulence standard deviation per axis of W", NonNegative())
          .Vector("length_scale_m", &P::length_scale_m, "m",
                  "turbulence length scale per axis", Positive())
          .Real("airspeed_mps", &P::airspeed_mps, "m/s",
                "speed through the turbulence for its time scale; 0: |mean_W|, at least 1",
                NonNegative())
          .Real("period_s", &P::period_s, "s", "update period of the turbulence", Positive())
          .Structural()
          .Int("seed", &P::seed, "-", "seed of the turbulence", InRange(0, 2147483647))
          .Build();
  return s;
}

Wind::Wind(const WindParams& p) : period_s_(p.period_s) {
  DeclareParameters(p);
  DeclareDiscreteState(Eigen::Vector3d::Zero());
  DeclarePeriodicDiscreteUpdate(p.period_s, 0.0, &Wind::Update);
  SetUnit(DeclareVectorOutputPort("wind_W", 3, &Wind::CalcWind, PortDeps::None(), kXyz),
          units::kMeterPerSecond);
}

void Wind::Update(const LeafContext& context, VectorOut next) const {
  const WindParams& p = context.params<WindParams>();
  const int64_t k = SampleIndex(context, period_s_);
  const auto g = context.discrete_state();
  const uint64_t seed = static_cast<uint64_t>(p.seed);
  // The filter's constants follow the context's parameters (all tunable but
  // the period): a = exp(-V T / L), b = sigma sqrt(1 - a^2).
  const double V = p.airspeed_mps > 0 ? p.airspeed_mps : std::max(1.0, p.mean_W.norm());
  for (int i = 0; i < 3; ++i) {
    const double n = CounterGaussian(seed, k, i);
    const double sigma = p.turbulence_stddev_mps[i];
    if (k == 0) {
      // The first sample from the stationary distribution, N(0, sigma^2).
      next[i] = sigma * n;
      continue;
    }
    const double a = std::exp(-V * period_s_ / p.length_scale_m[i]);
    next[i] = a * g[i] + sigma * std::sqrt(1.0 - a * a) * n;
  }
}

void Wind::CalcWind(const LeafContext& context, VectorOut wind_W) const {
  wind_W = context.params<WindParams>().mean_W + context.discrete_state();
}

// ------------------------------------------------------------------ estimate

const ParamSchema& StateEstimateParams::Schema() {
  using P = StateEstimateParams;
  static const ParamSchema s =
      ParamSchemaBuilder<P>("StateEstimateParams")
          .Real("position_stddev_m", &P::position_stddev_m, "m",
                "position noise, per component", NonNegative())
          .Real("velocity_stddev_mps", &P::velocity_stddev_mps, "m/s",
                "velocity noise, per component", NonNegative())
          .Real("attitude_stddev_rad", &P::attitude_stddev_rad, "rad",
                "attitude noise: a rotation vector in B, per component", NonNegative())
          .Real("rate_stddev_radps", &P::rate_stddev_radps, "rad/s",
                "body-rate noise, per component", NonNegative())
          .Real("period_s", &P::period_s, "s", "sample period", Positive())
          .Structural()
          .Int("delay_steps", &P::delay_steps, "-",
               "samples between measuring and putting out (delay = delay_steps * period_s)",
               InRange(0, 100000))
          .Structural()
          .Int("seed", &P::seed, "-", "seed of the noise", InRange(0, 2147483647))
          .Build();
  return s;
}

StateEstimate::StateEstimate(const StateEstimateParams& params)
    : delay_steps_(params.delay_steps), period_s_(params.period_s) {
  DeclareParameters(params);
  p_ = &DeclareVectorInputPort("position_W", 3, kXyz);
  v_ = &DeclareVectorInputPort("velocity_W", 3, kXyz);
  R_ = &DeclareRotationInputPort("R_WB");
  w_ = &DeclareVectorInputPort("w_B", 3, kXyz);
  SetUnit(*p_, units::kMeter);
  SetUnit(*v_, units::kMeterPerSecond);
  SetUnit(*w_, units::kRadianPerSecond);
  Eigen::VectorXd slot = Eigen::VectorXd::Zero(kSample);
  Eigen::Map<Eigen::Matrix3d>(slot.data() + 6).setIdentity();
  DeclareDiscreteState(slot.replicate(params.delay_steps + 1, 1));
  DeclarePeriodicDiscreteUpdate(params.period_s, 0.0, &StateEstimate::Shift);
  // The oldest slot, on each output (state only: no feedthrough).
  SetUnit(DeclareVectorOutputPort("position_W", 3, &StateEstimate::CalcP, PortDeps::None(), kXyz),
          units::kMeter);
  SetUnit(DeclareVectorOutputPort("velocity_W", 3, &StateEstimate::CalcV, PortDeps::None(), kXyz),
          units::kMeterPerSecond);
  DeclareRotationOutputPort("R_WB", &StateEstimate::CalcR, PortDeps::None());
  SetUnit(DeclareVectorOutputPort("w_B", 3, &StateEstimate::CalcW, PortDeps::None(), kXyz),
          units::kRadianPerSecond);
}

void StateEstimate::Sample(const LeafContext& context, int64_t k, double* out) const {
  const StateEstimateParams& p = context.params<StateEstimateParams>();
  const uint64_t seed = static_cast<uint64_t>(p.seed);
  auto noise = [&](int stream) {
    return Eigen::Vector3d(CounterGaussian(seed, k, 0, stream), CounterGaussian(seed, k, 1, stream),
                           CounterGaussian(seed, k, 2, stream));
  };
  Eigen::Map<Eigen::Vector3d> p_W(out), v_W(out + 3), w_B(out + 15);
  p_W = p_->EvalFixed<3>(context) + p.position_stddev_m * noise(0);
  v_W = v_->EvalFixed<3>(context) + p.velocity_stddev_mps * noise(1);
  const Eigen::Vector3d rv = p.attitude_stddev_rad * noise(2);
  const double angle = rv.norm();
  Eigen::Matrix3d R = R_->EvalRotation(context);
  if (angle > 0) R = R * Eigen::AngleAxisd(angle, rv / angle).toRotationMatrix();
  Eigen::Map<Eigen::Matrix3d> R_out(out + 6);
  R_out = R;
  w_B = w_->EvalFixed<3>(context) + p.rate_stddev_radps * noise(3);
}

void StateEstimate::Shift(const LeafContext& context, VectorOut next) const {
  const int64_t k = SampleIndex(context, period_s_);
  const Eigen::Index n = kSample, older = static_cast<Eigen::Index>(delay_steps_) * n;
  double sample[kSample];
  Sample(context, k, sample);
  if (k == 0) {
    // Nothing measured before: every slot holds the first sample.
    for (Eigen::Index s = 0; s <= older; s += n)
      for (Eigen::Index i = 0; i < n; ++i) next[s + i] = sample[i];
    return;
  }
  const auto x = context.discrete_state();
  for (Eigen::Index i = 0; i < older; ++i) next[i] = x[i + n];
  for (Eigen::Index i = 0; i < n; ++i) next[older + i] = sample[i];
}

void StateEstimate::CalcP(const LeafContext& context, VectorOut y) const {
  y = context.discrete_state().segment<3>(0);
}
void StateEstimate::CalcV(const LeafContext& context, VectorOut y) const {
  y = context.discrete_state().segment<3>(3);
}
void StateEstimate::CalcR(const LeafContext& context, Eigen::Map<Eigen::Matrix3d> R) const {
  R = Eigen::Map<const Eigen::Matrix3d>(context.discrete_state().data() + 6);
}
void StateEstimate::CalcW(const LeafContext& context, VectorOut y) const {
  y = context.discrete_state().segment<3>(15);
}

}  // namespace roterr
