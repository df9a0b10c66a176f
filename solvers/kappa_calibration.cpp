#include "solvers/kappa_calibration.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "core/error.hpp"
#include "core/eval/velocity_metrics.hpp"

namespace threedro::solvers {
namespace {

double Speed(const VzFeatures& f, bool signed_speed) {
  return signed_speed && f.vx_mps < 0.0 ? -f.speed_xy_mps : f.speed_xy_mps;
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// A linear least-squares problem: tight tolerances and a huge initial trust region make
// Levenberg-Marquardt land on the exact solution (to round-off) in a couple of iterations.
ceres::Solver::Options LinearLsOptions() {
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::DENSE_QR;
  o.initial_trust_region_radius = 1e16;
  o.max_num_iterations = 100;
  o.function_tolerance = 1e-20;
  o.gradient_tolerance = 1e-20;
  o.parameter_tolerance = 1e-20;
  o.logging_type = ceres::SILENT;
  return o;
}

}  // namespace

KappaSampleSet BuildKappaSamples(const std::vector<core::VelocityRecord>& records,
                                 const std::vector<core::GroundTruthPose>& gt,
                                 const std::vector<core::ImuSample>& gyro_radar) {
  KappaSampleSet set;
  const std::vector<VzFeatures> features = ComputeVzFeatures(records, gyro_radar);
  core::VelocityMetricsOptions options;  // exact row, else interpolation
  for (size_t i = 0; i < records.size(); ++i) {
    Eigen::Vector3d v_gt;
    bool interpolated = false;
    if (!core::GroundTruthBodyVelocityAt(gt, records[i].scan_us, options, &v_gt, &interpolated)) {
      ++set.num_dropped;
      continue;
    }
    if (interpolated) ++set.num_interpolated;
    KappaSample s;
    s.scan_us = records[i].scan_us;
    s.features = features[i];
    s.vz_gt_mps = v_gt.z();
    set.samples.push_back(s);
  }
  return set;
}

KappaResidual ParseKappaResidual(const std::string& text) {
  const std::string t = Lower(text);
  if (t == "ratio") return KappaResidual::kRatio;
  if (t == "difference") return KappaResidual::kDifference;
  throw core::ConfigError("unknown kappa residual '" + text + "' (ratio, difference)");
}

ceres::LossFunction* MakeLoss(const std::string& name, double scale) {
  const std::string n = Lower(name);
  if (n == "none" || n.empty()) return nullptr;
  if (!(scale > 0.0)) throw core::ConfigError("loss scale must be > 0");
  if (n == "huber") return new ceres::HuberLoss(scale);
  if (n == "cauchy") return new ceres::CauchyLoss(scale);
  throw core::ConfigError("unknown loss '" + name + "' (none, huber, cauchy)");
}

double MeanRatioKappa(const std::vector<KappaSample>& samples, double min_speed_mps,
                      bool signed_speed) {
  double sum = 0.0;
  int n = 0;
  for (const auto& s : samples) {
    if (s.features.speed_xy_mps <= min_speed_mps) continue;
    sum += s.vz_gt_mps / Speed(s.features, signed_speed);
    ++n;
  }
  if (n == 0) {
    throw core::ConfigError("kappa: no scan faster than " + std::to_string(min_speed_mps) + " m/s");
  }
  return sum / n;
}

KappaFit FitKappa(const std::vector<KappaSample>& samples, const KappaCalibrationConfig& config) {
  // A speed threshold of zero would divide by zero in the ratio form: require moving scans.
  const double min_speed = std::max(config.min_speed_mps, 1e-3);
  KappaFit fit;
  double kappa = 0.0;
  ceres::Problem problem;
  for (const auto& s : samples) {
    if (s.features.speed_xy_mps <= min_speed) continue;
    const double speed = Speed(s.features, config.signed_speed);
    ceres::CostFunction* cost =
        config.residual == KappaResidual::kRatio
            ? static_cast<ceres::CostFunction*>(
                  new ceres::AutoDiffCostFunction<KappaRatioResidual, 1, 1>(
                      new KappaRatioResidual{s.vz_gt_mps / speed}))
            : new ceres::AutoDiffCostFunction<KappaDifferenceResidual, 1, 1>(
                  new KappaDifferenceResidual{s.vz_gt_mps, speed});
    problem.AddResidualBlock(cost, MakeLoss(config.loss, config.loss_scale), &kappa);
    ++fit.num_used;
  }
  if (fit.num_used == 0) {
    throw core::ConfigError("kappa: no scan faster than " + std::to_string(min_speed) + " m/s");
  }
  ceres::Solver::Summary summary;
  ceres::Solve(LinearLsOptions(), &problem, &summary);
  fit.kappa = kappa;
  fit.tilt_rad = TiltFromKappa_rad(kappa);
  fit.converged = summary.IsSolutionUsable();
  fit.solver_summary = summary.BriefReport();
  return fit;
}

VzRegressionFit FitVzRegression(const std::vector<KappaSample>& samples,
                                const KappaCalibrationConfig& config) {
  VzRegressionFit fit;
  std::vector<double> w(kVzRegressionSize, 0.0);
  ceres::Problem problem;
  for (const auto& s : samples) {
    if (s.features.speed_xy_mps <= config.min_speed_mps) continue;
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<VzRegressionResidual, 1, kVzRegressionSize>(
            new VzRegressionResidual{s.vz_gt_mps, VzRegressors(s.features)}),
        MakeLoss(config.loss, config.loss_scale), w.data());
    ++fit.num_used;
  }
  if (fit.num_used < kVzRegressionSize) {
    throw core::ConfigError("vz regression: " + std::to_string(fit.num_used) +
                            " scans faster than " + std::to_string(config.min_speed_mps) +
                            " m/s, need at least " + std::to_string(kVzRegressionSize));
  }
  ceres::Solver::Summary summary;
  ceres::Solve(LinearLsOptions(), &problem, &summary);
  for (int i = 0; i < kVzRegressionSize; ++i) fit.weights(i) = w[static_cast<size_t>(i)];
  fit.converged = summary.IsSolutionUsable();
  return fit;
}

VzError EvaluateVz(const std::vector<KappaSample>& samples, const VerticalVelocityModel& model,
                   double min_speed_mps) {
  VzError e;
  double sum = 0.0, sum2 = 0.0;
  for (const auto& s : samples) {
    if (s.features.speed_xy_mps < min_speed_mps) continue;
    const double err = model.Vz_mps(s.features) - s.vz_gt_mps;
    sum += err;
    sum2 += err * err;
    ++e.num_used;
  }
  if (e.num_used > 0) {
    e.mean_mps = sum / e.num_used;
    e.rmse_mps = std::sqrt(sum2 / e.num_used);
  }
  return e;
}

std::string VzConfigYaml(const VerticalVelocityConfig& config, const std::string& comment) {
  std::ostringstream os;
  os << std::setprecision(10);
  std::istringstream lines(comment);
  for (std::string line; std::getline(lines, line);) os << "# " << line << "\n";
  os << "vz_model: " << config.model << "\n";
  os << "kappa: " << config.kappa << "\n";
  if (config.model == "regression") {
    os << "vz_regression_weights: [";
    for (int i = 0; i < kVzRegressionSize; ++i) {
      os << (i ? ", " : "") << config.regression_weights(i);
    }
    os << "]  # |v_xy| [1], d|v_xy|/dt [s], roll rate [m/rad], pitch rate [m/rad]\n";
  }
  return os.str();
}

}  // namespace threedro::solvers
