// The paper's cascade linearized at hover: every axis's poles against the
// roots of the characteristic polynomial derived by hand from the gains.
//
// At hover (yaw psi0, attitude error small) the loop decouples. With the
// position gains kp, kv (1/s^2, 1/s) and the attitude gains kR, kw, and a
// metric whose error is c * dtheta for a small rotation dtheta about an
// axis (c = 1 for every metric's roll and pitch; yaw: see below):
//   altitude:  z'' = -kp_z z - kv_z z'            -> s^2 + kv_z s + kp_z
//   yaw:       psi'' = -c kR_z psi - kw_z psi'    -> s^2 + kw_z s + c kR_z
//   x (and y): x'' = g theta, theta_des = -(kp x + kv x') / g,
//              theta'' = -kR (theta - theta_des) - kw theta'
//              -> s^4 + kw s^3 + kR s^2 + kR kv s + kR kp
// Metric F weighs the full rotation by a_yaw (eq. 19), so its yaw error is
// a_yaw * dtheta_z: c = a_yaw there. Every other metric has c = 1.
#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "roterr/diagrams/diagram_spec.h"
#include "roterr/diagrams/operating_point.h"
#include "roterr/diagrams/paper_diagrams.h"
#include "roterr/framework/linearize.h"

namespace roterr {
namespace {

using Complex = std::complex<double>;

// The roots of s^n + c[0] s^(n-1) + ... + c[n-1] (companion matrix).
std::vector<Complex> Roots(const std::vector<double>& c) {
  const int n = static_cast<int>(c.size());
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
  for (int j = 0; j < n; ++j) M(0, j) = -c[j];
  for (int i = 1; i < n; ++i) M(i, i - 1) = 1;
  const Eigen::VectorXcd e = Eigen::EigenSolver<Eigen::MatrixXd>(M).eigenvalues();
  return std::vector<Complex>(e.data(), e.data() + n);
}

// Each expected root matched to a distinct pole; returns the largest
// relative distance.
double MatchAll(std::vector<Complex> expected, std::vector<Complex> poles) {
  double worst = 0;
  for (const Complex& r : expected) {
    auto best = std::min_element(poles.begin(), poles.end(), [&](Complex a, Complex b) {
      return std::abs(a - r) < std::abs(b - r);
    });
    if (best == poles.end()) return INFINITY;
    worst = std::max(worst, std::abs(*best - r) / std::abs(r));
    poles.erase(best);
  }
  return poles.empty() ? worst : INFINITY;
}

std::vector<Complex> HoverPoles(const DiagramSpec& spec, HoldsMode holds) {
  BuiltDiagram built = BuildDiagram(spec);
  auto ctx = built.diagram->CreateDefaultContext();
  SetHoverAtGoal(*built.diagram, ctx.get(), 0.0);
  LinearizeOptions o;
  o.holds = holds;
  o.simulator = spec.simulation.options();
  const LinearModel lin = Linearize(*built.diagram, *ctx, {}, {}, o);
  std::vector<Complex> s;
  for (const Pole& p : Poles(lin)) {
    if (!p.overwritten) s.push_back(p.s);
  }
  return s;
}

std::vector<Complex> Expected(double yaw_scale) {
  std::vector<Complex> all;
  for (const auto& poly : std::vector<std::vector<double>>{
           {4, 6}, {10, 30 * yaw_scale}, {16, 120, 480, 840}, {16, 120, 480, 840}}) {
    const auto r = Roots(poly);
    all.insert(all.end(), r.begin(), r.end());
  }
  return all;
}

class HoverPolesTest : public ::testing::TestWithParam<MetricId> {};

TEST_P(HoverPolesTest, EachAxisHasItsHandDerivedPolynomial) {
  const MetricId id = GetParam();
  // Metric F's default a_yaw, the file's value (exp. 1 sets 0.5).
  const double yaw_scale = id == MetricId::kF ? 0.5 : 1.0;
  const DiagramSpec spec =
      LoadBuiltInPaperDiagram("exp1_direction_change", id, PlantType::kRigidBody);
  // The holds as wires: the continuous loop the 1 kHz controller samples.
  const std::vector<Complex> poles = HoverPoles(spec, HoldsMode::kPassthrough);
  ASSERT_EQ(poles.size(), 12u);  // 12 rigid-body states, no controller state
  EXPECT_LT(MatchAll(Expected(yaw_scale), poles), 1e-6) << MetricLetter(id);
}

INSTANTIATE_TEST_SUITE_P(AllMetrics, HoverPolesTest,
                         ::testing::ValuesIn(std::vector<MetricId>(kAllMetricIds.begin(),
                                                                   kAllMetricIds.end())),
                         [](const auto& info) { return std::string(MetricLetter(info.param)); });

// The Simbody plant gives the same hover model as the rigid body, and the
// sampled loop at 1 kHz comes within 1 % of the continuous one.
TEST(HoverPolesTest, SimbodyAndTheSampledLoopAgree) {
  const DiagramSpec simbody =
      LoadBuiltInPaperDiagram("exp1_direction_change", MetricId::kA, PlantType::kSimbody);
  EXPECT_LT(MatchAll(Expected(1.0), HoverPoles(simbody, HoldsMode::kPassthrough)), 1e-6);
  const std::vector<Complex> sampled = HoverPoles(simbody, HoldsMode::kSampled);
  ASSERT_EQ(sampled.size(), 12u);  // + 4 hold states, overwritten at each sample
  EXPECT_LT(MatchAll(Expected(1.0), sampled), 0.01);
}

}  // namespace
}  // namespace roterr
