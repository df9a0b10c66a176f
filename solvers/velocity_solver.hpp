// Maximises a per-scan velocity score (given as a Ceres FirstOrderFunction returning -score).
// Two methods:
//   "lbfgs"            Ceres GradientProblemSolver, LBFGS with a Wolfe line search (default);
//   "gradient_ascent"  the DRO reference's normalised gradient ascent with step halving (first
//                      step optimisation_first_step, at most 250 iterations), for parity runs.
// docs/dro.md compares the two.
#pragma once

#include <ceres/first_order_function.h>

#include <memory>
#include <string>

namespace threedro::solvers {

struct VelocitySolverConfig {
  std::string method = "lbfgs";
  int max_iterations = 250;
  double first_step = 0.1;  // gradient ascent: initial step length (state units)
  // lbfgs: relative cost change. 1e-5, not the reference's 1e-6: 29-43 % fewer evaluations, the
  // same accuracy over six simulated sequences (docs/performance.md, "Solver tolerance").
  double function_tolerance = 1e-5;
  double ascent_function_tolerance = 1e-6;  // gradient ascent: the reference's cost_tol
  double parameter_tolerance = 1e-5;        // gradient ascent: stop when the step falls below this
  double gradient_tolerance = 1e-10;        // lbfgs
  // lbfgs line search. Ceres' defaults are 20 and false; these cut the objective evaluations by
  // 25-30 % at the same accuracy on six simulated sequences (docs/performance.md, "Solver line
  // search"). At rest the score has a kink at v = 0 where no step decreases the cost: the line
  // search then gives up after these many trial steps instead of 20.
  int max_line_search_step_iterations = 4;  // max_num_line_search_step_size_iterations
  // use_approximate_eigenvalue_bfgs_scaling; applied to the 2-parameter (velocity) problems only.
  bool eigenvalue_bfgs_scaling = true;
  int threads = 1;  // of an objective evaluation (ObjectiveInputs::threads)
};

struct SolveReport {
  int iterations = 0;
  int evaluations = 0;
  double initial_cost = 0.0;  // -score at the initial state
  double final_cost = 0.0;    // -score at the solution
  std::string termination;    // "converged", "no_convergence", "failure" + Ceres' message
  bool converged = false;
};

// Solves in place: x holds the initial state and receives the solution. Throws
// core::ConfigError on an unknown method.
SolveReport SolveVelocity(std::unique_ptr<ceres::FirstOrderFunction> objective, double* x,
                          const VelocitySolverConfig& config);

}  // namespace threedro::solvers
