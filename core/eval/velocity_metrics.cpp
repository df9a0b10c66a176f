#include "core/eval/velocity_metrics.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace threedro::core {

VelocityJudgeTime ParseVelocityJudgeTime(const std::string& text) {
  if (text == "mid_scan") return VelocityJudgeTime::kMidScan;
  if (text == "scan_time") return VelocityJudgeTime::kScanTime;
  throw ConfigError("unknown velocity judging time '" + text + "' (mid_scan, scan_time)");
}

const char* VelocityJudgeTimeName(VelocityJudgeTime at) {
  return at == VelocityJudgeTime::kMidScan ? "mid_scan" : "scan_time";
}

Time_us VelocityJudgeTimeOf(const VelocityRecord& r, VelocityJudgeTime at) {
  if (at == VelocityJudgeTime::kScanTime) return r.scan_us;
  constexpr Time_us kMaxOffset_us = 1000000;
  if (r.last_azimuth_us < r.first_azimuth_us || r.first_azimuth_us < r.scan_us - kMaxOffset_us ||
      r.last_azimuth_us > r.scan_us + kMaxOffset_us) {
    throw DataError("velocity record of scan " + std::to_string(r.scan_us) + ": azimuth span [" +
                    std::to_string(r.first_azimuth_us) + ", " + std::to_string(r.last_azimuth_us) +
                    "] us is not a scan around its time; the mid-scan time needs it");
  }
  // Written so that it cannot overflow.
  return r.first_azimuth_us + (r.last_azimuth_us - r.first_azimuth_us) / 2;
}

bool GroundTruthBodyVelocityAt(const std::vector<GroundTruthPose>& gt, Time_us t_us,
                               const VelocityMetricsOptions& options, Eigen::Vector3d* v_mps,
                               bool* interpolated) {
  if (interpolated) *interpolated = false;
  if (gt.empty()) return false;
  // First row at or after t.
  const auto it = std::lower_bound(gt.begin(), gt.end(), t_us,
                                   [](const GroundTruthPose& p, Time_us t) { return p.t_us < t; });
  const Time_us tol = options.exact_tolerance_us;
  // Nearest of the two neighbouring rows within the tolerance.
  const GroundTruthPose* exact = nullptr;
  Time_us best = tol + 1;
  if (it != gt.end() && it->t_us - t_us < best) {
    best = it->t_us - t_us;
    exact = &*it;
  }
  if (it != gt.begin() && t_us - std::prev(it)->t_us < best) exact = &*std::prev(it);
  if (exact) {
    *v_mps = exact->v_sensor_mps();
    return true;
  }
  if (!options.interpolate || it == gt.begin() || it == gt.end()) return false;
  const GroundTruthPose& a = *std::prev(it);
  const GroundTruthPose& b = *it;
  // Interpolate in the body frame: in a steady turn the body velocity is constant while the ENU
  // velocity rotates with the vehicle (a linear ENU blend would shorten it); the body-frame blend
  // is exact for a constant body-frame acceleration.
  const double s = static_cast<double>(t_us - a.t_us) / static_cast<double>(b.t_us - a.t_us);
  *v_mps = (1.0 - s) * a.v_sensor_mps() + s * b.v_sensor_mps();
  if (interpolated) *interpolated = true;
  return true;
}

VelocityErrorStats EvaluateVelocity(const std::vector<VelocityRecord>& estimate,
                                    const std::vector<GroundTruthPose>& gt,
                                    const VelocityMetricsOptions& options) {
  if (options.exact_tolerance_us < 0) throw ConfigError("velocity tolerance must be >= 0 us");
  VelocityErrorStats stats;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum_sq = Eigen::Vector3d::Zero();
  for (const VelocityRecord& r : estimate) {
    // A bridged row is an interpolation of its neighbours, not an estimate: not judged.
    if (r.bridged) {
      ++stats.num_bridged;
      continue;
    }
    const Time_us t_us = VelocityJudgeTimeOf(r, options.at);
    Eigen::Vector3d v_gt;
    bool interpolated = false;
    if (!GroundTruthBodyVelocityAt(gt, t_us, options, &v_gt, &interpolated)) {
      DroppedRows& d = stats.dropped;
      if (d.count == 0) d.first_us = t_us;
      d.last_us = t_us;
      ++d.count;
      // Relative to the ground truth's time span.
      if (gt.empty() || t_us < gt.front().t_us) {
        ++d.before;
      } else if (t_us > gt.back().t_us) {
        ++d.after;
      } else {
        ++d.inside;
      }
      continue;
    }
    const Eigen::Vector3d e = r.v_mps - v_gt;
    const double planar = e.head<2>().norm();
    if (stats.num_used == 0 || planar > stats.max_planar_mps) {
      stats.max_planar_mps = planar;
      stats.max_planar_at_us = t_us;
    }
    sum += e;
    sum_sq += e.cwiseProduct(e);
    ++stats.num_used;
    if (interpolated) ++stats.num_interpolated;
  }
  if (stats.num_used == 0) {
    throw DataError("velocity evaluation: none of the " + std::to_string(estimate.size()) +
                    " records lies within the ground truth's time range" +
                    (stats.num_bridged ? " (" + std::to_string(stats.num_bridged) + " bridged)"
                                       : std::string()));
  }
  const double n = static_cast<double>(stats.num_used);
  stats.mean_mps = sum / n;
  stats.rmse_mps = (sum_sq / n).cwiseSqrt();
  return stats;
}

}  // namespace threedro::core
