#include "core/radar/motion_model.hpp"

#include <ceres/jet.h>
#include <gtest/gtest.h>

namespace threedro::core {
namespace {

std::vector<YawRateSample> ConstantGyro(double w, Time_us t0, Time_us t1, Time_us step) {
  std::vector<YawRateSample> g;
  for (Time_us t = t0; t <= t1; t += step) g.push_back({t, w});
  return g;
}

std::vector<Time_us> AzimuthTimes(Time_us t0, int n, Time_us step) {
  std::vector<Time_us> t(n);
  for (int i = 0; i < n; ++i) t[i] = t0 + i * step;
  return t;
}

TEST(MotionModel, GyroMatchesClosedFormForConstantYawRate) {
  const double w = 0.8;  // rad/s, a sharp turn
  const Eigen::Vector2d v(12.0, -0.7);
  const Time_us t0 = 1'000'000'000;
  const auto gyro = ConstantGyro(w, t0 - 100'000, t0 + 400'000, 5'000);
  const auto times = AzimuthTimes(t0, 400, 625);
  // Origin in the middle of the scan: azimuths before it get negative times.
  const Time_us origin = times[199];
  const ScanMotion m = GyroScanMotion(gyro, origin, times);
  ASSERT_EQ(m.size(), times.size());
  for (size_t i = 0; i < times.size(); ++i) {
    const double dt = UsToS(times[i] - origin);
    double yaw;
    Eigen::Matrix2d A;
    ConstantYawRateMotion(w, dt, &yaw, &A);
    EXPECT_NEAR(m.yaw_rad[i], yaw, 1e-12);
    EXPECT_NEAR((m.A[i] * v - A * v).norm(), 0.0, 2e-6) << i;
  }
  EXPECT_NEAR(m.yaw_rad.front(), -w * 199 * 625e-6, 1e-12);
}

TEST(MotionModel, ClosedFormIsACircularArc) {
  // Constant speed 10 m/s forward, yaw rate 0.5 rad/s: radius 20 m, turning towards +y.
  const Pose2 T = ConstantYawRatePose(Eigen::Vector2d(10.0, 0.0), 0.5, 2.0 * M_PI);  // half a turn
  EXPECT_NEAR(T.r_m.x(), 0.0, 1e-12);
  EXPECT_NEAR(T.r_m.y(), 40.0, 1e-12);
  EXPECT_NEAR(T.yaw_rad, M_PI, 1e-12);
  // Near-zero rate: the series branch is continuous with the exact branch.
  const Pose2 a = ConstantYawRatePose(Eigen::Vector2d(10.0, 2.0), 1e-3, 0.25);
  const Pose2 b = ConstantYawRatePose(Eigen::Vector2d(10.0, 2.0), 1e-3 * (1 + 1e-9), 0.25);
  EXPECT_NEAR((a.r_m - b.r_m).norm(), 0.0, 1e-9);
  const Pose2 z = ConstantYawRatePose(Eigen::Vector2d(10.0, 2.0), 0.0, 0.25);
  EXPECT_NEAR((z.r_m - Eigen::Vector2d(2.5, 0.5)).norm(), 0.0, 1e-15);
}

TEST(MotionModel, ClosedFormJetDerivativeMatchesNumeric) {
  using J = ceres::Jet<double, 1>;
  for (double w : {0.0, 1e-5, 0.3, -1.2}) {
    J yaw;
    Eigen::Matrix<J, 2, 2> A;
    ConstantYawRateMotion(J(w, 0), 0.2, &yaw, &A);
    const double h = 1e-6;
    double y1, y2;
    Eigen::Matrix2d A1, A2;
    ConstantYawRateMotion(w + h, 0.2, &y1, &A1);
    ConstantYawRateMotion(w - h, 0.2, &y2, &A2);
    const Eigen::Matrix2d num = (A1 - A2) / (2 * h);
    for (int r = 0; r < 2; ++r)
      for (int c = 0; c < 2; ++c) EXPECT_NEAR(A(r, c).v[0], num(r, c), 1e-7) << w;
  }
}

TEST(MotionModel, YawIntegrationIsExactForLinearRate) {
  // Rate ramps linearly: w(t) = 0.2 + 0.4 t; integral 0.2 t + 0.2 t^2, exact under trapezoid.
  std::vector<YawRateSample> g;
  for (int k = 0; k <= 100; ++k) g.push_back({k * 5000, 0.2 + 0.4 * k * 5e-3});
  const auto yaw = IntegrateYaw(g, 0, {0, 2500, 123456, 500000});
  for (size_t i = 0; i < yaw.size(); ++i) {
    const double t = UsToS(std::vector<Time_us>{0, 2500, 123456, 500000}[i]);
    EXPECT_NEAR(yaw[i], 0.2 * t + 0.2 * t * t, 1e-12);
  }
  EXPECT_THROW(IntegrateYaw({}, 0, {1}), std::invalid_argument);
}

TEST(MotionModel, RadarYawRateUsesRadarZ) {
  // DMU with z up, radar with z down (rotation of pi about x): a left turn (+z_dmu) is a negative
  // yaw rate about the radar's down axis.
  Eigen::Matrix3d C_radar_dmu = Eigen::Vector3d(1, -1, -1).asDiagonal();
  ImuSample s;
  s.t_us = 5;
  s.gyro_radps = Eigen::Vector3d(0.01, 0.02, 0.3);
  const auto r = RadarYawRates({s}, C_radar_dmu, 0.001);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_NEAR(r[0].yaw_rate_radps, -0.301, 1e-15);
}

TEST(MotionModel, RelativePoseComposes) {
  const auto gyro = ConstantGyro(0.3, 0, 2'000'000, 5000);
  const Eigen::Vector2d v(8.0, 0.5);
  const Pose2 a = GyroRelativePose(gyro, v, 100'000, 350'000);
  const Pose2 b = GyroRelativePose(gyro, v, 350'000, 600'000);
  const Pose2 ab = GyroRelativePose(gyro, v, 100'000, 600'000);
  const Pose2 c = a * b;
  EXPECT_NEAR(c.yaw_rad, ab.yaw_rad, 1e-12);
  EXPECT_NEAR((c.r_m - ab.r_m).norm(), 0.0, 1e-6);
  const Pose2 closed = ConstantYawRatePose(v, 0.3, 0.5);
  EXPECT_NEAR((closed.r_m - ab.r_m).norm(), 0.0, 1e-6);
  const Pose2 id = c * c.Inverse();
  EXPECT_NEAR(id.r_m.norm() + std::abs(id.yaw_rad), 0.0, 1e-12);
}

}  // namespace
}  // namespace threedro::core
