#include "solvers/bridged_scans.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "core/lie.hpp"

namespace threedro::solvers {
namespace {

// The skipped times sorted, each checked against the estimated rows' (sorted) times.
std::vector<core::Time_us> CheckedSkips(const std::vector<core::Time_us>& row_times_us,
                                        const std::vector<core::Time_us>& skipped_us) {
  if (row_times_us.empty()) {
    throw std::invalid_argument("bridging skipped scans: no estimated row");
  }
  std::vector<core::Time_us> skips = skipped_us;
  std::sort(skips.begin(), skips.end());
  for (size_t i = 0; i < skips.size(); ++i) {
    if ((i > 0 && skips[i] == skips[i - 1]) ||
        std::binary_search(row_times_us.begin(), row_times_us.end(), skips[i])) {
      throw std::invalid_argument("bridging skipped scans: time " + std::to_string(skips[i]) +
                                  " us already has a row");
    }
  }
  return skips;
}

// Index of the first row after t (rows sorted, t not among them).
size_t FirstAfter(const std::vector<core::Time_us>& times_us, core::Time_us t_us) {
  return static_cast<size_t>(std::upper_bound(times_us.begin(), times_us.end(), t_us) -
                             times_us.begin());
}

}  // namespace

std::vector<core::VelocityRecord> BridgeVelocityRecords(
    const std::vector<core::VelocityRecord>& records,
    const std::vector<core::Time_us>& skipped_us) {
  std::vector<core::Time_us> times;
  times.reserve(records.size());
  for (const auto& r : records) times.push_back(r.scan_us);
  const std::vector<core::Time_us> skips = CheckedSkips(times, skipped_us);
  std::vector<core::VelocityRecord> out;
  out.reserve(records.size() + skips.size());
  size_t next = 0;  // next estimated record to copy
  for (const core::Time_us t : skips) {
    const size_t after = FirstAfter(times, t);
    for (; next < after; ++next) out.push_back(records[next]);
    const core::VelocityRecord* a = after > 0 ? &records[after - 1] : nullptr;
    const core::VelocityRecord* b = after < records.size() ? &records[after] : nullptr;
    core::VelocityRecord r;
    r.scan_us = t;
    r.bridged = true;
    if (a && b) {
      const double s =
          static_cast<double>(t - a->scan_us) / static_cast<double>(b->scan_us - a->scan_us);
      r.v_mps = (1.0 - s) * a->v_mps + s * b->v_mps;
    } else {
      r.v_mps = (a ? a : b)->v_mps;
    }
    // The span of the nearer estimated scan, moved to this scan's time.
    const core::VelocityRecord& near = (a && (!b || t - a->scan_us <= b->scan_us - t)) ? *a : *b;
    r.first_azimuth_us = t + (near.first_azimuth_us - near.scan_us);
    r.last_azimuth_us = t + (near.last_azimuth_us - near.scan_us);
    // Earlier bridged rows of the same gap count as neighbours too.
    const core::Time_us lo =
        !out.empty() && out.back().scan_us < t ? out.back().last_azimuth_us : r.first_azimuth_us;
    const core::Time_us hi = b ? b->first_azimuth_us : r.last_azimuth_us;
    r.first_azimuth_us = std::max(r.first_azimuth_us, lo);
    r.last_azimuth_us = std::min(r.last_azimuth_us, hi);
    if (r.last_azimuth_us < r.first_azimuth_us) r.first_azimuth_us = r.last_azimuth_us = t;
    out.push_back(r);
  }
  for (; next < records.size(); ++next) out.push_back(records[next]);
  return out;
}

std::vector<core::StampedPose> BridgeStampedPoses(const std::vector<core::StampedPose>& poses,
                                                  const std::vector<core::Time_us>& skipped_us) {
  std::vector<core::Time_us> times;
  times.reserve(poses.size());
  for (const auto& p : poses) times.push_back(p.t_us);
  const std::vector<core::Time_us> skips = CheckedSkips(times, skipped_us);
  std::vector<core::StampedPose> out;
  out.reserve(poses.size() + skips.size());
  size_t next = 0;
  for (const core::Time_us t : skips) {
    const size_t after = FirstAfter(times, t);
    for (; next < after; ++next) out.push_back(poses[next]);
    if (poses.size() == 1) {
      out.push_back({t, poses.front().T_k_0});
      continue;
    }
    // The bracketing pair, or the nearest pair at either end (extrapolation).
    const size_t ib = std::clamp<size_t>(after, 1, poses.size() - 1);
    const core::StampedPose& a = poses[ib - 1];
    const core::StampedPose& b = poses[ib];
    const core::Matrix4d T_0_a = core::InverseSE3(a.T_k_0);
    const core::Matrix4d T_a_b = a.T_k_0 * core::InverseSE3(b.T_k_0);
    const double s = static_cast<double>(t - a.t_us) / static_cast<double>(b.t_us - a.t_us);
    const core::Matrix4d T_0_t = T_0_a * core::ExpSE3(s * core::LogSE3(T_a_b));
    out.push_back({t, core::InverseSE3(T_0_t)});
  }
  for (; next < poses.size(); ++next) out.push_back(poses[next]);
  return out;
}

}  // namespace threedro::solvers
