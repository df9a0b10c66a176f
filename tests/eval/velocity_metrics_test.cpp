#include "core/eval/velocity_metrics.hpp"

#include <gtest/gtest.h>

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
    r.scan_us = gt[k].t_us;
    // x error alternates +0.3 / -0.1 (mean 0.1, rms sqrt(0.05)); z error constant 0.05.
    r.v_mps = gt[k].v_sensor_mps() + Eigen::Vector3d(k % 2 ? -0.1 : 0.3, 0.0, 0.05);
    est.push_back(r);
  }
  VelocityRecord outside;
  outside.scan_us = gt.back().t_us + 1000000;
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
}

}  // namespace
}  // namespace threedro::core
