#include "core/eval/velocity_evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/error.hpp"
#include "core/eval/odometry_evaluation.hpp"
#include "core/io/csv_io.hpp"
#include "core/io/sequence.hpp"

namespace threedro::core {

namespace fs = std::filesystem;

VelocityReport RunVelocityEvaluation(const std::string& vel_dir, const std::string& gt_root,
                                     const std::vector<std::string>& sequences,
                                     const VelocityMetricsOptions& options) {
  if (!fs::is_directory(vel_dir)) throw DataError(vel_dir, 0, "velocity log folder not found");
  std::vector<std::string> stems = sequences;
  if (stems.empty()) {
    for (const auto& entry : fs::directory_iterator(vel_dir)) {
      if (entry.is_regular_file() && entry.path().extension() == ".csv") {
        stems.push_back(entry.path().stem().string());
      }
    }
    std::sort(stems.begin(), stems.end());
    if (stems.empty())
      throw DataError(vel_dir, 0, "no <sequence>.csv velocity logs in this folder");
  }
  VelocityReport report;
  report.at = options.at;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum_sq = Eigen::Vector3d::Zero();
  for (const std::string& stem : stems) {
    SequenceVelocityEvaluation ev;
    ev.sequence = stem;
    ev.vel_file = (fs::path(vel_dir) / (stem + ".csv")).string();
    const std::string gt_seq = GroundTruthSequenceName(stem);
    if (!fs::is_regular_file(ev.vel_file)) {
      throw DataError(ev.vel_file, 0, "missing velocity log for sequence " + stem);
    }
    ev.gt_file = GroundTruthPosesFile(gt_root, gt_seq);
    const std::vector<VelocityRecord> log = ReadVelocityCsv(ev.vel_file);
    const std::vector<GroundTruthPose> gt = ReadPosesCsv(ev.gt_file);
    try {
      ev.stats = EvaluateVelocity(log, gt, options);
    } catch (const DataError& e) {
      throw DataError(ev.vel_file, 0, e.what());
    }
    const double n = ev.stats.num_used;
    sum += ev.stats.mean_mps * n;
    sum_sq += ev.stats.rmse_mps.cwiseProduct(ev.stats.rmse_mps) * n;
    report.num_used += ev.stats.num_used;
    report.sequences.push_back(std::move(ev));
  }
  report.mean_mps = sum / report.num_used;
  report.rmse_mps = (sum_sq / report.num_used).cwiseSqrt();
  return report;
}

std::string FormatVelocityTable(const VelocityReport& report) {
  size_t w = 10;
  for (const auto& s : report.sequences) w = std::max(w, s.sequence.size() + 2);
  auto row = [&](const std::string& name, const Eigen::Vector3d& rmse, const Eigen::Vector3d& mean,
                 double max_planar, int n, const std::string& tail) {
    char buf[320];
    std::snprintf(buf, sizeof(buf),
                  "%-*s %8.4f %8.4f %8.4f   %8.4f %8.4f %8.4f   %8.4f %8.4f  %7d  ",
                  static_cast<int>(w), name.c_str(), rmse.x(), rmse.y(), rmse.z(), mean.x(),
                  mean.y(), mean.z(), std::hypot(rmse.x(), rmse.y()), max_planar, n);
    std::string line = std::string(buf) + tail;
    line.erase(line.find_last_not_of(' ') + 1);
    return line + "\n";
  };
  std::string out = "body-velocity error (estimate - ground truth) of the radar frame [m/s], ";
  out += report.at == VelocityJudgeTime::kMidScan
             ? "ground truth at mid-scan ((first + last azimuth time) / 2)\n"
             : "ground truth at the scan (file-name) time\n";
  char head[320];
  std::snprintf(head, sizeof(head), "%-*s %8s %8s %8s   %8s %8s %8s   %8s %8s  %7s  %s\n",
                static_cast<int>(w), "sequence", "rmse x", "rmse y", "rmse z", "mean x", "mean y",
                "mean z", "rmse xy", "max xy", "scans", "dropped");
  out += head;
  double max_planar = 0.0;
  for (const auto& s : report.sequences) {
    max_planar = std::max(max_planar, s.stats.max_planar_mps);
    out += row(s.sequence, s.stats.rmse_mps, s.stats.mean_mps, s.stats.max_planar_mps,
               s.stats.num_used,
               s.stats.dropped.Describe() +
                   (s.stats.num_interpolated
                        ? "; " + std::to_string(s.stats.num_interpolated) + " interpolated"
                        : "") +
                   (s.stats.num_bridged
                        ? "; " + std::to_string(s.stats.num_bridged) + " bridged (not judged)"
                        : ""));
  }
  out += row("all", report.rmse_mps, report.mean_mps, max_planar, report.num_used, "");
  return out;
}

}  // namespace threedro::core
