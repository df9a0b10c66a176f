// The integrator on the real Boreas ground truth: integrating the ground truth's own body
// velocities and angular velocities must reproduce the ground-truth poses. This checks the
// integrator and the frame / sign convention of the angular-velocity columns of radar_poses.csv
// (sensor frame, as pyboreas documents) at once: a wrong frame or sign drifts by tens of percent.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "core/eval/kitti_metrics.hpp"
#include "core/io/csv_io.hpp"
#include "core/lie.hpp"
#include "solvers/pose_integrator.hpp"
#include "tests/test_support.hpp"

namespace threedro {
namespace {

const char* kPoses = "boreas-2021-09-02-11-42/applanix/radar_poses.csv";

struct Drift {
  double kitti_t_percent = 0.0;
  double kitti_r_deg_per_100m = 0.0;
  double end_percent = 0.0;  // final position error / path length
};

// Body-frame angular velocity that carries row k's orientation exactly into row k+1's:
// Log(C_enu_k^T C_enu_k+1) / dt, the right increment of C_enu_sensor (sensor frame).
std::vector<Eigen::Vector3d> FiniteDifferenceRates(const std::vector<core::GroundTruthPose>& gt) {
  std::vector<Eigen::Vector3d> w(gt.size() - 1);
  for (size_t k = 0; k + 1 < gt.size(); ++k) {
    const Eigen::Matrix3d C_k = gt[k].T_enu_sensor().topLeftCorner<3, 3>();
    const Eigen::Matrix3d C_k1 = gt[k + 1].T_enu_sensor().topLeftCorner<3, 3>();
    w[k] = core::LogSO3(C_k.transpose() * C_k1) / core::UsToS(gt[k + 1].t_us - gt[k].t_us);
  }
  return w;
}

enum class Rates {
  kColumns,
  kNegatedColumns,
  kFiniteDifference,
  kFiniteDifferenceYawColumn,
  kFiniteDifferenceNegatedYawColumn
};

Drift Evaluate(const std::vector<core::GroundTruthPose>& gt,
               const std::vector<core::Matrix4d>& T_pred_k_0) {
  std::vector<core::Matrix4d> T_gt;
  for (const auto& row : gt)
    T_gt.push_back(core::GroundTruthToT_k_i(row, core::OdometryMode::kSE3));
  const auto stats =
      core::GetStats(core::CalcSequenceErrors(T_gt, T_pred_k_0, core::OdometryMode::kSE3));
  const std::vector<double> dist = core::TrajectoryDistances(T_gt);
  const core::Matrix4d T_0_end_gt = T_gt.front() * core::InverseSE3(T_gt.back());
  const core::Matrix4d T_0_end_pred = core::InverseSE3(T_pred_k_0.back());
  Drift d;
  d.kitti_t_percent = stats.t_err_percent;
  d.kitti_r_deg_per_100m = stats.r_err_deg_per_m * 100.0;
  d.end_percent = 100.0 *
                  (T_0_end_gt.topRightCorner<3, 1>() - T_0_end_pred.topRightCorner<3, 1>()).norm() /
                  dist.back();
  return d;
}

// The floor set by the data itself: exact ground-truth orientation and the trapezoidal integral
// of the ENU velocity column at 4 Hz (no body frame involved).
Drift EnuTrapezoidFloor(const std::vector<core::GroundTruthPose>& gt) {
  const core::Matrix4d T_enu_0 = gt.front().T_enu_sensor();
  std::vector<core::Matrix4d> T_pred;
  Eigen::Vector3d p_enu = gt.front().p_enu_m;
  for (size_t k = 0; k < gt.size(); ++k) {
    if (k > 0) {
      p_enu +=
          0.5 * (gt[k - 1].v_enu_mps + gt[k].v_enu_mps) * core::UsToS(gt[k].t_us - gt[k - 1].t_us);
    }
    core::Matrix4d T_enu_k = gt[k].T_enu_sensor();
    T_enu_k.topRightCorner<3, 1>() = p_enu;
    T_pred.push_back(core::InverseSE3(core::InverseSE3(T_enu_0) * T_enu_k));
  }
  return Evaluate(gt, T_pred);
}

// Integrates the ground truth's body velocities with angular velocities from `rates` and
// evaluates the result against the ground truth in SE(3). The columns are sampled at the rows
// (4 Hz, interpolated linearly in between); finite-difference rates are held constant between
// rows (two samples 1 us inside each interval), which carries the orientation over exactly.
Drift IntegrateGroundTruth(const std::vector<core::GroundTruthPose>& gt, Rates rates) {
  std::vector<core::VelocityRecord> records;
  for (const auto& row : gt) {
    core::VelocityRecord r;
    r.scan_us = row.t_us;  // azimuth times unset: each velocity holds between the midpoints
    r.v_mps = row.v_sensor_mps();
    records.push_back(r);
  }
  std::vector<core::ImuSample> gyro;
  const auto add = [&gyro](core::Time_us t_us, const Eigen::Vector3d& w) {
    core::ImuSample s;
    s.t_us = t_us;
    s.gyro_radps = w;
    gyro.push_back(s);
  };
  if (rates == Rates::kColumns || rates == Rates::kNegatedColumns) {
    const double sign = rates == Rates::kColumns ? 1.0 : -1.0;
    for (const auto& row : gt) add(row.t_us, sign * row.w_sensor_radps);
  } else {
    const auto fd = FiniteDifferenceRates(gt);
    for (size_t k = 0; k + 1 < gt.size(); ++k) {
      Eigen::Vector3d w0 = fd[k], w1 = fd[k];
      if (rates != Rates::kFiniteDifference) {
        const double sign = rates == Rates::kFiniteDifferenceYawColumn ? 1.0 : -1.0;
        w0.z() = sign * gt[k].w_sensor_radps.z();
        w1.z() = sign * gt[k + 1].w_sensor_radps.z();
      }
      add(gt[k].t_us + 1, w0);
      add(gt[k + 1].t_us - 1, w1);
    }
  }
  const auto res = solvers::IntegrateVelocities(records, gyro);
  std::vector<core::Matrix4d> T_pred;
  for (const auto& pose : res.poses) T_pred.push_back(pose.T_k_0);
  return Evaluate(gt, T_pred);
}

std::ostream& operator<<(std::ostream& os, const Drift& d) {
  return os << "KITTI " << d.kitti_t_percent << " % / " << d.kitti_r_deg_per_100m
            << " deg/100 m, end point " << d.end_percent << " % of the path";
}

TEST(RealTrajectory, GroundTruthVelocitiesIntegrateToGroundTruthPoses) {
  const auto path = testing::SharedData(kPoses);
  THREEDRO_REQUIRE_SHARED(path);
  const auto gt = core::ReadPosesCsv(path.string());
  ASSERT_GT(gt.size(), 4000u);
  const Drift columns = IntegrateGroundTruth(gt, Rates::kColumns);
  const Drift negated = IntegrateGroundTruth(gt, Rates::kNegatedColumns);
  const Drift fd = IntegrateGroundTruth(gt, Rates::kFiniteDifference);
  const Drift fd_yaw = IntegrateGroundTruth(gt, Rates::kFiniteDifferenceYawColumn);
  const Drift fd_neg_yaw = IntegrateGroundTruth(gt, Rates::kFiniteDifferenceNegatedYawColumn);
  const Drift floor = EnuTrapezoidFloor(gt);
  std::cout << "[ real trajectory ] floor (GT orientation, ENU velocity trapezoid): " << floor
            << "\n[ real trajectory ] finite-difference rates: " << fd
            << "\n[ real trajectory ] same, yaw rate from the wz column: " << fd_yaw
            << "\n[ real trajectory ] same, yaw rate from the negated wz column: " << fd_neg_yaw
            << "\n[ real trajectory ] columns (wx, wy, wz) at 4 Hz: " << columns
            << "\n[ real trajectory ] columns negated: " << negated << "\n";
  // Integrator and body-velocity convention: with the exact orientation the integrator must
  // stay within the floor the 4 Hz velocity samples set (+25 %).
  EXPECT_LT(fd.kitti_t_percent, 1.25 * floor.kitti_t_percent);
  EXPECT_LT(fd.kitti_r_deg_per_100m, 0.01);
  // The wz column is the sensor-frame yaw rate with this sign: still close to the floor.
  EXPECT_LT(fd_yaw.kitti_t_percent, 2.5 * floor.kitti_t_percent);
  EXPECT_GT(fd_neg_yaw.kitti_t_percent, 20.0 * fd_yaw.kitti_t_percent);
  // All three columns at 4 Hz: roll and pitch rates are aliased suspension motion at this rate,
  // so this drifts more; negating them is far worse still.
  EXPECT_LT(columns.kitti_t_percent, 8.0);
  EXPECT_GT(negated.kitti_t_percent, 5.0 * columns.kitti_t_percent);
}

}  // namespace
}  // namespace threedro
