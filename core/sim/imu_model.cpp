#include "core/sim/imu_model.hpp"

#include <cmath>
#include <random>

namespace threedro::core::sim {

std::vector<ImuSample> SimulateImu(const Trajectory& trajectory, const Matrix4d& T_radar_dmu,
                                   Time_us t0_us, Time_us t1_us, const ImuModelConfig& config,
                                   std::uint64_t seed) {
  std::vector<ImuSample> out;
  const double period_us = 1e6 / config.rate_hz;
  const Eigen::Matrix3d C_radar_dmu = T_radar_dmu.topLeftCorner<3, 3>();
  const Eigen::Matrix3d C_dmu_radar = C_radar_dmu.transpose();
  const Eigen::Vector3d r_radar = T_radar_dmu.topRightCorner<3, 1>();  // DMU origin, radar frame
  std::mt19937_64 rng(seed ^ 0x696d75ULL);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const double sg = config.gyro_noise_radps_per_sqrt_hz * std::sqrt(config.rate_hz);
  const double sa = config.accel_noise_mps2_per_sqrt_hz * std::sqrt(config.rate_hz);
  const Eigen::Vector3d g_enu(0.0, 0.0, -config.gravity_mps2);
  for (long k = 0;; ++k) {
    const Time_us t = t0_us + static_cast<Time_us>(std::llround(k * period_us));
    if (t > t1_us) break;
    const TrajectoryState s = trajectory.At(t);
    const Eigen::Vector3d& w = s.w_radar_radps;
    const Eigen::Vector3d lever = s.dw_radar_radps2.cross(r_radar) + w.cross(w.cross(r_radar));
    const Eigen::Vector3d a_dmu_enu = s.a_enu_mps2 + s.C_enu_radar * lever;
    ImuSample m;
    m.t_us = t;
    m.gyro_radps = C_dmu_radar * w;
    m.accel_mps2 = C_dmu_radar * (s.C_enu_radar.transpose() * (a_dmu_enu - g_enu));
    // Draw noise for every grid sample (dropped or not) so drop-outs do not shift the noise.
    Eigen::Vector3d ng, na;
    for (int i = 0; i < 3; ++i) ng[i] = gauss(rng);
    for (int i = 0; i < 3; ++i) na[i] = gauss(rng);
    const double drop = uni(rng);
    if (config.add_bias) {
      m.gyro_radps += config.gyro_bias_radps;
      m.accel_mps2 += config.accel_bias_mps2;
    }
    if (config.add_noise) {
      m.gyro_radps += sg * ng;
      m.accel_mps2 += sa * na;
    }
    if (drop < config.dropout_probability) continue;
    out.push_back(m);
  }
  return out;
}

}  // namespace threedro::core::sim
