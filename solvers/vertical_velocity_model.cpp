#include "solvers/vertical_velocity_model.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>

#include "core/error.hpp"

namespace threedro::solvers {
namespace {

// 3DRO No v_z: the paper's ablation, the trajectory stays in the radar plane.
class NoVzModel : public VerticalVelocityModel {
 public:
  std::string name() const override { return "none"; }
  double Vz_mps(const VzFeatures&) const override { return 0.0; }
};

// 3DRO: v_z = kappa |v_xy| (the radar plane is tilted from the plane of motion).
class KappaModel : public VerticalVelocityModel {
 public:
  explicit KappaModel(double kappa) : kappa_(kappa) {}
  std::string name() const override { return "kappa"; }
  double Vz_mps(const VzFeatures& f) const override { return kappa_ * f.speed_xy_mps; }

 private:
  double kappa_;
};

// Reversing flips the sign of the tilt-induced v_z: v_z = kappa sign(v_x) |v_xy|.
class KappaSignedModel : public VerticalVelocityModel {
 public:
  explicit KappaSignedModel(double kappa) : kappa_(kappa) {}
  std::string name() const override { return "kappa_signed"; }
  double Vz_mps(const VzFeatures& f) const override {
    const double sign = f.vx_mps < 0.0 ? -1.0 : 1.0;
    return kappa_ * sign * f.speed_xy_mps;
  }

 private:
  double kappa_;
};

// Linear in the regressors: the speed term is the tilt, the acceleration term the suspension's
// pitch under acceleration, the roll and pitch rates a lever arm between radar and rotation centre
// (v_z = (w x r)_z = w_x r_y - w_y r_x).
class RegressionModel : public VerticalVelocityModel {
 public:
  explicit RegressionModel(const VzRegressionWeights& w) : w_(w) {}
  std::string name() const override { return "regression"; }
  double Vz_mps(const VzFeatures& f) const override { return w_.dot(VzRegressors(f)); }

 private:
  VzRegressionWeights w_;
};

// Keeps the v_z of the log (e.g. a 3D velocity source, or ground truth in tests).
class MeasuredModel : public VerticalVelocityModel {
 public:
  std::string name() const override { return "measured"; }
  double Vz_mps(const VzFeatures& f) const override { return f.logged_vz_mps; }
};

struct Registry {
  std::mutex mutex;
  std::map<std::string, VerticalVelocityModelFactory> factories;
  Registry() {
    factories["none"] = [](const VerticalVelocityConfig&) {
      return std::unique_ptr<VerticalVelocityModel>(new NoVzModel());
    };
    factories["kappa"] = [](const VerticalVelocityConfig& c) {
      return std::unique_ptr<VerticalVelocityModel>(new KappaModel(c.kappa));
    };
    factories["kappa_signed"] = [](const VerticalVelocityConfig& c) {
      return std::unique_ptr<VerticalVelocityModel>(new KappaSignedModel(c.kappa));
    };
    factories["regression"] = [](const VerticalVelocityConfig& c) {
      return std::unique_ptr<VerticalVelocityModel>(new RegressionModel(c.regression_weights));
    };
    factories["measured"] = [](const VerticalVelocityConfig&) {
      return std::unique_ptr<VerticalVelocityModel>(new MeasuredModel());
    };
  }
};

Registry& GetRegistry() {
  static Registry registry;
  return registry;
}

}  // namespace

VzRegressionWeights VzRegressors(const VzFeatures& f) {
  VzRegressionWeights x;
  x << f.speed_xy_mps, f.speed_rate_mps2, f.roll_rate_radps, f.pitch_rate_radps;
  return x;
}

void RegisterVerticalVelocityModel(const std::string& name, VerticalVelocityModelFactory factory) {
  Registry& r = GetRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  r.factories[name] = std::move(factory);
}

std::vector<std::string> VerticalVelocityModelNames() {
  Registry& r = GetRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  std::vector<std::string> names;
  for (const auto& kv : r.factories) names.push_back(kv.first);
  return names;
}

std::unique_ptr<VerticalVelocityModel> MakeVerticalVelocityModel(
    const VerticalVelocityConfig& config) {
  VerticalVelocityModelFactory factory;
  {
    Registry& r = GetRegistry();
    std::lock_guard<std::mutex> lock(r.mutex);
    const auto it = r.factories.find(config.model);
    if (it != r.factories.end()) factory = it->second;
  }
  if (!factory) {
    std::string known;
    for (const auto& n : VerticalVelocityModelNames()) known += (known.empty() ? "" : ", ") + n;
    throw core::ConfigError("unknown vz_model '" + config.model + "' (known: " + known + ")");
  }
  if (!std::isfinite(config.kappa)) throw core::ConfigError("kappa must be finite");
  if (!config.regression_weights.allFinite()) {
    throw core::ConfigError("vz_regression_weights must be finite");
  }
  return factory(config);
}

std::vector<VzFeatures> ComputeVzFeatures(const std::vector<core::VelocityRecord>& records,
                                          const std::vector<core::ImuSample>& gyro_radar) {
  std::vector<VzFeatures> out(records.size());
  for (size_t i = 0; i < records.size(); ++i) {
    const core::VelocityRecord& r = records[i];
    VzFeatures& f = out[i];
    f.vx_mps = r.v_mps.x();
    f.speed_xy_mps = r.v_mps.head<2>().norm();
    f.logged_vz_mps = r.v_mps.z();
    if (i > 0) {
      const double dt_s = core::UsToS(r.scan_us - records[i - 1].scan_us);
      if (dt_s > 0.0) {
        f.speed_rate_mps2 = (f.speed_xy_mps - records[i - 1].v_mps.head<2>().norm()) / dt_s;
      }
    }
    if (gyro_radar.empty()) continue;
    const auto by_time = [](const core::ImuSample& s, core::Time_us t) { return s.t_us < t; };
    // A log without azimuth times (both 0) takes the sample nearest to the scan time.
    const bool unset = r.first_azimuth_us == 0 && r.last_azimuth_us == 0;
    const core::Time_us first_us = unset ? r.scan_us : r.first_azimuth_us;
    const core::Time_us last_us = unset ? r.scan_us - 1 : r.last_azimuth_us;
    auto lo = std::lower_bound(gyro_radar.begin(), gyro_radar.end(), first_us, by_time);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
    for (auto it = lo; it != gyro_radar.end() && it->t_us <= last_us; ++it, ++n) {
      sum += it->gyro_radps;
    }
    if (n == 0) {  // no sample inside the scan: the nearest one
      auto near = lo == gyro_radar.end() ? std::prev(lo) : lo;
      if (lo != gyro_radar.begin() && lo != gyro_radar.end() &&
          first_us - std::prev(lo)->t_us < lo->t_us - first_us) {
        near = std::prev(lo);
      }
      sum = near->gyro_radps;
      n = 1;
    }
    f.roll_rate_radps = sum.x() / n;
    f.pitch_rate_radps = sum.y() / n;
  }
  return out;
}

std::vector<core::VelocityRecord> ApplyVerticalVelocityModel(
    const std::vector<core::VelocityRecord>& records, const std::vector<VzFeatures>& features,
    const VerticalVelocityModel& model) {
  if (features.size() != records.size()) {
    throw core::ConfigError("ApplyVerticalVelocityModel: features and records differ in size");
  }
  std::vector<core::VelocityRecord> out = records;
  for (size_t i = 0; i < out.size(); ++i) out[i].v_mps.z() = model.Vz_mps(features[i]);
  return out;
}

double TiltFromKappa_rad(double kappa) {
  if (std::abs(2.0 * kappa) > 1.0) {
    throw core::ConfigError("kappa " + std::to_string(kappa) + " implies no tilt (|2 kappa| > 1)");
  }
  return 0.5 * std::asin(2.0 * kappa);
}

}  // namespace threedro::solvers
