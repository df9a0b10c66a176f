// The trajectory's velocity, acceleration and angular velocity are the derivatives of its poses.
#include "core/sim/trajectory.hpp"

#include <gtest/gtest.h>

#include "core/io/csv_io.hpp"
#include "core/lie.hpp"
#include "core/sim/route.hpp"
#include "core/sim/sensor_rig.hpp"
#include "test_support.hpp"

namespace threedro::core::sim {
namespace {

Trajectory RouteTrajectory(const std::string& name) {
  const VehicleSamples vs = IntegrateRoute(MakeRoute(name), 1000000000, 0.05);
  SensorRig rig;
  rig.radar_tilt_rad = 0.34 * M_PI / 180;
  std::vector<Matrix4d> T(vs.T_enu_vehicle.size());
  for (size_t i = 0; i < T.size(); ++i) T[i] = vs.T_enu_vehicle[i] * rig.T_vehicle_radar();
  return Trajectory::FromSamples(vs.t_us, T, 0.1);
}

// Checks derivatives by central differences at many times in [t0, t1] (seconds since origin).
void CheckDerivatives(const Trajectory& tr, double t0, double t1, double scale) {
  const double h = 1e-4;
  int checked = 0;
  for (double t = t0; t < t1; t += 0.731) {
    const TrajectoryState s = tr.AtSeconds(t);
    const TrajectoryState a = tr.AtSeconds(t - h), b = tr.AtSeconds(t + h);
    const Eigen::Vector3d v_num = (b.p_enu_m - a.p_enu_m) / (2 * h);
    EXPECT_LT((v_num - s.v_enu_mps).norm(), 1e-6 * scale) << "t=" << t;
    const Eigen::Vector3d a_num = (b.v_enu_mps - a.v_enu_mps) / (2 * h);
    EXPECT_LT((a_num - s.a_enu_mps2).norm(), 1e-5 * scale) << "t=" << t;
    // Body angular velocity: C(t)^T dC/dt = hat(w), so Log(C(t-h)^T C(t+h)) / 2h -> w.
    const Eigen::Vector3d w_num = LogSO3(a.C_enu_radar.transpose() * b.C_enu_radar) / (2 * h);
    EXPECT_LT((w_num - s.w_radar_radps).norm(), 1e-7 * scale) << "t=" << t;
    const Eigen::Vector3d dw_num = (b.w_radar_radps - a.w_radar_radps) / (2 * h);
    EXPECT_LT((dw_num - s.dw_radar_radps2).norm(), 1e-5 * scale) << "t=" << t;
    ++checked;
  }
  EXPECT_GT(checked, 20);
}

TEST(Trajectory, DerivativesOfRouteMatchNumericDifferences) {
  const Trajectory tr = RouteTrajectory("loop");
  CheckDerivatives(tr, 1.0, 120.0, 1.0);
}

TEST(Trajectory, RouteHasStopsReversingAndTurns) {
  const Trajectory tr = RouteTrajectory("loop");
  double min_forward = 1e9, max_speed = 0, max_yaw_rate = 0;
  int stopped_samples = 0;
  for (double t = 1.0; t < UsToS(tr.end_us() - tr.origin_us()) - 1.0; t += 0.1) {
    const TrajectoryState s = tr.AtSeconds(t);
    const Eigen::Vector3d v_radar = s.C_enu_radar.transpose() * s.v_enu_mps;
    min_forward = std::min(min_forward, v_radar.x());
    max_speed = std::max(max_speed, s.v_enu_mps.norm());
    max_yaw_rate = std::max(max_yaw_rate, std::abs(s.w_radar_radps.z()));
    if (s.v_enu_mps.norm() < 1e-3) ++stopped_samples;
  }
  EXPECT_LT(min_forward, -2.0);  // reversing
  EXPECT_GT(max_speed, 14.0);
  EXPECT_GT(max_yaw_rate, 0.3);    // turns
  EXPECT_GT(stopped_samples, 50);  // several seconds of standstill
}

TEST(Trajectory, TiltGivesPositiveDownwardVelocityWhenDrivingForward) {
  const Trajectory tr = RouteTrajectory("straight");
  const TrajectoryState s = tr.AtSeconds(50.0);
  const Eigen::Vector3d v = s.C_enu_radar.transpose() * s.v_enu_mps;
  EXPECT_NEAR(v.z() / v.head<2>().norm(), std::tan(0.34 * M_PI / 180), 1e-6);
}

TEST(Trajectory, RealTrajectoryDerivativesAndFidelity) {
  const auto path = testing::SharedData("boreas-2021-09-02-11-42/applanix/radar_poses.csv");
  THREEDRO_REQUIRE_SHARED(path);
  const std::vector<GroundTruthPose> gt = ReadPosesCsv(path.string());
  std::vector<Time_us> t;
  std::vector<Matrix4d> T;
  for (size_t i = 0; i < 800; ++i) {
    t.push_back(gt[i].t_us);
    T.push_back(gt[i].T_enu_sensor());
  }
  const Trajectory tr = Trajectory::FromSamples(t, T, 0.25);
  const double t0 = UsToS(t[4] - tr.origin_us()), t1 = UsToS(t[790] - tr.origin_us());
  CheckDerivatives(tr, t0, t1, 10.0);
  // The spline stays close to the real poses and its velocity close to the recorded one.
  for (size_t i = 10; i < 790; i += 13) {
    const TrajectoryState s = tr.At(gt[i].t_us);
    EXPECT_LT((s.p_enu_m - gt[i].p_enu_m).norm(), 0.05) << i;
    EXPECT_LT(RotationAngle(s.C_enu_radar.transpose() * T[i].topLeftCorner<3, 3>()), 2e-3) << i;
    EXPECT_LT((s.v_enu_mps - gt[i].v_enu_mps).norm(), 0.3) << i;
  }
}

TEST(Trajectory, GroundTruthRowRoundTripsThroughYpr) {
  const Trajectory tr = RouteTrajectory("loop");
  const Time_us t = tr.origin_us() + 40000000;
  const GroundTruthPose g = GroundTruthAt(tr, t);
  const TrajectoryState s = tr.At(t);
  EXPECT_LT((g.T_enu_sensor() - s.T_enu_radar()).norm(), 1e-12);
  EXPECT_NEAR(g.roll_rad, M_PI, 0.1);  // radar z points down
}

TEST(Trajectory, RejectsBadSamples) {
  EXPECT_THROW(Trajectory::FromSamples({1, 1}, {Matrix4d::Identity(), Matrix4d::Identity()}, 0.1),
               std::invalid_argument);
  EXPECT_THROW(Trajectory::FromSamples({1}, {Matrix4d::Identity()}, 0.1), std::invalid_argument);
}

}  // namespace
}  // namespace threedro::core::sim
