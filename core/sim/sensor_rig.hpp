// Where the sensors sit on the simulated vehicle, and the calibration files that follow from it.
//
// Vehicle frame: x forward, y left, z up, origin on the ground below the radar. Radar frame:
// x forward, y right, z down (Navtech / Boreas), pitched nose-up by radar_tilt_rad about its own
// y axis, so that driving forward gives a positive radar-frame v_z (downwards) of about
// tilt * |v|: the known kappa of 3DRO.
#pragma once

#include <Eigen/Core>

#include "core/io/sequence.hpp"
#include "core/types.hpp"

namespace threedro::core::sim {

struct SensorRig {
  double radar_tilt_rad = 0.0;  // nose-up pitch of the radar against the vehicle's x-y plane
  Eigen::Vector3d radar_lever_arm_m{0.0, 0.0, 1.9};  // radar origin in the vehicle frame
  // Rigid transforms of the other sensors in the vehicle frame (set by the constructor to
  // Boreas-like, deliberately non-trivial values: the DMU is yawed by 90 deg and slightly
  // misaligned, so C_radar_dmu is a real rotation).
  Matrix4d T_vehicle_lidar = Matrix4d::Identity();
  Matrix4d T_vehicle_applanix = Matrix4d::Identity();
  Matrix4d T_vehicle_dmu = Matrix4d::Identity();

  SensorRig();

  // The untilted radar mount (what a real radar_poses.csv already describes) and the tilted one.
  Matrix4d T_vehicle_radar_untilted() const;
  Matrix4d T_vehicle_radar() const;
  Matrix4d T_radar_dmu() const;
  // The three calibration files of a Boreas sequence, consistent with T_radar_dmu().
  Calibration ToCalibration() const;
};

}  // namespace threedro::core::sim
