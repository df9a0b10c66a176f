// The row moments in ComputeRowMoments' documented order, as a plain loop: four interleaved sums
// of x - x[0], the tail into sum 0. The reference both the old-implementation test and the kernel
// tests compare against.
#pragma once

#include <algorithm>

#include "core/radar/row_filter.hpp"

namespace threedro::testing {

inline core::RowMoments PlainMoments(const float* x, int n) {
  const double shift = x[0];
  double s[4] = {0, 0, 0, 0}, q[4] = {0, 0, 0, 0};
  int c = 0;
  for (; c + 4 <= n; c += 4) {
    for (int k = 0; k < 4; ++k) {
      const double d = x[c + k] - shift;
      s[k] += d;
      q[k] += d * d;
    }
  }
  for (; c < n; ++c) {
    const double d = x[c] - shift;
    s[0] += d;
    q[0] += d * d;
  }
  const double sum = s[0] + s[1] + s[2] + s[3];
  const double sq = q[0] + q[1] + q[2] + q[3];
  core::RowMoments m;
  m.mean = shift + sum / n;
  m.var = n > 1 ? std::max(0.0, (sq - sum * sum / n) / (n - 1)) : 0.0;
  return m;
}

}  // namespace threedro::testing
