// `linear`: plain intensity correlation, each pixel contributes psi * M (maximised).
#pragma once

#include "factors/loss_params.hpp"

namespace threedro::factors {

struct LinearLoss {
  explicit LinearLoss(const LossParams& = {}) {}
  template <typename T>
  T operator()(double psi, const T& m) const {
    return psi * m;
  }
};

}  // namespace threedro::factors
