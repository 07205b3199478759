// Simbody translation unit: compile with -UNDEBUG (see docs/simbody.md), or
// Simbody's CacheEntryInfo layout differs from the library's and
// realizeTopology() segfaults.
#include "roterr/framework/errors.h"
#include "roterr/plants/simbody_quadrotor.h"

#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Simbody.h>

#include "roterr/plants/rigid_body_dynamics.h"

namespace roterr {
namespace {

// Layout offsets documented in the header; the constructor checks that
// Simbody really assigns them.
constexpr int kFrameQuaternion = 0;
constexpr int kFramePosition = 4;
constexpr int kFrameNq = 7;
constexpr int kFrameAngularVelocity = 0;  // relative to the u block
constexpr int kFrameVelocity = 3;
constexpr int kFrameNu = 6;

// Share of mass_kg given to each rotor body in kBodies (motor bell and
// propeller of a ~0.7 kg vehicle: ~13 g).
constexpr double kRotorMassFraction = 0.02;

// Throws unless J is a physically possible inertia, naming what it is.
void CheckInertia(const std::string& what, const ::Eigen::Matrix3d& J) {
  const ::Eigen::SelfAdjointEigenSolver<::Eigen::Matrix3d> eig(J);
  const ::Eigen::Vector3d m = eig.eigenvalues();
  if (!(m(0) > 0.0) || m(2) > m(0) + m(1) + 1e-12 * m(2)) {
    std::ostringstream out;
    out << "SimbodyQuadrotorModel: " << what << " has principal moments ("
        << m.transpose()
        << "), which must be > 0 and satisfy the triangle inequality";
    throw InputError(out.str());
  }
}

// Signed so that a reversed (negative) thrust means a reversed rotor and the
// rate stays continuous through zero.
double RotorRateForThrust(const QuadrotorParams& p, int i, double T) {
  return p.spin_directions(i) * (T < 0 ? -1.0 : 1.0) *
         std::sqrt(std::abs(T) / p.rotor_thrust_coefficient);
}

SimTK::Inertia ToInertia(const ::Eigen::Matrix3d& J) {
  return SimTK::Inertia(J(0, 0), J(1, 1), J(2, 2), J(0, 1), J(0, 2), J(1, 2));
}

}  // namespace

// Lives on the heap and never moves: the force element keeps a pointer to
// it, and Simbody handles refer into its system.
struct SimbodyQuadrotorModel::Impl {
  Impl(const QuadrotorParams& params, RotorModel rotor_model,
       double tracking_rate_per_s, bool force_elements);

  class Forces;

  QuadrotorParams params;
  bool rotor_bodies;
  double tracking_rate_per_s;
  // The operators path: the frame's mass and centre of mass (B), each
  // body's mass (for gravity), and the buffers the operators use.
  double frame_mass_kg = 0, rotor_mass_kg = 0;
  SimTK::Vec3 frame_com_in_B{0};
  SimTK::Vector_<SimTK::SpatialVec> body_forces;
  SimTK::Vector mobility_forces, udot, zero_udot, residual;
  SimTK::Vector_<SimTK::SpatialVec> A_GB;

  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter;
  SimTK::GeneralForceSubsystem forces;
  SimTK::MobilizedBody::Free frame;
  SimTK::MobilizedBody::Pin rotors[4];
  // The inputs live in the State as discrete variables that invalidate
  // Dynamics: a value in a member would let Simbody reuse forces cached
  // for an older input (docs/simbody.md).
  SimTK::Measure_<SimTK::Vec4>::Variable thrust_input;
  SimTK::Measure_<SimTK::Vec3>::Variable external_force_input;
  // The one scratch State; copying a State costs ~30 us.
  SimTK::State state;
};

// All rotor and external forces. Reads the inputs from the State only.
class SimbodyQuadrotorModel::Impl::Forces
    : public SimTK::Force::Custom::Implementation {
 public:
  explicit Forces(const Impl* impl) : impl_(impl) {}

  void calcForce(const SimTK::State& s,
                 SimTK::Vector_<SimTK::SpatialVec>& body_forces,
                 SimTK::Vector_<SimTK::Vec3>& /*particle_forces*/,
                 SimTK::Vector& mobility_forces) const override {
    const QuadrotorParams& p = impl_->params;
    const SimTK::MobilizedBody& frame = impl_->frame;
    const SimTK::Vec4& thrust_N = impl_->thrust_input.getValue(s);
    const SimTK::Vec3& external_N_W = impl_->external_force_input.getValue(s);
    const SimTK::Vec3 z_W = frame.getBodyRotation(s).z();

    double drag_torque_z = 0.0;
    for (int i = 0; i < 4; ++i) {
      const SimTK::Vec3 r_B(p.rotor_positions_m_B(0, i),
                            p.rotor_positions_m_B(1, i),
                            p.rotor_positions_m_B(2, i));
      frame.applyForceToBodyPoint(s, r_B, thrust_N[i] * z_W, body_forces);
      drag_torque_z -=
          p.spin_directions(i) * p.rotor_drag_torque_ratio_m * thrust_N[i];
    }
    frame.applyBodyTorque(s, drag_torque_z * z_W, body_forces);

    const SimTK::Vec3& v_W = frame.getBodyOriginVelocity(s);
    frame.applyBodyForce(
        s,
        SimTK::SpatialVec(SimTK::Vec3(0),
                          external_N_W - p.linear_drag_coefficient_Ns_per_m * v_W),
        body_forces);

    if (impl_->rotor_bodies) {
      // A joint mobility force acts between the frame and the rotor: the
      // frame receives the opposite torque without further work here.
      const double gain =
          p.rotor_spin_inertia_kgm2 * impl_->tracking_rate_per_s;
      for (int i = 0; i < 4; ++i) {
        const double omega_cmd = RotorRateForThrust(p, i, thrust_N[i]);
        const double omega = impl_->rotors[i].getOneU(s, 0);
        impl_->rotors[i].applyOneMobilityForce(s, 0, gain * (omega_cmd - omega),
                                               mobility_forces);
      }
    }
  }

  SimTK::Real calcPotentialEnergy(const SimTK::State&) const override {
    return 0.0;
  }

 private:
  const Impl* impl_;
};

SimbodyQuadrotorModel::Impl::Impl(const QuadrotorParams& p, RotorModel model,
                                  double rate, bool force_elements)
    : params(p),
      rotor_bodies(model == RotorModel::kBodies),
      tracking_rate_per_s(rate),
      matter(system),
      forces(system) {
  using namespace SimTK;

  const double J_r = p.rotor_spin_inertia_kgm2;
  // A thin disc: transverse moments half the axial one.
  const ::Eigen::Vector3d rotor_moments_B(0.5 * J_r, 0.5 * J_r, J_r);
  // Simbody rejects a massless body with inertia. Since each rotor's centre
  // of mass is fixed in B, how the mass is split between frame and rotors
  // does not change the dynamics; a fixed share keeps it simple.
  const double m_r = rotor_bodies ? kRotorMassFraction * p.mass_kg : 0.0;
  const double m_frame = p.mass_kg - 4.0 * m_r;
  // Inertias about the body origin (Simbody's convention), which is the
  // centre of mass of the whole vehicle: the frame gets what the rotors
  // (own inertia plus parallel-axis term) do not carry.
  ::Eigen::Matrix3d J_frame_B = p.inertia_kgm2;
  ::Eigen::Vector3d first_moment_B = ::Eigen::Vector3d::Zero();
  if (rotor_bodies) {
    for (int i = 0; i < 4; ++i) {
      const ::Eigen::Vector3d r = p.rotor_positions_m_B.col(i);
      J_frame_B -= rotor_moments_B.asDiagonal().toDenseMatrix() +
                   m_r * (r.squaredNorm() * ::Eigen::Matrix3d::Identity() -
                          r * r.transpose());
      first_moment_B += m_r * r;
    }
  }
  // Keeps the vehicle's centre of mass at the body origin even when the
  // rotors sit above or below it.
  const ::Eigen::Vector3d frame_com_B = -first_moment_B / m_frame;
  if (rotor_bodies) {
    const ::Eigen::Matrix3d J_frame_com =
        J_frame_B - m_frame * (frame_com_B.squaredNorm() *
                                   ::Eigen::Matrix3d::Identity() -
                               frame_com_B * frame_com_B.transpose());
    CheckInertia("the frame inertia without the rotors (inertia_kgm2 minus "
                 "the rotor bodies)",
                 J_frame_com);
  }

  const Body::Rigid frame_body(MassProperties(
      m_frame, Vec3(frame_com_B(0), frame_com_B(1), frame_com_B(2)),
      ToInertia(J_frame_B)));
  frame = MobilizedBody::Free(matter.Ground(), Transform(), frame_body,
                              Transform());
  if (rotor_bodies) {
    // Rotor body origin at its hub (its centre of mass), on the spin axis.
    const Body::Rigid rotor_body(MassProperties(
        m_r, Vec3(0),
        Inertia(rotor_moments_B(0), rotor_moments_B(1), rotor_moments_B(2))));
    for (int i = 0; i < 4; ++i) {
      const Vec3 r_B(p.rotor_positions_m_B(0, i), p.rotor_positions_m_B(1, i),
                     p.rotor_positions_m_B(2, i));
      // Pin axis is the common z of the joint frames: z_B.
      rotors[i] = MobilizedBody::Pin(frame, Transform(r_B), rotor_body,
                                     Transform());
    }
  }

  frame_mass_kg = m_frame;
  rotor_mass_kg = m_r;
  frame_com_in_B = Vec3(frame_com_B(0), frame_com_B(1), frame_com_B(2));
  if (force_elements) {
    Force::Gravity(forces, matter, UnitVec3(0, 0, -1), p.gravity_mps2);
    thrust_input = Measure_<Vec4>::Variable(forces, Stage::Dynamics, Vec4(0));
    external_force_input =
        Measure_<Vec3>::Variable(forces, Stage::Dynamics, Vec3(0));
    Force::Custom(forces, new Forces(this));
  }

  system.realizeTopology();
  state = system.getDefaultState();
  system.realizeModel(state);
}

SimbodyQuadrotorModel::SimbodyQuadrotorModel(const QuadrotorParams& params,
                                             RotorModel rotor_model,
                                             double tracking_rate_per_s,
                                             DerivativePath path)
    : params_(params), rotor_model_(rotor_model), path_(path) {
  params_.Validate();
  if (!std::isfinite(tracking_rate_per_s) || !(tracking_rate_per_s > 0.0)) {
    std::ostringstream out;
    out << "SimbodyQuadrotorModel: rotor_speed_tracking_rate_per_s ("
        << tracking_rate_per_s << ") must be finite and > 0";
    throw ParamError("rotor_speed_tracking_rate_per_s", out.str());
  }
  impl_ = std::make_unique<Impl>(params_, rotor_model, tracking_rate_per_s,
                                 path == DerivativePath::kRealizeAcceleration);

  const SimTK::State& s = impl_->state;
  num_q_ = s.getNQ();
  num_u_ = s.getNU();
  const int rotor_dofs = rotor_model == RotorModel::kBodies ? 4 : 0;
  // The raw-vector interface relies on this layout; fail loudly if a
  // Simbody version orders things differently.
  bool layout_ok = num_q_ == kFrameNq + rotor_dofs &&
                   num_u_ == kFrameNu + rotor_dofs && s.getNZ() == 0 &&
                   impl_->frame.getFirstQIndex(s) == 0 &&
                   impl_->frame.getFirstUIndex(s) == 0 &&
                   s.getY().hasContiguousData();
  for (int i = 0; i < rotor_dofs; ++i) {
    layout_ok = layout_ok && impl_->rotors[i].getFirstQIndex(s) == kFrameNq + i &&
                impl_->rotors[i].getFirstUIndex(s) == kFrameNu + i;
  }
  if (!layout_ok) {
    throw std::logic_error(
        "SimbodyQuadrotorModel: Simbody's state layout differs from the "
        "documented [q_WB p_W rotor angles; w_W v_W rotor rates]");
  }
}

SimbodyQuadrotorModel::~SimbodyQuadrotorModel() = default;
SimbodyQuadrotorModel::SimbodyQuadrotorModel(SimbodyQuadrotorModel&&) noexcept =
    default;
SimbodyQuadrotorModel& SimbodyQuadrotorModel::operator=(
    SimbodyQuadrotorModel&&) noexcept = default;

::Eigen::Vector4d SimbodyQuadrotorModel::RotorRatesForThrust(
    const ::Eigen::Vector4d& rotor_thrust_N) const {
  ::Eigen::Vector4d omega;
  for (int i = 0; i < 4; ++i) {
    omega(i) = RotorRateForThrust(params_, i, rotor_thrust_N(i));
  }
  return omega;
}

void SimbodyQuadrotorModel::SetInitialState(
    const ::Eigen::Vector3d& p_W, const ::Eigen::Vector3d& v_W,
    const ::Eigen::Matrix3d& R_WB, const ::Eigen::Vector3d& w_B,
    const ::Eigen::Vector4d& rotor_thrust_N, double* x) const {
  CheckRotationMatrix("SimbodyQuadrotorModel::SetInitialState", R_WB);
  ::Eigen::Quaterniond q(R_WB);
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  x[kFrameQuaternion + 0] = q.w();
  x[kFrameQuaternion + 1] = q.x();
  x[kFrameQuaternion + 2] = q.y();
  x[kFrameQuaternion + 3] = q.z();
  ::Eigen::Map<::Eigen::Vector3d>(x + kFramePosition) = p_W;
  double* u = x + num_q_;
  ::Eigen::Map<::Eigen::Vector3d>(u + kFrameAngularVelocity) = R_WB * w_B;
  ::Eigen::Map<::Eigen::Vector3d>(u + kFrameVelocity) = v_W;
  if (rotor_model_ == RotorModel::kBodies) {
    const ::Eigen::Vector4d omega = RotorRatesForThrust(rotor_thrust_N);
    for (int i = 0; i < 4; ++i) {
      x[kFrameNq + i] = 0.0;
      u[kFrameNu + i] = omega(i);
    }
  }
}

void SimbodyQuadrotorModel::CalcDerivatives(
    const double* x, const ::Eigen::Vector4d& rotor_thrust_N,
    const ::Eigen::Vector3d& external_force_N_W, double* xdot) {
  SimTK::State& s = impl_->state;
  const int n = num_states();
  std::memcpy(s.updY().updContiguousScalarData(), x, n * sizeof(double));
  if (path_ == DerivativePath::kOperators) {
    CalcDerivativesByOperators(rotor_thrust_N, external_force_N_W, xdot);
    return;
  }
  impl_->thrust_input.setValue(
      s, SimTK::Vec4(rotor_thrust_N(0), rotor_thrust_N(1), rotor_thrust_N(2),
                     rotor_thrust_N(3)));
  impl_->external_force_input.setValue(
      s, SimTK::Vec3(external_force_N_W(0), external_force_N_W(1),
                     external_force_N_W(2)));
  impl_->system.realize(s, SimTK::Stage::Acceleration);
  const SimTK::Vector& ydot = s.getYDot();
  std::memcpy(xdot, ydot.getContiguousScalarData(), n * sizeof(double));
}

void SimbodyQuadrotorModel::CalcDerivativesByOperators(
    const ::Eigen::Vector4d& thrust_N, const ::Eigen::Vector3d& external_force_N_W,
    double* xdot) {
  using namespace SimTK;
  Impl& m = *impl_;
  State& s = m.state;
  const QuadrotorParams& p = m.params;
  // Kinematics only (Stage::Velocity): the operators below need positions
  // and velocities; there are no force elements to run.
  m.system.realize(s, Stage::Velocity);
  // R_WB and v_W straight from the state vector (the same values Simbody
  // holds; asking the State for them costs cache lookups).
  const double* x = s.getY().getContiguousScalarData();
  const ::Eigen::Matrix3d R = ::Eigen::Quaterniond(x[kFrameQuaternion], x[kFrameQuaternion + 1],
                                                   x[kFrameQuaternion + 2], x[kFrameQuaternion + 3])
                                  .normalized()
                                  .toRotationMatrix();
  const Mat33 R_WB(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1),
                   R(2, 2));
  const Vec3 z_W = R_WB.col(2);
  const Vec3 g_W(0, 0, -p.gravity_mps2);

  m.body_forces.resize(m.matter.getNumBodies());
  m.body_forces.setToZero();
  m.mobility_forces.resize(num_u_);
  m.mobility_forces.setToZero();
  // Thrust at each rotor, drag reaction about z_B, gravity at the frame's
  // centre of mass, linear drag and the external force at the origin (the
  // vehicle's centre of mass): as the force elements of the other path.
  Vec3 torque_W(0), force_W(0);
  double drag_torque_z = 0.0;
  for (int i = 0; i < 4; ++i) {
    const Vec3 r_W = R_WB * Vec3(p.rotor_positions_m_B(0, i), p.rotor_positions_m_B(1, i),
                                 p.rotor_positions_m_B(2, i));
    const Vec3 f_W = thrust_N(i) * z_W;
    torque_W += r_W % f_W;
    force_W += f_W;
    drag_torque_z -= p.spin_directions(i) * p.rotor_drag_torque_ratio_m * thrust_N(i);
  }
  torque_W += drag_torque_z * z_W;
  const Vec3 weight_W = m.frame_mass_kg * g_W;
  torque_W += (R_WB * m.frame_com_in_B) % weight_W;
  force_W += weight_W;
  const Vec3 v_W(x[num_q_ + kFrameVelocity], x[num_q_ + kFrameVelocity + 1],
                 x[num_q_ + kFrameVelocity + 2]);
  force_W += Vec3(external_force_N_W(0), external_force_N_W(1), external_force_N_W(2)) -
             p.linear_drag_coefficient_Ns_per_m * v_W;
  m.body_forces[m.frame.getMobilizedBodyIndex()] = SpatialVec(torque_W, force_W);
  if (m.rotor_bodies) {
    const double gain = p.rotor_spin_inertia_kgm2 * m.tracking_rate_per_s;
    for (int i = 0; i < 4; ++i) {
      // Each rotor's weight at its hub (its origin and centre of mass).
      m.body_forces[m.rotors[i].getMobilizedBodyIndex()] =
          SpatialVec(Vec3(0), m.rotor_mass_kg * g_W);
      const double omega = x[num_q_ + kFrameNu + i];  // the layout the constructor checked
      m.mobility_forces[kFrameNu + i] =
          gain * (RotorRateForThrust(p, i, thrust_N(i)) - omega);
    }
  }
  // M udot = f_applied - f_inertial: inverse dynamics at udot = 0 gives
  // the residual f_inertial - f_applied, and M^-1 of its negative is udot.
  // Both operators need only Stage::Velocity, so Dynamics is never realized.
  m.zero_udot.resize(num_u_);
  m.zero_udot.setToZero();
  m.matter.calcResidualForceIgnoringConstraints(s, m.mobility_forces, m.body_forces,
                                                m.zero_udot, m.residual);
  const Vector& qdot = s.getQDot();
  std::memcpy(xdot, qdot.getContiguousScalarData(), num_q_ * sizeof(double));
  if (m.rotor_bodies) {
    m.residual.negateInPlace();
    m.matter.multiplyByMInv(s, m.residual, m.udot);
    for (int i = 0; i < num_u_; ++i) xdot[num_q_ + i] = m.udot[i];
    return;
  }
  // One body on a Free mobilizer, whose u are the body's angular velocity
  // and origin velocity in Ground (H = identity): M is the body's 6x6
  // spatial inertia matrix about its origin in Ground, which Simbody
  // keeps, and a Cholesky solve with it is several times cheaper than the
  // M^-1 operator (whose articulated-body inertias invert a 6x6 matrix
  // through LAPACK at every call). M is symmetric positive definite.
  const SpatialMat I_G = m.frame.calcBodySpatialInertiaMatrixInGround(s);
  ::Eigen::Matrix<double, 6, 6> M;
  ::Eigen::Matrix<double, 6, 1> f;
  for (int bi = 0; bi < 2; ++bi) {
    for (int i = 0; i < 3; ++i) {
      f[3 * bi + i] = -m.residual[3 * bi + i];
      for (int bj = 0; bj < 2; ++bj)
        for (int j = 0; j < 3; ++j) M(3 * bi + i, 3 * bj + j) = I_G(bi, bj)(i, j);
    }
  }
  const ::Eigen::LLT<::Eigen::Matrix<double, 6, 6>> llt(M);
  if (llt.info() != ::Eigen::Success)
    throw SimulationError("SimbodyQuadrotorModel: the body's spatial inertia is not positive definite");
  ::Eigen::Map<::Eigen::Matrix<double, 6, 1>>(xdot + num_q_) = llt.solve(f);
}

void SimbodyQuadrotorModel::ReadOutputs(const double* x, ::Eigen::Vector3d* p_W,
                                        ::Eigen::Vector3d* v_W,
                                        ::Eigen::Matrix3d* R_WB,
                                        ::Eigen::Vector3d* w_B) const {
  const ::Eigen::Matrix3d R =
      ::Eigen::Quaterniond(x[kFrameQuaternion + 0], x[kFrameQuaternion + 1],
                         x[kFrameQuaternion + 2], x[kFrameQuaternion + 3])
          .normalized()
          .toRotationMatrix();
  const double* u = x + num_q_;
  if (p_W != nullptr) *p_W = ::Eigen::Map<const ::Eigen::Vector3d>(x + kFramePosition);
  if (v_W != nullptr) *v_W = ::Eigen::Map<const ::Eigen::Vector3d>(u + kFrameVelocity);
  if (R_WB != nullptr) *R_WB = R;
  if (w_B != nullptr) {
    *w_B = R.transpose() *
           ::Eigen::Map<const ::Eigen::Vector3d>(u + kFrameAngularVelocity);
  }
}

::Eigen::Vector4d SimbodyQuadrotorModel::ReadRotorRates(const double* x) const {
  if (rotor_model_ != RotorModel::kBodies) return ::Eigen::Vector4d::Zero();
  return ::Eigen::Map<const ::Eigen::Vector4d>(x + num_q_ + kFrameNu);
}

}  // namespace roterr
