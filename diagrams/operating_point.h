#pragma once

#include <string>

#include <Eigen/Core>

#include "roterr/framework/context.h"
#include "roterr/framework/diagram.h"

namespace roterr {

/// Where SetHoverAtGoal put the vehicle.
struct HoverPoint {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  double time_s = 0.0;
  std::string plant;      ///< the plant block's path
  std::string reference;  ///< the block whose p_des_W and yaw_des gave the goal
};

/// The hover operating point of a cascade (`roterr linearize --about
/// hover`): the diagram's quadrotor plant (there must be exactly one) at
/// rest at the reference's goal, its position p_des_W and its yaw yaw_des
/// read from the block that has both outputs at time `t_goal_s` (the run's
/// end for a trajectory; any time for a set point): zero velocity and body
/// rate, R_WB a pure yaw, motors at the hover thrust m g / 4 each. Sets the
/// context's time to t_goal_s. Throws InputError naming what is missing
/// (no plant, two plants, no block with a goal).
HoverPoint SetHoverAtGoal(const Diagram& diagram, Context* context, double t_goal_s);

}  // namespace roterr
