#include "core/eval/velocity_metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "core/error.hpp"
#include "tests/eval/eval_test_util.hpp"

namespace threedro::core {
namespace {

TEST(VelocityMetrics, GroundTruthBodyVelocityIsInTheSensorFrame) {
  // The test trajectory drives along the sensor's x axis: body velocity (speed, 0, 0).
  const auto gt = testing::MakeGroundTruth(20, 12.0);
  Eigen::Vector3d v;
  bool interp = true;
  ASSERT_TRUE(GroundTruthBodyVelocityAt(gt, gt[5].t_us, {}, &v, &interp));
  EXPECT_FALSE(interp);
  EXPECT_LT((v - Eigen::Vector3d(12.0, 0, 0)).norm(), 1e-12);
}

TEST(VelocityMetrics, InterpolatesBetweenRowsAndRefusesOutsideTheRange) {
  std::vector<GroundTruthPose> gt(2);
  gt[0].t_us = 1000;
  gt[1].t_us = 2000;
  gt[0].roll_rad = gt[1].roll_rad = M_PI;  // z down: ENU up = sensor -z, ENU north = sensor -y
  gt[0].v_enu_mps = {10, 0, 0};
  gt[1].v_enu_mps = {14, 0, 2};
  Eigen::Vector3d v;
  bool interp = false;
  ASSERT_TRUE(GroundTruthBodyVelocityAt(gt, 1250, {}, &v, &interp));
  EXPECT_TRUE(interp);
  EXPECT_LT((v - Eigen::Vector3d(11.0, 0.0, -0.5)).norm(), 1e-12);
  VelocityMetricsOptions no_interp;
  no_interp.interpolate = false;
  EXPECT_FALSE(GroundTruthBodyVelocityAt(gt, 1250, no_interp, &v));
  EXPECT_FALSE(GroundTruthBodyVelocityAt(gt, 999, {}, &v));
  EXPECT_FALSE(GroundTruthBodyVelocityAt(gt, 2001, {}, &v));
  VelocityMetricsOptions tol;
  tol.exact_tolerance_us = 3;
  ASSERT_TRUE(GroundTruthBodyVelocityAt(gt, 2002, tol, &v, &interp));
  EXPECT_FALSE(interp);
  EXPECT_LT((v - Eigen::Vector3d(14.0, 0.0, -2.0)).norm(), 1e-12);
}

TEST(VelocityMetrics, RmseAndMeanPerAxis) {
  const auto gt = testing::MakeGroundTruth(10, 8.0);
  std::vector<VelocityRecord> est;
  for (size_t k = 0; k < gt.size(); ++k) {
    VelocityRecord r;
    // A zero-length azimuth span: the mid-scan time is the row's own time, so only the
    // statistics are under test here.
    r.scan_us = r.first_azimuth_us = r.last_azimuth_us = gt[k].t_us;
    // x error alternates +0.3 / -0.1 (mean 0.1, rms sqrt(0.05)); z error constant 0.05.
    r.v_mps = gt[k].v_sensor_mps() + Eigen::Vector3d(k % 2 ? -0.1 : 0.3, 0.0, 0.05);
    est.push_back(r);
  }
  VelocityRecord outside;
  outside.scan_us = outside.first_azimuth_us = outside.last_azimuth_us = gt.back().t_us + 1000000;
  est.push_back(outside);
  const VelocityErrorStats s = EvaluateVelocity(est, gt);
  EXPECT_EQ(s.num_used, 10);
  EXPECT_EQ(s.num_interpolated, 0);
  EXPECT_EQ(s.dropped.count, 1);
  EXPECT_EQ(s.dropped.first_us, outside.scan_us);
  EXPECT_EQ(s.dropped.after, 1);
  EXPECT_NEAR(s.mean_mps.x(), 0.1, 1e-12);
  EXPECT_NEAR(s.rmse_mps.x(), std::sqrt(0.05), 1e-12);
  EXPECT_NEAR(s.mean_mps.y(), 0.0, 1e-12);
  EXPECT_NEAR(s.mean_mps.z(), 0.05, 1e-12);
  EXPECT_NEAR(s.rmse_mps.z(), 0.05, 1e-12);
  EXPECT_THROW(EvaluateVelocity({outside}, gt), DataError);
  // The largest planar error is the +0.3 of an even record (which one is up to rounding).
  EXPECT_NEAR(s.max_planar_mps, 0.3, 1e-12);
  EXPECT_EQ((s.max_planar_at_us - gt[0].t_us) % 500000, 0);
}

// Rows at 4 Hz of a radar (z down) driving along its x axis with heading changing at
// yaw_rate_radps and speed v0 + a t: body velocity (v0 + a t, 0, 0) at every time.
std::vector<GroundTruthPose> Accelerating(int n, double v0_mps, double a_mps2,
                                          double yaw_rate_radps) {
  std::vector<GroundTruthPose> rows;
  const Time_us t0_us = 1600000000000000;
  for (int k = 0; k < n; ++k) {
    GroundTruthPose p;
    const double t_s = 0.25 * k;
    p.t_us = t0_us + static_cast<Time_us>(k) * 250000;
    p.roll_rad = M_PI;
    p.heading_rad = 0.3 + yaw_rate_radps * t_s;
    const Eigen::Matrix3d C = YprToC_enu_sensor(p.heading_rad, 0.0, p.roll_rad);
    p.v_enu_mps = (v0_mps + a_mps2 * t_s) * (C * Eigen::Vector3d::UnitX());
    rows.push_back(p);
  }
  return rows;
}

// Scans that start at the rows' times and last span_us, with the mean of a linear velocity over
// the scan, i.e. its value at mid-scan: what a perfect constant-velocity fit of the scan returns.
std::vector<VelocityRecord> PerfectScanMeans(const std::vector<GroundTruthPose>& gt, double v0_mps,
                                             double a_mps2, Time_us span_us) {
  std::vector<VelocityRecord> log;
  for (const auto& g : gt) {
    VelocityRecord r;
    r.scan_us = r.first_azimuth_us = g.t_us;
    r.last_azimuth_us = g.t_us + span_us;
    const double t_mid_s = 1e-6 * static_cast<double>(g.t_us - gt.front().t_us + span_us / 2);
    r.v_mps = Eigen::Vector3d(v0_mps + a_mps2 * t_mid_s, 0.0, 0.0);
    log.push_back(r);
  }
  return log;
}

TEST(VelocityMetrics, AcceleratingScanIsJudgedAtMidScanNotAtItsFileTime) {
  const double a = 2.0;               // m/s^2
  const Time_us span_us = 399 * 625;  // 400 azimuths at 1600 Hz: 0.249 s
  const auto gt = Accelerating(40, 1.0, a, 0.0);
  const auto log = PerfectScanMeans(gt, 1.0, a, span_us);

  VelocityMetricsOptions file_time;
  file_time.at = VelocityJudgeTime::kScanTime;
  const VelocityErrorStats at_file = EvaluateVelocity(log, gt, file_time);
  EXPECT_EQ(at_file.num_used, 40);
  EXPECT_EQ(at_file.num_interpolated, 0);  // every scan time is a row
  // The file-time comparison is off by a * T / 2 (0.249 m/s) on every scan, all along x (to the
  // microsecond that rounds the middle of an odd span).
  const double half_span_s = 0.5e-6 * span_us;
  EXPECT_NEAR(at_file.mean_mps.x(), a * half_span_s, 1e-5);
  EXPECT_NEAR(at_file.rmse_mps.x(), a * half_span_s, 1e-5);
  EXPECT_NEAR(at_file.max_planar_mps, a * half_span_s, 1e-5);
  EXPECT_LT(std::abs(at_file.mean_mps.y()) + std::abs(at_file.mean_mps.z()), 1e-9);

  const VelocityErrorStats at_mid = EvaluateVelocity(log, gt);  // the default
  // The last scan's middle lies past the final row: dropped, and said so.
  EXPECT_EQ(at_mid.num_used, 39);
  EXPECT_EQ(at_mid.num_interpolated, 39);
  EXPECT_EQ(at_mid.dropped.after, 1);
  EXPECT_EQ(at_mid.dropped.first_us, gt.back().t_us + span_us / 2);
  EXPECT_LT(at_mid.rmse_mps.norm(), 1e-9);
  EXPECT_LT(at_mid.max_planar_mps, 1e-9);
}

TEST(VelocityMetrics, MidScanGroundTruthInATurnIsTheBodyVelocity) {
  // 12 m/s in a 0.5 rad/s turn: the ENU velocity rotates 7 deg between rows, the body velocity is
  // constant. A blend of ENU velocities would shorten it by 1 - cos(3.6 deg) at the middle
  // (2.4 cm/s); the body-frame blend is exact.
  const auto gt = Accelerating(20, 12.0, 0.0, 0.5);
  const auto log = PerfectScanMeans(gt, 12.0, 0.0, 250000);
  const VelocityErrorStats s = EvaluateVelocity(log, gt);
  EXPECT_EQ(s.num_used, 19);
  EXPECT_EQ(s.num_interpolated, 19);
  EXPECT_LT(s.rmse_mps.norm(), 1e-9);
}

TEST(VelocityMetrics, MidScanTimeNeedsAPlausibleAzimuthSpan) {
  VelocityRecord r;
  r.scan_us = 1600000000000000;
  r.first_azimuth_us = r.scan_us;
  r.last_azimuth_us = r.scan_us + 249375;
  EXPECT_EQ(VelocityJudgeTimeOf(r, VelocityJudgeTime::kMidScan), r.scan_us + 124687);
  EXPECT_EQ(VelocityJudgeTimeOf(r, VelocityJudgeTime::kScanTime), r.scan_us);
  // A scan stamped at its middle azimuth (the Boreas-RT documentation's convention).
  r.first_azimuth_us = r.scan_us - 124000;
  r.last_azimuth_us = r.scan_us + 124000;
  EXPECT_EQ(VelocityJudgeTimeOf(r, VelocityJudgeTime::kMidScan), r.scan_us);
  // Unset (zero) or reversed spans cannot give a mid-scan time; the scan time still works.
  VelocityRecord unset;
  unset.scan_us = r.scan_us;
  EXPECT_THROW(VelocityJudgeTimeOf(unset, VelocityJudgeTime::kMidScan), DataError);
  EXPECT_EQ(VelocityJudgeTimeOf(unset, VelocityJudgeTime::kScanTime), r.scan_us);
  VelocityRecord reversed = r;
  std::swap(reversed.first_azimuth_us, reversed.last_azimuth_us);
  EXPECT_THROW(VelocityJudgeTimeOf(reversed, VelocityJudgeTime::kMidScan), DataError);
  std::string msg;
  try {
    EvaluateVelocity({unset}, testing::MakeGroundTruth(4));
  } catch (const DataError& e) {
    msg = e.what();
  }
  EXPECT_NE(msg.find(std::to_string(r.scan_us)), std::string::npos) << msg;
}

// A bridged row (a skipped scan's, interpolated from its neighbours) is not an estimate: it is
// counted, not judged, however far off it is.
TEST(VelocityMetrics, BridgedRecordsAreCountedNotJudged) {
  const auto gt = testing::MakeGroundTruth(10, 8.0);
  std::vector<VelocityRecord> est;
  for (size_t k = 0; k < gt.size(); ++k) {
    VelocityRecord r;
    r.scan_us = r.first_azimuth_us = r.last_azimuth_us = gt[k].t_us;
    r.v_mps = gt[k].v_sensor_mps();
    if (k == 4) {
      r.v_mps.x() += 5.0;
      r.bridged = true;
    }
    est.push_back(r);
  }
  const VelocityErrorStats s = EvaluateVelocity(est, gt);
  EXPECT_EQ(s.num_used, 9);
  EXPECT_EQ(s.num_bridged, 1);
  EXPECT_LT(s.rmse_mps.norm(), 1e-12);
  est[4].bridged = false;
  EXPECT_GT(EvaluateVelocity(est, gt).rmse_mps.x(), 1.0) << "the same row judged";
}

TEST(VelocityMetrics, JudgingTimeNames) {
  for (auto at : {VelocityJudgeTime::kMidScan, VelocityJudgeTime::kScanTime}) {
    EXPECT_EQ(ParseVelocityJudgeTime(VelocityJudgeTimeName(at)), at);
  }
  EXPECT_THROW(ParseVelocityJudgeTime("middle"), ConfigError);
}

}  // namespace
}  // namespace threedro::core
