#include <ceres/jet.h>
#include <gtest/gtest.h>

#include "factors/losses.hpp"

namespace threedro::factors {
namespace {

TEST(Losses, Values) {
  EXPECT_DOUBLE_EQ(DroCubicLoss()(0.5, 0.8), 0.4 * 0.4 * 0.4);
  EXPECT_DOUBLE_EQ(LinearLoss()(0.5, 0.8), 0.4);
  LossParams p;
  p.scale = 0.1;
  ceres::HuberLoss huber(0.1);
  double rho[3];
  huber.Evaluate(0.09, rho);  // residual 0.3: in the linear part
  EXPECT_DOUBLE_EQ(HuberLsLoss(p)(0.5, 0.2), -0.5 * rho[0]);
  ceres::CauchyLoss cauchy(0.1);
  cauchy.Evaluate(0.01, rho);
  EXPECT_DOUBLE_EQ(CauchyLsLoss(p)(0.3, 0.2), -0.5 * rho[0]);
  // The least-squares losses peak where the map reproduces the scan.
  EXPECT_GT(HuberLsLoss(p)(0.5, 0.5), HuberLsLoss(p)(0.5, 0.45));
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
  for (double m : {0.05, 0.3, 0.9}) {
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

}  // namespace
}  // namespace threedro::factors
