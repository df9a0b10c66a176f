// Readers and writers of the Boreas text formats. Every reader validates each row (field count,
// numbers, NaN/inf, strictly increasing time) and throws DataError("file:line: ...").
// Every writer writes to a temporary file and renames it, so no partial file is ever left.
#pragma once

#include <string>
#include <vector>

#include "core/types.hpp"

namespace threedro::core {

// imu/dmu_imu.csv (Boreas-RT DMU41): time [ns], wx, wy, wz [rad/s], ax, ay, az [m/s^2].
std::vector<ImuSample> ReadDmuImuCsv(const std::string& path);
void WriteDmuImuCsv(const std::string& path, const std::vector<ImuSample>& samples);

// applanix/imu.csv (older Boreas): GPSTime, angvel_z, angvel_y, angvel_x, accelz, accely, accelx.
std::vector<ImuSample> ReadApplanixImuCsv(const std::string& path);

// applanix/radar_poses.csv (also lidar_poses / camera_poses). Time unit detected by magnitude
// (nanoseconds in some older files) and returned in microseconds.
std::vector<GroundTruthPose> ReadPosesCsv(const std::string& path);
void WritePosesCsv(const std::string& path, const std::vector<GroundTruthPose>& poses);

// calib/*.txt: a 4x4 homogeneous transform, whitespace separated; the last row must be 0 0 0 1
// and the rotation orthonormal.
Matrix4d ReadCalibTxt(const std::string& path);
void WriteCalibTxt(const std::string& path, const Matrix4d& T);

// Odometry result in the Boreas evaluator format: per row `t_us` + the upper 3x4 of T_k_0,
// space separated.
std::vector<StampedPose> ReadOdometryTxt(const std::string& path);
void WriteOdometryTxt(const std::string& path, const std::vector<StampedPose>& poses);

// Velocity log CSV with header `scan_us,first_azimuth_us,last_azimuth_us,vx_mps,vy_mps,vz_mps,
// bridged` (bridged: 0 = estimated, 1 = a skipped scan's row bridged from its neighbours). Logs
// without the bridged column (a 6-column header) read as all estimated.
std::vector<VelocityRecord> ReadVelocityCsv(const std::string& path);
void WriteVelocityCsv(const std::string& path, const std::vector<VelocityRecord>& records);

// Writes `content` to path atomically (temporary file + rename). Creates parent folders.
void WriteFileAtomic(const std::string& path, const std::string& content);

}  // namespace threedro::core
