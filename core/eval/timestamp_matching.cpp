#include "core/eval/timestamp_matching.hpp"

#include <algorithm>

#include "core/error.hpp"

namespace threedro::core {

namespace {

// Summarises the rows of `times` whose `matched` flag is false.
DroppedRows Summarise(const std::vector<Time_us>& times, const std::vector<bool>& matched) {
  DroppedRows d;
  size_t first_match = times.size(), last_match = 0;
  for (size_t k = 0; k < times.size(); ++k) {
    if (!matched[k]) continue;
    first_match = std::min(first_match, k);
    last_match = k;
  }
  for (size_t k = 0; k < times.size(); ++k) {
    if (matched[k]) continue;
    if (d.count == 0) d.first_us = times[k];
    d.last_us = times[k];
    ++d.count;
    if (k < first_match) {
      ++d.before;
    } else if (k > last_match) {
      ++d.after;
    } else {
      ++d.inside;
    }
  }
  return d;
}

}  // namespace

std::string DroppedRows::Describe() const {
  if (count == 0) return "none";
  return std::to_string(count) + (count == 1 ? " row (" : " rows (") + std::to_string(before) +
         " before, " + std::to_string(inside) + " inside, " + std::to_string(after) +
         " after the matched span), t = " + std::to_string(first_us) + " .. " +
         std::to_string(last_us) + " us";
}

TimestampMatch MatchTimestamps(const std::vector<Time_us>& gt_times_us,
                               const std::vector<Time_us>& pred_times_us, Time_us tolerance_us) {
  if (tolerance_us < 0) throw ConfigError("timestamp matching tolerance must be >= 0 us");
  TimestampMatch m;
  std::vector<bool> gt_used(gt_times_us.size(), false), pred_used(pred_times_us.size(), false);
  size_t i = 0, j = 0;
  while (i < gt_times_us.size() && j < pred_times_us.size()) {
    const Time_us a = gt_times_us[i], b = pred_times_us[j];
    if (a - b <= tolerance_us && b - a <= tolerance_us) {
      gt_used[i] = pred_used[j] = true;
      m.gt_index.push_back(i++);
      m.pred_index.push_back(j++);
    } else if (a < b) {
      ++i;
    } else {
      ++j;
    }
  }
  m.pred_dropped = Summarise(pred_times_us, pred_used);
  m.gt_unmatched = Summarise(gt_times_us, gt_used);
  return m;
}

}  // namespace threedro::core
