// Rows for the scans a run could not read (corrupt_scan: skip), so that every output
// (velocities/, odometry_se2/, odometry_no_vz/, odometry/) keeps exactly one row per radar frame,
// in order: the Boreas devkit pairs the k-th prediction row with the k-th ground-truth row, so a
// missing row would misalign every row after it (docs/evaluator.md, "Pairing").
#pragma once

#include <vector>

#include "core/types.hpp"

namespace threedro::solvers {

// `records` (strictly increasing scan_us, at least one) with one record inserted at each time of
// `skipped_us`, flagged bridged: its velocity is the linear interpolation in time (scan times)
// of the nearest estimated records before and after it, or the nearest one's at either end; its
// azimuth span is the nearest estimated record's span moved to the skipped scan's time, clamped
// so that it does not overlap the neighbouring records' spans. The SE(3) stage then integrates
// the measured gyro across it like any other scan. Throws std::invalid_argument for no records
// or a skipped time that already has a record.
std::vector<core::VelocityRecord> BridgeVelocityRecords(
    const std::vector<core::VelocityRecord>& records, const std::vector<core::Time_us>& skipped_us);

// `poses` (T_k_0, strictly increasing t_us, at least one) with one pose inserted at each time of
// `skipped_us`: constant-twist interpolation between the nearest poses a before and b after,
// T_0_s = T_0_a Exp(s Log(inv(T_0_a) T_0_b)), s = (t - t_a) / (t_b - t_a). Before the first or
// after the last pose the nearest pair's twist is extrapolated (s < 0 or s > 1); with a single
// pose, that pose is repeated. Planar poses stay planar. Throws std::invalid_argument as above.
std::vector<core::StampedPose> BridgeStampedPoses(const std::vector<core::StampedPose>& poses,
                                                  const std::vector<core::Time_us>& skipped_us);

}  // namespace threedro::solvers
