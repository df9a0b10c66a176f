#include "solvers/scene_conditioning.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace threedro::solvers {
namespace {

// Pixels from points, each point seen in two neighbouring rows along its azimuth as a beam a
// few rows wide sees it (MakeDirectPixels' layout: rows of pixels).
factors::DirectPixels PixelsOf(const std::vector<Eigen::Vector2d>& points) {
  factors::DirectPixels px;
  for (const Eigen::Vector2d& p : points) {
    for (int copy = 0; copy < 2; ++copy) {
      px.row_begin.push_back(px.num_pixels());
      px.u.push_back(p.normalized());
      px.range_m.push_back(p.norm());
      px.psi.push_back(1.0);
    }
  }
  px.row_begin.push_back(px.num_pixels());
  return px;
}

// Two walls along x at y = +-6 m (a straight tunnel), sampled every 5 cm up to 60 m.
std::vector<Eigen::Vector2d> Walls() {
  std::vector<Eigen::Vector2d> p;
  for (double x = -60.0; x <= 60.0; x += 0.05) {
    p.emplace_back(x, 6.0);
    p.emplace_back(x, -6.0);
  }
  return p;
}

TEST(SceneConditioning, WallsAlongTheTravelAreDegenerateAlongItOnly) {
  const factors::DirectPixels px = PixelsOf(Walls());
  const double along = SceneConditioning(px, Eigen::Vector2d(1.0, 0.0));
  EXPECT_LT(along, 0.1);
  // Travelling across the walls, the same scene fixes the motion well.
  EXPECT_GT(SceneConditioning(px, Eigen::Vector2d(0.0, 1.0)), 5.0);
}

TEST(SceneConditioning, ScatteredPointsAreWellConditionedInEveryDirection) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-50.0, 50.0);
  std::vector<Eigen::Vector2d> p;
  for (int k = 0; k < 3000; ++k) p.emplace_back(u(rng), u(rng));
  const factors::DirectPixels px = PixelsOf(p);
  for (double a : {0.0, 0.7, 1.9}) {
    const double c = SceneConditioning(px, Eigen::Vector2d(std::cos(a), std::sin(a)));
    EXPECT_GT(c, 0.7) << a;
    EXPECT_LT(c, 1.4) << a;
  }
}

TEST(SceneConditioning, NoPixelsGiveZero) {
  EXPECT_EQ(SceneConditioning(factors::DirectPixels{}, Eigen::Vector2d(1.0, 0.0)), 0.0);
}

}  // namespace
}  // namespace threedro::solvers
