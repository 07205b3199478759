#pragma once

#include "roterr/framework/leaf_system.h"
#include "roterr/framework/parameters.h"

namespace roterr {

/// What the ground does when the vehicle reaches it.
enum class GroundContact {
  kStop,    ///< the run ends at the contact (Simulator::stopped())
  kBounce,  ///< the vertical velocity reverses, times the restitution
};

struct GroundParams {
  GroundContact contact = GroundContact::kStop;
  /// Where the ground is: the plane z = height_m of the world frame (z up).
  double height_m = 0.0;
  /// kBounce: v_z after = -restitution * v_z before, in [0, 1].
  double restitution = 0.5;
  /// kBounce: a bounce slower than this ends the run instead (the vehicle
  /// has landed), so bounces cannot pile up without end.
  double min_bounce_speed_mps = 0.05;
  static const ParamSchema& Schema();
  void Validate() const { Schema().Validate(this); }
};

/// The ground plane as a witness function: its input is the plant's
/// position, and the vehicle's height above the plane, p_W.z - height_m,
/// crossing zero downwards fires it, located to the simulator's witness
/// tolerance. Then the run stops, or (kBounce) the quadrotor plant whose
/// position_W feeds it has its vertical velocity reversed and scaled by
/// the restitution.
///
///     position_W -> [Ground]
///
/// `contact` is fixed when the block is made (a structural parameter).
class Ground final : public LeafSystem {
 public:
  explicit Ground(const GroundParams& params = {});
  std::string type_name() const override { return "Ground"; }
  const InputPort& position_input() const { return *position_; }

 private:
  double Height(const LeafContext& c) const;
  bool Bounce(Context& root, LeafContext& self) const;
  const InputPort* position_ = nullptr;
};

}  // namespace roterr
