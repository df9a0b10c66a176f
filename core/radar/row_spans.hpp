// Where the rows of a polar image may be non-zero: per row, bin spans [begin, end) in increasing
// order, outside which the row is +0.0f. Preprocess records them for its images from the blocks its
// blur computed (on Boreas-RT about 13 % of a row), so that the readers looking for non-zero pixels
// (the Doppler factor, the direct pixels, the local-map update) skip the rest of each row.
#pragma once

#include <algorithm>
#include <vector>

namespace threedro::core {

class RowSpans {
 public:
  // Unknown until Start ... Finish: a reader then visits whole rows.
  bool known() const { return known_; }
  int rows() const { return rows_; }

  // Unknown, with room for `rows` rows of up to max_spans spans each; every row has no span. With
  // keep_rows, when the rows and the room are as before, every row keeps its spans instead (read
  // them with RowCount and RowBounds until SetRow replaces them); returns whether they were kept.
  bool Start(int rows, int max_spans, bool keep_rows = false) {
    known_ = false;
    rows = std::max(rows, 0);
    max_spans = std::max(max_spans, 1);
    if (keep_rows && rows == rows_ && max_spans == max_spans_) return true;
    rows_ = rows;
    max_spans_ = max_spans;
    count_.assign(static_cast<size_t>(rows_), 0);
    bounds_.resize(static_cast<size_t>(rows_) * static_cast<size_t>(2 * max_spans_));
    return false;
  }
  // Row i's spans as last set (whether or not known() now): RowCount(i) pairs of bins
  // [RowBounds(i)[2 k], RowBounds(i)[2 k + 1]).
  int RowCount(int i) const { return count_[static_cast<size_t>(i)]; }
  const int* RowBounds(int i) const { return bounds_.data() + RowOffset(i); }
  // Row i's spans: [bounds[2 k] + offset, bounds[2 k + 1] + offset) for k < num_spans,
  // increasing. More than max_spans of them are stored as the one span that covers them all. Rows
  // may be set from different threads.
  void SetRow(int i, const int* bounds, int num_spans, int offset) {
    int* out = bounds_.data() + RowOffset(i);
    if (num_spans > max_spans_) {
      out[0] = bounds[0] + offset;
      out[1] = bounds[2 * num_spans - 1] + offset;
      count_[static_cast<size_t>(i)] = 1;
      return;
    }
    for (int k = 0; k < 2 * num_spans; ++k) out[k] = bounds[k] + offset;
    count_[static_cast<size_t>(i)] = std::max(num_spans, 0);
  }
  // Row i may be non-zero anywhere in [begin, end).
  void SetRowWhole(int i, int begin, int end) {
    const int b[2] = {begin, end};
    SetRow(i, b, end > begin ? 1 : 0, 0);
  }
  void Finish() { known_ = true; }
  // Back to unknown (after writing into the image).
  void Clear() { known_ = false; }

  // fn(begin, end) for each of row i's spans intersected with [lo, hi), in increasing order, or
  // fn(lo, hi) when the spans are unknown.
  template <typename Fn>
  void ForEach(int i, int lo, int hi, const Fn& fn) const {
    if (!known_) {
      if (hi > lo) fn(lo, hi);
      return;
    }
    const int* b = RowBounds(i);
    for (int k = 0; k < RowCount(i); ++k) {
      const int s = std::max(b[2 * k], lo), e = std::min(b[2 * k + 1], hi);
      if (e > s) fn(s, e);
    }
  }

  void swap(RowSpans& other) {
    std::swap(known_, other.known_);
    std::swap(rows_, other.rows_);
    std::swap(max_spans_, other.max_spans_);
    count_.swap(other.count_);
    bounds_.swap(other.bounds_);
  }

 private:
  size_t RowOffset(int i) const {
    return static_cast<size_t>(i) * static_cast<size_t>(2 * max_spans_);
  }

  bool known_ = false;
  int rows_ = 0;
  int max_spans_ = 1;
  std::vector<int> count_;   // per row
  std::vector<int> bounds_;  // per row, 2 * max_spans_ ints
};

}  // namespace threedro::core
