// 3DRO against the simulator (no radar rendering): on the built-in `loop` route with the default
// 0.34 deg radar tilt, (1) kappa calibrated from the simulated ground truth recovers
// sin(a) cos(a) within 10 %, and (2) integrating the true radar-frame velocities with the
// simulated DMU gyro, rotated through the simulated calibration, reproduces the ground truth:
// the simulator's gyro frame and calibration agree with the integrator's conventions.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "core/eval/kitti_metrics.hpp"
#include "core/lie.hpp"
#include "core/sim/imu_model.hpp"
#include "core/sim/simulator.hpp"
#include "solvers/kappa_calibration.hpp"
#include "solvers/pose_integrator.hpp"

namespace threedro {
namespace {

TEST(SimulatedRoute, KappaRecoveryAndGyroIntegration) {
  core::sim::SimulatorConfig config;
  config.route = "loop";
  config.duration_s = 120.0;
  config.tilt_deg = 0.34;
  config.rig.radar_tilt_rad = 0.34 * M_PI / 180.0;
  const core::sim::Simulation sim = core::sim::BuildSimulation(config);
  const double a = sim.config.rig.radar_tilt_rad;
  ASSERT_NEAR(a, 0.34 * M_PI / 180.0, 1e-12);
  ASSERT_GT(sim.scan_times_us.size(), 300u);

  std::vector<core::VelocityRecord> records;
  std::vector<core::GroundTruthPose> gt;
  for (const core::Time_us t : sim.scan_times_us) {
    core::VelocityRecord r;
    r.scan_us = t;
    r.first_azimuth_us = t;
    r.last_azimuth_us = t + 249'375;
    // The scan's constant velocity: the true body velocity at mid-scan.
    const auto mid = sim.trajectory.At(t + 124'688);
    r.v_mps = mid.C_enu_radar.transpose() * mid.v_enu_mps;
    records.push_back(r);
    gt.push_back(core::sim::GroundTruthAt(sim.trajectory, t));
  }

  // (1) kappa from the ground truth with ideal planar velocities.
  std::vector<core::VelocityRecord> planar = records;
  for (auto& r : planar) r.v_mps.z() = 0.0;
  const auto set = solvers::BuildKappaSamples(planar, gt);
  const auto fit = solvers::FitKappa(set.samples, {});
  const double expected = std::sin(a) * std::cos(a);
  std::cout << "[ simulated loop ] kappa " << fit.kappa << " (sin a cos a = " << expected
            << ") over " << fit.num_used << " scans\n";
  EXPECT_NEAR(fit.kappa, expected, 0.1 * expected);

  // (2) SE(3) integration with the simulated DMU gyro.
  const core::Matrix4d T_radar_dmu = sim.config.rig.T_radar_dmu();
  const std::vector<core::ImuSample> imu = core::sim::SimulateImu(
      sim.trajectory, T_radar_dmu, sim.imu_begin_us, sim.imu_end_us, config.imu, 3);
  solvers::PoseIntegratorConfig pc;
  pc.vz.model = "measured";
  const auto run = [&](const Eigen::Matrix3d& C_radar_imu) {
    const auto res = solvers::IntegratePoses(records, imu, C_radar_imu, pc);
    std::vector<core::Matrix4d> T_gt, T_pred;
    for (size_t k = 0; k < gt.size(); ++k) {
      T_gt.push_back(core::GroundTruthToT_k_i(gt[k], core::OdometryMode::kSE3));
      T_pred.push_back(res.poses[k].T_k_0);
    }
    return core::GetStats(core::CalcSequenceErrors(T_gt, T_pred, core::OdometryMode::kSE3));
  };
  const auto good = run(T_radar_dmu.topLeftCorner<3, 3>());
  const auto wrong = run(T_radar_dmu.topLeftCorner<3, 3>().transpose());
  std::cout << "[ simulated loop ] true velocities + simulated gyro: KITTI " << good.t_err_percent
            << " % / " << good.r_err_deg_per_m * 100
            << " deg/100 m; C_radar_dmu transposed: " << wrong.t_err_percent << " %\n";
  EXPECT_LT(good.t_err_percent, 0.2);
  EXPECT_LT(good.r_err_deg_per_m * 100.0, 0.05);
  EXPECT_GT(wrong.t_err_percent, 5.0 * good.t_err_percent);
}

}  // namespace
}  // namespace threedro
