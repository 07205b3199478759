#pragma once

#include <complex>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "roterr/framework/context.h"
#include "roterr/framework/simulator.h"
#include "roterr/framework/system.h"

namespace roterr {

/// What Linearize does with the zero-order holds (and other discrete
/// state) of a sampled-data system.
enum class HoldsMode {
  /// The discrete closed loop at the hold period T: the map from the state
  /// just after one sample to the state just after the next, x[k+1] =
  /// A x[k] + B u[k], with the inputs held over the period. Its eigenvalues
  /// are z; s = ln(z) / T compares them with a continuous loop.
  kSampled,
  /// Every ZeroOrderHold taken as a wire (its output is its input), so a
  /// loop closed through holds is linearized as the continuous loop it
  /// approximates: dx/dt = A x + B u. Other discrete state is refused.
  kPassthrough,
};

struct LinearizeOptions {
  HoldsMode holds = HoldsMode::kSampled;
  /// false: the operating point must be an equilibrium (every state
  /// derivative, or for the sampled loop every change over a period divided
  /// by T, within equilibrium_tolerance), else InputError names the largest.
  /// true: a first-order Taylor model about any point, dx/dt = f0 + A dx +
  /// B du (x[k+1] = x0 + f0 T + ... for the sampled loop), as along a
  /// trajectory; f0 is returned.
  bool taylor = false;
  double equilibrium_tolerance = 1e-6;
  /// The central difference's step for a variable of size |v| is
  /// relative_step * max(1, |v|); the error estimate compares it with the
  /// step twice as large.
  double relative_step = 1e-6;
  /// The sampled loop's integration within a period (the run's integrator
  /// and step; step_s is cut to T / 10 when larger).
  SimulatorOptions simulator;
};

/// A linear model about an operating point, with named rows and columns.
/// Continuous (period_s == 0):  d(dx)/dt = f0 + A dx + B du,  y = y0 + C dx + D du.
/// Discrete (period_s > 0):     dx[k+1] = f0 T + A dx[k] + B du[k], y as above,
/// where dx is the state minus the operating state, in the coordinates
/// `state_names` lists: each entry of a leaf's continuous and discrete state
/// ("plant.p_W.x"), except that a unit quaternion the leaf declared
/// (LeafSystem::DeclareQuaternionState) becomes the three components of a
/// rotation vector about the operating attitude in the body frame
/// ("plant.q_WB.dtheta_x", ... : q = q0 * Exp(dtheta)). Inputs and outputs
/// are the components of the ports asked for ("port.x"); a rotation port is
/// three rotation-vector components about its operating value, likewise in
/// its own (body) frame: R = R0 Exp(dtheta).
struct LinearModel {
  Eigen::MatrixXd A, B, C, D;
  /// The state's derivative at the operating point (continuous; for the
  /// discrete map (x[k+1] - x[k]) / T), in the state coordinates.
  Eigen::VectorXd f0;
  Eigen::VectorXd y0;
  double period_s = 0.0;
  double time_s = 0.0;
  std::vector<std::string> state_names, input_names, output_names;
  /// The central differences' error estimate: the largest difference
  /// between the Jacobians at one step and at twice the step, over all
  /// entries of A, B, C and D (their truncation error is about a third of
  /// it; rounding adds ~1e-10 relative).
  double error_estimate = 0.0;

  bool is_discrete() const { return period_s > 0; }
  int num_states() const { return static_cast<int>(A.rows()); }
};

/// Linearizes `system` about `context` (its time, state, parameters and
/// input values) with respect to the given input ports (of `system` itself:
/// a diagram's exported inputs, each fixed or defaulted in the context) and
/// output ports (any below `system`). Throws InputError naming the port,
/// the state or the block for a bad request, and for an operating point
/// that is not an equilibrium unless options.taylor. The sampled loop's
/// operating point is the context after the events due at its time have
/// fired (as Simulator::Initialize fires them): the holds have just
/// sampled, so a context at rest is an equilibrium of the map.
LinearModel Linearize(const System& system, const Context& context,
                      const std::vector<const InputPort*>& inputs = {},
                      const std::vector<const OutputPort*>& outputs = {},
                      const LinearizeOptions& options = {});

/// One eigenvalue of a linear model, with what a control engineer reads
/// off it. For a discrete model, `z` is the eigenvalue and `s` = ln(z) / T
/// (a |z| below 1e-8, a hold's value overwritten at each sample, has
/// s = -inf and `overwritten`: it is exactly 0 but for the central
/// differences' noise, and any real mode that fast, s < -18.4 / T, is over
/// within a sample); for a continuous one s is the eigenvalue.
struct Pole {
  std::complex<double> s;
  std::complex<double> z;  // discrete only (else = s)
  /// For s = -zeta wn +- j wn sqrt(1 - zeta^2): wn = |s|, zeta = -Re(s) / |s|
  /// (a real pole: wn = |s|, zeta = +-1; s = 0: wn = 0, zeta = 1).
  double natural_frequency_radps = 0.0;
  double damping_ratio = 0.0;
  bool overwritten = false;
};
/// The eigenvalues of model.A as poles, sorted by real part of s (slowest,
/// i.e. largest, first), then imaginary part.
std::vector<Pole> Poles(const LinearModel& model);

/// A state-feedback design u = -K x for dx/dt = A x + B u minimizing the
/// integral of x'Qx + u'Ru: K = R^-1 B' S with S the stabilizing solution of
/// the continuous algebraic Riccati equation, computed from the stable
/// invariant subspace of the Hamiltonian matrix (its matrix sign function,
/// by Newton's iteration: Eigen has no ordered Schur form).
/// Throws InputError for mismatched sizes, an R that is not positive
/// definite, or a pair (A, B) without a stabilizing solution.
struct LqrResult {
  Eigen::MatrixXd K, S;
};
LqrResult Lqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
              const Eigen::MatrixXd& R);
/// The same for x[k+1] = A x[k] + B u[k] and the sum of x'Qx + u'Ru:
/// K = (R + B'SB)^-1 B'SA, S from the discrete Riccati equation, iterated
/// by the structure-preserving doubling algorithm to convergence.
LqrResult DiscreteLqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                      const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R);

}  // namespace roterr
