// Offline calibration of 3DRO's vertical-velocity models, each its own small least-squares
// problem in Ceres: kappa (v_z = kappa |v_xy|), signed kappa, and the regression model's weights,
// fitted from an estimated velocity log and the ground-truth radar-frame body velocities.
#pragma once

#include <ceres/ceres.h>

#include <string>
#include <vector>

#include "core/types.hpp"
#include "solvers/vertical_velocity_model.hpp"

namespace threedro::solvers {

// One scan: the estimate's features and the ground-truth vertical body velocity at its time.
struct KappaSample {
  core::Time_us scan_us = 0;
  VzFeatures features;
  double vz_gt_mps = 0.0;
};

struct KappaSampleSet {
  std::vector<KappaSample> samples;
  int num_interpolated = 0;  // ground truth interpolated between two rows (no row at scan_us)
  int num_dropped = 0;       // records outside the ground truth's time range
};

// Ground truth at each record's scan time: the row with exactly that time (a scan's ground-truth
// row carries its file-name time), else the linear interpolation of the two bracketing rows'
// body velocities (GroundTruthPose::v_sensor_mps); records outside the ground truth are dropped.
// gyro_radar (bias-corrected, radar frame; may be empty) feeds the roll and pitch rate features.
KappaSampleSet BuildKappaSamples(const std::vector<core::VelocityRecord>& records,
                                 const std::vector<core::GroundTruthPose>& gt,
                                 const std::vector<core::ImuSample>& gyro_radar = {});

enum class KappaResidual {
  kRatio,       // r_i = v_z_gt,i / s_i - kappa: the paper's mean of ratios is its LS solution
  kDifference,  // r_i = v_z_gt,i - kappa s_i: better conditioned (slow scans weigh less)
};
// "ratio" / "difference"; throws ConfigError otherwise.
KappaResidual ParseKappaResidual(const std::string& text);

struct KappaCalibrationConfig {
  double min_speed_mps = 3.0;  // scans with |v_xy| at or below this are not used (paper: 3)
  KappaResidual residual = KappaResidual::kRatio;
  std::string loss = "none";  // none | huber | cauchy
  double loss_scale = 0.1;    // in the residual's unit (m/s for difference, 1 for ratio)
  bool signed_speed = false;  // s_i = sign(v_x) |v_xy| (the kappa_signed model)
};

// Ceres residuals (public for the Jacobian tests).
struct KappaRatioResidual {
  double ratio;  // v_z_gt / s
  template <typename T>
  bool operator()(const T* kappa, T* r) const {
    r[0] = T(ratio) - kappa[0];
    return true;
  }
};
struct KappaDifferenceResidual {
  double vz_gt_mps, speed_mps;
  template <typename T>
  bool operator()(const T* kappa, T* r) const {
    r[0] = T(vz_gt_mps) - kappa[0] * T(speed_mps);
    return true;
  }
};
struct VzRegressionResidual {
  double vz_gt_mps;
  VzRegressionWeights x;  // regressors (VzRegressors)
  template <typename T>
  bool operator()(const T* w, T* r) const {
    T pred = T(0);
    for (int i = 0; i < kVzRegressionSize; ++i) pred += w[i] * T(x(i));
    r[0] = T(vz_gt_mps) - pred;
    return true;
  }
};

// nullptr for "none"; throws ConfigError for an unknown name or a non-positive scale.
ceres::LossFunction* MakeLoss(const std::string& name, double scale);

// The paper's closed form: mean over the used scans of v_z_gt / s. Throws ConfigError if no scan
// is faster than min_speed_mps.
double MeanRatioKappa(const std::vector<KappaSample>& samples, double min_speed_mps,
                      bool signed_speed = false);

struct KappaFit {
  double kappa = 0.0;
  double tilt_rad = 0.0;  // asin(2 kappa) / 2
  int num_used = 0;
  bool converged = false;
  std::string solver_summary;  // Ceres' one-line report
};
KappaFit FitKappa(const std::vector<KappaSample>& samples, const KappaCalibrationConfig& config);

struct VzRegressionFit {
  VzRegressionWeights weights = VzRegressionWeights::Zero();
  int num_used = 0;
  bool converged = false;
};
// Difference residual v_z_gt - w . x on the scans faster than min_speed_mps, with the loss.
VzRegressionFit FitVzRegression(const std::vector<KappaSample>& samples,
                                const KappaCalibrationConfig& config);

// Vertical-velocity error of a model, error = model - ground truth (as core/eval's velocity
// metrics), over the samples faster than min_speed_mps (0: all).
struct VzError {
  double rmse_mps = 0.0;
  double mean_mps = 0.0;
  int num_used = 0;
};
VzError EvaluateVz(const std::vector<KappaSample>& samples, const VerticalVelocityModel& model,
                   double min_speed_mps = 0.0);

// The YAML snippet `threedro run --config` reads (PoseIntegratorConfigFromYaml keys).
std::string VzConfigYaml(const VerticalVelocityConfig& config, const std::string& comment);

}  // namespace threedro::solvers
