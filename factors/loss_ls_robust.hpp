// `ls_huber` / `ls_cauchy`: least-squares forms. Each pixel's residual is r = psi - M (the scan
// should reproduce the map; both are in [0, 1]) under a Ceres robust loss rho, so pixels the map
// does not explain (moving objects, new structure) are down-weighted. The score is the robust
// cost the pixel saves against an empty map, (rho(psi^2) - rho(r^2)) / 2: the constant offset
// changes neither the minimiser nor the gradient, but keeps the registry's contract that a pixel
// over empty map scores 0 and agreement scores above 0. Without it every score is negative and
// the bootstrap's coarse speed search (which keeps the best score above 0) never leaves v = 0:
// 86 % / 73 % translation error on the real Oxford scans instead of 3.6 % / 3.5 % (docs/losses.md).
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
    return 0.5 * (ApplyCeresLoss(*loss, psi * psi) - ApplyCeresLoss(*loss, r * r));
  }
  std::shared_ptr<const ceres::LossFunction> loss;
};

using HuberLsLoss = LeastSquaresRobustLoss<ceres::HuberLoss>;
using CauchyLsLoss = LeastSquaresRobustLoss<ceres::CauchyLoss>;

}  // namespace threedro::factors
