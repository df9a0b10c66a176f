// `dro_cubic`: DRO's objective, each pixel contributes (psi * M)^3 (maximised).
#pragma once

#include "factors/loss_params.hpp"

namespace threedro::factors {

struct DroCubicLoss {
  explicit DroCubicLoss(const LossParams& = {}) {}
  template <typename T>
  T operator()(double psi, const T& m) const {
    const T x = psi * m;
    return x * x * x;
  }
};

}  // namespace threedro::factors
