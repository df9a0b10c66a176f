#include "core/radar/local_map.hpp"

#include <gtest/gtest.h>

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
  EXPECT_NEAR(map.RegistrationView().scale * blur_max, raw_max, 1e-6);
  EXPECT_GT(map.RegistrationAt(p + Eigen::Vector2d(0.1, 0.1)), 0.0f);
  // Cells nearer than min_range are never touched.
  EXPECT_EQ(map.RawAt(Eigen::Vector2d(1.0, 1.0)), 0.0f);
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
