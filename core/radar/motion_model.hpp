// DRO's motion model inside one radar scan: constant body velocity v (radar frame, planar) and a
// yaw that comes either from the gyro (integrated by trapezoid) or from a constant yaw rate.
//
// Frames: the radar frame has x forward, y right, z down; the yaw theta(t) is the rotation about
// the radar z axis from the origin time t0 to t (positive turns x towards y). A point x_s measured
// in the sensor frame at time t lies at  x_0 = R(theta(t)) x_s + p(t)  in the frame at t0, with
// p(t) = int_t0^t R(theta(s)) v ds = A(t) v: linear in v, so A is precomputed once per scan.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "core/types.hpp"

namespace threedro::core {

// Planar rigid transform T_a_b: x_a = R(yaw_rad) x_b + r_m.
struct Pose2 {
  double yaw_rad = 0.0;
  Eigen::Vector2d r_m = Eigen::Vector2d::Zero();

  Eigen::Matrix2d C() const;
  Eigen::Vector2d operator*(const Eigen::Vector2d& x_b) const { return C() * x_b + r_m; }
  Pose2 operator*(const Pose2& T_b_c) const;  // T_a_c = T_a_b * T_b_c
  Pose2 Inverse() const;
  Matrix4d ToSE3() const;  // embedded about z (radar z down; same algebra)
};

template <typename T>
Eigen::Matrix<T, 2, 2> Rot2(const T& yaw) {
  using std::cos;
  using std::sin;
  Eigen::Matrix<T, 2, 2> R;
  const T c = cos(yaw), s = sin(yaw);
  R << c, -s, s, c;
  return R;
}

// One gyro yaw-rate sample about the radar z axis, bias already removed.
struct YawRateSample {
  Time_us t_us = 0;
  double yaw_rate_radps = 0.0;
};

// Projects DMU gyro samples into the radar frame (w_radar = C_radar_dmu w_dmu) and keeps the z
// component minus bias_radps.
std::vector<YawRateSample> RadarYawRates(const std::vector<ImuSample>& imu,
                                         const Eigen::Matrix3d& C_radar_dmu,
                                         double bias_radps = 0.0);

// Integral of the piecewise-linear yaw-rate signal (exact trapezoid between samples; held constant
// beyond the first/last sample) from t0 to each time in `times_us` (any order, may precede t0).
// Throws std::invalid_argument when `gyro` is empty or unsorted.
std::vector<double> IntegrateYaw(const std::vector<YawRateSample>& gyro, Time_us t0_us,
                                 const std::vector<Time_us>& times_us);

// Per-azimuth motion of one scan relative to an origin time.
struct ScanMotion {
  Time_us origin_us = 0;
  std::vector<double> dt_s;        // t_i - origin
  std::vector<double> yaw_rad;     // theta_i (gyro modes)
  std::vector<Eigen::Matrix2d> A;  // p_i = A_i v (gyro modes)
  size_t size() const { return dt_s.size(); }
};

// Gyro motion model: yaw from IntegrateYaw, A_i = int R(theta) ds by trapezoid over the sorted
// union of the azimuth times and the origin (azimuths 625 us apart: the error is far below 1 mm).
ScanMotion GyroScanMotion(const std::vector<YawRateSample>& gyro, Time_us origin_us,
                          const std::vector<Time_us>& times_us);

// Pose of the sensor at t1 in the frame at t0 under body velocity v and the gyro yaw, integrated on
// a grid of at most step_us (used between scans and to report the pose at the file-name time).
Pose2 GyroRelativePose(const std::vector<YawRateSample>& gyro, const Eigen::Vector2d& v_mps,
                       Time_us t0_us, Time_us t1_us, Time_us step_us = 625);

// Constant yaw rate w (no gyro) in closed form: theta = w dt and
// A = int_0^dt R(w s) ds = [[sin(w dt), cos(w dt) - 1], [1 - cos(w dt), sin(w dt)]] / w.
// A Taylor series near w dt = 0 keeps it exact and differentiable (Jets pass through).
template <typename T>
void ConstantYawRateMotion(const T& w_radps, double dt_s, T* yaw_rad, Eigen::Matrix<T, 2, 2>* A) {
  using std::abs;
  using std::cos;
  using std::sin;
  const T th = w_radps * dt_s;
  *yaw_rad = th;
  T s_over, c_over;  // sin(th)/th and (1 - cos th)/th
  if (abs(th) < 1e-4) {
    const T th2 = th * th;
    s_over = T(1.0) - th2 / 6.0;
    c_over = th * (T(0.5) - th2 / 24.0);
  } else {
    s_over = sin(th) / th;
    c_over = (T(1.0) - cos(th)) / th;
  }
  (*A)(0, 0) = s_over * dt_s;
  (*A)(0, 1) = -c_over * dt_s;
  (*A)(1, 0) = c_over * dt_s;
  (*A)(1, 1) = s_over * dt_s;
}

// Pose at t0 + dt in the frame at t0 under constant v and yaw rate (closed form).
Pose2 ConstantYawRatePose(const Eigen::Vector2d& v_mps, double w_radps, double dt_s);

}  // namespace threedro::core
