#include "core/radar/row_spans.hpp"

#include <gtest/gtest.h>

#include <utility>
#include <vector>

namespace threedro::core {
namespace {

std::vector<std::pair<int, int>> Visit(const RowSpans& s, int i, int lo, int hi) {
  std::vector<std::pair<int, int>> out;
  s.ForEach(i, lo, hi, [&](int b, int e) { out.emplace_back(b, e); });
  return out;
}

using Spans = std::vector<std::pair<int, int>>;

TEST(RowSpans, UnknownVisitsTheWholeInterval) {
  RowSpans s;
  EXPECT_FALSE(s.known());
  EXPECT_EQ(Visit(s, 3, 10, 20), (Spans{{10, 20}}));
  EXPECT_TRUE(Visit(s, 3, 20, 20).empty());
  s.Start(4, 3);  // sized, still unknown until Finish
  EXPECT_FALSE(s.known());
  EXPECT_EQ(Visit(s, 0, 0, 5), (Spans{{0, 5}}));
}

TEST(RowSpans, KnownSpansAreOffsetAndClipped) {
  RowSpans s;
  s.Start(3, 4);
  const int b[] = {0, 32, 64, 100};
  s.SetRow(0, b, 2, 10);  // [10, 42), [74, 110)
  s.SetRowWhole(1, 5, 9);
  s.Finish();
  ASSERT_TRUE(s.known());
  EXPECT_EQ(Visit(s, 0, 0, 1000), (Spans{{10, 42}, {74, 110}}));
  EXPECT_EQ(Visit(s, 0, 20, 80), (Spans{{20, 42}, {74, 80}}));
  EXPECT_EQ(Visit(s, 0, 42, 74), Spans{});
  EXPECT_EQ(Visit(s, 1, 0, 100), (Spans{{5, 9}}));
  EXPECT_EQ(Visit(s, 2, 0, 100), Spans{});  // a row never set has no span: all zero
  s.Clear();
  EXPECT_EQ(Visit(s, 2, 0, 100), (Spans{{0, 100}}));
}

TEST(RowSpans, MoreSpansThanRoomBecomeOneCoveringSpan) {
  RowSpans s;
  s.Start(1, 2);
  const int b[] = {1, 2, 5, 6, 9, 12};
  s.SetRow(0, b, 3, 0);
  s.Finish();
  EXPECT_EQ(Visit(s, 0, 0, 100), (Spans{{1, 12}}));
}

TEST(RowSpans, SwapExchangesEverything) {
  RowSpans a, b;
  a.Start(2, 1);
  a.SetRowWhole(1, 3, 4);
  a.Finish();
  a.swap(b);
  EXPECT_FALSE(a.known());
  ASSERT_TRUE(b.known());
  EXPECT_EQ(b.rows(), 2);
  EXPECT_EQ(Visit(b, 1, 0, 10), (Spans{{3, 4}}));
}

}  // namespace
}  // namespace threedro::core
