#include "core/eval/timestamp_matching.hpp"

#include <gtest/gtest.h>

#include "core/error.hpp"

namespace threedro::core {
namespace {

TEST(TimestampMatching, PairsEqualTimesAndReportsTheRest) {
  const std::vector<Time_us> gt = {100, 200, 300, 400, 500, 600};
  const std::vector<Time_us> pred = {50, 60, 200, 300, 450, 500, 700, 800};
  const TimestampMatch m = MatchTimestamps(gt, pred, 0);
  EXPECT_EQ(m.gt_index, (std::vector<size_t>{1, 2, 4}));
  EXPECT_EQ(m.pred_index, (std::vector<size_t>{2, 3, 5}));
  EXPECT_EQ(m.pred_dropped.count, 5);  // 50, 60, 450, 700, 800
  EXPECT_EQ(m.pred_dropped.first_us, 50);
  EXPECT_EQ(m.pred_dropped.last_us, 800);
  EXPECT_EQ(m.gt_unmatched.count, 3);  // 100, 400, 600
  EXPECT_EQ(m.gt_unmatched.first_us, 100);
  EXPECT_EQ(m.gt_unmatched.last_us, 600);
  EXPECT_EQ(m.pred_dropped.before, 2);
  EXPECT_EQ(m.pred_dropped.inside, 1);
  EXPECT_EQ(m.pred_dropped.after, 2);
  EXPECT_EQ(m.gt_unmatched.before, 1);
  EXPECT_EQ(m.gt_unmatched.inside, 1);
  EXPECT_EQ(m.gt_unmatched.after, 1);
  EXPECT_EQ(m.pred_dropped.Describe(),
            "5 rows (2 before, 1 inside, 2 after the matched span), t = 50 .. 800 us");
  EXPECT_EQ(DroppedRows{}.Describe(), "none");
}

TEST(TimestampMatching, ToleranceIsInclusiveAndOneToOne) {
  const std::vector<Time_us> gt = {1000, 2000, 3000};
  const std::vector<Time_us> pred = {998, 2003, 2004, 3005};
  TimestampMatch m = MatchTimestamps(gt, pred, 0);
  EXPECT_TRUE(m.gt_index.empty());
  m = MatchTimestamps(gt, pred, 5);
  EXPECT_EQ(m.gt_index, (std::vector<size_t>{0, 1, 2}));
  EXPECT_EQ(m.pred_index, (std::vector<size_t>{0, 1, 3}));  // 2004 has no partner left
  EXPECT_EQ(m.pred_dropped.count, 1);
  EXPECT_EQ(m.pred_dropped.first_us, 2004);
  m = MatchTimestamps(gt, pred, 4);
  EXPECT_EQ(m.gt_index, (std::vector<size_t>{0, 1}));  // 3005 is 5 us off
  EXPECT_THROW(MatchTimestamps(gt, pred, -1), ConfigError);
}

TEST(TimestampMatching, EmptyInputs) {
  const TimestampMatch m = MatchTimestamps({}, {1, 2}, 0);
  EXPECT_TRUE(m.gt_index.empty());
  EXPECT_EQ(m.pred_dropped.count, 2);
  EXPECT_EQ(m.pred_dropped.before, 2);
  EXPECT_EQ(MatchTimestamps({1, 2, 3}, {}, 0).gt_unmatched.count, 3);
}

}  // namespace
}  // namespace threedro::core
