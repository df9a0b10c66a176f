// `ls_huber` / `ls_cauchy`: least-squares forms. Each pixel's residual is psi - M (the scan should
// reproduce the map) and contributes -rho(residual^2) / 2 with a Ceres robust loss rho, so pixels
// the map does not explain (moving objects, new structure) are down-weighted.
#pragma once

#include <memory>

#include "factors/loss_params.hpp"

namespace threedro::factors {

template <class CeresLoss>
struct LeastSquaresRobustLoss {
  explicit LeastSquaresRobustLoss(const LossParams& p = {})
      : loss(std::make_shared<CeresLoss>(p.scale)) {}
  template <typename T>
  T operator()(double psi, const T& m) const {
    const T r = psi - m;
    return -0.5 * ApplyCeresLoss(*loss, r * r);
  }
  std::shared_ptr<const ceres::LossFunction> loss;
};

using HuberLsLoss = LeastSquaresRobustLoss<ceres::HuberLoss>;
using CauchyLsLoss = LeastSquaresRobustLoss<ceres::CauchyLoss>;

}  // namespace threedro::factors
