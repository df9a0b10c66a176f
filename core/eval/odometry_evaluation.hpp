// Odometry evaluation of whole sequences and data sets: reads predictions and ground truth,
// pairs rows by time, runs the devkit's KITTI metric (kitti_metrics.hpp) per sequence and
// averages over sequences and routes. `threedro evaluate` is a thin wrapper of RunEvaluation.
#pragma once

#include <string>
#include <vector>

#include "core/eval/kitti_metrics.hpp"
#include "core/eval/route_table.hpp"
#include "core/eval/timestamp_matching.hpp"
#include "core/types.hpp"

namespace threedro::core {

struct EvaluationOptions {
  OdometryMode mode = OdometryMode::kSE3;
  KittiOptions kitti;
  // A prediction row and a ground-truth row pair when their times differ by at most this.
  // 0 = exact: prediction rows carry the scan (file-name) times, as do the ground-truth rows.
  Time_us match_tolerance_us = 0;
};

struct SequenceEvaluation {
  std::string sequence;     // prediction file stem (normally the sequence name)
  std::string gt_sequence;  // ground-truth sequence it was compared with
  std::string route = "unknown";
  std::string pred_file;
  std::string gt_file;
  OdometryMode mode = OdometryMode::kSE3;
  KittiStats stats;
  int num_matched = 0;       // rows used (pairs)
  DroppedRows pred_dropped;  // prediction rows with no ground truth at their time
  DroppedRows gt_unmatched;  // ground-truth rows without a prediction
};

// One sequence from memory. Throws DataError naming pred_name when fewer than 2 rows pair up or
// when the matched ground truth is too short for the shortest segment length.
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
  std::string gt_root;   // holds <sequence>/applanix/radar_poses.csv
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
