// Continuous-time trajectory of the radar frame: a uniform cumulative cubic B-spline on R^3
// (position) and on SO(3) (orientation). Velocity, acceleration, angular velocity and angular
// acceleration are the analytic derivatives of the same spline, so Doppler (velocity) and gyro
// (angular velocity) are consistent with the poses by construction.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/types.hpp"

namespace threedro::core::sim {

// Full kinematic state of the radar frame at one instant.
struct TrajectoryState {
  Eigen::Matrix3d C_enu_radar = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_enu_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_enu_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_enu_mps2 = Eigen::Vector3d::Zero();
  // Body-frame angular velocity: C_enu_radar^T dC_enu_radar/dt = hat(w_radar_radps).
  Eigen::Vector3d w_radar_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d dw_radar_radps2 = Eigen::Vector3d::Zero();

  Matrix4d T_enu_radar() const;
};

class Trajectory {
 public:
  Trajectory() = default;

  // Builds the spline from poses T_enu_radar at increasing times (any spacing). The samples are
  // resampled (linear position, slerp orientation) onto uniform knots `knot_dt_s` apart; the knots
  // are the spline's control points (the spline smooths slightly: it approximates, it does not
  // interpolate). Throws std::invalid_argument on fewer than 2 samples or non-increasing times.
  static Trajectory FromSamples(const std::vector<Time_us>& times_us,
                                const std::vector<Matrix4d>& T_enu_radar, double knot_dt_s);

  // Valid time interval (the spline needs one control point either side of a segment).
  Time_us begin_us() const { return begin_us_; }
  Time_us end_us() const { return end_us_; }
  bool Contains(Time_us t_us) const { return t_us >= begin_us_ && t_us <= end_us_; }

  // State at time t (clamped to [begin, end]). The double overload takes seconds since
  // origin_us(), for derivative tests at sub-microsecond steps.
  TrajectoryState At(Time_us t_us) const;
  TrajectoryState AtSeconds(double t_s) const;
  Time_us origin_us() const { return origin_us_; }

 private:
  Time_us origin_us_ = 0;  // time of control point 0
  double dt_s_ = 0.25;
  Time_us begin_us_ = 0, end_us_ = 0;
  std::vector<Eigen::Vector3d> p_;     // control points
  std::vector<Eigen::Matrix3d> C_;     // control rotations
  std::vector<Eigen::Vector3d> dphi_;  // dphi_[k] = Log(C_[k-1]^T C_[k]), k >= 1
};

// The radar_poses.csv row of the trajectory at time t: position, ENU velocity, Boreas
// yaw-pitch-roll of C_enu_radar (core::C_enu_sensorToYpr) and the radar-frame angular velocity.
GroundTruthPose GroundTruthAt(const Trajectory& trajectory, Time_us t_us);
// The same row for another sensor rigidly mounted at T_radar_sensor (lidar_poses.csv,
// camera_poses.csv): its position, ENU velocity, attitude and sensor-frame angular velocity.
GroundTruthPose GroundTruthAt(const Trajectory& trajectory, Time_us t_us,
                              const Matrix4d& T_radar_sensor);

}  // namespace threedro::core::sim
