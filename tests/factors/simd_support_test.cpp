// The set-up of the direct and Doppler factors collects pixels 8 at a time: the marks must be
// exactly those of the scalar tests, in ascending order, for every start, length and tail.
#include "factors/simd_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace threedro::factors {
namespace {

TEST(SimdSupport, ForEachMarkedFindsWhatTheScalarTestsFind) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<float> x(300, 0.0f);
  for (float& v : x) {
    const unsigned k = rng() % 10;
    v = k < 6 ? 0.0f : u(rng);  // mostly zeros, as in a preprocessed image
  }
  x[5] = -0.0f;
  x[17] = std::numeric_limits<float>::quiet_NaN();
  x[18] = std::numeric_limits<float>::infinity();
  x[40] = -std::numeric_limits<float>::infinity();
  x[41] = std::numeric_limits<float>::denorm_min();
  auto nonzero = [](float v) { return v != 0.0f; };
  auto positive = [](float v) { return v > 0.0f; };
  for (int begin = 0; begin < 20; ++begin) {
    for (int end = begin; end <= static_cast<int>(x.size()); end += 7) {
      std::vector<int> want_nz, want_pos, got_nz, got_pos;
      for (int j = begin; j < end; ++j) {
        if (nonzero(x[j])) want_nz.push_back(j);
        if (positive(x[j])) want_pos.push_back(j);
      }
      ForEachMarked(x.data(), begin, end, NonZeroMask8, nonzero,
                    [&](int j) { got_nz.push_back(j); });
      ForEachMarked(x.data(), begin, end, PositiveMask8, positive,
                    [&](int j) { got_pos.push_back(j); });
      ASSERT_EQ(got_nz, want_nz) << begin << " " << end;
      ASSERT_EQ(got_pos, want_pos) << begin << " " << end;
    }
  }
}

}  // namespace
}  // namespace threedro::factors
