// Mode dro-d: the planar body velocity of one Doppler scan from its two chirps alone (no map, no
// gyro): maximise the Doppler factor's score over v with Ceres' line-search solver (LBFGS).
#pragma once

#include <Eigen/Core>
#include <string>

#include "core/radar/preprocess.hpp"
#include "factors/doppler_factor.hpp"

namespace threedro::solvers {

struct DopplerVelocityConfig {
  factors::DopplerFactorConfig factor;
  Eigen::Vector2d v_init_mps = Eigen::Vector2d::Zero();  // e.g. the previous scan's velocity
  // As the DRO reference: a seed slower than this starts from rest.
  double zero_init_below_mps = 0.75;
  // Cold start (e.g. the first scan of a run that starts moving): when > 0, first scan the score
  // along vx in [-max, max] at `coarse_search_step_mps` (vy kept at the seed's) and start from
  // the best; the score's basin is only ~1-2 m/s wide. 0 disables it (DRO seeds from the
  // previous scan instead).
  double coarse_search_max_mps = 0.0;
  double coarse_search_step_mps = 0.5;
  int max_iterations = 100;
  double function_tolerance = 1e-10;
  double gradient_tolerance = 1e-12;
  double parameter_tolerance = 1e-9;
};

struct DopplerVelocityReport {
  bool converged = false;  // Ceres reported convergence (not an iteration limit or failure)
  int iterations = 0;
  double initial_score = 0.0;
  double final_score = 0.0;
  int num_pixels = 0;   // down-image pixels in the factor
  std::string message;  // Ceres' termination message
};

// Throws std::invalid_argument when the scan has no Doppler images.
Eigen::Vector2d EstimateDopplerVelocity(const core::PreprocessedScan& scan,
                                        const DopplerVelocityConfig& config = {},
                                        DopplerVelocityReport* report = nullptr);

}  // namespace threedro::solvers
