#include "roterr/diagrams/operating_point.h"

#include <cmath>
#include <vector>

#include "roterr/framework/errors.h"
#include "roterr/framework/leaf_system.h"
#include "roterr/plants/quadrotor_plant.h"

namespace roterr {

HoverPoint SetHoverAtGoal(const Diagram& diagram, Context* context, double t_goal_s) {
  const FlatSystem& flat = context->flat();
  std::vector<int> plants, references;
  for (int i = 0; i < context->num_leaves(); ++i) {
    const LeafSystem& leaf = context->leaf_at(i).system();
    if (dynamic_cast<const QuadrotorPlant*>(&leaf) != nullptr) plants.push_back(i);
    if (leaf.HasOutputPort("p_des_W") && leaf.HasOutputPort("yaw_des")) references.push_back(i);
  }
  auto names = [&](const std::vector<int>& leaves) {
    std::string s;
    for (int i : leaves) s += (s.empty() ? "'" : ", '") + flat.leaves[i].path + "'";
    return s;
  };
  const std::string what = "--about hover of diagram '" + diagram.name() + "'";
  if (plants.size() != 1)
    throw InputError(what + ": needs exactly one quadrotor plant block, found " +
                     (plants.empty() ? std::string("none") : names(plants)));
  if (references.empty())
    throw InputError(what +
                     ": no block has outputs p_des_W and yaw_des, so the goal is unknown; "
                     "set the state yourself and linearize at a time (--at)");
  if (references.size() > 1)
    throw InputError(what + ": several blocks have outputs p_des_W and yaw_des (" +
                     names(references) + "): the goal is ambiguous");
  if (!std::isfinite(t_goal_s) || t_goal_s < 0)
    throw InputError(what + ": the goal's time must be finite and >= 0");
  context->SetTime(t_goal_s);
  const LeafSystem& reference = context->leaf_at(references[0]).system();
  HoverPoint h;
  h.time_s = t_goal_s;
  h.reference = flat.leaves[references[0]].path;
  h.plant = flat.leaves[plants[0]].path;
  h.p_W = Eigen::Map<const Eigen::Vector3d>(
      context->EvalOutput(reference.GetOutputPort("p_des_W")));
  h.yaw_rad = *context->EvalOutput(reference.GetOutputPort("yaw_des"));
  if (!h.p_W.allFinite() || !std::isfinite(h.yaw_rad))
    throw InputError(what + ": the goal of '" + h.reference + "' at t = " +
                     std::to_string(t_goal_s) + " s is not finite");
  PlantInitialState s;
  s.p_W = h.p_W;
  s.R_WB = PlantInitialState::FromRollPitchYaw(0, 0, h.yaw_rad);
  const auto& plant = static_cast<const QuadrotorPlant&>(context->leaf_at(plants[0]).system());
  plant.SetInitialState(context->leaf_at(plants[0]), s);
  return h;
}

}  // namespace roterr
