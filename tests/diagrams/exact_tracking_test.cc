// Exact tracking proves the feedforward. With a perfect model (rigid body,
// ideal motors and mixer, the controller's vehicle the plant's), starting
// on the trajectory, the controller evaluated in continuous time (no
// holds) and RK4 at 1 ms, the vehicle stays on the trajectory: the
// position error is what the integrator and the feedforward's difference
// quotients leave, below 1e-6 m, for every metric. A missing term (the yaw
// rate's part of the desired body rate, the w x w_des term, the snap
// feedforward) shows as millimetres or more.
#include <cmath>
#include <string>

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

// The cascade without holds: the thrust and torque reach the mixer at once.
std::string TrackingDiagram(const std::string& reference_block, double duration_s) {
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
    {"name": "plant", "type": "rigid_body_quadrotor_plant"}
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
    ["attitude_command.thrust_N", "mixer.thrust_N"],
    ["attitude_controller.torque_Nm_B", "mixer.torque_Nm_B"],
    ["mixer.rotor_thrust_cmd_N", "plant.rotor_thrust_cmd_N"]
  ],
  "simulation": {"duration_s": )" +
         FormatNumber(duration_s) + R"(, "integrator": "rk4", "step_s": 0.001},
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
double LargestError(const std::string& diagram, const std::vector<std::string>& sets) {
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

}  // namespace
}  // namespace roterr
