#include "core/eval/kitti_metrics.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "core/lie.hpp"

namespace threedro::core {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Unnormalised axis part of C (twice the antisymmetric part's vector), as pylgmath uses it.
Eigen::Vector3d AntisymmetricVector(const Eigen::Matrix3d& C) {
  return Eigen::Vector3d(C(2, 1) - C(1, 2), C(0, 2) - C(2, 0), C(1, 0) - C(0, 1));
}

// pylgmath so3 rot2vec: angle from the clamped arccos of the trace; axis from the antisymmetric
// part unless sin(angle) is below 1e-9 (then near pi: the symmetric part; near 0: zero).
Eigen::Vector3d DevkitLogSO3(const Eigen::Matrix3d& C) {
  const double phi = std::acos(std::clamp(0.5 * (C.trace() - 1.0), -1.0, 1.0));
  const double s = std::sin(phi);
  if (std::abs(s) > 1e-9) return phi * (0.5 / s) * AntisymmetricVector(C);
  if (std::abs(phi) > 1e-9) return LogSO3(C);  // angle ~ pi: any consistent axis choice
  return Eigen::Vector3d::Zero();
}

// pylgmath vec2jacinv (below an angle of 1e-12 its series with zero terms is the identity).
Eigen::Matrix3d DevkitJacobianInverse(const Eigen::Vector3d& phi) {
  const double angle = phi.norm();
  if (angle < 1e-12) return Eigen::Matrix3d::Identity();
  const Eigen::Vector3d a = phi / angle;
  const double h = 0.5 * angle;
  const double h_cot = h / std::tan(h);
  return h_cot * Eigen::Matrix3d::Identity() + (1.0 - h_cot) * a * a.transpose() - h * Hat(a);
}

// pylgmath vec2rot / vec2jac, identity below an angle of 1e-12.
Eigen::Matrix3d DevkitExpSO3(const Eigen::Vector3d& phi) {
  const double angle = phi.norm();
  if (angle < 1e-12) return Eigen::Matrix3d::Identity();
  const Eigen::Vector3d a = phi / angle;
  const double c = std::cos(angle), s = std::sin(angle);
  return c * Eigen::Matrix3d::Identity() + (1.0 - c) * a * a.transpose() + s * Hat(a);
}

Eigen::Matrix3d DevkitJacobian(const Eigen::Vector3d& phi) {
  const double angle = phi.norm();
  if (angle < 1e-12) return Eigen::Matrix3d::Identity();
  const Eigen::Vector3d a = phi / angle;
  const double sa = std::sin(angle) / angle;
  const double ca = (1.0 - std::cos(angle)) / angle;
  return sa * Eigen::Matrix3d::Identity() + (1.0 - sa) * a * a.transpose() + ca * Hat(a);
}

// The devkit's get_inverse_tf: [C^T, -C^T r].
Matrix4d InverseTf(const Matrix4d& T) {
  Matrix4d out = Matrix4d::Identity();
  const Eigen::Matrix3d Ct = T.topLeftCorner<3, 3>().transpose();
  out.topLeftCorner<3, 3>() = Ct;
  out.topRightCorner<3, 1>() = -Ct * T.topRightCorner<3, 1>();
  return out;
}

}  // namespace

std::string ToString(OdometryMode mode) { return mode == OdometryMode::kSE2 ? "se2" : "se3"; }

OdometryMode ParseOdometryMode(const std::string& text) {
  std::string t = text;
  std::transform(t.begin(), t.end(), t.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (t == "se3") return OdometryMode::kSE3;
  if (t == "se2") return OdometryMode::kSE2;
  throw ConfigError("unknown odometry mode '" + text + "' (expected se3 or se2)");
}

Matrix4d EnforceOrthogonality(const Matrix4d& T) {
  const Eigen::Matrix3d C = T.topLeftCorner<3, 3>();
  if (std::abs(C.determinant() - 1.0) < 1e-10) return T;
  const Eigen::Vector3d c1 = C.col(1).normalized();
  const Eigen::Vector3d c2 = C.col(2).normalized();
  const Eigen::Vector3d c0 = c1.cross(c2);
  Matrix4d out = T;
  out.block<3, 1>(0, 0) = c0;
  out.block<3, 1>(0, 1) = c2.cross(c0);
  out.block<3, 1>(0, 2) = c2;
  return out;
}

Matrix4d GroundTruthToT_k_i(const GroundTruthPose& row, OdometryMode mode,
                            const Matrix4d& T_frame_sensor) {
  Matrix4d T_i_k = Matrix4d::Identity();
  if (mode == OdometryMode::kSE3) {
    T_i_k.topLeftCorner<3, 3>() = YprToC_enu_sensor(row.heading_rad, row.pitch_rad, row.roll_rad);
    T_i_k.topRightCorner<3, 1>() = row.p_enu_m;
  } else {
    // std::nearbyint rounds half to even in the default rounding mode, as numpy.round does.
    const double pitch = std::nearbyint(row.pitch_rad / M_PI) * M_PI;
    const double roll = std::nearbyint(row.roll_rad / M_PI) * M_PI;
    T_i_k.topLeftCorner<3, 3>() = YprToC_enu_sensor(row.heading_rad, pitch, roll);
    T_i_k(0, 3) = row.p_enu_m.x();
    T_i_k(1, 3) = row.p_enu_m.y();
  }
  if (T_frame_sensor == Matrix4d::Identity()) return EnforceOrthogonality(InverseTf(T_i_k));
  return EnforceOrthogonality(EnforceOrthogonality(T_frame_sensor) * InverseTf(T_i_k));
}

std::vector<double> TrajectoryDistances(const std::vector<Matrix4d>& T_k_i) {
  std::vector<double> dist;
  dist.reserve(T_k_i.size());
  if (T_k_i.empty()) return dist;
  dist.push_back(0.0);
  Eigen::Vector3d prev = InverseTf(T_k_i[0]).topRightCorner<3, 1>();
  for (size_t k = 1; k < T_k_i.size(); ++k) {
    const Eigen::Vector3d cur = InverseTf(T_k_i[k]).topRightCorner<3, 1>();
    dist.push_back(dist.back() + (prev - cur).norm());
    prev = cur;
  }
  return dist;
}

int LastFrameFromSegmentLength(const std::vector<double>& dist, int first_frame, double length_m) {
  if (first_frame < 0) return -1;
  for (size_t k = static_cast<size_t>(first_frame); k < dist.size(); ++k) {
    if (dist[k] > dist[static_cast<size_t>(first_frame)] + length_m) return static_cast<int>(k);
  }
  return -1;
}

Matrix4d ProjectErrorToSE2(const Matrix4d& E) {
  const Eigen::Vector3d phi = DevkitLogSO3(E.topLeftCorner<3, 3>());
  Eigen::Vector3d rho = DevkitJacobianInverse(phi) * E.topRightCorner<3, 1>();
  rho.z() = 0.0;
  const Eigen::Vector3d phi_planar(0.0, 0.0, phi.z());
  return MakeSE3(DevkitExpSO3(phi_planar), DevkitJacobian(phi_planar) * rho);
}

double DevkitRotationError_rad(const Matrix4d& E) {
  return std::acos(std::clamp(0.5 * (E.topLeftCorner<3, 3>().trace() - 1.0), -1.0, 1.0));
}

std::vector<SegmentError> CalcSequenceErrors(const std::vector<Matrix4d>& T_gt_k_i,
                                             const std::vector<Matrix4d>& T_pred_k_i,
                                             OdometryMode mode, const KittiOptions& options) {
  if (T_gt_k_i.size() != T_pred_k_i.size()) {
    throw ConfigError("CalcSequenceErrors: " + std::to_string(T_gt_k_i.size()) +
                      " ground-truth poses but " + std::to_string(T_pred_k_i.size()) +
                      " predicted poses (align them by time first)");
  }
  if (options.step_size < 1) throw ConfigError("CalcSequenceErrors: step_size must be >= 1");
  const std::vector<double> dist = TrajectoryDistances(T_gt_k_i);
  std::vector<SegmentError> segments;
  const int n = static_cast<int>(T_gt_k_i.size());
  for (int first = 0; first < n; first += options.step_size) {
    const Matrix4d inv_gt_first = InverseTf(T_gt_k_i[first]);
    const Matrix4d inv_pred_first = InverseTf(T_pred_k_i[first]);
    for (const double length : options.lengths_m) {
      const int last = LastFrameFromSegmentLength(dist, first, length);
      if (last < 0) continue;
      const Matrix4d dT_gt = T_gt_k_i[last] * inv_gt_first;
      const Matrix4d dT_pred = T_pred_k_i[last] * inv_pred_first;
      Matrix4d E = dT_gt * InverseTf(dT_pred);
      if (mode == OdometryMode::kSE2) E = ProjectErrorToSE2(E);
      SegmentError s;
      s.first_frame = first;
      s.last_frame = last;
      s.length_m = length;
      s.r_err_rad_per_m = DevkitRotationError_rad(E) / length;
      s.t_err_m_per_m = E.topRightCorner<3, 1>().norm() / length;
      segments.push_back(s);
    }
  }
  return segments;
}

KittiStats GetStats(const std::vector<SegmentError>& segments, const KittiOptions& options) {
  KittiStats stats;
  const size_t m = options.lengths_m.size();
  stats.lengths_m = options.lengths_m;
  std::vector<double> t_sum(m, 0.0), r_sum(m, 0.0);
  stats.num_segments_per_length.assign(m, 0);
  double t_total = 0.0, r_total = 0.0;
  for (const SegmentError& s : segments) {
    t_total += s.t_err_m_per_m;
    r_total += s.r_err_rad_per_m;
    const auto it = std::find(options.lengths_m.begin(), options.lengths_m.end(), s.length_m);
    if (it == options.lengths_m.end()) {
      throw ConfigError("GetStats: segment length " + std::to_string(s.length_m) +
                        " m is not one of the evaluated lengths");
    }
    const size_t j = static_cast<size_t>(it - options.lengths_m.begin());
    t_sum[j] += s.t_err_m_per_m;
    r_sum[j] += s.r_err_rad_per_m;
    ++stats.num_segments_per_length[j];
  }
  constexpr double kRadToDeg = 180.0 / M_PI;
  stats.num_segments = static_cast<int>(segments.size());
  const double count = static_cast<double>(segments.size());
  stats.t_err_percent = segments.empty() ? kNaN : t_total / count * 100.0;
  stats.r_err_deg_per_m = segments.empty() ? kNaN : r_total / count * kRadToDeg;
  for (size_t j = 0; j < m; ++j) {
    const int c = stats.num_segments_per_length[j];
    stats.t_err_percent_per_length.push_back(c ? t_sum[j] / c * 100.0 : kNaN);
    stats.r_err_deg_per_m_per_length.push_back(c ? r_sum[j] / c * kRadToDeg : kNaN);
  }
  return stats;
}

}  // namespace threedro::core
