// Pairs the rows of a prediction with the ground-truth rows of the same time, and reports what
// could not be paired. The devkit itself assumes equal row counts (and crops by index); matching by
// time instead makes a prediction that skips, adds or trims scans evaluate on the right poses.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "core/types.hpp"

namespace threedro::core {

// Rows of one side that found no partner.
struct DroppedRows {
  int count = 0;
  Time_us first_us = 0;  // time range of the dropped rows (meaningful when count > 0)
  Time_us last_us = 0;
  // Where they lie relative to the matched rows: before the first pair, between pairs (gaps),
  // after the last pair (all count as `before` when nothing matched).
  int before = 0;
  int inside = 0;
  int after = 0;
  // "none" or "N rows (b before, i inside, a after the matched span), t = first .. last us".
  std::string Describe() const;
};

struct TimestampMatch {
  // Index pairs, increasing in both.
  std::vector<size_t> gt_index;
  std::vector<size_t> pred_index;
  DroppedRows pred_dropped;  // prediction rows with no ground-truth row at their time
  DroppedRows gt_unmatched;  // ground-truth rows the prediction does not cover
};

// Matches two strictly increasing time lists: times a and b pair when |a - b| <= tolerance_us,
// each row at most once (a merge walk). tolerance_us must be below half the row spacing for the
// pairing to be unambiguous; the evaluator's default is 0 (exact microsecond match).
// Throws ConfigError for a negative tolerance.
TimestampMatch MatchTimestamps(const std::vector<Time_us>& gt_times_us,
                               const std::vector<Time_us>& pred_times_us, Time_us tolerance_us);

}  // namespace threedro::core
