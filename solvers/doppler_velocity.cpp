#include "solvers/doppler_velocity.hpp"

#include <ceres/ceres.h>

#include <cmath>

namespace threedro::solvers {

Eigen::Vector2d EstimateDopplerVelocity(const core::PreprocessedScan& scan,
                                        const DopplerVelocityConfig& config,
                                        DopplerVelocityReport* report) {
  const factors::DopplerFactor factor(scan, config.factor);
  Eigen::Vector2d v = config.v_init_mps;
  if (v.norm() < config.zero_init_below_mps) v.setZero();

  DopplerVelocityReport local;
  DopplerVelocityReport& rep = report ? *report : local;
  rep = DopplerVelocityReport();
  rep.num_pixels = factor.num_pixels();
  if (config.coarse_search_max_mps > 0.0 && config.coarse_search_step_mps > 0.0) {
    Eigen::Vector2d best = v;
    double best_score = factor.Score(v);
    const int steps =
        static_cast<int>(std::floor(config.coarse_search_max_mps / config.coarse_search_step_mps));
    for (int k = -steps; k <= steps; ++k) {
      const Eigen::Vector2d c(k * config.coarse_search_step_mps, v.y());
      const double score = factor.Score(c);
      if (score > best_score) {
        best_score = score;
        best = c;
      }
    }
    v = best;
  }
  rep.initial_score = factor.Score(v);
  if (factor.num_pixels() == 0) {
    rep.message = "no non-zero down-chirp pixels in the range window";
    rep.final_score = rep.initial_score;
    return v;
  }
  // Scale the cost to O(1) at the start so the solver's absolute tolerances mean the same for
  // every scene; the score is positive wherever the chirps overlap at all.
  const double scale = rep.initial_score > 0.0 ? 1.0 / rep.initial_score : 1.0;
  ceres::GradientProblem problem(factors::MakeDopplerFirstOrderFunction(&factor, scale));
  ceres::GradientProblemSolver::Options options;
  options.line_search_direction_type = ceres::LBFGS;
  options.max_num_iterations = config.max_iterations;
  options.function_tolerance = config.function_tolerance;
  options.gradient_tolerance = config.gradient_tolerance;
  options.parameter_tolerance = config.parameter_tolerance;
  options.logging_type = ceres::SILENT;
  ceres::GradientProblemSolver::Summary summary;
  ceres::Solve(options, problem, v.data(), &summary);

  rep.converged = summary.termination_type == ceres::CONVERGENCE;
  rep.iterations = static_cast<int>(summary.iterations.size());
  rep.final_score = factor.Score(v);
  rep.message = summary.message;
  return v;
}

}  // namespace threedro::solvers
