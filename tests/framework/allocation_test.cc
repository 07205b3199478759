// Counts heap allocations inside Simulator::AdvanceTo by replacing the
// global operator new. Stepping must not allocate; the only allocations
// allowed are the logger's one-time reservation at the start of a call.
#include <atomic>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "roterr/diagrams/mass_spring_damper.h"
#include "roterr/framework/diagram_builder.h"
#include "roterr/framework/primitives/gain.h"
#include "roterr/framework/primitives/integrator.h"
#include "roterr/framework/primitives/zero_order_hold.h"
#include "roterr/framework/simulator.h"

namespace {
std::atomic<long> g_allocations{0};
int* volatile g_sink = nullptr;  // keeps the compiler from eliding new
}

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace roterr {
namespace {

long AllocationsDuring(Simulator& sim, double t) {
  const long before = g_allocations.load();
  sim.AdvanceTo(t);
  return g_allocations.load() - before;
}

TEST(AllocationTest, CountingWorks) {
  const long before = g_allocations.load();
  g_sink = new int(3);
  delete g_sink;
  EXPECT_EQ(g_allocations.load() - before, 1);
}

TEST(AllocationTest, SampledLoopStepsWithoutAllocating) {
  for (IntegratorType type : {IntegratorType::kRk4, IntegratorType::kDormandPrince}) {
    DiagramBuilder b;
    b.AddSystem("x", std::make_unique<Integrator>(1, Eigen::VectorXd::Ones(1)));
    b.AddSystem("zoh", std::make_unique<ZeroOrderHold>(1, 0.001));
    b.AddSystem("k", std::make_unique<Gain>(1, -3.0));
    b.Connect("x.y", "zoh.u");
    b.Connect("zoh.y", "k.u");
    b.Connect("k.y", "x.u");
    auto d = b.Build();
    SimulatorOptions opt;
    opt.integrator = type;
    Simulator sim(*d, nullptr, opt);
    sim.AdvanceTo(0.01);  // the run has started
    EXPECT_EQ(AllocationsDuring(sim, 5.0), 0);
    EXPECT_GT(sim.num_steps(), 4000);
  }
}

TEST(AllocationTest, LoggerAllocatesOnlyItsReservation) {
  MassSpringDamperParams p;
  p.log_period_s = 0.001;
  MassSpringDamper msd = BuildMassSpringDamper(p);
  Simulator sim(*msd.diagram);
  sim.AdvanceTo(0.01);
  // 5,000 and 10,000 samples: the same small number of allocations (the
  // reservation of the time and value buffers), not one per sample.
  const long a = AllocationsDuring(sim, 5.0);
  const long b = AllocationsDuring(sim, 15.0);
  EXPECT_LE(a, 2);
  EXPECT_LE(b, 2);
  EXPECT_EQ(msd.logger->log(sim.context()).num_samples(), 15001);
}

}  // namespace
}  // namespace roterr
