#include "solvers/velocity_solver.hpp"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include "core/error.hpp"

namespace threedro::solvers {
namespace {

// -score of a smooth single-peaked score with its maximum at (9, -0.5).
struct Bowl {
  template <typename T>
  bool operator()(const T* x, T* cost) const {
    const T dx = x[0] - 9.0, dy = x[1] + 0.5;
    cost[0] = -exp(-(dx * dx + 4.0 * dy * dy) / 50.0);
    return true;
  }
};

std::unique_ptr<ceres::FirstOrderFunction> MakeBowl() {
  return std::make_unique<ceres::AutoDiffFirstOrderFunction<Bowl, 2>>(new Bowl);
}

TEST(VelocitySolver, LbfgsFindsThePeak) {
  double x[2] = {0.0, 0.0};
  VelocitySolverConfig c;
  const SolveReport r = SolveVelocity(MakeBowl(), x, c);
  EXPECT_TRUE(r.converged) << r.termination;
  EXPECT_NEAR(x[0], 9.0, 1e-3);
  EXPECT_NEAR(x[1], -0.5, 1e-3);
  EXPECT_LT(r.final_cost, r.initial_cost);
  EXPECT_GT(r.iterations, 0);
}

// A peak with a kink at the origin, like the score at rest: no step from it decreases the cost.
struct Kink {
  template <typename T>
  bool operator()(const T* x, T* cost) const {
    using std::abs;
    cost[0] = abs(x[0] - 0.1) + 2.0 * abs(x[1] + 0.2) - 10.0;
    return true;
  }
};

TEST(VelocitySolver, LbfgsGivesUpAtAKinkAfterTheConfiguredTrialSteps) {
  auto evaluations = [](int step_iterations) {
    double x[2] = {0.1, -0.2};
    VelocitySolverConfig c;
    c.max_line_search_step_iterations = step_iterations;
    const SolveReport r =
        SolveVelocity(std::make_unique<ceres::AutoDiffFirstOrderFunction<Kink, 2>>(new Kink), x, c);
    EXPECT_DOUBLE_EQ(x[0], 0.1);
    EXPECT_DOUBLE_EQ(x[1], -0.2);
    EXPECT_EQ(r.final_cost, r.initial_cost);
    return r.evaluations;
  };
  const int few = evaluations(4), ceres_default = evaluations(20);
  EXPECT_LE(few, 2 + 4) << "the initial point, at most 4 trial steps, 1 spare";
  EXPECT_GT(ceres_default, few);
}

TEST(VelocitySolver, ReferenceGradientAscentFindsThePeak) {
  double x[2] = {8.0, 0.0};
  VelocitySolverConfig c;
  c.method = "gradient_ascent";
  c.ascent_function_tolerance = 1e-12;
  const SolveReport r = SolveVelocity(MakeBowl(), x, c);
  EXPECT_TRUE(r.converged) << r.termination;
  EXPECT_NEAR(x[0], 9.0, 1e-3);
  EXPECT_NEAR(x[1], -0.5, 1e-3);
  EXPECT_LE(r.iterations, c.max_iterations);
}

TEST(VelocitySolver, UnknownMethodThrows) {
  double x[2] = {0.0, 0.0};
  VelocitySolverConfig c;
  c.method = "newton";
  EXPECT_THROW(SolveVelocity(MakeBowl(), x, c), core::ConfigError);
}

}  // namespace
}  // namespace threedro::solvers
