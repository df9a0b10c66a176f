#include "core/radar/doppler.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace threedro::core {
namespace {

TEST(DopplerConstants, BoreasRtBeta) {
  const DopplerConstants c;
  // 0.944 * (76.04 GHz + 446.5 MHz) / (893 MHz * 1600 Hz) = 0.05053 s.
  EXPECT_NEAR(c.beta_s(), 0.050534, 1e-6);
}

// The range rate formula against the time derivative of |q - p(t)| for a sensor moving with v.
TEST(StaticRangeRate, MatchesDerivativeOfTheDistance) {
  const Eigen::Vector2d v(7.0, -2.0);
  for (double a = -3.0; a < 3.2; a += 0.7) {
    const Eigen::Vector2d q = 25.0 * Eigen::Vector2d(std::cos(a), std::sin(a));
    const double h = 1e-6;
    const double numeric = ((q - v * h).norm() - (q + v * h).norm()) / (2 * h);
    EXPECT_NEAR(StaticRangeRate_mps(v.x(), v.y(), std::cos(a), std::sin(a)), numeric, 1e-6);
  }
}

TEST(DopplerRangeShift, DrivingTowardsATargetAhead) {
  const double beta = DopplerConstants().beta_s();
  // Forward at 10 m/s, target straight ahead (azimuth 0): the range shrinks, rdot = -10 m/s.
  EXPECT_DOUBLE_EQ(StaticRangeRate_mps(10.0, 0.0, 1.0, 0.0), -10.0);
  // The up-chirp sees it closer (r - 10 beta), the down-chirp farther (r + 10 beta).
  EXPECT_NEAR(DopplerRangeShift_m(10.0, 0.0, 1.0, 0.0, kUpChirpSign, beta), -10.0 * beta, 1e-12);
  EXPECT_NEAR(DopplerRangeShift_m(10.0, 0.0, 1.0, 0.0, kDownChirpSign, beta), 10.0 * beta, 1e-12);
  // Correction undoes the shift.
  const double r_true = 30.0;
  const double r_up = r_true + DopplerRangeShift_m(10.0, 0.0, 1.0, 0.0, kUpChirpSign, beta);
  EXPECT_NEAR(DopplerCorrectedRange_m(r_up, 10.0, 0.0, 1.0, 0.0, kUpChirpSign, beta), r_true,
              1e-12);
  // Lateral motion to the right (+y) seen at azimuth +90 deg behaves the same way.
  EXPECT_NEAR(DopplerRangeShift_m(0.0, 3.0, 0.0, 1.0, kUpChirpSign, beta), -3.0 * beta, 1e-12);
  // A target behind recedes.
  EXPECT_NEAR(DopplerRangeShift_m(10.0, 0.0, -1.0, 0.0, kUpChirpSign, beta), 10.0 * beta, 1e-12);
}

TEST(DopplerShiftGradient, IsTheLinearMapOfTheShift) {
  const double beta = 0.05;
  for (int sign : {1, -1}) {
    const double a = 0.8;
    const Eigen::Vector2d g = DopplerShiftGradient_m_per_mps(a, sign, beta);
    const Eigen::Vector2d v(4.0, 1.5);
    EXPECT_NEAR(g.dot(v), DopplerRangeShift_m(v.x(), v.y(), std::cos(a), std::sin(a), sign, beta),
                1e-12);
  }
}

}  // namespace
}  // namespace threedro::core
