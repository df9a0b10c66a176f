#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "factors/losses.hpp"

namespace threedro::factors {
namespace {

TEST(Losses, Values) {
  EXPECT_DOUBLE_EQ(DroCubicLoss()(0.5, 0.8), 0.4 * 0.4 * 0.4);
  EXPECT_DOUBLE_EQ(LinearLoss()(0.5, 0.8), 0.4);
  LossParams p;
  p.scale = 0.1;
  ceres::HuberLoss huber(0.1);
  double rho0[3], rho[3];
  huber.Evaluate(0.25, rho0);  // empty map: residual 0.5
  huber.Evaluate(0.09, rho);   // residual 0.3: in the linear part
  EXPECT_DOUBLE_EQ(HuberLsLoss(p)(0.5, 0.2), 0.5 * (rho0[0] - rho[0]));
  ceres::CauchyLoss cauchy(0.1);
  cauchy.Evaluate(0.09, rho0);
  cauchy.Evaluate(0.01, rho);
  EXPECT_DOUBLE_EQ(CauchyLsLoss(p)(0.3, 0.2), 0.5 * (rho0[0] - rho[0]));
  // The least-squares losses peak where the map reproduces the scan, and beyond it fall again.
  EXPECT_GT(HuberLsLoss(p)(0.5, 0.5), HuberLsLoss(p)(0.5, 0.45));
  EXPECT_GT(HuberLsLoss(p)(0.5, 0.5), HuberLsLoss(p)(0.5, 0.6));
  EXPECT_GT(CauchyLsLoss(p)(0.5, 0.5), CauchyLsLoss(p)(0.5, 0.6));
}

TEST(Losses, JetDerivativesMatchNumeric) {
  using J = ceres::Jet<double, 1>;
  LossParams p;
  const auto check = [](auto loss, double psi, double m) {
    const J out = loss(psi, J(m, 0));
    const double h = 1e-7;
    const double num = (loss(psi, m + h) - loss(psi, m - h)) / (2 * h);
    EXPECT_NEAR(out.v[0], num, 1e-6 * std::max(1.0, std::abs(num)));
    EXPECT_DOUBLE_EQ(out.a, loss(psi, m));
  };
  for (double m : {0.05, 0.3, 0.65, 0.9}) {
    check(DroCubicLoss(p), 0.7, m);
    check(LinearLoss(p), 0.7, m);
    check(HuberLsLoss(p), 0.7, m);
    check(CauchyLsLoss(p), 0.7, m);
  }
}

TEST(Losses, RegistryListsEveryLoss) {
  const auto names = LossNames();
  for (const char* n : {"dro_cubic", "linear", "ls_huber", "ls_cauchy"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  }
}

// The registry's contract, through the objective every loss is built into: a scan over an empty
// map scores 0, the same scan over structure that reproduces it scores above 0. (Before the
// least-squares losses kept it, their scores were all negative and the bootstrap's coarse speed
// search never left v = 0 on the real Oxford scans.)
TEST(Losses, EmptyMapScoresZeroAndAgreementScoresAbove) {
  DirectPixels px;  // gyro model, one row along x, at rest
  px.u = {Eigen::Vector2d(1.0, 0.0)};
  px.g_doppler = {Eigen::Vector2d::Zero()};
  px.dt_s = {0.0};
  px.yaw_rad = {0.0};
  px.A = {Eigen::Matrix2d::Zero()};
  px.row_begin = {0, 3};
  px.range_m = {2.0, 3.0, 4.0};
  px.psi = {0.3, 0.8, 0.5};
  const int n = 100;  // cells cover -3 m .. 7 m
  std::vector<float> empty(n * n, 0.0f), full(n * n, 0.0f);
  core::MapView map;
  map.rows = map.cols = map.stride = n;
  map.origin_x_m = -3.0;
  map.origin_y_m = -3.0;
  map.resolution_m = 0.1;
  // The map holds the scan's own intensities around each pixel (x = range, y = 0).
  for (int j = 0; j < 3; ++j) {
    const int r = static_cast<int>(std::lround((px.range_m[j] - map.origin_x_m) / 0.1));
    const int c = static_cast<int>(std::lround(-map.origin_y_m / 0.1));
    for (int dr = -2; dr <= 2; ++dr)
      for (int dc = -2; dc <= 2; ++dc) full[(r + dr) * n + c + dc] = px.psi[j];
  }
  for (const std::string& name : LossNames()) {
    ObjectiveInputs in;
    in.pixels = &px;
    in.map = map;
    const double x[2] = {0.0, 0.0};
    double cost = 1.0;
    in.map.data = empty.data();
    ASSERT_TRUE(MakeObjective(name, in)->Evaluate(x, &cost, nullptr)) << name;
    EXPECT_DOUBLE_EQ(cost, 0.0) << name;
    in.map.data = full.data();
    ASSERT_TRUE(MakeObjective(name, in)->Evaluate(x, &cost, nullptr)) << name;
    EXPECT_LT(cost, -1e-3) << name;  // cost = -score
  }
}

}  // namespace
}  // namespace threedro::factors
