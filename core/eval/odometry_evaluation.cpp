#include "core/eval/odometry_evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>

#include "core/error.hpp"
#include "core/io/csv_io.hpp"
#include "core/io/sequence.hpp"

namespace threedro::core {

namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Mean of the finite entries, NaN when there are none.
double FiniteMean(const std::vector<double>& v) {
  double sum = 0.0;
  int n = 0;
  for (const double x : v) {
    if (std::isfinite(x)) {
      sum += x;
      ++n;
    }
  }
  return n ? sum / n : kNaN;
}

}  // namespace

std::string ToString(RowPairing pairing) {
  return pairing == RowPairing::kIndex ? "index" : "time";
}

RowPairing ParseRowPairing(const std::string& text) {
  if (text == "time") return RowPairing::kTime;
  if (text == "index") return RowPairing::kIndex;
  throw ConfigError("unknown pairing '" + text + "' (time, index)");
}

std::string ToString(GroundTruthPoses poses) {
  return poses == GroundTruthPoses::kLidar ? "lidar" : "radar";
}

GroundTruthPoses ParseGroundTruthPoses(const std::string& text) {
  if (text == "radar") return GroundTruthPoses::kRadar;
  if (text == "lidar") return GroundTruthPoses::kLidar;
  throw ConfigError("unknown ground-truth poses '" + text + "' (radar, lidar)");
}

GroundTruthRows RadarGroundTruth(std::vector<GroundTruthPose> rows, const std::string& file) {
  GroundTruthRows g;
  g.file_rows = rows.size();
  g.crop_end = rows.size();
  g.rows = std::move(rows);
  g.file = file;
  return g;
}

namespace {

// The folder of `sequence`: gt_root/<sequence>, or gt_root itself when it is that folder.
fs::path SequenceFolder(const std::string& gt_root, const std::string& sequence) {
  const fs::path root(gt_root);
  if (fs::is_directory(root / sequence / "applanix")) return root / sequence;
  if (fs::is_directory(root / "applanix")) {
    const std::string name = fs::absolute(root).lexically_normal().filename().string();
    const std::string folder =
        name.empty() ? fs::absolute(root).lexically_normal().parent_path().filename().string()
                     : name;
    if (sequence.empty() || folder == sequence) return root;
    throw DataError(gt_root, 0,
                    "--gt is the folder of sequence " + folder + ", not of " + sequence +
                        " (give the dataset root, or the folder of " + sequence + ")");
  }
  throw DataError(gt_root, 0,
                  "no ground truth for sequence " + sequence + ": looked for " +
                      (root / sequence / "applanix").string() + " (--gt as a dataset root) and " +
                      (root / "applanix").string() + " (--gt as the sequence folder)");
}

// Rows [begin, end) of `times_us` as dropped rows, all before or all after the pairs.
DroppedRows RangeDropped(const std::vector<Time_us>& times_us, size_t begin, size_t end,
                         bool before) {
  DroppedRows d;
  if (end <= begin) return d;
  d.count = static_cast<int>(end - begin);
  d.first_us = times_us[begin];
  d.last_us = times_us[end - 1];
  (before ? d.before : d.after) = d.count;
  return d;
}

DroppedRows Merge(const DroppedRows& a, const DroppedRows& b) {
  if (a.count == 0) return b;
  if (b.count == 0) return a;
  DroppedRows d = a;
  d.count += b.count;
  d.last_us = b.last_us;
  d.before += b.before;
  d.after += b.after;
  return d;
}

}  // namespace

GroundTruthRows ReadGroundTruthRows(const std::string& gt_root, const std::string& sequence,
                                    GroundTruthPoses poses) {
  if (poses == GroundTruthPoses::kRadar) {
    const std::string file = GroundTruthPosesFile(gt_root, sequence);
    return RadarGroundTruth(ReadPosesCsv(file), file);
  }
  const fs::path dir = SequenceFolder(gt_root, sequence);
  const fs::path lidar = dir / "applanix" / "lidar_poses.csv";
  const fs::path camera = dir / "applanix" / "camera_poses.csv";
  const fs::path calib = dir / "calib" / "T_applanix_lidar.txt";
  for (const fs::path& f : {lidar, camera, calib}) {
    if (!fs::is_regular_file(f)) {
      throw DataError(f.string(), 0,
                      "not found: SE(3) ground truth as the devkit reads it (--gt_poses lidar) "
                      "needs applanix/lidar_poses.csv, applanix/camera_poses.csv and "
                      "calib/T_applanix_lidar.txt");
    }
  }
  std::vector<GroundTruthPose> rows = ReadPosesCsv(lidar.string());
  const std::vector<GroundTruthPose> cam = ReadPosesCsv(camera.string());
  GroundTruthRows g;
  g.poses = GroundTruthPoses::kLidar;
  g.file = lidar.string();
  g.file_rows = rows.size();
  g.T_frame_sensor = ReadCalibTxt(calib.string());
  // numpy.searchsorted(times, t) with side "left": the first row at or after t.
  const auto first_at = [&](Time_us t) {
    return static_cast<size_t>(
        std::lower_bound(rows.begin(), rows.end(), t,
                         [](const GroundTruthPose& r, Time_us v) { return r.t_us < v; }) -
        rows.begin());
  };
  g.crop_begin = first_at(cam.front().t_us);
  g.crop_end = std::max(g.crop_begin, first_at(cam.back().t_us));
  if (g.crop_end - g.crop_begin < 2) {
    throw DataError(lidar.string(), 0,
                    std::to_string(g.crop_end - g.crop_begin) + " rows lie in the time span " +
                        std::to_string(cam.front().t_us) + " .. " +
                        std::to_string(cam.back().t_us) + " us of " + camera.string() +
                        "; at least 2 are needed");
  }
  g.rows.assign(rows.begin() + static_cast<std::ptrdiff_t>(g.crop_begin),
                rows.begin() + static_cast<std::ptrdiff_t>(g.crop_end));
  return g;
}

SequenceEvaluation EvaluateSequence(const std::vector<GroundTruthPose>& gt,
                                    const std::vector<StampedPose>& pred,
                                    const EvaluationOptions& options, const std::string& pred_name,
                                    const std::string& gt_name) {
  return EvaluateSequence(RadarGroundTruth(gt, gt_name), pred, options, pred_name);
}

SequenceEvaluation EvaluateSequence(const GroundTruthRows& gt, const std::vector<StampedPose>& pred,
                                    const EvaluationOptions& options,
                                    const std::string& pred_name) {
  const std::string& gt_name = gt.file.empty() ? std::string("ground truth") : gt.file;
  std::vector<Time_us> gt_times, pred_times;
  gt_times.reserve(gt.rows.size());
  pred_times.reserve(pred.size());
  for (const auto& g : gt.rows) gt_times.push_back(g.t_us);
  for (const auto& p : pred) pred_times.push_back(p.t_us);

  SequenceEvaluation ev;
  ev.pred_file = pred_name;
  ev.gt_file = gt_name;
  ev.mode = options.mode;
  ev.pairing = options.pairing;
  std::vector<size_t> gt_index, pred_index;
  if (options.pairing == RowPairing::kTime) {
    TimestampMatch match = MatchTimestamps(gt_times, pred_times, options.match_tolerance_us);
    gt_index = std::move(match.gt_index);
    pred_index = std::move(match.pred_index);
    ev.pred_dropped = match.pred_dropped;
    ev.gt_unmatched = match.gt_unmatched;
  } else {
    if (options.match_tolerance_us < 0) throw ConfigError("match tolerance must be >= 0 us");
    // The devkit: a prediction of another length is cut to the crop's rows (Python slicing).
    size_t begin = 0, end = pred.size();
    if (pred.size() != gt.rows.size()) {
      begin = std::min(gt.crop_begin, pred.size());
      end = std::min(gt.crop_end, pred.size());
    }
    const size_t n = std::min(end - begin, gt.rows.size());
    for (size_t k = 0; k < n; ++k) {
      gt_index.push_back(k);
      pred_index.push_back(begin + k);
      if (std::abs(pred_times[begin + k] - gt_times[k]) > options.match_tolerance_us) {
        if (ev.index_pairs_off_in_time++ == 0) {
          ev.first_off_row = static_cast<int>(k);
          ev.first_off_pred_us = pred_times[begin + k];
          ev.first_off_gt_us = gt_times[k];
        }
      }
    }
    ev.pred_dropped = Merge(RangeDropped(pred_times, 0, begin, true),
                            RangeDropped(pred_times, begin + n, pred.size(), false));
    ev.gt_unmatched = RangeDropped(gt_times, n, gt.rows.size(), false);
  }
  ev.num_matched = static_cast<int>(gt_index.size());
  if (ev.num_matched < 2) {
    throw DataError(
        pred_name, 0,
        options.pairing == RowPairing::kTime
            ? std::to_string(ev.num_matched) + " of " + std::to_string(pred.size()) +
                  " prediction rows have a ground-truth row at the same time (tolerance " +
                  std::to_string(options.match_tolerance_us) + " us) in " + gt_name +
                  "; at least 2 are needed"
            : "pairing by index: " + std::to_string(ev.num_matched) + " row pairs with the " +
                  std::to_string(gt.rows.size()) + " ground-truth rows of " + gt_name +
                  "; at least 2 are needed");
  }

  std::vector<Matrix4d> T_gt_k_i, T_pred_k_i;
  if (options.pairing == RowPairing::kTime) {
    for (size_t m = 0; m < gt_index.size(); ++m) {
      T_gt_k_i.push_back(GroundTruthToT_k_i(gt.rows[gt_index[m]], options.mode, gt.T_frame_sensor));
      T_pred_k_i.push_back(EnforceOrthogonality(pred[pred_index[m]].T_k_0));
    }
  } else {
    // The devkit's segments run over every ground-truth row; the rows a short prediction lacks
    // are padded, and a segment that reaches one is the devkit's IndexError (below).
    for (const auto& g : gt.rows) {
      T_gt_k_i.push_back(GroundTruthToT_k_i(g, options.mode, gt.T_frame_sensor));
    }
    for (const size_t i : pred_index) T_pred_k_i.push_back(EnforceOrthogonality(pred[i].T_k_0));
    T_pred_k_i.resize(T_gt_k_i.size(), T_pred_k_i.back());
  }
  const std::vector<SegmentError> segments =
      CalcSequenceErrors(T_gt_k_i, T_pred_k_i, options.mode, options.kitti);
  if (options.pairing == RowPairing::kIndex) {
    for (const SegmentError& s : segments) {
      if (s.last_frame < ev.num_matched) continue;
      throw DataError(pred_name, 0,
                      "pairing by index (as the devkit): " + std::to_string(ev.num_matched) +
                          " prediction rows pair with the " + std::to_string(gt.rows.size()) +
                          " ground-truth rows of " + gt_name + " (rows " +
                          std::to_string(gt.crop_begin) + " .. " + std::to_string(gt.crop_end - 1) +
                          " of " + std::to_string(gt.file_rows) + "), and the segment from row " +
                          std::to_string(s.first_frame) + " to row " +
                          std::to_string(s.last_frame) +
                          " has no prediction row at its end (the devkit stops there with an "
                          "IndexError). Write one row per ground-truth row.");
    }
  }
  if (segments.empty()) {
    const std::vector<double> dist = TrajectoryDistances(T_gt_k_i);
    const double shortest =
        options.kitti.lengths_m.empty()
            ? 0.0
            : *std::min_element(options.kitti.lengths_m.begin(), options.kitti.lengths_m.end());
    throw DataError(pred_name, 0,
                    "no evaluation segment fits: the matched ground-truth path is " +
                        std::to_string(dist.back()) + " m long, the shortest segment is " +
                        std::to_string(shortest) + " m");
  }
  ev.stats = GetStats(segments, options.kitti);
  return ev;
}

EvaluationReport AggregateEvaluations(std::vector<SequenceEvaluation> sequences,
                                      const RouteTable& routes, const EvaluationOptions& options) {
  EvaluationReport report;
  report.mode = options.mode;
  report.pairing = options.pairing;
  report.lengths_m = options.kitti.lengths_m;
  for (auto& s : sequences) s.route = routes.RouteOf(s.gt_sequence);
  report.sequences = std::move(sequences);

  std::vector<double> t, r;
  for (const auto& s : report.sequences) {
    t.push_back(s.stats.t_err_percent);
    r.push_back(s.stats.r_err_deg_per_m);
  }
  // np.mean over the sequences: a NaN sequence makes the average NaN, as in the devkit.
  auto mean = [](const std::vector<double>& v) {
    if (v.empty()) return kNaN;
    double sum = 0.0;
    for (const double x : v) sum += x;
    return sum / static_cast<double>(v.size());
  };
  report.t_err_percent = mean(t);
  report.r_err_deg_per_m = mean(r);

  for (size_t j = 0; j < report.lengths_m.size(); ++j) {
    std::vector<double> tj, rj;
    for (const auto& s : report.sequences) {
      if (j < s.stats.t_err_percent_per_length.size()) {
        tj.push_back(s.stats.t_err_percent_per_length[j]);
        rj.push_back(s.stats.r_err_deg_per_m_per_length[j]);
      }
    }
    report.t_err_percent_per_length.push_back(FiniteMean(tj));
    report.r_err_deg_per_m_per_length.push_back(FiniteMean(rj));
  }

  std::vector<std::string> order = routes.routes;
  order.push_back("unknown");
  std::vector<double> route_t, route_r;
  for (const std::string& name : order) {
    RouteAverage ra;
    ra.route = name;
    std::vector<double> rt, rr;
    for (const auto& s : report.sequences) {
      if (s.route != name) continue;
      rt.push_back(s.stats.t_err_percent);
      rr.push_back(s.stats.r_err_deg_per_m);
    }
    if (rt.empty()) continue;
    ra.num_sequences = static_cast<int>(rt.size());
    ra.t_err_percent = mean(rt);
    ra.r_err_deg_per_m = mean(rr);
    route_t.push_back(ra.t_err_percent);
    route_r.push_back(ra.r_err_deg_per_m);
    report.routes.push_back(ra);
  }
  report.route_mean_t_err_percent = mean(route_t);
  report.route_mean_r_err_deg_per_m = mean(route_r);
  return report;
}

std::string GroundTruthSequenceName(const std::string& pred_stem) {
  return pred_stem.substr(0, pred_stem.find('_'));
}

EvaluationReport RunEvaluation(const EvaluationRequest& request) {
  const fs::path pred_dir(request.pred_dir);
  if (request.pred_dir.empty()) throw ConfigError("evaluate: no prediction folder given (--pred)");
  if (request.gt_root.empty())
    throw ConfigError(
        "evaluate: no ground truth given (--gt: a dataset root or a sequence folder)");
  if (request.gt_poses == GroundTruthPoses::kLidar && request.options.mode == OdometryMode::kSE2) {
    throw ConfigError(
        "evaluate: se2 is judged on radar_poses.csv (the devkit's radar benchmark); lidar "
        "poses are for se3");
  }
  if (!fs::is_directory(pred_dir)) {
    throw DataError(request.pred_dir, 0, "prediction folder not found");
  }
  if (!fs::is_directory(request.gt_root)) {
    throw DataError(request.gt_root, 0, "ground-truth folder not found");
  }

  std::vector<std::string> stems = request.sequences;
  if (stems.empty()) {
    for (const auto& entry : fs::directory_iterator(pred_dir)) {
      if (entry.is_regular_file() && entry.path().extension() == ".txt") {
        stems.push_back(entry.path().stem().string());
      }
    }
    std::sort(stems.begin(), stems.end());
    if (stems.empty()) {
      throw DataError(request.pred_dir, 0, "no <sequence>.txt prediction files in this folder");
    }
  }

  const RouteTable routes =
      request.routes_file.empty() ? RouteTable{} : ReadRouteTable(request.routes_file);

  std::vector<SequenceEvaluation> evaluations;
  for (const std::string& stem : stems) {
    const fs::path pred_file = pred_dir / (stem + ".txt");
    if (!fs::is_regular_file(pred_file)) {
      throw DataError(pred_file.string(), 0, "missing prediction for sequence " + stem);
    }
    const std::string gt_seq = GroundTruthSequenceName(stem);
    const GroundTruthRows gt = ReadGroundTruthRows(request.gt_root, gt_seq, request.gt_poses);
    const std::vector<StampedPose> pred = ReadOdometryTxt(pred_file.string());
    SequenceEvaluation ev = EvaluateSequence(gt, pred, request.options, pred_file.string());
    ev.sequence = stem;
    ev.gt_sequence = gt_seq;
    evaluations.push_back(std::move(ev));
  }
  EvaluationReport report = AggregateEvaluations(std::move(evaluations), routes, request.options);
  report.gt_poses = request.gt_poses;
  return report;
}

}  // namespace threedro::core
