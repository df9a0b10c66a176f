// Plain data types shared by every layer. Times are int64 microseconds (UTC) everywhere.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

namespace threedro::core {

using Time_us = std::int64_t;

inline double UsToS(Time_us t_us) { return static_cast<double>(t_us) * 1e-6; }

using Matrix4d = Eigen::Matrix4d;
using MatrixXfRow = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using MatrixXu8Row = Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// The power a radar byte stands for: byte / 255 in float, correctly rounded (division, not a
// multiply by the reciprocal), in [0, 1].
inline float PowerOfByte(std::uint8_t b) { return static_cast<float>(b) / 255.0f; }

// What byte 10 of each polar row means.
enum class RadarByte10 {
  kChirp,  // Boreas-RT: 255 up-chirp, 0 down-chirp (alternating by azimuth)
  kValid,  // older Boreas / Oxford: 255 measured, else interpolated
};

// One polar radar scan as stored in a Boreas / Oxford PNG: one row per azimuth.
struct RadarScan {
  Time_us stamp_us = 0;                   // the file-name time
  std::vector<Time_us> azimuth_times_us;  // per row
  std::vector<std::uint16_t> encoders;    // per row, raw encoder count
  std::vector<double> azimuths_rad;       // per row, encoder * 2 pi / encoder_size
  std::vector<std::uint8_t> byte10;       // per row, chirp type or valid flag (see byte10_meaning)
  RadarByte10 byte10_meaning = RadarByte10::kValid;
  double resolution_m = 0.0;    // range bin size
  double range_offset_m = 0.0;  // range_m = bin * resolution_m + range_offset_m
  MatrixXu8Row power_bytes;     // rows x bins as stored; the power is PowerOfByte(byte), in [0, 1]
  std::string source;           // the file it came from, for error messages

  int num_azimuths() const { return static_cast<int>(power_bytes.rows()); }
  int num_bins() const { return static_cast<int>(power_bytes.cols()); }
  bool has_doppler() const { return byte10_meaning == RadarByte10::kChirp; }
  // True when row i was measured with an up-chirp (Boreas-RT byte 255).
  bool is_up_chirp(int i) const { return byte10[static_cast<size_t>(i)] == 255; }
  // Range of the centre of bin j.
  double BinRange_m(int j) const { return j * resolution_m + range_offset_m; }
};

// One IMU sample. For dmu_imu.csv: gyro and accelerometer in the DMU frame.
struct ImuSample {
  Time_us t_us = 0;
  Eigen::Vector3d gyro_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_mps2 = Eigen::Vector3d::Zero();
};

// One row of applanix/radar_poses.csv (or lidar_poses / camera_poses): the sensor's
// ground-truth state. Position and velocity in a fixed ENU frame, angular velocity in the sensor
// frame, orientation in the Boreas yaw-pitch-roll convention (core/lie.hpp, YprToC_enu_sensor).
struct GroundTruthPose {
  Time_us t_us = 0;
  Eigen::Vector3d p_enu_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_enu_mps = Eigen::Vector3d::Zero();
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double heading_rad = 0.0;
  Eigen::Vector3d w_sensor_radps = Eigen::Vector3d::Zero();  // (wx, wy, wz) in the sensor frame

  // T_enu_sensor: maps a point in the sensor frame into ENU.
  Matrix4d T_enu_sensor() const;
  // Body-frame (sensor-frame) linear velocity: C_enu_sensor^T v_enu.
  Eigen::Vector3d v_sensor_mps() const;
};

// One pose of an odometry file: T_k_0 (maps a point in the first frame into frame k).
struct StampedPose {
  Time_us t_us = 0;
  Matrix4d T_k_0 = Matrix4d::Identity();
};

// One row of the velocity log: the body velocity of the radar frame during one scan.
struct VelocityRecord {
  Time_us scan_us = 0;  // scan (file-name) time
  Time_us first_azimuth_us = 0;
  Time_us last_azimuth_us = 0;
  Eigen::Vector3d v_mps = Eigen::Vector3d::Zero();  // (vx, vy, vz) in the radar frame
  // No estimate: the scan was unreadable and its row is bridged from its neighbours
  // (solvers/bridged_scans.hpp), so that the outputs keep one row per radar frame.
  bool bridged = false;
};

}  // namespace threedro::core
