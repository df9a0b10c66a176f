// KITTI-style odometry drift metrics, computed exactly as the Boreas development kit (pyboreas,
// utils/odometry.py: trajectory_distances, last_frame_from_segment_length, calc_sequence_errors,
// get_stats) does. Pure functions on index-aligned pose lists; see docs/evaluator.md.
//
// Pose convention (the devkit's): every pose is T_k_i, mapping a point in a fixed frame i into the
// sensor frame at time k. Odometry files already hold T_k_0; ground truth rows give T_enu_sensor
// and are inverted (GroundTruthToT_k_i).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/types.hpp"

namespace threedro::core {

// kSE3: full ground truth, full error. kSE2 (the devkit's `dim = 2`, radar): ground truth
// flattened (z = 0, roll and pitch rounded to multiples of pi) and the error transform projected
// onto the plane (its se(3) vector's z, roll and pitch entries zeroed).
enum class OdometryMode { kSE3, kSE2 };

// "se3" / "se2".
std::string ToString(OdometryMode mode);
// Parses "se3" / "se2" (case-insensitive); throws ConfigError otherwise.
OdometryMode ParseOdometryMode(const std::string& text);

struct KittiOptions {
  std::vector<double> lengths_m = {100, 200, 300, 400, 500, 600, 700, 800};
  // A segment starts at every step_size-th frame: 4 in the devkit's radar benchmark (4 Hz scans),
  // 10 in its lidar benchmark.
  int step_size = 4;
};

// One evaluated segment, errors already divided by the segment length.
struct SegmentError {
  int first_frame = 0;
  int last_frame = 0;
  double length_m = 0.0;       // the nominal length (100, 200, ...)
  double t_err_m_per_m = 0;    // |translation of E| / length
  double r_err_rad_per_m = 0;  // rotation angle of E / length
};

// Averages in the units the devkit reports: percent and degrees per metre.
struct KittiStats {
  double t_err_percent = 0.0;    // mean over ALL segments (every length pooled), * 100
  double r_err_deg_per_m = 0.0;  // mean over all segments, rad -> deg
  int num_segments = 0;
  // Per entry of KittiOptions::lengths_m; NaN where no segment of that length fits.
  std::vector<double> lengths_m;
  std::vector<double> t_err_percent_per_length;
  std::vector<double> r_err_deg_per_m_per_length;
  std::vector<int> num_segments_per_length;
};

// The devkit's enforce_orthog: leaves T untouched when |det(C) - 1| < 1e-10, otherwise rebuilds
// C from its (normalised) second and third columns: c0 = c1 x c2, c1 = c2 x c0.
Matrix4d EnforceOrthogonality(const Matrix4d& T);

// Ground-truth row -> T_k_i (= inv(T_enu_sensor), then EnforceOrthogonality). kSE2 flattens
// first: z = 0 and roll, pitch rounded to the nearest multiple of pi (half to even, like numpy).
// T_frame_sensor (the devkit's T_calib, e.g. T_applanix_lidar) moves the sensor frame:
// T_k_i = EnforceOrthogonality(EnforceOrthogonality(T_frame_sensor) * inv(T_enu_sensor)).
Matrix4d GroundTruthToT_k_i(const GroundTruthPose& row, OdometryMode mode,
                            const Matrix4d& T_frame_sensor = Matrix4d::Identity());

// Cumulative ground-truth path length at each frame: dist[0] = 0, dist[k] = dist[k-1] +
// |p_k - p_{k-1}| with p_k the position of inv(T_k_i).
std::vector<double> TrajectoryDistances(const std::vector<Matrix4d>& T_k_i);

// First frame k >= first_frame with dist[k] > dist[first_frame] + length_m (strictly), or -1.
int LastFrameFromSegmentLength(const std::vector<double>& dist, int first_frame, double length_m);

// The devkit's SE(2) projection of an error transform: xi = Log(E) with xi = (rho, phi), then
// rho_z = phi_x = phi_y = 0, then Exp. Log/Exp as pylgmath computes them (arccos-based angle).
Matrix4d ProjectErrorToSE2(const Matrix4d& E);

// arccos(clamp((trace(C) - 1) / 2, -1, 1)), the devkit's rotation_error (exactly 0 for a
// rotation whose trace rounds to 3).
double DevkitRotationError_rad(const Matrix4d& E);

// All segments of a sequence. T_gt_k_i[k] and T_pred_k_i[k] must belong to the same time;
// distances come from the ground truth. E = dT_gt * inv(dT_pred), dT = T_last_i * inv(T_first_i).
// Throws ConfigError on mismatched sizes or a bad step.
std::vector<SegmentError> CalcSequenceErrors(const std::vector<Matrix4d>& T_gt_k_i,
                                             const std::vector<Matrix4d>& T_pred_k_i,
                                             OdometryMode mode, const KittiOptions& options = {});

// The devkit's get_stats. With no segments at all the overall averages are NaN.
KittiStats GetStats(const std::vector<SegmentError>& segments, const KittiOptions& options = {});

}  // namespace threedro::core
