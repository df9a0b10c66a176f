#include "core/radar/motion_model.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace threedro::core {

Eigen::Matrix2d Pose2::C() const { return Rot2(yaw_rad); }

Pose2 Pose2::operator*(const Pose2& T_b_c) const {
  Pose2 out;
  out.yaw_rad = std::remainder(yaw_rad + T_b_c.yaw_rad, 2.0 * M_PI);
  out.r_m = C() * T_b_c.r_m + r_m;
  return out;
}

Pose2 Pose2::Inverse() const {
  Pose2 out;
  out.yaw_rad = -yaw_rad;
  out.r_m = -(C().transpose() * r_m);
  return out;
}

Matrix4d Pose2::ToSE3() const {
  Matrix4d T = Matrix4d::Identity();
  T.topLeftCorner<2, 2>() = C();
  T.block<2, 1>(0, 3) = r_m;
  return T;
}

std::vector<YawRateSample> RadarYawRates(const std::vector<ImuSample>& imu,
                                         const Eigen::Matrix3d& C_radar_dmu, double bias_radps) {
  std::vector<YawRateSample> out;
  out.reserve(imu.size());
  const Eigen::RowVector3d z_row = C_radar_dmu.row(2);
  for (const ImuSample& s : imu) out.push_back({s.t_us, z_row.dot(s.gyro_radps) - bias_radps});
  return out;
}

namespace {

// Cumulative integral of the piecewise-linear rate at each sample time (from sample 0).
std::vector<double> CumulativeYaw(const std::vector<YawRateSample>& g) {
  std::vector<double> c(g.size(), 0.0);
  for (size_t k = 1; k < g.size(); ++k) {
    c[k] = c[k - 1] +
           0.5 * (g[k].yaw_rate_radps + g[k - 1].yaw_rate_radps) * UsToS(g[k].t_us - g[k - 1].t_us);
  }
  return c;
}

// Integral of the rate from sample 0's time to t (constant extrapolation outside).
double YawAt(const std::vector<YawRateSample>& g, const std::vector<double>& cum, Time_us t) {
  if (t <= g.front().t_us) return g.front().yaw_rate_radps * UsToS(t - g.front().t_us);
  if (t >= g.back().t_us) return cum.back() + g.back().yaw_rate_radps * UsToS(t - g.back().t_us);
  const auto it = std::upper_bound(g.begin(), g.end(), t,
                                   [](Time_us a, const YawRateSample& s) { return a < s.t_us; });
  const size_t k = static_cast<size_t>(it - g.begin()) - 1;  // g[k].t <= t < g[k+1].t
  const double span = UsToS(g[k + 1].t_us - g[k].t_us);
  const double dt = UsToS(t - g[k].t_us);
  const double w_t = g[k].yaw_rate_radps +
                     (g[k + 1].yaw_rate_radps - g[k].yaw_rate_radps) * (span > 0 ? dt / span : 0.0);
  return cum[k] + 0.5 * (g[k].yaw_rate_radps + w_t) * dt;
}

void CheckGyro(const std::vector<YawRateSample>& gyro) {
  if (gyro.empty()) throw std::invalid_argument("motion model: no gyro samples");
  for (size_t k = 1; k < gyro.size(); ++k) {
    if (gyro[k].t_us < gyro[k - 1].t_us) {
      throw std::invalid_argument("motion model: gyro samples not sorted by time");
    }
  }
}

}  // namespace

std::vector<double> IntegrateYaw(const std::vector<YawRateSample>& gyro, Time_us t0_us,
                                 const std::vector<Time_us>& times_us) {
  CheckGyro(gyro);
  const std::vector<double> cum = CumulativeYaw(gyro);
  const double y0 = YawAt(gyro, cum, t0_us);
  std::vector<double> out(times_us.size());
  for (size_t i = 0; i < times_us.size(); ++i) out[i] = YawAt(gyro, cum, times_us[i]) - y0;
  return out;
}

ScanMotion GyroScanMotion(const std::vector<YawRateSample>& gyro, Time_us origin_us,
                          const std::vector<Time_us>& times_us) {
  ScanMotion m;
  m.origin_us = origin_us;
  const size_t n = times_us.size();
  m.dt_s.resize(n);
  m.A.assign(n, Eigen::Matrix2d::Zero());
  m.yaw_rad = IntegrateYaw(gyro, origin_us, times_us);
  for (size_t i = 0; i < n; ++i) m.dt_s[i] = UsToS(times_us[i] - origin_us);

  // Trapezoid of R(theta) outwards from the origin, over the sorted azimuth times.
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](size_t a, size_t b) { return times_us[a] < times_us[b]; });
  const auto first_after = std::lower_bound(order.begin(), order.end(), origin_us,
                                            [&](size_t a, Time_us t) { return times_us[a] < t; });
  const size_t split = static_cast<size_t>(first_after - order.begin());
  // Forward: origin -> later times.
  double prev_dt = 0.0, prev_yaw = 0.0;
  Eigen::Matrix2d acc = Eigen::Matrix2d::Zero();
  for (size_t k = split; k < n; ++k) {
    const size_t i = order[k];
    acc += 0.5 * (Rot2(prev_yaw) + Rot2(m.yaw_rad[i])) * (m.dt_s[i] - prev_dt);
    m.A[i] = acc;
    prev_dt = m.dt_s[i];
    prev_yaw = m.yaw_rad[i];
  }
  // Backward: origin -> earlier times (negative dt gives the negative integral).
  prev_dt = 0.0;
  prev_yaw = 0.0;
  acc.setZero();
  for (size_t k = split; k-- > 0;) {
    const size_t i = order[k];
    acc += 0.5 * (Rot2(prev_yaw) + Rot2(m.yaw_rad[i])) * (m.dt_s[i] - prev_dt);
    m.A[i] = acc;
    prev_dt = m.dt_s[i];
    prev_yaw = m.yaw_rad[i];
  }
  return m;
}

Pose2 GyroRelativePose(const std::vector<YawRateSample>& gyro, const Eigen::Vector2d& v_mps,
                       Time_us t0_us, Time_us t1_us, Time_us step_us) {
  if (t1_us == t0_us) return Pose2{};
  const Time_us span = t1_us - t0_us;
  const Time_us n = std::max<Time_us>(1, (std::abs(span) + step_us - 1) / step_us);
  std::vector<Time_us> times;
  times.reserve(static_cast<size_t>(n));
  for (Time_us k = 1; k <= n; ++k) times.push_back(t0_us + span * k / n);
  const ScanMotion m = GyroScanMotion(gyro, t0_us, times);
  Pose2 T;
  T.yaw_rad = m.yaw_rad.back();
  T.r_m = m.A.back() * v_mps;
  return T;
}

Pose2 ConstantYawRatePose(const Eigen::Vector2d& v_mps, double w_radps, double dt_s) {
  double yaw = 0.0;
  Eigen::Matrix2d A;
  ConstantYawRateMotion(w_radps, dt_s, &yaw, &A);
  Pose2 T;
  T.yaw_rad = yaw;
  T.r_m = A * v_mps;
  return T;
}

}  // namespace threedro::core
