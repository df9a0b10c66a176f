// Body-velocity accuracy of a velocity log against ground truth, per radar-frame axis
// (x forward, y right, z down), including the vertical axis that 3DRO's kappa model predicts.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/eval/timestamp_matching.hpp"
#include "core/types.hpp"

namespace threedro::core {

// The time at which a record's velocity is compared with the ground truth. A record holds the
// scan's velocity, which stands for the whole scan (a constant-velocity fit over its azimuths), so
// it is judged at the middle of the azimuth span. Judging at the file-name time (the first azimuth
// in Boreas-RT and Oxford data) adds about a * T / 2 of error while accelerating at a (T ~ 0.25 s);
// kScanTime stays available to reproduce figures computed that way.
enum class VelocityJudgeTime { kMidScan, kScanTime };

// "mid_scan" / "scan_time"; throws ConfigError otherwise.
VelocityJudgeTime ParseVelocityJudgeTime(const std::string& text);
const char* VelocityJudgeTimeName(VelocityJudgeTime at);

// The record's judging time: (first_azimuth_us + last_azimuth_us) / 2 or scan_us. Throws DataError
// for a mid-scan time of a record whose azimuth span is reversed or lies more than 1 s from its
// scan time (an unset or mis-scaled span would otherwise be judged against the wrong row).
Time_us VelocityJudgeTimeOf(const VelocityRecord& r, VelocityJudgeTime at);

struct VelocityMetricsOptions {
  VelocityJudgeTime at = VelocityJudgeTime::kMidScan;
  // A record whose scan time is within this of a ground-truth row takes that row's velocity.
  Time_us exact_tolerance_us = 0;
  // Otherwise, inside the ground-truth time range: linear interpolation of the two neighbouring
  // rows' body velocities (false: such records are dropped).
  bool interpolate = true;
};

struct VelocityErrorStats {
  // error = estimate - ground truth, per axis (x, y, z) of the sensor frame, m/s.
  Eigen::Vector3d rmse_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d mean_mps = Eigen::Vector3d::Zero();
  // Largest planar (x, y) error norm of a compared record and that record's judging time.
  double max_planar_mps = 0.0;
  Time_us max_planar_at_us = 0;
  int num_used = 0;          // records compared
  int num_interpolated = 0;  // of which the ground truth was interpolated
  int num_bridged = 0;       // bridged records (VelocityRecord::bridged): no estimate, not judged
  // Records not compared: outside the ground truth's time span (before / after) or, with
  // interpolation off, between rows (inside).
  DroppedRows dropped;
};

// Ground-truth body velocity (GroundTruthPose::v_sensor_mps) at t_us: a row's value when a row is
// within exact_tolerance_us, else the linear interpolation of the bracketing rows. Returns false
// outside the ground truth's time range (or off-row when interpolation is off).
// gt must be sorted by time (ReadPosesCsv guarantees strictly increasing times).
bool GroundTruthBodyVelocityAt(const std::vector<GroundTruthPose>& gt, Time_us t_us,
                               const VelocityMetricsOptions& options, Eigen::Vector3d* v_mps,
                               bool* interpolated = nullptr);

// Compares every record's v_mps with the ground truth at its judging time (options.at; the
// dropped rows' times are judging times too). Throws DataError when no record can be compared.
VelocityErrorStats EvaluateVelocity(const std::vector<VelocityRecord>& estimate,
                                    const std::vector<GroundTruthPose>& gt,
                                    const VelocityMetricsOptions& options = {});

}  // namespace threedro::core
