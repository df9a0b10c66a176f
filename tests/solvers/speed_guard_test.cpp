#include "solvers/speed_guard.hpp"

#include <gtest/gtest.h>

namespace threedro {
namespace {

TEST(SpeedGuard, NothingIsImplausibleBeforeTheFirstScan) {
  const solvers::SpeedGuard g(10.0);
  EXPECT_FALSE(g.Implausible(40.0, 0.25));
}

TEST(SpeedGuard, BoundIsAccelerationTimesDuration) {
  solvers::SpeedGuard g(10.0);
  g.Accept(5.0);
  EXPECT_FALSE(g.Implausible(7.4, 0.25));
  EXPECT_TRUE(g.Implausible(7.6, 0.25));
  EXPECT_TRUE(g.Implausible(2.4, 0.25));  // decelerating counts too
  EXPECT_FALSE(g.Implausible(7.6, 0.5));
}

// A degraded scan's final speed is the next reference (the DRO reference does the same): after a
// flagged jump 0 -> 12 m/s that is accepted, steady 12 m/s is plausible again.
TEST(SpeedGuard, TheAcceptedDegradedSpeedBecomesTheReference) {
  solvers::SpeedGuard g(10.0);
  g.Accept(0.0);
  ASSERT_TRUE(g.Implausible(12.0, 0.25));
  g.Accept(12.0);
  EXPECT_FALSE(g.Implausible(12.1, 0.25));
  EXPECT_TRUE(g.Implausible(0.0, 0.25));
}

}  // namespace
}  // namespace threedro
