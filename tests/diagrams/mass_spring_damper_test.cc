#include "roterr/diagrams/mass_spring_damper.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "roterr/framework/simulator.h"

namespace roterr {
namespace {

TEST(MassSpringDamperTest, MatchesAnalyticSolution) {
  for (double damping : {0.4, 4.0, 10.0}) {  // under, critically, over damped
    MassSpringDamperParams p;
    p.damping_Ns_per_m = damping;
    MassSpringDamper msd = BuildMassSpringDamper(p);
    SimulatorOptions opt;
    opt.step_s = 1e-3;
    Simulator sim(*msd.diagram, nullptr, opt);
    sim.AdvanceTo(10.0);
    const LogData& log = msd.logger->log(sim.context());
    ASSERT_EQ(log.num_samples(), 1001);
    double worst = 0;
    for (int i = 0; i < log.num_samples(); ++i)
      worst = std::max(worst, std::abs(log.at(i, 0) - p.ExactPosition(log.times[i])));
    EXPECT_LT(worst, 1e-8) << "damping " << damping;
  }
}

TEST(MassSpringDamperTest, DormandPrinceMatchesAnalyticSolution) {
  MassSpringDamperParams p;
  MassSpringDamper msd = BuildMassSpringDamper(p);
  SimulatorOptions opt;
  opt.integrator = IntegratorType::kDormandPrince;
  opt.rtol = 1e-11;
  opt.atol = 1e-12;
  opt.step_s = 0.1;
  Simulator sim(*msd.diagram, nullptr, opt);
  sim.AdvanceTo(10.0);
  const LogData& log = msd.logger->log(sim.context());
  double worst = 0;
  for (int i = 0; i < log.num_samples(); ++i)
    worst = std::max(worst, std::abs(log.at(i, 0) - p.ExactPosition(log.times[i])));
  EXPECT_LT(worst, 1e-8);
}

TEST(MassSpringDamperTest, BadParametersAreRejected) {
  MassSpringDamperParams p;
  p.mass_kg = 0;
  try {
    BuildMassSpringDamper(p);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "MassSpringDamperParams: mass_kg (0) must be finite and > 0");
  }
}

}  // namespace
}  // namespace roterr
