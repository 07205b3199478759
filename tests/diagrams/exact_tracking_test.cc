// Exact tracking proves the feedforward. With a perfect model (rigid body,
// ideal motors and mixer, the controller's vehicle the plant's), starting
// on the trajectory, the controller evaluated in continuous time (no
// holds) and RK4 at 1 ms, the vehicle stays on the trajectory: the
// position error is what the integrator and the feedforward's difference
// quotients leave, below 1e-6 m, for every metric. A missing term (the yaw
// rate's part of the desired body rate, the w x w_des term, the snap
// feedforward) shows as millimetres or more.
#include <cmath>
#include <complex>
#include <string>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "roterr/blocks/attitude_command_math.h"
#include "roterr/blocks/trajectories.h"
#include "roterr/diagrams/diagram_loader.h"
#include "roterr/diagrams/diagram_spec.h"
#include "roterr/framework/parameters.h"
#include "roterr/framework/primitives/logger.h"
#include "roterr/framework/simulator.h"

namespace roterr {
namespace {

constexpr double kG = 9.81;

// The cascade without holds: the thrust and torque reach the mixer at once;
// with hold_s > 0, through zero-order holds of that period (the paper's
// 1 kHz control is 0.001 s), RK4 at step_s.
std::string TrackingDiagram(const std::string& reference_block, double duration_s,
                            double hold_s = 0, double step_s = 0.001) {
  std::string holds, thrust_to = "mixer.thrust_N", torque_to = "mixer.torque_Nm_B", wires;
  if (hold_s > 0) {
    holds = R"(,
    {"name": "thrust_hold", "type": "zero_order_hold", "params": {"size": 1, "period_s": )" +
            FormatNumber(hold_s) + R"(}},
    {"name": "torque_hold", "type": "zero_order_hold", "params": {"size": 3, "period_s": )" +
            FormatNumber(hold_s) + "}}";
    thrust_to = "thrust_hold.u";
    torque_to = "torque_hold.u";
    wires = R"(,
    ["thrust_hold.y", "mixer.thrust_N"], ["torque_hold.y", "mixer.torque_Nm_B"])";
  }
  return R"({
  "format": "roterr-diagram", "version": 1,
  "vehicle": {"motor_time_constant_s": 0},
  "blocks": [
    )" + reference_block + R"(,
    {"name": "position_controller", "type": "position_controller"},
    {"name": "attitude_command", "type": "attitude_command"},
    {"name": "metric", "type": "metric_rotation_vector"},
    {"name": "attitude_controller", "type": "attitude_controller",
     "params": {"max_torque_norm_Nm": 1e6}},
    {"name": "mixer", "type": "mixer", "params": {"mode": "ideal"}},
    {"name": "plant", "type": "rigid_body_quadrotor_plant"})" + holds + R"(
  ],
  "connections": [
    ["reference.p_des_W", "position_controller.p_des_W"],
    ["reference.v_des_W", "position_controller.v_des_W"],
    ["reference.a_ref_W", "position_controller.a_ff_W"],
    ["plant.position_W", "position_controller.position_W"],
    ["plant.velocity_W", "position_controller.velocity_W"],
    ["position_controller.a_des_W", "attitude_command.a_des_W"],
    ["plant.R_WB", "attitude_command.R_WB"],
    ["reference.yaw_des", "attitude_command.yaw_des"],
    ["reference.j_ref_W", "attitude_command.j_ref_W"],
    ["reference.s_ref_W", "attitude_command.s_ref_W"],
    ["reference.a_ref_W", "attitude_command.a_ref_W"],
    ["plant.R_WB", "metric.R_WB"],
    ["attitude_command.R_WD", "metric.R_WD"],
    ["metric.e_R_B", "attitude_controller.e_R_B"],
    ["plant.w_B", "attitude_controller.w_B"],
    ["attitude_command.w_des_B", "attitude_controller.w_des_B"],
    ["attitude_command.alpha_des_B", "attitude_controller.alpha_des_B"],
    ["attitude_command.thrust_N", ")" + thrust_to + R"("],
    ["attitude_controller.torque_Nm_B", ")" + torque_to + R"("],
    ["mixer.rotor_thrust_cmd_N", "plant.rotor_thrust_cmd_N"])" + wires + R"(
  ],
  "simulation": {"duration_s": )" +
         FormatNumber(duration_s) + R"(, "integrator": "rk4", "step_s": )" + FormatNumber(step_s) + R"(},
  "log": {"period_s": 0.001, "signals": ["plant.position_W", "reference.p_des_W"]}
})";
}

std::string Json(const Eigen::Vector3d& v) {
  return "[" + FormatNumber(v[0]) + "," + FormatNumber(v[1]) + "," + FormatNumber(v[2]) + "]";
}

// The plant's state on the reference at t = 0: position and velocity, the
// attitude of the flatness map, and its body rate.
std::vector<std::string> StartOn(const ReferenceSource& r) {
  const FlatReference f = r.Evaluate(0);
  const Eigen::Vector3d f_W = f.a_W + kG * Eigen::Vector3d::UnitZ();
  const Eigen::Matrix3d R_WD = DesiredAttitudeFromThrustAndYaw(f_W.normalized(), f.yaw_rad);
  const DesiredRates w = DesiredRatesFromFlatOutputs(f_W, f.j_W, f.s_W, f.yaw_rad,
                                                     f.yaw_rate_radps, f.yaw_accel_radps2);
  std::string R = "[";
  for (int i = 0; i < 3; ++i) R += (i ? "," : "") + Json(R_WD.row(i).transpose());
  R += "]";
  return {"plant.initial_p_W=" + Json(f.p_W), "plant.initial_v_W=" + Json(f.v_W),
          "plant.initial_R_WB=" + R, "plant.initial_w_B=" + Json(w.w_D)};
}

// The largest distance between the plant and the reference over the run.
double LargestError(const std::string& diagram, const std::vector<std::string>& sets,
                    double from_s = 0) {
  LoadOptions o;
  for (const auto& s : sets) o.overrides.push_back(DiagramOverride::Parse(s));
  const DiagramSpec spec = LoadDiagramString(diagram, "tracking.json", o);
  const BuiltDiagram built = BuildDiagram(spec);
  Simulator sim(*built.diagram, nullptr, spec.simulation.options());
  sim.AdvanceTo(spec.simulation.duration_s);
  const LogData& log = built.log->log(sim.context());
  const int p = built.log->column_of("position_W"), r = built.log->column_of("p_des_W");
  double worst = 0;
  for (int i = 0; i < log.num_samples(); ++i) {
    if (log.times[i] < from_s) continue;
    const Eigen::Vector3d e(log.at(i, p) - log.at(i, r), log.at(i, p + 1) - log.at(i, r + 1),
                            log.at(i, p + 2) - log.at(i, r + 2));
    worst = std::max(worst, e.norm());
  }
  EXPECT_GT(log.num_samples(), 1000);
  return worst;
}

const char* const kMetrics[] = {"A", "B", "C", "D", "E", "F", "G", "ZYX"};

TEST(ExactTrackingTest, CircleWithTurningHeading) {
  // 1 m, 10 s per turn, the heading turning once in 40 s: the decoupled-yaw
  // comparison's circle.
  CircleTrajectoryParams p;
  p.heading = HeadingMode::kTurning;
  const std::string block = R"({"name": "reference", "type": "circle_trajectory",
     "params": {"heading": "turning", "heading_period_s": 40}})";
  for (const char* metric : kMetrics) {
    std::vector<std::string> sets = StartOn(CircleTrajectory(p));
    sets.push_back(std::string("metric.type=") + metric);
    const double e = LargestError(TrackingDiagram(block, 10), sets);
    EXPECT_LT(e, 1e-6) << "metric " << metric;
    RecordProperty(std::string("circle_") + metric, FormatNumber(e));
  }
}

TEST(ExactTrackingTest, FigureEightFastAlongItsTangent) {
  // The figure-8 flown twice as fast as its default, heading along the
  // path: body rates and yaw accelerations all along.
  LissajousTrajectoryParams p;
  p.heading = HeadingMode::kTangent;
  p.time_scale = 2;
  const std::string block = R"({"name": "reference", "type": "lissajous_trajectory",
     "params": {"heading": "tangent", "time_scale": 2}})";
  for (const char* metric : kMetrics) {
    std::vector<std::string> sets = StartOn(LissajousTrajectory(p));
    sets.push_back(std::string("metric.type=") + metric);
    const double e = LargestError(TrackingDiagram(block, 5), sets);
    EXPECT_LT(e, 1e-6) << "metric " << metric;
    RecordProperty(std::string("figure8_") + metric, FormatNumber(e));
  }
}

TEST(ExactTrackingTest, WithoutTheFeedforwardTheVehicleFallsBehind) {
  // The same circle with the attitude command's rate feedforward off: the
  // error is orders above the bound, so the bound above tests something.
  CircleTrajectoryParams p;
  p.heading = HeadingMode::kTurning;
  const std::string block = R"({"name": "reference", "type": "circle_trajectory",
     "params": {"heading": "turning", "heading_period_s": 40}})";
  std::vector<std::string> sets = StartOn(CircleTrajectory(p));
  sets.push_back("attitude_command.tracking_feedforward=false");
  const double e = LargestError(TrackingDiagram(block, 10), sets);
  EXPECT_GT(e, 1e-4);
  RecordProperty("circle_without_feedforward", FormatNumber(e));
}

// The error the holds' half-sample lag predicts. A zero-order hold of
// period T gives each command its value at the last sample: on average the
// command T/2 late, which to first order is a disturbance of -(T/2) times
// the command's rate. On the fixed-heading circle (radius r, rate w) the
// thrust's size is constant, so only the torque's counts: its rate tau'
// (a vector turning with the circle, computed from the flatness map here)
// tilts the vehicle by e_i = (T/2) tau'_i / J_ii / |K_R,i - w^2 + j K_w,i w|,
// that tilt turns the thrust |f| = sqrt(g^2 + (r w^2)^2) by |e_xy| and
// accelerates the vehicle by |f| |e_xy|, and the position loop answers a
// disturbance turning at w with e_p = |f| |e_xy| / |k_p - w^2 + j k_v w|.
// The simulation (started on the circle, RK4 at 0.25 ms) agrees within 1 %
// and the error halves with the hold period.
double PredictedHoldError(double T) {
  const CircleTrajectoryParams p;
  const CircleTrajectory circle(p);
  const Eigen::Vector3d J(0.005, 0.007, 0.006), kR(120, 120, 30), kw(16, 16, 10);
  const double kp = 7, kv = 4;  // the position controller's defaults, x and y
  auto torque = [&](double t) {
    const FlatReference f = circle.Evaluate(t);
    const Eigen::Vector3d f_W = f.a_W + kG * Eigen::Vector3d::UnitZ();
    const DesiredRates r = DesiredRatesFromFlatOutputs(f_W, f.j_W, f.s_W, f.yaw_rad,
                                                       f.yaw_rate_radps, f.yaw_accel_radps2);
    return Eigen::Vector3d(J.cwiseProduct(r.alpha_D) + r.w_D.cross(J.cwiseProduct(r.w_D)));
  };
  const double t = 3.0, h = 1e-4, w = 2 * M_PI / p.period_s;
  const Eigen::Vector3d dtau = (torque(t + h) - torque(t - h)) / (2 * h);
  Eigen::Vector3d e;
  for (int i = 0; i < 3; ++i)
    e[i] = T / 2 * dtau[i] / J[i] / std::abs(std::complex<double>(kR[i] - w * w, kw[i] * w));
  const double f = std::hypot(kG, p.radius_m * w * w);
  return f * e.head<2>().norm() / std::abs(std::complex<double>(kp - w * w, kv * w));
}

TEST(ExactTrackingTest, HoldsLagByHalfASample) {
  const std::string block = R"({"name": "reference", "type": "circle_trajectory"})";
  const CircleTrajectoryParams p;
  double last = 0;
  for (double hold : {0.001, 0.0005, 0.00025}) {
    // After 10 s the start's transient is gone.
    const double e = LargestError(TrackingDiagram(block, 20, hold, 0.00025),
                                  StartOn(CircleTrajectory(p)), 10);
    const double predicted = PredictedHoldError(hold);
    EXPECT_NEAR(e / predicted, 1, 0.01) << "hold " << hold << ": " << e << " m, predicted "
                                        << predicted << " m";
    if (last > 0) EXPECT_NEAR(last / e, 2, 0.04) << "hold " << hold;
    last = e;
    RecordProperty("hold_" + FormatNumber(hold), FormatNumber(e) + " m, predicted " +
                                                     FormatNumber(predicted) + " m");
  }
}

}  // namespace
}  // namespace roterr
