#include "roterr/plants/simbody_check.h"

#include <Simbody.h>

namespace roterr {

SimbodyCheckResult RunSimbodyCheck(double gravity_mps2) {
  using SimTK::Vec3;
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter(system);
  SimTK::GeneralForceSubsystem forces(system);
  // Gravity's default direction in Simbody is -Y; give the vector instead.
  SimTK::Force::Gravity gravity(forces, matter, Vec3(0, 0, -gravity_mps2));
  SimTK::Body::Rigid body(SimTK::MassProperties(
      1.0, Vec3(0), SimTK::Inertia(0.005, 0.007, 0.006)));
  SimTK::MobilizedBody::Free free(matter.Ground(), body);
  SimTK::State state = system.realizeTopology();
  system.realize(state, SimTK::Stage::Acceleration);
  const Vec3 a = free.getBodyOriginAcceleration(state);
  SimbodyCheckResult r;
  r.acceleration_W = Eigen::Vector3d(a[0], a[1], a[2]);
  r.num_q = state.getNQ();
  r.num_u = state.getNU();
  return r;
}

}  // namespace roterr
