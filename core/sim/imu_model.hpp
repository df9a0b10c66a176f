// The simulated DMU41 gyro and accelerometer (Boreas-RT imu/dmu_imu.csv, 200 Hz).
#pragma once

#include <cstdint>
#include <vector>

#include "core/sim/trajectory.hpp"
#include "core/types.hpp"

namespace threedro::core::sim {

struct ImuModelConfig {
  double rate_hz = 200.0;
  // Constant gyro bias per axis (DMU frame). ~0.1 deg/h in magnitude by default, like a DMU41's
  // in-run bias; bias-estimation tests use larger values (e.g. 1e-3 rad/s).
  Eigen::Vector3d gyro_bias_radps{3.0e-7, -4.0e-7, 2.5e-7};
  // White noise densities (DMU41 class: ARW 0.02 deg/sqrt(h), VRW 0.02 m/s/sqrt(h)).
  double gyro_noise_radps_per_sqrt_hz = 5.8e-6;
  Eigen::Vector3d accel_bias_mps2{2e-3, -1e-3, 3e-3};
  double accel_noise_mps2_per_sqrt_hz = 3.3e-4;
  double gravity_mps2 = 9.80665;
  // Probability that a sample is missing (the real driver drops samples; 0 keeps all).
  double dropout_probability = 0.0;
  bool add_noise = true;
  bool add_bias = true;
};

// Samples on the grid t0_us + k / rate in [t0_us, t1_us]. Gyro: angular velocity of the DMU
// frame in the DMU frame (C_dmu_radar w_radar) + bias + noise. Accelerometer: specific force
// C_dmu_enu (a_dmu - g_enu), g_enu = (0, 0, -g), with a_dmu including the lever-arm terms.
std::vector<ImuSample> SimulateImu(const Trajectory& trajectory, const Matrix4d& T_radar_dmu,
                                   Time_us t0_us, Time_us t1_us, const ImuModelConfig& config,
                                   std::uint64_t seed);

}  // namespace threedro::core::sim
