#include "solvers/kappa_calibration.hpp"

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <iomanip>
#include <memory>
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

std::string Num(double v) {
  std::ostringstream os;
  os << std::setprecision(8) << v;
  return os.str();
}

// The scans a fit uses: faster than the threshold and, with a limit, not accelerating. A
// non-finite speed is kept, so that the checks name its scan instead of dropping it.
bool Used(const KappaSample& s, double min_speed_mps, double max_speed_rate_mps2) {
  const VzFeatures& f = s.features;
  if (std::isfinite(f.speed_xy_mps) && f.speed_xy_mps <= min_speed_mps) return false;
  return !(max_speed_rate_mps2 > 0.0 && std::isfinite(f.speed_rate_mps2) &&
           std::abs(f.speed_rate_mps2) >= max_speed_rate_mps2);
}

// "faster than 3 m/s" (and "with |d|v_xy|/dt| below 0.5 m/s^2").
std::string Selection(const KappaCalibrationConfig& config) {
  std::string s = "faster than " + Num(config.min_speed_mps) + " m/s";
  if (config.max_speed_rate_mps2 > 0.0) {
    s += " with |d|v_xy|/dt| below " + Num(config.max_speed_rate_mps2) + " m/s^2";
  }
  return s;
}

// One of the fits as linear least squares: r_i = b_i - a_i . x over the used scans.
struct LinearProblem {
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
  std::vector<core::Time_us> scan_us;
  int num_candidates = 0;  // scans with ground truth, before the speed threshold
};

struct LinearSolution {
  Eigen::VectorXd x, closed_form, se;
  int iterations = 0;
  std::string summary;
};

// Ceres from x = 0 (cost(i) is row i's residual block), then the checks FitKappa documents.
template <typename MakeCost>
LinearSolution SolveChecked(const LinearProblem& lp, const KappaCalibrationConfig& config,
                            const std::string& what, const std::vector<std::string>& names,
                            MakeCost cost) {
  const int n = static_cast<int>(lp.b.size());
  const int p = static_cast<int>(lp.A.cols());
  // One loss for the problem (Ceres deletes a shared loss once) and one to weigh the residuals;
  // an unknown loss is a ConfigError before anything else.
  const std::unique_ptr<ceres::LossFunction> weigh(MakeLoss(config.loss, config.loss_scale));
  if (config.min_scans < p + 1) {
    throw core::ConfigError(what + ": min_scans must be at least " + std::to_string(p + 1));
  }
  if (config.max_iterations < 1) throw core::ConfigError(what + ": max_iterations must be >= 1");
  if (n < config.min_scans) {
    throw core::DataError(
        config.source, 0,
        what + ": " + std::to_string(n) + " of " + std::to_string(lp.num_candidates) +
            " scans with ground truth are " + Selection(config) + ", need at least " +
            std::to_string(config.min_scans) + " (a longer drive, or a lower --min_speed_mps)");
  }
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(lp.b(i)) || !lp.A.row(i).allFinite()) {
      throw core::DataError(config.source, 0,
                            what + ": the scan at t = " + std::to_string(lp.scan_us[i]) +
                                " us has a non-finite velocity or ground truth");
    }
  }
  ceres::LossFunction* loss = MakeLoss(config.loss, config.loss_scale);
  std::vector<double> x(static_cast<size_t>(p), 0.0);
  ceres::Problem problem;
  for (int i = 0; i < n; ++i) problem.AddResidualBlock(cost(i), loss, x.data());
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::DENSE_QR;
  o.max_num_iterations = config.max_iterations;
  o.function_tolerance = config.function_tolerance;
  o.gradient_tolerance = config.gradient_tolerance;
  o.parameter_tolerance = config.parameter_tolerance;
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(o, &problem, &summary);
  LinearSolution sol;
  sol.iterations = static_cast<int>(summary.iterations.size()) - 1;
  sol.summary = summary.BriefReport();
  if (summary.termination_type != ceres::CONVERGENCE) {
    throw core::DataError(config.source, 0,
                          what + ": the least-squares fit over " + std::to_string(n) +
                              " scans did not converge (Ceres " +
                              ceres::TerminationTypeToString(summary.termination_type) + " after " +
                              std::to_string(sol.iterations) + " iterations: " + summary.message +
                              ")");
  }
  sol.x = Eigen::Map<const Eigen::VectorXd>(x.data(), p);

  // The weighted normal equations at Ceres' answer.
  const Eigen::VectorXd r = lp.b - lp.A * sol.x;
  Eigen::VectorXd w = Eigen::VectorXd::Ones(n);
  if (weigh) {
    for (int i = 0; i < n; ++i) {
      double rho[3];
      weigh->Evaluate(r(i) * r(i), rho);
      w(i) = rho[1];
    }
  }
  const Eigen::VectorXd sw = w.cwiseSqrt();
  const Eigen::MatrixXd WA = sw.asDiagonal() * lp.A;
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(WA);
  if (qr.rank() < p) {
    throw core::DataError(config.source, 0,
                          what + ": the regressors are linearly dependent over the " +
                              std::to_string(n) + " used scans (rank " + std::to_string(qr.rank()) +
                              " of " + std::to_string(p) + "); e.g. a rate that is always zero");
  }
  sol.closed_form = qr.solve(Eigen::VectorXd(sw.cwiseProduct(lp.b)));
  const double sigma2 = w.dot(r.cwiseProduct(r)) / (n - p);
  const Eigen::MatrixXd cov =
      sigma2 * (WA.transpose() * WA).ldlt().solve(Eigen::MatrixXd::Identity(p, p));
  sol.se = cov.diagonal().cwiseMax(0.0).cwiseSqrt();
  for (int i = 0; i < p; ++i) {
    CheckAgainstClosedForm(config.source, what + " " + names[static_cast<size_t>(i)], sol.x(i),
                           sol.closed_form(i), sol.se(i));
  }
  return sol;
}

}  // namespace

KappaSampleSet BuildKappaSamples(const std::vector<core::VelocityRecord>& records,
                                 const std::vector<core::GroundTruthPose>& gt,
                                 const std::vector<core::ImuSample>& gyro_radar) {
  KappaSampleSet set;
  const std::vector<VzFeatures> features = ComputeVzFeatures(records, gyro_radar);
  core::VelocityMetricsOptions options;  // exact row, else interpolation
  for (size_t i = 0; i < records.size(); ++i) {
    if (records[i]
            .bridged) {  // no estimate of its own: fitting it would count its neighbours twice
      ++set.num_bridged;
      continue;
    }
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

double ClosedFormTolerance(double closed_form, double standard_error) {
  return 1e-2 * standard_error + 1e-6 * std::abs(closed_form) + 1e-12;
}

void CheckAgainstClosedForm(const std::string& source, const std::string& what, double ceres,
                            double closed_form, double standard_error) {
  const double tol = ClosedFormTolerance(closed_form, standard_error);
  if (!(std::abs(ceres - closed_form) <= tol)) {
    throw core::DataError(source, 0,
                          what + ": the solver's answer " + Num(ceres) +
                              " disagrees with the closed form " + Num(closed_form) +
                              " (standard error " + Num(standard_error) + ", tolerance " +
                              Num(tol) + "): the fit did not reach the least-squares optimum");
  }
}

void TiltInterval_rad(double kappa, double kappa_se, double* low_rad, double* high_rad) {
  const auto tilt = [](double k) { return 0.5 * std::asin(std::clamp(2.0 * k, -1.0, 1.0)); };
  *low_rad = tilt(kappa - 1.96 * kappa_se);
  *high_rad = tilt(kappa + 1.96 * kappa_se);
}

KappaFit FitKappa(const std::vector<KappaSample>& samples, const KappaCalibrationConfig& config) {
  // A speed threshold of zero would divide by zero in the ratio form: require moving scans.
  const double min_speed = std::max(config.min_speed_mps, 1e-3);
  const bool ratio = config.residual == KappaResidual::kRatio;
  LinearProblem lp;
  lp.num_candidates = static_cast<int>(samples.size());
  std::vector<double> a, b;
  for (const auto& s : samples) {
    if (!Used(s, min_speed, config.max_speed_rate_mps2)) continue;
    const double speed = Speed(s.features, config.signed_speed);
    a.push_back(ratio ? 1.0 : speed);
    b.push_back(ratio ? s.vz_gt_mps / speed : s.vz_gt_mps);
    lp.scan_us.push_back(s.scan_us);
  }
  lp.A = Eigen::Map<const Eigen::VectorXd>(a.data(), static_cast<Eigen::Index>(a.size()));
  lp.b = Eigen::Map<const Eigen::VectorXd>(b.data(), static_cast<Eigen::Index>(b.size()));
  const std::string what = config.signed_speed ? "kappa_signed" : "kappa";
  const LinearSolution sol = SolveChecked(lp, config, what, {"kappa"}, [&](int i) {
    return ratio ? static_cast<ceres::CostFunction*>(
                       new ceres::AutoDiffCostFunction<KappaRatioResidual, 1, 1>(
                           new KappaRatioResidual{lp.b(i)}))
                 : new ceres::AutoDiffCostFunction<KappaDifferenceResidual, 1, 1>(
                       new KappaDifferenceResidual{lp.b(i), lp.A(i, 0)});
  });
  KappaFit fit;
  fit.kappa = sol.x(0);
  fit.kappa_se = sol.se(0);
  fit.closed_form_kappa = sol.closed_form(0);
  fit.num_used = static_cast<int>(lp.b.size());
  fit.iterations = sol.iterations;
  fit.solver_summary = sol.summary;
  if (!(std::abs(2.0 * fit.kappa) <= 1.0)) {
    throw core::DataError(config.source, 0,
                          what + " = " + Num(fit.kappa) +
                              " implies no tilt (|2 kappa| > 1): the vertical velocities are not "
                              "those of a tilted radar");
  }
  fit.tilt_rad = TiltFromKappa_rad(fit.kappa);
  TiltInterval_rad(fit.kappa, fit.kappa_se, &fit.tilt_low_rad, &fit.tilt_high_rad);
  return fit;
}

VzRegressionFit FitVzRegression(const std::vector<KappaSample>& samples,
                                const KappaCalibrationConfig& config) {
  LinearProblem lp;
  lp.num_candidates = static_cast<int>(samples.size());
  std::vector<VzRegressionWeights> rows;
  std::vector<double> b;
  for (const auto& s : samples) {
    if (!Used(s, config.min_speed_mps, config.max_speed_rate_mps2)) continue;
    rows.push_back(VzRegressors(s.features));
    b.push_back(s.vz_gt_mps);
    lp.scan_us.push_back(s.scan_us);
  }
  lp.A.resize(static_cast<Eigen::Index>(rows.size()), kVzRegressionSize);
  for (size_t i = 0; i < rows.size(); ++i) lp.A.row(static_cast<Eigen::Index>(i)) = rows[i];
  lp.b = Eigen::Map<const Eigen::VectorXd>(b.data(), static_cast<Eigen::Index>(b.size()));
  const LinearSolution sol = SolveChecked(
      lp, config, "vz regression",
      {"weight of |v_xy|", "weight of d|v_xy|/dt", "weight of the roll rate",
       "weight of the pitch rate"},
      [&](int i) {
        return new ceres::AutoDiffCostFunction<VzRegressionResidual, 1, kVzRegressionSize>(
            new VzRegressionResidual{lp.b(i), rows[static_cast<size_t>(i)]});
      });
  VzRegressionFit fit;
  fit.weights = sol.x;
  fit.weights_se = sol.se;
  fit.closed_form_weights = sol.closed_form;
  fit.num_used = static_cast<int>(lp.b.size());
  fit.iterations = sol.iterations;
  fit.solver_summary = sol.summary;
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

std::string VzConfigYaml(const VerticalVelocityConfig& config, const std::string& comment,
                         double kappa_se) {
  std::ostringstream os;
  os << std::setprecision(10);
  std::istringstream lines(comment);
  for (std::string line; std::getline(lines, line);) os << "# " << line << "\n";
  if (kappa_se >= 0.0) os << "# kappa standard error: " << kappa_se << "\n";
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

double KappaStandardErrorFromYaml(const std::string& text) {
  const std::string key = "# kappa standard error: ";
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind(key, 0) != 0) continue;
    try {
      const double se = std::stod(line.substr(key.size()));
      if (std::isfinite(se) && se >= 0.0) return se;
    } catch (const std::exception&) {
    }
    return -1.0;
  }
  return -1.0;
}

}  // namespace threedro::solvers
