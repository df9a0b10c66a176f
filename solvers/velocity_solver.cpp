#include "solvers/velocity_solver.hpp"

#include <ceres/gradient_problem.h>
#include <ceres/gradient_problem_solver.h>

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "core/error.hpp"

namespace threedro::solvers {
namespace {

SolveReport SolveLbfgs(std::unique_ptr<ceres::FirstOrderFunction> f, double* x,
                       const VelocitySolverConfig& c) {
  const int n = f->NumParameters();
  ceres::GradientProblem problem(f.release());
  ceres::GradientProblemSolver::Options options;
  options.line_search_direction_type = ceres::LBFGS;
  options.max_num_iterations = c.max_iterations;
  options.function_tolerance = c.function_tolerance;
  options.gradient_tolerance = c.gradient_tolerance;
  options.parameter_tolerance = 1e-8;
  options.logging_type = ceres::SILENT;
  options.max_num_line_search_step_size_iterations = c.max_line_search_step_iterations;
  // One scalar initial Hessian suits parameters of one unit: the planar velocity alone. With the
  // no-gyro state's yaw rate it misjudged the scale and stopped a bootstrap 1 m/s short
  // (SyntheticDro.NoGyroModeRecoversVelocityAndYawRate).
  options.use_approximate_eigenvalue_bfgs_scaling = c.eigenvalue_bfgs_scaling && n == 2;
  ceres::GradientProblemSolver::Summary summary;
  ceres::Solve(options, problem, x, &summary);
  SolveReport r;
  r.iterations = static_cast<int>(summary.iterations.size()) - 1;
  r.evaluations = summary.num_cost_evaluations + summary.num_gradient_evaluations;
  r.initial_cost = summary.initial_cost;
  r.final_cost = summary.final_cost;
  r.converged = summary.termination_type == ceres::CONVERGENCE;
  r.termination = (summary.termination_type == ceres::CONVERGENCE      ? "converged"
                   : summary.termination_type == ceres::NO_CONVERGENCE ? "no_convergence"
                                                                       : "failure") +
                  std::string(": ") + summary.message;
  return r;
}

// The reference's scheme: move by `step` along the normalised gradient; when the score drops,
// return to the last improving state and halve the step.
SolveReport SolveGradientAscent(const ceres::FirstOrderFunction& f, double* x,
                                const VelocitySolverConfig& c) {
  const int n = f.NumParameters();
  Eigen::Map<Eigen::VectorXd> state(x, n);
  Eigen::VectorXd grad(n), best_state = state, best_grad(n);
  double cost = 0.0, best_cost = 0.0;
  SolveReport r;
  double step = c.first_step;
  r.termination = "no_convergence: iteration limit";
  for (int it = 0; it < c.max_iterations; ++it) {
    if (!f.Evaluate(state.data(), &cost, grad.data())) {
      r.termination = "failure: objective evaluation failed";
      state = best_state;
      break;
    }
    ++r.evaluations;
    if (it == 0) {
      r.initial_cost = cost;
      best_cost = cost;
      best_grad = grad;
    } else if (cost > best_cost) {  // cost = -score: the score dropped
      state = best_state;
      grad = best_grad;
      step *= 0.5;
    } else {
      const double rel = std::abs((cost - best_cost) / (best_cost != 0.0 ? best_cost : 1.0));
      best_state = state;
      best_cost = cost;
      best_grad = grad;
      if (rel < c.ascent_function_tolerance && it > 1) {
        r.iterations = it;
        r.converged = true;
        r.termination = "converged: relative score change below tolerance";
        break;
      }
    }
    r.iterations = it + 1;
    if (step < c.parameter_tolerance) {
      r.converged = true;
      r.termination = "converged: step below tolerance";
      break;
    }
    const double gn = grad.norm();
    if (!(gn > 0.0)) {
      r.converged = true;
      r.termination = "converged: zero gradient";
      break;
    }
    state -= grad / gn * step;  // descend the cost = ascend the score
  }
  state = best_state;
  r.final_cost = best_cost;
  return r;
}

}  // namespace

SolveReport SolveVelocity(std::unique_ptr<ceres::FirstOrderFunction> objective, double* x,
                          const VelocitySolverConfig& config) {
  if (config.method == "lbfgs") return SolveLbfgs(std::move(objective), x, config);
  if (config.method == "gradient_ascent") return SolveGradientAscent(*objective, x, config);
  throw core::ConfigError("unknown solver method '" + config.method +
                          "' (known: lbfgs, gradient_ascent)");
}

}  // namespace threedro::solvers
