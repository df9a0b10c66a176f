// Proof of the ground-truth conventions on the real Boreas trajectory
// (boreas-2021-09-02-11-42/applanix/radar_poses.csv): the yaw-pitch-roll matrix of core/lie.hpp,
// the radar's z-down axis, the ENU velocity and the sign of the sensor-frame angular velocity.
// The measured numbers are printed and recorded in docs/conventions.md.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <iostream>

#include "core/io/csv_io.hpp"
#include "core/lie.hpp"
#include "test_support.hpp"

namespace threedro::core {
namespace {

const std::vector<GroundTruthPose>& RealPoses() {
  static const std::vector<GroundTruthPose> poses = [] {
    const auto path =
        threedro::testing::SharedData("boreas-2021-09-02-11-42/applanix/radar_poses.csv");
    return std::filesystem::exists(path) ? ReadPosesCsv(path.string())
                                         : std::vector<GroundTruthPose>{};
  }();
  return poses;
}

#define REQUIRE_REAL_POSES()                                                              \
  THREEDRO_REQUIRE_SHARED(                                                                \
      threedro::testing::SharedData("boreas-2021-09-02-11-42/applanix/radar_poses.csv")); \
  const auto& P = RealPoses();                                                            \
  ASSERT_EQ(P.size(), 4134u)

constexpr double kDrivingSpeed_mps = 5.0;

// Driving forward, the body-frame velocity C_enu_sensor^T v_enu must point along radar +x.
TEST(GroundTruthConvention, BodyVelocityIsAlongRadarX) {
  REQUIRE_REAL_POSES();
  double sum_x = 0, sum_abs_y = 0, sum_abs_z = 0, min_x = 1;
  int n = 0;
  for (const auto& p : P) {
    const double speed = p.v_enu_mps.norm();
    if (speed < kDrivingSpeed_mps) continue;
    const Eigen::Vector3d v = p.v_sensor_mps() / speed;
    sum_x += v.x();
    sum_abs_y += std::abs(v.y());
    sum_abs_z += std::abs(v.z());
    min_x = std::min(min_x, v.x());
    ++n;
  }
  ASSERT_GT(n, 2000);
  std::cout << "rows > 5 m/s: " << n << ", mean vx/|v| " << sum_x / n << ", min " << min_x
            << ", mean |vy|/|v| " << sum_abs_y / n << ", mean |vz|/|v| " << sum_abs_z / n << "\n";
  EXPECT_GT(sum_x / n, 0.99);  // measured 0.9996
  EXPECT_GT(min_x, 0.98);      // measured 0.990: never sideways, never backwards
  EXPECT_LT(sum_abs_y / n, 0.02);
  EXPECT_LT(sum_abs_z / n, 0.04);
}

// The radar frame is z-down: roll near pi puts C_enu_sensor * e_z close to ENU -up.
TEST(GroundTruthConvention, RadarZAxisPointsDown) {
  REQUIRE_REAL_POSES();
  double max_up = -1;
  for (const auto& p : P) {
    const Eigen::Matrix3d C = YprToC_enu_sensor(p.heading_rad, p.pitch_rad, p.roll_rad);
    max_up = std::max(max_up, C.col(2).z());
    EXPECT_LT(std::abs(std::remainder(p.roll_rad - M_PI, 2 * M_PI)), 0.1);  // roll ~ pi
  }
  std::cout << "largest ENU-up component of the radar z axis: " << max_up << "\n";
  EXPECT_LT(max_up, -0.99);  // measured -0.9954
}

// Heading is the ENU yaw of the radar x axis (counter-clockwise from East, seen from above).
TEST(GroundTruthConvention, HeadingIsTheVelocityAzimuth) {
  REQUIRE_REAL_POSES();
  double sum = 0, worst_axis = 0;
  int n = 0;
  for (const auto& p : P) {
    if (p.v_enu_mps.head<2>().norm() < kDrivingSpeed_mps) continue;
    const Eigen::Matrix3d C = YprToC_enu_sensor(p.heading_rad, p.pitch_rad, p.roll_rad);
    const double azimuth_x = std::atan2(C(1, 0), C(0, 0));
    // Equal up to a second-order pitch x roll coupling.
    worst_axis =
        std::max(worst_axis, std::abs(std::remainder(azimuth_x - p.heading_rad, 2 * M_PI)));
    sum += std::remainder(std::atan2(p.v_enu_mps.y(), p.v_enu_mps.x()) - p.heading_rad, 2 * M_PI);
    ++n;
  }
  std::cout << "mean(velocity azimuth - heading): " << sum / n
            << " rad; max |azimuth of radar x - heading| " << worst_axis << " rad\n";
  EXPECT_LT(worst_axis, 5e-3);         // measured 0.0033 rad
  EXPECT_LT(std::abs(sum / n), 0.01);  // measured 0.0007 rad
}

// Central differences of the positions reproduce the ENU velocity columns.
TEST(GroundTruthConvention, PositionDifferencesMatchEnuVelocity) {
  REQUIRE_REAL_POSES();
  double sq = 0, sq_speed = 0, worst = 0;
  int n = 0;
  for (size_t k = 1; k + 1 < P.size(); ++k) {
    const double dt_s = UsToS(P[k + 1].t_us - P[k - 1].t_us);
    const Eigen::Vector3d fd = (P[k + 1].p_enu_m - P[k - 1].p_enu_m) / dt_s;
    const double e = (fd - P[k].v_enu_mps).norm();
    sq += e * e;
    sq_speed += P[k].v_enu_mps.squaredNorm();
    worst = std::max(worst, e);
    ++n;
  }
  std::cout << "finite-difference velocity error: rms " << std::sqrt(sq / n) << " m/s, max "
            << worst << " m/s (rms speed " << std::sqrt(sq_speed / n) << " m/s)\n";
  EXPECT_LT(std::sqrt(sq / n), 0.15);  // measured 0.090 m/s (4 Hz sampling of real accelerations)
  EXPECT_LT(worst, 0.6);               // measured 0.40 m/s
}

// Angular velocity columns are in the sensor frame: with z down, wz = -d(heading)/dt.
TEST(GroundTruthConvention, YawRateSignFollowsZDown) {
  REQUIRE_REAL_POSES();
  double sq_plus = 0, sq_minus = 0, sq_rate = 0, dot_enu = 0;
  int n = 0;
  for (size_t k = 1; k + 1 < P.size(); ++k) {
    const double dt_s = UsToS(P[k + 1].t_us - P[k - 1].t_us);
    const double heading_rate =
        std::remainder(P[k + 1].heading_rad - P[k - 1].heading_rad, 2 * M_PI) / dt_s;
    const double wz = P[k].w_sensor_radps.z();
    sq_plus += (heading_rate + wz) * (heading_rate + wz);
    sq_minus += (heading_rate - wz) * (heading_rate - wz);
    sq_rate += heading_rate * heading_rate;
    // Rotated into ENU, the angular velocity's up component is the heading rate.
    const Eigen::Matrix3d C = YprToC_enu_sensor(P[k].heading_rad, P[k].pitch_rad, P[k].roll_rad);
    dot_enu += (C * P[k].w_sensor_radps).z() * heading_rate;
    ++n;
  }
  const double rms_rate = std::sqrt(sq_rate / n);
  std::cout << "rms heading rate " << rms_rate << " rad/s; rms(hdot + wz) "
            << std::sqrt(sq_plus / n) << ", rms(hdot - wz) " << std::sqrt(sq_minus / n)
            << "; ENU-up rate / hdot " << dot_enu / sq_rate << "\n";
  EXPECT_LT(std::sqrt(sq_plus / n), 0.1 * rms_rate);   // measured 0.0052 vs 0.103
  EXPECT_GT(std::sqrt(sq_minus / n), 1.5 * rms_rate);  // the other sign is plainly wrong
  EXPECT_NEAR(dot_enu / sq_rate, 1.0, 0.02);           // measured 1.003
}

// Finding (docs/conventions.md): in this file the devkit matrix gives the radar x axis an
// elevation of -(pitch cos(heading) + (roll - pi) sin(heading)), while the measured velocity
// elevation follows +pitch whatever the heading. Least squares of the velocity elevation on
// [p, p cos y, p sin y, d cos y, d sin y] (d = roll - pi) shows it; the test pins the numbers so a
// change of convention or data is noticed.
TEST(GroundTruthConvention, DevkitPitchIsHeadingIndependentInTheData) {
  REQUIRE_REAL_POSES();
  std::vector<Eigen::Matrix<double, 5, 1>> rows;
  std::vector<double> elevation;
  for (const auto& p : P) {
    const double speed = p.v_enu_mps.norm();
    if (speed < kDrivingSpeed_mps) continue;
    const double y = p.heading_rad, pitch = p.pitch_rad;
    const double d = std::remainder(p.roll_rad - M_PI, 2 * M_PI);
    Eigen::Matrix<double, 5, 1> x;
    x << pitch, pitch * std::cos(y), pitch * std::sin(y), d * std::cos(y), d * std::sin(y);
    rows.push_back(x);
    elevation.push_back(std::asin(p.v_enu_mps.z() / speed));
  }
  Eigen::MatrixXd A(rows.size(), 5);
  Eigen::VectorXd b(rows.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    A.row(static_cast<Eigen::Index>(i)) = rows[i].transpose();
    b(static_cast<Eigen::Index>(i)) = elevation[i];
  }
  const Eigen::VectorXd c = A.colPivHouseholderQr().solve(b);
  std::cout << "velocity elevation ~ [p, p cy, p sy, d cy, d sy]: " << c.transpose() << "\n";
  EXPECT_NEAR(c(0), 0.81, 0.1);                       // elevation follows +pitch
  EXPECT_LT(c.tail<4>().cwiseAbs().maxCoeff(), 0.1);  // devkit matrix predicts -1 for c(1), c(4)

  // Consequence: the body-frame vertical velocity under the devkit matrix has a heading-dependent
  // error; the heading-independent form C = Rz(y) Ry(-p) Rx(r) (active rotations) explains the
  // data three times better.
  double sq_devkit = 0, sq_zyx = 0;
  int n = 0;
  for (const auto& p : P) {
    const double speed = p.v_enu_mps.norm();
    if (speed < kDrivingSpeed_mps) continue;
    const Eigen::Matrix3d C_zyx = (Eigen::AngleAxisd(p.heading_rad, Eigen::Vector3d::UnitZ()) *
                                   Eigen::AngleAxisd(-p.pitch_rad, Eigen::Vector3d::UnitY()) *
                                   Eigen::AngleAxisd(p.roll_rad, Eigen::Vector3d::UnitX()))
                                      .matrix();
    sq_devkit += std::pow(p.v_sensor_mps().z() / speed, 2);
    sq_zyx += std::pow((C_zyx.transpose() * p.v_enu_mps).z() / speed, 2);
    ++n;
  }
  std::cout << "rms vz/|v|: devkit matrix " << std::sqrt(sq_devkit / n) << ", Rz Ry(-p) Rx "
            << std::sqrt(sq_zyx / n) << "\n";
  EXPECT_GT(std::sqrt(sq_devkit / n), 2.0 * std::sqrt(sq_zyx / n));  // measured 0.0255 vs 0.0079
}

}  // namespace
}  // namespace threedro::core
