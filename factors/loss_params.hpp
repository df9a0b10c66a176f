// Parameters shared by the per-pixel losses (factors/losses.hpp); each loss reads what it needs.
#pragma once

#include <ceres/loss_function.h>

#include <memory>

namespace threedro::factors {

struct LossParams {
  double scale = 0.1;  // robust-loss scale (in intensity units) for the least-squares losses
};

// rho(s) of a Ceres robust loss applied to a double or a Ceres Jet: the Jet's derivative follows
// from rho'(s) by the chain rule, so any ceres::LossFunction drops into an autodiff objective.
inline double ApplyCeresLoss(const ceres::LossFunction& loss, double s) {
  double rho[3];
  loss.Evaluate(s, rho);
  return rho[0];
}
template <typename J>
J ApplyCeresLoss(const ceres::LossFunction& loss, const J& s) {
  double rho[3];
  loss.Evaluate(s.a, rho);
  J out;
  out.a = rho[0];
  out.v = rho[1] * s.v;
  return out;
}

}  // namespace threedro::factors
