#include "core/sim/sensor_rig.hpp"

#include "core/lie.hpp"

namespace threedro::core::sim {

namespace {
Eigen::Matrix3d Rot(const Eigen::Vector3d& phi) { return ExpSO3<double>(phi); }
}  // namespace

SensorRig::SensorRig() {
  // Lidar above the radar, yawed by -90 deg (a Velodyne-style mount).
  T_vehicle_lidar = MakeSE3(Rot(Eigen::Vector3d(0.0, 0.0, -M_PI / 2)), {0.05, 0.0, 2.25});
  // Applanix: x right, y forward, z up (its usual vehicle convention), near the rear axle.
  T_vehicle_applanix = MakeSE3(Rot(Eigen::Vector3d(0.0, 0.0, M_PI / 2)), {-1.2, 0.0, 1.1});
  // DMU41: x left, y backward, z up (yaw +90 deg), with a small real misalignment.
  const Eigen::Matrix3d misalign = Rot(Eigen::Vector3d(0.004, -0.006, 0.012));
  T_vehicle_dmu = MakeSE3(Rot(Eigen::Vector3d(0.0, 0.0, M_PI / 2)) * misalign, {-0.9, 0.25, 1.0});
}

Matrix4d SensorRig::T_vehicle_radar_untilted() const {
  // x forward, y right, z down: a rotation by pi about the vehicle's x axis.
  return MakeSE3(Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal(), radar_lever_arm_m);
}

Matrix4d SensorRig::T_vehicle_radar() const {
  // Positive rotation about the radar's y axis (right) turns x towards -z (up): nose up.
  return T_vehicle_radar_untilted() *
         MakeSE3(Rot(Eigen::Vector3d(0.0, radar_tilt_rad, 0.0)), Eigen::Vector3d::Zero());
}

Matrix4d SensorRig::T_radar_dmu() const { return InverseSE3(T_vehicle_radar()) * T_vehicle_dmu; }

Calibration SensorRig::ToCalibration() const {
  Calibration c;
  const Matrix4d T_radar_vehicle = InverseSE3(T_vehicle_radar());
  const Matrix4d T_applanix_vehicle = InverseSE3(T_vehicle_applanix);
  c.T_radar_lidar = T_radar_vehicle * T_vehicle_lidar;
  c.T_applanix_lidar = T_applanix_vehicle * T_vehicle_lidar;
  c.T_applanix_dmu = T_applanix_vehicle * T_vehicle_dmu;
  return c;
}

}  // namespace threedro::core::sim
