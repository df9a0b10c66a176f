// Body-velocity accuracy of a velocity log against ground truth, per radar-frame axis
// (x forward, y right, z down), including the vertical axis that 3DRO's kappa model predicts.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/eval/timestamp_matching.hpp"
#include "core/types.hpp"

namespace threedro::core {

struct VelocityMetricsOptions {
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
  int num_used = 0;          // records compared
  int num_interpolated = 0;  // of which the ground truth was interpolated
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

// Compares every record's v_mps with the ground truth at its scan time (scan_us).
// Throws DataError when no record can be compared.
VelocityErrorStats EvaluateVelocity(const std::vector<VelocityRecord>& estimate,
                                    const std::vector<GroundTruthPose>& gt,
                                    const VelocityMetricsOptions& options = {});

}  // namespace threedro::core
