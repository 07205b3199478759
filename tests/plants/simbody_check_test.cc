#include "roterr/plants/simbody_check.h"

#include <gtest/gtest.h>

namespace roterr {
namespace {

// A free body under gravity only: Simbody links, realizes without the
// NDEBUG layout crash, and computes a = (0, 0, -g).
TEST(SimbodyCheckTest, FreeBodyFallsAlongMinusZ) {
  const SimbodyCheckResult r = RunSimbodyCheck(9.81);
  EXPECT_EQ(r.num_q, 7);
  EXPECT_EQ(r.num_u, 6);
  EXPECT_NEAR(r.acceleration_W.x(), 0.0, 1e-12);
  EXPECT_NEAR(r.acceleration_W.y(), 0.0, 1e-12);
  EXPECT_NEAR(r.acceleration_W.z(), -9.81, 1e-12);
}

}  // namespace
}  // namespace roterr
