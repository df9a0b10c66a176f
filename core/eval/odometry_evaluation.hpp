// Odometry evaluation of whole sequences and data sets: reads predictions and ground truth,
// pairs rows by time (or by index, as the devkit), runs the devkit's KITTI metric
// (kitti_metrics.hpp) per sequence and averages over sequences and routes. `threedro evaluate` is
// a thin wrapper of RunEvaluation.
#pragma once

#include <string>
#include <vector>

#include "core/eval/kitti_metrics.hpp"
#include "core/eval/route_table.hpp"
#include "core/eval/timestamp_matching.hpp"
#include "core/types.hpp"

namespace threedro::core {

// kTime: a prediction row pairs with the ground-truth row of the same time (MatchTimestamps).
// kIndex: the devkit's eval_odom: the k-th prediction row with the k-th ground-truth row, after
// its crop (GroundTruthRows); times are only compared to report pairs that disagree.
enum class RowPairing { kTime, kIndex };
std::string ToString(RowPairing pairing);
RowPairing ParseRowPairing(const std::string& text);  // "time" / "index"; ConfigError otherwise

// Which ground-truth file a prediction is judged against, as the devkit chooses it:
// kRadar: applanix/radar_poses.csv, every row, radar frame (its SE(2) benchmark);
// kLidar: applanix/lidar_poses.csv moved into the applanix frame by calib/T_applanix_lidar.txt
// and cropped to the time span of applanix/camera_poses.csv (its SE(3) benchmark).
enum class GroundTruthPoses { kRadar, kLidar };
std::string ToString(GroundTruthPoses poses);
GroundTruthPoses ParseGroundTruthPoses(const std::string& text);  // "radar" / "lidar"

struct EvaluationOptions {
  OdometryMode mode = OdometryMode::kSE3;
  KittiOptions kitti;
  // A prediction row and a ground-truth row pair when their times differ by at most this.
  // 0 = exact: prediction rows carry the scan (file-name) times, as do the ground-truth rows.
  // With kIndex pairing: index pairs further apart than this are reported.
  Time_us match_tolerance_us = 0;
  RowPairing pairing = RowPairing::kTime;
};

// One sequence's ground truth as the devkit uses it.
struct GroundTruthRows {
  std::vector<GroundTruthPose> rows;  // the rows kept: file rows [crop_begin, crop_end)
  // Applied to every row: T_k_i = T_frame_sensor * inv(T_enu_sensor) (the devkit's T_calib):
  // T_applanix_lidar for lidar poses, identity for radar poses.
  Matrix4d T_frame_sensor = Matrix4d::Identity();
  // The devkit's crop: a prediction whose row count differs from rows.size() is cut to its rows
  // [crop_begin, crop_end) before pairing by index.
  size_t crop_begin = 0;
  size_t crop_end = 0;
  size_t file_rows = 0;
  GroundTruthPoses poses = GroundTruthPoses::kRadar;
  std::string file;
};

// Radar poses as they are: every row, no calibration, crop [0, rows.size()).
GroundTruthRows RadarGroundTruth(std::vector<GroundTruthPose> rows, const std::string& file = "");

// Reads the ground truth of `sequence` under gt_root (a data-set root or the sequence's folder).
// kLidar: rows [lower_bound(t_camera_first), lower_bound(t_camera_last)) of lidar_poses.csv, as
// numpy.searchsorted (side left) in the devkit. Throws DataError naming the missing or malformed
// file, or when fewer than 2 lidar rows lie in the camera's span.
GroundTruthRows ReadGroundTruthRows(const std::string& gt_root, const std::string& sequence,
                                    GroundTruthPoses poses);

struct SequenceEvaluation {
  std::string sequence;     // prediction file stem (normally the sequence name)
  std::string gt_sequence;  // ground-truth sequence it was compared with
  std::string route = "unknown";
  std::string pred_file;
  std::string gt_file;
  OdometryMode mode = OdometryMode::kSE3;
  KittiStats stats;
  RowPairing pairing = RowPairing::kTime;
  int num_matched = 0;       // rows used (pairs)
  DroppedRows pred_dropped;  // prediction rows with no ground truth at their time (kIndex: cropped)
  DroppedRows gt_unmatched;  // ground-truth rows without a prediction
  // kIndex only: pairs whose times differ by more than the tolerance (the prediction skips or
  // adds rows, so the devkit compares them with the wrong ground truth), and the first of them.
  int index_pairs_off_in_time = 0;
  int first_off_row = -1;
  Time_us first_off_pred_us = 0;
  Time_us first_off_gt_us = 0;
};

// One sequence from memory. Throws DataError naming pred_name when fewer than 2 rows pair up,
// when the matched ground truth is too short for the shortest segment length, or (kIndex) where
// the devkit fails: a prediction with fewer rows than a segment reaches (its IndexError).
SequenceEvaluation EvaluateSequence(const GroundTruthRows& gt, const std::vector<StampedPose>& pred,
                                    const EvaluationOptions& options,
                                    const std::string& pred_name = "prediction");
// The same on radar poses (RadarGroundTruth(gt, gt_name)).
SequenceEvaluation EvaluateSequence(const std::vector<GroundTruthPose>& gt,
                                    const std::vector<StampedPose>& pred,
                                    const EvaluationOptions& options,
                                    const std::string& pred_name = "prediction",
                                    const std::string& gt_name = "ground truth");

struct RouteAverage {
  std::string route;
  int num_sequences = 0;
  double t_err_percent = 0.0;  // unweighted mean over the route's sequences
  double r_err_deg_per_m = 0.0;
};

struct EvaluationReport {
  OdometryMode mode = OdometryMode::kSE3;
  RowPairing pairing = RowPairing::kTime;
  GroundTruthPoses gt_poses = GroundTruthPoses::kRadar;
  std::vector<SequenceEvaluation> sequences;
  // The devkit's overall figure: unweighted mean of the per-sequence averages.
  double t_err_percent = 0.0;
  double r_err_deg_per_m = 0.0;
  // Per segment length: mean over the sequences that have segments of that length (NaN if none).
  std::vector<double> lengths_m;
  std::vector<double> t_err_percent_per_length;
  std::vector<double> r_err_deg_per_m_per_length;
  // Per route, in the route table's order, "unknown" last; and the unweighted mean over routes.
  std::vector<RouteAverage> routes;
  double route_mean_t_err_percent = 0.0;
  double route_mean_r_err_deg_per_m = 0.0;
};

// Fills the averages of a report from its sequences (assigning each sequence its route).
EvaluationReport AggregateEvaluations(std::vector<SequenceEvaluation> sequences,
                                      const RouteTable& routes, const EvaluationOptions& options);

struct EvaluationRequest {
  std::string pred_dir;  // holds <sequence>.txt (T_k_0 rows, ReadOdometryTxt)
  std::string gt_root;   // holds <sequence>/applanix/radar_poses.csv (or lidar_poses.csv, ...)
  GroundTruthPoses gt_poses = GroundTruthPoses::kRadar;
  // Sequences to evaluate; empty = every *.txt in pred_dir (sorted by name).
  std::vector<std::string> sequences;
  std::string routes_file;  // empty = no route table (every route "unknown")
  EvaluationOptions options;
};

// Ground-truth sequence of a prediction file stem, as the devkit derives it: the text before the
// first '_' ("boreas-2021-10-15-12-35_kstrongest" -> "boreas-2021-10-15-12-35").
std::string GroundTruthSequenceName(const std::string& pred_stem);

// Reads, matches and evaluates. Throws DataError naming the file for: a missing prediction
// folder or file, no prediction files, missing ground truth, too few matches, too short a
// sequence; and whatever the readers throw for malformed files.
EvaluationReport RunEvaluation(const EvaluationRequest& request);

}  // namespace threedro::core
