#include "roterr/plants/ground.h"

#include <cmath>
#include <string>

#include "roterr/framework/context.h"
#include "roterr/framework/errors.h"
#include "roterr/plants/quadrotor_plant.h"

namespace roterr {

const ParamSchema& GroundParams::Schema() {
  using P = GroundParams;
  static const ParamSchema s =
      ParamSchemaBuilder<P>("GroundParams")
          .Choice("contact", &P::contact,
                  {{"stop", GroundContact::kStop}, {"bounce", GroundContact::kBounce}},
                  "stop: the run ends at the contact; bounce: the plant's vertical velocity "
                  "reverses, times the restitution")
          .Structural()
          .Real("height_m", &P::height_m, "m", "the ground plane z = height_m (world, z up)")
          .Real("restitution", &P::restitution, "-",
                "bounce: v_z after = -restitution v_z before", InRange(0.0, 1.0))
          .Real("min_bounce_speed_mps", &P::min_bounce_speed_mps, "m/s",
                "bounce: a slower bounce ends the run (landed)", NonNegative())
          .Build();
  return s;
}

Ground::Ground(const GroundParams& params) {
  DeclareParameters(params);
  position_ = &DeclareVectorInputPort("position_W", 3, {"x", "y", "z"});
  SetUnit(*position_, units::kMeter);
  DeclareTimeIndependent();
  if (params.contact == GroundContact::kStop)
    DeclareWitnessFunction("contact", WitnessDirection::kFalling, &Ground::Height,
                           WitnessFunction::Action::kStop);
  else
    DeclareWitnessFunction("contact", WitnessDirection::kFalling, &Ground::Height,
                           &Ground::Bounce);
}

double Ground::Height(const LeafContext& c) const {
  return position_->EvalFixed<3>(c)[2] - c.params<GroundParams>().height_m;
}

bool Ground::Bounce(Context& root, LeafContext& self) const {
  // The plant is the block whose output feeds position_W.
  const FlatSystem& flat = root.flat();
  const int me = flat.leaf_index.at(this);
  const int source = flat.slots[flat.leaves[me].first_slot + position_->index()].source_output;
  const QuadrotorPlant* plant =
      source < 0 ? nullptr
                 : dynamic_cast<const QuadrotorPlant*>(flat.leaves[flat.outputs[source].leaf].system);
  if (plant == nullptr)
    throw InputError("block '" + flat.leaves[me].path +
                     "' (ground, contact bounce): position_W must come from a quadrotor plant, "
                     "whose velocity the bounce reverses");
  const GroundParams& p = self.params<GroundParams>();
  LeafContext& plant_context = root.leaf(*plant);
  const double v_after = plant->ReverseVerticalVelocity(plant_context, p.restitution);
  return v_after < p.min_bounce_speed_mps;  // landed: the run ends
}

}  // namespace roterr
