// Whole-pipeline benchmark of one sequence (`threedro bench`): times every stage of every scan --
// PNG decode, preprocessing, per-scan setup, solve, map update -- and the SE(3) integration, and
// reports per-stage median / p99, throughput, solver iterations, peak memory and the accuracy
// figures the speed work must not change (SE(2)/SE(3) KITTI errors, velocity RMSE).
//
// Usage:
//   const core::Sequence seq = core::Sequence::Open(dir);
//   PipelineBenchmarkResult r = RunPipelineBenchmark(seq, {});
//   std::cout << PipelineBenchmarkText(r);
//   core::WriteFileAtomic("bench.json", PipelineBenchmarkJson(r));
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "apps/run/run_results.hpp"
#include "core/io/sequence.hpp"
#include "solvers/dro_config.hpp"
#include "solvers/pose_integrator.hpp"

namespace threedro::apps {

struct PipelineBenchmarkOptions {
  solvers::DroConfig dro;  // defaults: the paper's (Boreas-RT: dro-gd via mode auto)
  solvers::PoseIntegratorConfig integration;  // the SE(3) stage
  size_t max_scans = 0;                       // 0: every scan
  int threads = 1;                            // worker threads the pipeline may use
  bool evaluate = true;                       // accuracy figures when the sequence has ground truth
};

// Per-scan time of one stage, in milliseconds.
struct StageTiming {
  std::string name;
  double median_ms = 0.0;
  double p99_ms = 0.0;
  double mean_ms = 0.0;
  double max_ms = 0.0;
  double total_s = 0.0;
  // The stage runs once per sequence (SE(3) integration); its per-scan figures are total / scans.
  bool amortised = false;
};

// One scan's stage times, in milliseconds (the columns of PipelineBenchmarkScansCsv).
struct ScanStageTimes {
  size_t index = 0;  // in the sequence
  double decode_ms = 0.0, preprocess_ms = 0.0, setup_ms = 0.0, solve_ms = 0.0, map_ms = 0.0;
  double total_ms = 0.0;  // the sum of the above and the amortised integration
  int iterations = 0;
  int evaluations = 0;
  bool degraded = false;
  bool zero_init = false;
};

struct PipelineBenchmarkResult {
  std::string sequence;
  std::string mode;  // resolved DRO mode
  size_t num_scans = 0;
  // Shape of the first scan. Issue 6's targets are for the Boreas-RT shape, 400 x 6848.
  int num_azimuths = 0, num_bins = 0;
  int threads = 1;
  // decode, preprocess, setup, solve, map, integrate, total (the sum per scan).
  std::vector<StageTiming> stages;
  std::vector<ScanStageTimes> scans;  // in scan order, for finding the slow ones
  double wall_s = 0.0;                // whole loop incl. integration
  double scans_per_second = 0.0;
  double iterations_mean = 0.0;
  double iterations_median = 0.0;
  int iterations_max = 0;
  double evaluations_mean = 0.0;  // cost + gradient evaluations per scan (solvers::SolveReport)
  int num_degraded = 0;
  double peak_rss_mb = 0.0;  // process high-water mark (VmHWM)
  KittiFigures se2, se3;
  bool velocity_available = false;
  Eigen::Vector3d velocity_rmse_mps = Eigen::Vector3d::Zero();  // radar x, y, z
  double velocity_rmse_planar_mps = 0.0;                        // sqrt(rmse_x^2 + rmse_y^2)
  int velocity_num_used = 0;
  std::string velocity_note;

  const StageTiming* Stage(const std::string& name) const;
};

// Median (and p-quantile) of a sample, by linear interpolation between order statistics.
double Quantile(std::vector<double> values, double q);

// Peak resident set size of this process in MB (VmHWM, else getrusage's ru_maxrss).
double PeakRssMb();

// Runs the pipeline over the sequence. Throws what the pipeline throws (DataError, ConfigError).
PipelineBenchmarkResult RunPipelineBenchmark(const core::Sequence& sequence,
                                             const PipelineBenchmarkOptions& options);

std::string PipelineBenchmarkJson(const PipelineBenchmarkResult& result);
std::string PipelineBenchmarkText(const PipelineBenchmarkResult& result);
// One row per scan: scan,decode_ms,preprocess_ms,setup_ms,solve_ms,map_ms,total_ms,iterations,
// evaluations,degraded,zero_init.
std::string PipelineBenchmarkScansCsv(const PipelineBenchmarkResult& result);

}  // namespace threedro::apps
