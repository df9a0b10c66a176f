#include "core/sim/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/lie.hpp"

namespace threedro::core::sim {

Matrix4d TrajectoryState::T_enu_radar() const { return MakeSE3(C_enu_radar, p_enu_m); }

namespace {

// Slerp between two rotations: C0 Exp(s Log(C0^T C1)).
Eigen::Matrix3d Slerp(const Eigen::Matrix3d& C0, const Eigen::Matrix3d& C1, double s) {
  return C0 * ExpSO3<double>(s * LogSO3(C0.transpose() * C1));
}

// Cumulative uniform cubic B-spline basis and its first two derivatives (per unit u), for the
// three differences following the first control point of the segment.
void CumulativeBasis(double u, Eigen::Vector3d* b, Eigen::Vector3d* db, Eigen::Vector3d* ddb) {
  const double u2 = u * u, u3 = u2 * u;
  *b << (5.0 + 3.0 * u - 3.0 * u2 + u3) / 6.0, (1.0 + 3.0 * u + 3.0 * u2 - 2.0 * u3) / 6.0,
      u3 / 6.0;
  *db << (3.0 - 6.0 * u + 3.0 * u2) / 6.0, (3.0 + 6.0 * u - 6.0 * u2) / 6.0, 0.5 * u2;
  *ddb << (-6.0 + 6.0 * u) / 6.0, (6.0 - 12.0 * u) / 6.0, u;
}

}  // namespace

Trajectory Trajectory::FromSamples(const std::vector<Time_us>& times_us,
                                   const std::vector<Matrix4d>& T_enu_radar, double knot_dt_s) {
  if (times_us.size() < 2 || times_us.size() != T_enu_radar.size())
    throw std::invalid_argument("Trajectory::FromSamples: need at least 2 samples");
  if (!(knot_dt_s > 0.0)) throw std::invalid_argument("Trajectory::FromSamples: knot_dt_s <= 0");
  for (size_t i = 1; i < times_us.size(); ++i)
    if (times_us[i] <= times_us[i - 1])
      throw std::invalid_argument("Trajectory::FromSamples: times not strictly increasing at " +
                                  std::to_string(i));
  Trajectory tr;
  tr.dt_s_ = knot_dt_s;
  const Time_us dt_us = static_cast<Time_us>(std::llround(knot_dt_s * 1e6));
  tr.dt_s_ = static_cast<double>(dt_us) * 1e-6;
  tr.origin_us_ = times_us.front() - dt_us;
  const Time_us span_us = times_us.back() - times_us.front();
  const int n = static_cast<int>((span_us + dt_us - 1) / dt_us) + 3;
  tr.p_.resize(n);
  tr.C_.resize(n);
  size_t j = 0;  // samples j, j+1 bracket the knot time
  for (int k = 0; k < n; ++k) {
    const Time_us tk = std::clamp(tr.origin_us_ + k * dt_us, times_us.front(), times_us.back());
    while (j + 2 < times_us.size() && times_us[j + 1] < tk) ++j;
    const double s =
        static_cast<double>(tk - times_us[j]) / static_cast<double>(times_us[j + 1] - times_us[j]);
    const Matrix4d& A = T_enu_radar[j];
    const Matrix4d& B = T_enu_radar[j + 1];
    tr.p_[k] = (1.0 - s) * A.topRightCorner<3, 1>() + s * B.topRightCorner<3, 1>();
    tr.C_[k] = NormalizeSE3(MakeSE3(Slerp(A.topLeftCorner<3, 3>(), B.topLeftCorner<3, 3>(), s),
                                    Eigen::Vector3d::Zero()))
                   .topLeftCorner<3, 3>();
  }
  // A B-spline with the samples as control points would smooth them (it passes through
  // (c_{k-1} + 4 c_k + c_{k+1}) / 6 at knot k). Iterate the control points until the spline
  // passes through the resampled poses at the knots (Jacobi on the 1-4-1 system, error x2/3 per
  // sweep), so the ground truth stays the recorded motion.
  tr.begin_us_ = times_us.front();
  tr.end_us_ = times_us.back();
  const std::vector<Eigen::Vector3d> p_target = tr.p_;
  const std::vector<Eigen::Matrix3d> C_target = tr.C_;
  tr.dphi_.assign(n, Eigen::Vector3d::Zero());
  for (int iter = 0; iter <= 30; ++iter) {
    for (int k = 1; k < n; ++k) tr.dphi_[k] = LogSO3(tr.C_[k - 1].transpose() * tr.C_[k]);
    if (iter == 30) break;
    std::vector<Eigen::Vector3d> dp(n, Eigen::Vector3d::Zero()), dr(n, Eigen::Vector3d::Zero());
    for (int k = 1; k + 2 < n; ++k) {
      const TrajectoryState s = tr.AtSeconds(k * tr.dt_s_);
      dp[k] = p_target[k] - s.p_enu_m;
      dr[k] = LogSO3(s.C_enu_radar.transpose() * C_target[k]);
    }
    for (int k = 1; k + 2 < n; ++k) {
      tr.p_[k] += dp[k];
      tr.C_[k] = tr.C_[k] * ExpSO3<double>(dr[k]);
    }
  }
  return tr;
}

TrajectoryState Trajectory::At(Time_us t_us) const {
  return AtSeconds(static_cast<double>(t_us - origin_us_) * 1e-6);
}

TrajectoryState Trajectory::AtSeconds(double t_s) const {
  if (p_.size() < 4) throw std::logic_error("Trajectory: empty");
  const double t_begin = static_cast<double>(begin_us_ - origin_us_) * 1e-6;
  const double t_end = static_cast<double>(end_us_ - origin_us_) * 1e-6;
  t_s = std::clamp(t_s, t_begin, t_end);
  const int n = static_cast<int>(p_.size());
  int k = static_cast<int>(std::floor(t_s / dt_s_));
  k = std::clamp(k, 1, n - 3);
  const double u = t_s / dt_s_ - k;
  Eigen::Vector3d b, db, ddb;
  CumulativeBasis(u, &b, &db, &ddb);
  const double inv_dt = 1.0 / dt_s_;

  TrajectoryState s;
  // Position: p = c_{k-1} + sum_j b_j (c_{k-1+j} - c_{k-2+j}).
  s.p_enu_m = p_[k - 1];
  for (int j = 0; j < 3; ++j) {
    const Eigen::Vector3d d = p_[k + j] - p_[k + j - 1];
    s.p_enu_m += b[j] * d;
    s.v_enu_mps += db[j] * inv_dt * d;
    s.a_enu_mps2 += ddb[j] * inv_dt * inv_dt * d;
  }
  // Orientation: C = C_{k-1} prod_j A_j, A_j = Exp(b_j dphi_{k+j}). Body rate by the recursion
  // w_j = A_j^T w_{j-1} + db_j dphi, and its derivative.
  Eigen::Matrix3d C = C_[k - 1];
  Eigen::Vector3d w = Eigen::Vector3d::Zero(), dw = Eigen::Vector3d::Zero();
  for (int j = 0; j < 3; ++j) {
    const Eigen::Vector3d& phi = dphi_[k + j];
    const Eigen::Matrix3d A = ExpSO3<double>(Eigen::Vector3d(b[j] * phi));
    const Eigen::Vector3d rate = db[j] * inv_dt * phi;
    const Eigen::Vector3d w_prev = A.transpose() * w;
    dw = A.transpose() * dw - Hat(rate) * w_prev + ddb[j] * inv_dt * inv_dt * phi;
    w = w_prev + rate;
    C = C * A;
  }
  s.C_enu_radar = C;
  s.w_radar_radps = w;
  s.dw_radar_radps2 = dw;
  return s;
}

GroundTruthPose GroundTruthAt(const Trajectory& trajectory, Time_us t_us) {
  const TrajectoryState s = trajectory.At(t_us);
  GroundTruthPose g;
  g.t_us = t_us;
  g.p_enu_m = s.p_enu_m;
  g.v_enu_mps = s.v_enu_mps;
  C_enu_sensorToYpr(s.C_enu_radar, &g.heading_rad, &g.pitch_rad, &g.roll_rad);
  g.w_sensor_radps = s.w_radar_radps;
  return g;
}

GroundTruthPose GroundTruthAt(const Trajectory& trajectory, Time_us t_us,
                              const Matrix4d& T_radar_sensor) {
  const TrajectoryState s = trajectory.At(t_us);
  const Eigen::Matrix3d C_radar_sensor = T_radar_sensor.topLeftCorner<3, 3>();
  const Eigen::Vector3d r_radar_sensor = T_radar_sensor.topRightCorner<3, 1>();
  GroundTruthPose g;
  g.t_us = t_us;
  g.p_enu_m = s.p_enu_m + s.C_enu_radar * r_radar_sensor;
  // A point fixed to the radar moves with v + C (w x r).
  g.v_enu_mps = s.v_enu_mps + s.C_enu_radar * s.w_radar_radps.cross(r_radar_sensor);
  C_enu_sensorToYpr(s.C_enu_radar * C_radar_sensor, &g.heading_rad, &g.pitch_rad, &g.roll_rad);
  g.w_sensor_radps = C_radar_sensor.transpose() * s.w_radar_radps;
  return g;
}

}  // namespace threedro::core::sim
