// Bridged rows for skipped scans: one row per radar frame, interpolated from the neighbours.
#include "solvers/bridged_scans.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "core/lie.hpp"

namespace threedro::solvers {
namespace {

constexpr core::Time_us kT0 = 1733239501859565;
constexpr core::Time_us kPeriod = 250000;

core::VelocityRecord Record(int k, double vx) {
  core::VelocityRecord r;
  r.scan_us = kT0 + k * kPeriod;
  r.first_azimuth_us = r.scan_us + 10;
  r.last_azimuth_us = r.scan_us + 249000;
  r.v_mps = {vx, 0.1 * vx, 0.0};
  return r;
}

TEST(BridgeVelocityRecords, InsertsInterpolatedFlaggedRowsInOrder) {
  // Scans 0..5, with 2 and 3 unreadable, and 6 (the last) too.
  const std::vector<core::VelocityRecord> good = {Record(0, 1.0), Record(1, 2.0), Record(4, 5.0),
                                                  Record(5, 6.0)};
  const std::vector<core::Time_us> skipped = {kT0 + 3 * kPeriod, kT0 + 6 * kPeriod,
                                              kT0 + 2 * kPeriod};
  const auto all = BridgeVelocityRecords(good, skipped);
  ASSERT_EQ(all.size(), 7u);
  for (size_t k = 0; k < all.size(); ++k) {
    EXPECT_EQ(all[k].scan_us, kT0 + static_cast<core::Time_us>(k) * kPeriod) << k;
    EXPECT_EQ(all[k].bridged, k == 2 || k == 3 || k == 6) << k;
    if (k > 0) {
      EXPECT_GE(all[k].first_azimuth_us, all[k - 1].last_azimuth_us) << "spans overlap at " << k;
    }
    EXPECT_LE(all[k].first_azimuth_us, all[k].last_azimuth_us) << k;
  }
  // Linear in time between scans 1 (2 m/s) and 4 (5 m/s); held after the last estimate.
  EXPECT_NEAR(all[2].v_mps.x(), 3.0, 1e-12);
  EXPECT_NEAR(all[3].v_mps.x(), 4.0, 1e-12);
  EXPECT_NEAR(all[3].v_mps.y(), 0.4, 1e-12);
  EXPECT_EQ(all[6].v_mps, good.back().v_mps);
  // The span is the neighbour's, moved to the bridged scan's time.
  EXPECT_EQ(all[2].first_azimuth_us - all[2].scan_us, 10);
  EXPECT_EQ(all[2].last_azimuth_us - all[2].scan_us, 249000);
  // Estimated rows are copied unchanged.
  EXPECT_EQ(all[4].v_mps, good[2].v_mps);
  EXPECT_FALSE(all[4].bridged);
}

TEST(BridgeVelocityRecords, RejectsATimeThatHasARowAndNoRows) {
  const std::vector<core::VelocityRecord> good = {Record(0, 1.0), Record(1, 2.0)};
  EXPECT_THROW(BridgeVelocityRecords(good, {kT0 + kPeriod}), std::invalid_argument);
  EXPECT_THROW(BridgeVelocityRecords({}, {kT0}), std::invalid_argument);
  EXPECT_EQ(BridgeVelocityRecords(good, {}).size(), 2u);
}

// A steady turn: constant body velocity and yaw rate, so constant-twist interpolation (and
// extrapolation) recovers the true poses exactly.
core::StampedPose TurnPose(double t_s) {
  const double v_mps = 10.0, w_radps = 0.3;
  const double yaw = w_radps * t_s;
  const double x = v_mps / w_radps * std::sin(yaw);
  const double y = v_mps / w_radps * (1.0 - std::cos(yaw));
  return {kT0 + static_cast<core::Time_us>(std::llround(t_s * 1e6)),
          core::InverseSE3(core::SE2ToSE3(x, y, yaw))};
}

TEST(BridgeStampedPoses, ConstantTwistIsRecoveredInsideAndAtTheEnds) {
  std::vector<core::StampedPose> good;
  for (int k : {1, 2, 4, 5}) good.push_back(TurnPose(0.25 * k));
  const auto all = BridgeStampedPoses(good, {kT0, kT0 + 3 * kPeriod, kT0 + 6 * kPeriod});
  ASSERT_EQ(all.size(), 7u);
  for (int k = 0; k < 7; ++k) {
    const core::StampedPose truth = TurnPose(0.25 * k);
    EXPECT_EQ(all[k].t_us, truth.t_us);
    EXPECT_LT((all[k].T_k_0 - truth.T_k_0).cwiseAbs().maxCoeff(), 1e-9) << "scan " << k;
    EXPECT_NEAR(all[k].T_k_0(2, 3), 0.0, 1e-15) << "planar stays planar";
  }
  // Estimated poses are copied bit for bit.
  EXPECT_EQ(all[1].T_k_0, good[0].T_k_0);
  // One pose only: repeated.
  const auto one = BridgeStampedPoses({good[0]}, {kT0 + 9 * kPeriod});
  ASSERT_EQ(one.size(), 2u);
  EXPECT_EQ(one[1].T_k_0, good[0].T_k_0);
  EXPECT_THROW(BridgeStampedPoses(good, {good[2].t_us}), std::invalid_argument);
}

}  // namespace
}  // namespace threedro::solvers
