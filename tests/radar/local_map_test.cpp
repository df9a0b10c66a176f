#include "core/radar/local_map.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <random>
#include <vector>

#include "core/radar/local_map_kernel.hpp"

namespace threedro::core {
namespace {

constexpr int kRows = 400;
constexpr int kBins = 1200;
constexpr double kRes = 0.0596;

// A polar image with one bright patch at (row, bin), identical sensor poses for every row.
struct Scene {
  MatrixXfRow image = MatrixXfRow::Zero(kRows, kBins);
  PlacedScan placed(const Pose2& T) const {
    PlacedScan s;
    s.image = &image;
    s.resolution_m = kRes;
    s.T_world_sensor.assign(kRows, T);
    return s;
  }
};

LocalMapConfig SmallMap() {
  LocalMapConfig c;
  c.max_range_m = 80.0;
  c.recentre_margin_m = 5.0;
  return c;
}

TEST(LocalMap, PointLandsWhereThePolarConventionSays) {
  Scene sc;
  const int row = 50, bin = 500;  // azimuth 50 * 2pi/400, range 500 * res
  sc.image.block(row - 1, bin - 2, 3, 5).setConstant(1.0f);
  const Pose2 T{0.3, Eigen::Vector2d(2.0, -1.0)};
  LocalMap map(SmallMap());
  map.Update(sc.placed(T), T);
  const double a = row * 2.0 * M_PI / kRows, r = bin * kRes;
  const Eigen::Vector2d p = T * Eigen::Vector2d(r * std::cos(a), r * std::sin(a));
  EXPECT_NEAR(map.RawAt(p), 1.0f, 0.05f);
  // Nothing half a metre away along range, and nothing at the mirrored azimuth.
  const Eigen::Vector2d q = T * Eigen::Vector2d((r + 0.5) * std::cos(a), (r + 0.5) * std::sin(a));
  EXPECT_EQ(map.RawAt(q), 0.0f);
  EXPECT_EQ(map.RawAt(T * Eigen::Vector2d(r * std::cos(a), -r * std::sin(a))), 0.0f);
}

TEST(LocalMap, DopplerShiftMovesTheSampledRange) {
  Scene sc;
  sc.image.middleCols(499, 3).setConstant(1.0f);  // a ring at the measured range 500 * res
  PlacedScan s = sc.placed(Pose2{});
  s.range_shift_m.assign(kRows, 0.6);  // measured = true + 0.6: the true ring is 0.6 m nearer
  LocalMap map(SmallMap());
  map.Update(s, Pose2{});
  const double r_true = 500 * kRes - 0.6;
  EXPECT_GT(map.RawAt(Eigen::Vector2d(r_true, 0.0)), 0.9f);
  EXPECT_EQ(map.RawAt(Eigen::Vector2d(r_true + 0.6, 0.0)), 0.0f);
}

// With the image's spans the update visits only the bins inside them: the same grid as a visit
// of whole rows when the spans hold every non-zero pixel, and no trace of a patch left outside.
TEST(LocalMap, SpansGiveTheWholeRowsGrid) {
  Scene sc;
  sc.image.block(40, 300, 6, 20).setConstant(0.7f);
  sc.image.block(200, 800, 3, 40).setConstant(1.0f);
  sc.image.block(201, 100, 1, 1).setConstant(0.4f);
  RowSpans spans;
  spans.Start(kRows, 2);
  const int near_patch[] = {100, 101, 800, 840};
  for (int i = 40; i < 46; ++i) spans.SetRowWhole(i, 290, 330);
  for (int i = 200; i < 203; ++i)
    spans.SetRow(i, near_patch + (i == 201 ? 0 : 2), i == 201 ? 2 : 1, 0);
  spans.Finish();
  const Pose2 T{0.2, Eigen::Vector2d(1.0, 0.5)};
  LocalMap whole(SmallMap()), with_spans(SmallMap());
  whole.Update(sc.placed(T), T);
  PlacedScan placed = sc.placed(T);
  placed.image_spans = &spans;
  with_spans.Update(placed, T);
  ASSERT_EQ(whole.raw().total(), with_spans.raw().total());
  EXPECT_EQ(
      std::memcmp(whole.raw().data, with_spans.raw().data, whole.raw().total() * sizeof(float)), 0);
  EXPECT_GT(cv::norm(whole.raw(), cv::NORM_INF), 0.5);
  // Spans that leave the first patch out: it is not mapped.
  RowSpans partial;
  partial.Start(kRows, 1);
  for (int i = 200; i < 203; ++i) partial.SetRowWhole(i, 0, kBins);
  partial.Finish();
  placed.image_spans = &partial;
  LocalMap some(SmallMap());
  some.Update(placed, T);
  const double a = 42 * 2.0 * M_PI / kRows, r = 310 * kRes;
  const Eigen::Vector2d p = T * Eigen::Vector2d(r * std::cos(a), r * std::sin(a));
  EXPECT_GT(whole.RawAt(p), 0.5f);
  EXPECT_EQ(some.RawAt(p), 0.0f);
}

TEST(LocalMap, LowPassFilterAndRenormalisedBlur) {
  Scene sc;
  sc.image.middleCols(299, 3).setConstant(1.0f);
  LocalMap map(SmallMap());
  map.Update(sc.placed(Pose2{}), Pose2{});
  const Eigen::Vector2d p(0.0, 300 * kRes);
  const float v0 = map.RawAt(p);
  EXPECT_GT(v0, 0.9f);
  Scene empty;
  map.Update(empty.placed(Pose2{}), Pose2{});
  EXPECT_NEAR(map.RawAt(p), 0.9f * v0, 1e-5f);  // alpha = 0.1
  // The registration copy is blurred (wider) and renormalised to the raw maximum.
  double raw_max, blur_max;
  cv::minMaxLoc(map.raw(), nullptr, &raw_max);
  cv::minMaxLoc(map.blurred(), nullptr, &blur_max);
  EXPECT_LT(blur_max, raw_max);
  // Stored grids carry the lazy decay: true = decay() * stored.
  EXPECT_NEAR(map.RegistrationView().scale * blur_max, map.decay() * raw_max, 1e-6);
  EXPECT_GT(map.RegistrationAt(p + Eigen::Vector2d(0.1, 0.1)), 0.0f);
  // Cells nearer than min_range are never touched.
  EXPECT_EQ(map.RawAt(Eigen::Vector2d(1.0, 1.0)), 0.0f);
}

// A scan that is non-zero everywhere, taken while moving, turning and with alternating Doppler
// shifts, must land exactly once in every cell of the update annulus: the gaps between rows
// partition the plane. Turning left, the end of the scan overlaps its start (kept once); turning
// right, the beam misses a wedge of the scan's yaw change (left untouched, never doubled).
TEST(LocalMap, UniformScanLandsOnceInEveryAnnulusCell) {
  for (const double yaw_per_row : {0.3e-3, -0.3e-3}) {
    Scene sc;
    sc.image.setConstant(1.0f);
    LocalMapConfig c = SmallMap();
    c.update_range_m = 60.0;
    LocalMap map(c);
    PlacedScan s = sc.placed(Pose2{});
    for (int i = 0; i < kRows; ++i) {
      s.T_world_sensor[i].yaw_rad = yaw_per_row * i;              // 0.12 rad over the scan
      s.T_world_sensor[i].r_m = Eigen::Vector2d(0.012 * i, 0.0);  // 4.8 m over the scan
    }
    s.range_shift_m.resize(kRows);
    for (int i = 0; i < kRows; ++i) s.range_shift_m[i] = i % 2 ? 0.4 : -0.4;
    const Pose2 centre = s.T_world_sensor[kRows / 2];
    map.Update(s, centre);
    const cv::Mat& raw = map.raw();
    int inside = 0, ones = 0, zeros = 0;
    for (int r = 0; r < raw.rows; ++r) {
      for (int col = 0; col < raw.cols; ++col) {
        const Eigen::Vector2d p = map.origin_m() + Eigen::Vector2d(r, col) * c.resolution_m;
        const double d = (p - centre.r_m).norm();
        const float v = raw.at<float>(r, col);
        if (d > c.min_range_m + 0.01 && d < c.update_range_m - 0.01) {
          ++inside;
          if (std::abs(v - 1.0f) <= 1e-6f) ++ones;
          if (v == 0.0f) ++zeros;
        } else if (d < c.min_range_m - 0.01 || d > c.update_range_m + 0.01) {
          EXPECT_EQ(v, 0.0f) << "outside the annulus at " << p.transpose();
        }
      }
    }
    EXPECT_GT(inside, 1000000);
    EXPECT_EQ(ones + zeros, inside) << "a cell was counted twice or partly";
    if (yaw_per_row > 0) {
      EXPECT_EQ(zeros, 0);
    } else {
      const double wedge = 0.12 / (2 * M_PI) * inside;  // the missed wedge
      EXPECT_GT(zeros, 0.5 * wedge);
      EXPECT_LT(zeros, 1.5 * wedge);
    }
  }
}

// Lazy decay (and its periodic fold into the grids) is the explicit low-pass filter: after scans
// s_0..s_N-1 a cell holds sum_k w_k m_k, m_k the cell of a fresh map given s_k alone.
TEST(LocalMap, LazyDecayIsTheExplicitLowPassFilter) {
  LocalMapConfig c = SmallMap();
  c.alpha = 0.5;  // the fold happens after 20 updates
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<Scene> scenes(26);
  for (auto& sc : scenes) {
    for (int k = 0; k < 4000; ++k) sc.image(rng() % kRows, rng() % kBins) = u(rng);
  }
  const Pose2 T{0.2, Eigen::Vector2d(1.0, 2.0)};
  LocalMap map(c);
  std::vector<std::unique_ptr<LocalMap>> single;
  for (auto& sc : scenes) {
    map.Update(sc.placed(T), T);
    single.push_back(std::make_unique<LocalMap>(c));
    single.back()->Update(sc.placed(T), T);
  }
  std::uniform_real_distribution<double> pos(-60.0, 60.0);
  int checked = 0;
  for (int k = 0; k < 20000; ++k) {
    const Eigen::Vector2d p = T.r_m + Eigen::Vector2d(pos(rng), pos(rng));
    double expected = 0.0;
    const int N = static_cast<int>(scenes.size());
    for (int j = 0; j < N; ++j) {
      const double w = (j == 0 ? 1.0 : c.alpha) * std::pow(1.0 - c.alpha, N - 1 - j);
      expected += w * single[j]->RawAt(p);
    }
    if (expected > 1e-3) ++checked;
    EXPECT_NEAR(map.RawAt(p), expected, 1e-5 + 1e-5 * expected);
  }
  EXPECT_GT(checked, 1000);
  EXPECT_LT(map.decay(), 1.0);
}

TEST(LocalMap, RecentreKeepsWorldContent) {
  Scene sc;
  sc.image.block(99, 598, 4, 5).setConstant(1.0f);
  LocalMap map(SmallMap());
  map.Update(sc.placed(Pose2{}), Pose2{});
  const double a = 100.5 * 2.0 * M_PI / kRows, r = 600 * kRes;
  const Eigen::Vector2d p(r * std::cos(a), r * std::sin(a));
  const float before = map.RawAt(p);
  ASSERT_GT(before, 0.5f);
  EXPECT_FALSE(map.Recentre(Eigen::Vector2d(3.0, -2.0)));  // within the margin
  EXPECT_TRUE(map.Recentre(Eigen::Vector2d(12.34, -7.0)));
  EXPECT_NEAR((map.centre_m() - Eigen::Vector2d(12.3, -7.0)).norm(), 0.0, 1e-9);
  EXPECT_FLOAT_EQ(map.RawAt(p), before);  // whole-cell shift: exact
}

// A recentre moves the grids' window inside larger buffers and copies only when the window would
// leave them: after every shift the grids must be exactly those of a plain copy,
// new(r, c) = old(r + dr, c + dc) with zeros taken in, over long walks in every direction (many
// window moves back to the buffer centre), a diagonal and a jump larger than the grid.
TEST(LocalMap, RecentreIsAPlainShiftOfTheGrids) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  Scene sc;
  for (int k = 0; k < 4000; ++k) sc.image(rng() % kRows, rng() % kBins) = u(rng);
  LocalMapConfig c = SmallMap();
  c.max_range_m = 20.0;  // a 501-cell grid, quick to compare after every shift
  LocalMap map(c);
  map.Update(sc.placed(Pose2{}), Pose2{});
  auto shifted = [](const cv::Mat& m, int dr, int dc) {
    cv::Mat out = cv::Mat::zeros(m.size(), m.type());
    for (int r = 0; r < m.rows; ++r) {
      for (int c = 0; c < m.cols; ++c) {
        const int sr = r + dr, sc2 = c + dc;
        if (sr >= 0 && sr < m.rows && sc2 >= 0 && sc2 < m.cols) {
          out.at<float>(r, c) = m.at<float>(sr, sc2);
        }
      }
    }
    return out;
  };
  std::vector<Eigen::Vector2d> walk;
  Eigen::Vector2d p(0.0, 0.0);
  for (const Eigen::Vector2d& step :
       {Eigen::Vector2d(7.3, 0.0), Eigen::Vector2d(0.0, -9.1), Eigen::Vector2d(-11.2, 0.0),
        Eigen::Vector2d(0.0, 6.4), Eigen::Vector2d(8.1, 8.7)}) {
    for (int k = 0; k < 12; ++k) walk.push_back(p += step);
  }
  walk.push_back(p += Eigen::Vector2d(25.0, -3.0));   // more than the margin in one go
  walk.push_back(p += Eigen::Vector2d(900.0, 40.0));  // farther than the grid is wide
  int shifts = 0;
  for (size_t k = 0; k < walk.size(); ++k) {
    if (k == walk.size() - 1) {
      ASSERT_GT(cv::norm(map.raw(), cv::NORM_INF), 0.0);
    }
    const cv::Mat raw = map.raw().clone(), blurred = map.blurred().clone();
    const Eigen::Vector2d o = map.origin_m();
    if (!map.Recentre(walk[k])) continue;
    ++shifts;
    const Eigen::Vector2d d = (map.origin_m() - o) / c.resolution_m;
    const int dr = static_cast<int>(std::lround(d.x())), dc = static_cast<int>(std::lround(d.y()));
    ASSERT_EQ(cv::norm(map.raw(), shifted(raw, dr, dc), cv::NORM_INF), 0.0) << "step " << k;
    ASSERT_EQ(cv::norm(map.blurred(), shifted(blurred, dr, dc), cv::NORM_INF), 0.0) << "step " << k;
    // Scans still land where the world says after the window moved.
    if (k + 1 < walk.size()) map.Update(sc.placed(Pose2{0.0, walk[k]}), Pose2{0.0, walk[k]});
  }
  EXPECT_GT(shifts, 40);
  EXPECT_EQ(cv::norm(map.raw(), cv::NORM_INF), 0.0);  // the jump left nothing behind
}

// The bin runs the update samples: maximal runs of bins that are not <= 0, found 64 at a time,
// must be those of a bin-by-bin scan (runs across chunk boundaries, at both ends, -0 and
// negative bins, lengths that are not a multiple of 4).
TEST(LocalMap, PositiveRunsMatchABinByBinScan) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 1 + static_cast<int>(rng() % 300);
    std::vector<float> x(n, 0.0f);
    const int mode = trial % 4;  // sparse, dense, all positive, all zero
    for (int j = 0; j < n; ++j) {
      const unsigned r = rng() % 8;
      if (mode == 2 || (mode == 0 && r == 0) || (mode == 1 && r < 5)) x[j] = 0.5f + r;
      if (mode != 2 && r == 7) x[j] = (j % 2) ? -1.0f : -0.0f;
    }
    std::vector<BinRun> runs;
    AppendPositiveRuns(x.data(), n, &runs);
    std::vector<BinRun> expected;
    for (int j = 0; j < n;) {
      if (x[j] <= 0.0f) {
        ++j;
        continue;
      }
      const int first = j;
      while (j < n && !(x[j] <= 0.0f)) ++j;
      expected.push_back({first, j - 1});
    }
    ASSERT_EQ(runs.size(), expected.size()) << "trial " << trial;
    for (size_t k = 0; k < runs.size(); ++k) {
      EXPECT_EQ(runs[k].first, expected[k].first) << "trial " << trial;
      EXPECT_EQ(runs[k].last, expected[k].last) << "trial " << trial;
    }
  }
}

TEST(LocalMap, BilinearJetMatchesNumeric) {
  const float g[9] = {0, 1, 2, 3, 5, 4, 1, 0, 7};
  const double r = 0.3, c = 1.2;
  const double v = BilinearSample(g, 3, 3, 3, r, c);
  // Corners (0,1)=1 (0,2)=2 (1,1)=5 (1,2)=4
  EXPECT_NEAR(v, (1 * 0.8 + 2 * 0.2) * 0.7 + (5 * 0.8 + 4 * 0.2) * 0.3, 1e-12);
  EXPECT_EQ(BilinearSample(g, 3, 3, 3, -0.1, 1.0), 0.0);
  EXPECT_EQ(BilinearSample(g, 3, 3, 3, 2.0, 1.0), 0.0);
}

}  // namespace
}  // namespace threedro::core
