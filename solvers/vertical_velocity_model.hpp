// Vertical-velocity models of 3DRO: DRO measures the planar body velocity v_xy of the radar; a
// model supplies v_z so the integrated trajectory can leave the radar plane. Models are chosen by
// name from a registry (config key `vz_model`), so a richer model is just another entry.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/types.hpp"

namespace threedro::solvers {

// What a model may look at for one scan. Built by ComputeVzFeatures from the velocity log and the
// bias-corrected gyro (radar frame: x forward, y right, z down).
struct VzFeatures {
  double vx_mps = 0.0;            // forward body velocity (its sign gives the direction of motion)
  double speed_xy_mps = 0.0;      // |v_xy|
  double speed_rate_mps2 = 0.0;   // (|v_xy,i| - |v_xy,i-1|) / (t_i - t_{i-1}); 0 for the first scan
  double roll_rate_radps = 0.0;   // mean gyro x during the scan (radar frame)
  double pitch_rate_radps = 0.0;  // mean gyro y during the scan (radar frame)
  double logged_vz_mps = 0.0;     // the v_z the velocity log carries (used by `measured`)
};

// Number and order of the regression model's weights: v_z = w . (|v_xy|, d|v_xy|/dt, w_x, w_y).
inline constexpr int kVzRegressionSize = 4;
using VzRegressionWeights = Eigen::Matrix<double, kVzRegressionSize, 1>;
// The regressors of one scan, in the order of VzRegressionWeights.
VzRegressionWeights VzRegressors(const VzFeatures& f);

// Plain configuration; YAML keys `vz_model`, `kappa`, `vz_regression_weights` map onto it.
struct VerticalVelocityConfig {
  std::string model = "kappa";  // none | kappa | kappa_signed | regression | measured
  double kappa = 5.9e-3;        // 3DRO paper, calibrated on Boreas-RT boreas-2024-12-03-12-54
  VzRegressionWeights regression_weights = VzRegressionWeights::Zero();
};

class VerticalVelocityModel {
 public:
  virtual ~VerticalVelocityModel() = default;
  virtual std::string name() const = 0;
  virtual double Vz_mps(const VzFeatures& features) const = 0;
};

using VerticalVelocityModelFactory =
    std::function<std::unique_ptr<VerticalVelocityModel>(const VerticalVelocityConfig&)>;

// Adds a model to the registry (the built-in ones are always present). Replaces a same-named one.
void RegisterVerticalVelocityModel(const std::string& name, VerticalVelocityModelFactory factory);
// Names of all registered models, sorted.
std::vector<std::string> VerticalVelocityModelNames();
// Throws core::ConfigError naming the known models when config.model is unknown.
std::unique_ptr<VerticalVelocityModel> MakeVerticalVelocityModel(
    const VerticalVelocityConfig& config);

// Features of every record: gyro_radar must be bias-corrected and in the radar frame; the mean
// rate of a scan is taken over the samples within [first_azimuth_us, last_azimuth_us] (the
// nearest sample when none falls inside).
std::vector<VzFeatures> ComputeVzFeatures(const std::vector<core::VelocityRecord>& records,
                                          const std::vector<core::ImuSample>& gyro_radar);

// Applies the model: returns the records with v_z replaced (v_xy untouched).
std::vector<core::VelocityRecord> ApplyVerticalVelocityModel(
    const std::vector<core::VelocityRecord>& records, const std::vector<VzFeatures>& features,
    const VerticalVelocityModel& model);

// The radar plane tilted by alpha from the plane of motion gives kappa = sin(a) cos(a), so
// a = asin(2 kappa) / 2 (|2 kappa| <= 1).
double TiltFromKappa_rad(double kappa);

}  // namespace threedro::solvers
