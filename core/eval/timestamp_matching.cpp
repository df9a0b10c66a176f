#include "core/eval/timestamp_matching.hpp"

#include "core/error.hpp"

namespace threedro::core {

namespace {

void AddDropped(DroppedRows* d, Time_us t_us) {
  if (d->count == 0) d->first_us = t_us;
  d->last_us = t_us;
  ++d->count;
}

}  // namespace

std::string DroppedRows::Describe() const {
  if (count == 0) return "none";
  return std::to_string(count) + (count == 1 ? " row" : " rows") +
         ", t = " + std::to_string(first_us) + " .. " + std::to_string(last_us) + " us";
}

TimestampMatch MatchTimestamps(const std::vector<Time_us>& gt_times_us,
                               const std::vector<Time_us>& pred_times_us, Time_us tolerance_us) {
  if (tolerance_us < 0) throw ConfigError("timestamp matching tolerance must be >= 0 us");
  TimestampMatch m;
  size_t i = 0, j = 0;
  while (i < gt_times_us.size() && j < pred_times_us.size()) {
    const Time_us a = gt_times_us[i], b = pred_times_us[j];
    if (a - b <= tolerance_us && b - a <= tolerance_us) {
      m.gt_index.push_back(i++);
      m.pred_index.push_back(j++);
    } else if (a < b) {
      AddDropped(&m.gt_unmatched, gt_times_us[i++]);
    } else {
      AddDropped(&m.pred_dropped, pred_times_us[j++]);
    }
  }
  for (; i < gt_times_us.size(); ++i) AddDropped(&m.gt_unmatched, gt_times_us[i]);
  for (; j < pred_times_us.size(); ++j) AddDropped(&m.pred_dropped, pred_times_us[j]);
  return m;
}

}  // namespace threedro::core
