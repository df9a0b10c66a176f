// The registry of direct-cost objectives, keyed by the config name `direct: loss`. To add a loss:
// write factors/loss_<name>.hpp with a struct `XLoss { explicit XLoss(const LossParams&);
// template <typename T> T operator()(double psi, const T& m) const; }` returning the pixel's
// contribution to the score (maximised), include it here and add one line to LossRegistry().
// Contract: a pixel over empty map (M = 0) contributes 0 and agreement contributes more (the
// bootstrap's coarse search keeps the best score above 0). See docs/losses.md.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "factors/direct_factor.hpp"
#include "factors/loss_dro_cubic.hpp"
#include "factors/loss_linear.hpp"
#include "factors/loss_ls_robust.hpp"

namespace threedro::factors {

using ObjectiveFactory =
    std::function<std::unique_ptr<ceres::FirstOrderFunction>(const ObjectiveInputs&)>;

inline const std::map<std::string, ObjectiveFactory>& LossRegistry() {
  static const std::map<std::string, ObjectiveFactory> registry = {
      {"dro_cubic", &MakeObjectiveFor<DroCubicLoss>},
      {"linear", &MakeObjectiveFor<LinearLoss>},
      {"ls_huber", &MakeObjectiveFor<HuberLsLoss>},
      {"ls_cauchy", &MakeObjectiveFor<CauchyLsLoss>},
  };
  return registry;
}

inline std::vector<std::string> LossNames() {
  std::vector<std::string> names;
  for (const auto& kv : LossRegistry()) names.push_back(kv.first);
  return names;
}

// Throws core::ConfigError naming the known losses when `name` is not registered.
std::unique_ptr<ceres::FirstOrderFunction> MakeObjective(const std::string& name,
                                                         const ObjectiveInputs& inputs);

}  // namespace threedro::factors
