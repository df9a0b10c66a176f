#include "core/lie.hpp"

#include <Eigen/Dense>
#include <algorithm>

namespace threedro::core {

Eigen::Vector3d LogSO3(const Eigen::Matrix3d& C) {
  const double cos_theta = std::clamp((C.trace() - 1.0) * 0.5, -1.0, 1.0);
  // atan2 keeps full precision near 0 and pi, where acos alone loses half the digits.
  const double theta = std::atan2(Vee(C).norm(), cos_theta);
  if (theta < 1e-7) return Vee(C);  // first order: C ~ I + hat(phi)
  if (M_PI - theta < 1e-5) {
    // Near pi the antisymmetric part vanishes: take the axis from the symmetric part.
    // (C + C^T) / 2 = cos(theta) I + (1 - cos(theta)) a a^T.
    const Eigen::Matrix3d B =
        ((C + C.transpose()) * 0.5 - cos_theta * Eigen::Matrix3d::Identity()) / (1.0 - cos_theta);
    int k;
    B.diagonal().maxCoeff(&k);
    Eigen::Vector3d axis = B.col(k) / std::sqrt(std::max(B(k, k), 1e-300));
    // Fix the sign with the (small) antisymmetric part when it is informative.
    const Eigen::Vector3d w = Vee(C);
    if (w.dot(axis) < 0) axis = -axis;
    return axis.normalized() * theta;
  }
  return Vee(C) * (theta / std::sin(theta));
}

Eigen::Matrix3d LeftJacobianSO3(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  const Eigen::Matrix3d K = Hat(phi);
  if (theta < 1e-6) return Eigen::Matrix3d::Identity() + 0.5 * K + K * K / 6.0;
  const double t2 = theta * theta;
  return Eigen::Matrix3d::Identity() + (1.0 - std::cos(theta)) / t2 * K +
         (theta - std::sin(theta)) / (t2 * theta) * K * K;
}

Matrix4d MakeSE3(const Eigen::Matrix3d& C, const Eigen::Vector3d& r) {
  Matrix4d T = Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = C;
  T.topRightCorner<3, 1>() = r;
  return T;
}

Matrix4d ExpSE3(const Eigen::Matrix<double, 6, 1>& xi) {
  const Eigen::Vector3d rho = xi.head<3>();
  const Eigen::Vector3d phi = xi.tail<3>();
  return MakeSE3(ExpSO3<double>(phi), LeftJacobianSO3(phi) * rho);
}

Eigen::Matrix<double, 6, 1> LogSE3(const Matrix4d& T) {
  const Eigen::Vector3d phi = LogSO3(T.topLeftCorner<3, 3>());
  Eigen::Matrix<double, 6, 1> xi;
  xi.head<3>() = LeftJacobianSO3(phi).inverse() * T.topRightCorner<3, 1>();
  xi.tail<3>() = phi;
  return xi;
}

Matrix4d InverseSE3(const Matrix4d& T) {
  const Eigen::Matrix3d Ct = T.topLeftCorner<3, 3>().transpose();
  return MakeSE3(Ct, -Ct * T.topRightCorner<3, 1>());
}

Matrix4d NormalizeSE3(const Matrix4d& T) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(T.topLeftCorner<3, 3>(),
                                        Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d C = svd.matrixU() * svd.matrixV().transpose();
  if (C.determinant() < 0) {
    Eigen::Matrix3d U = svd.matrixU();
    U.col(2) *= -1;
    C = U * svd.matrixV().transpose();
  }
  return MakeSE3(C, T.topRightCorner<3, 1>());
}

Matrix4d SE2ToSE3(double x_m, double y_m, double yaw_rad) {
  Eigen::Matrix3d C = Eigen::Matrix3d::Identity();
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  C(0, 0) = c;
  C(0, 1) = -s;
  C(1, 0) = s;
  C(1, 1) = c;
  return MakeSE3(C, Eigen::Vector3d(x_m, y_m, 0.0));
}

Eigen::Matrix3d YprToC_enu_sensor(double yaw_rad, double pitch_rad, double roll_rad) {
  const double cy = std::cos(yaw_rad), sy = std::sin(yaw_rad);
  const double cp = std::cos(pitch_rad), sp = std::sin(pitch_rad);
  const double cr = std::cos(roll_rad), sr = std::sin(roll_rad);
  Eigen::Matrix3d Rx, Ry, Rz;
  Rx << 1, 0, 0, 0, cr, sr, 0, -sr, cr;
  Ry << cp, 0, -sp, 0, 1, 0, sp, 0, cp;
  Rz << cy, sy, 0, -sy, cy, 0, 0, 0, 1;
  return Rx * Ry * Rz;
}

void C_enu_sensorToYpr(const Eigen::Matrix3d& C, double* yaw_rad, double* pitch_rad,
                       double* roll_rad) {
  // C = Rx(r) Ry(p) Rz(y); its last column is (-sp, sr cp, cr cp) and first row (cp cy, cp sy, -sp).
  const double c_p = std::hypot(C(2, 2), C(1, 2));
  if (c_p > 1e-14) {
    *roll_rad = std::atan2(C(1, 2), C(2, 2));
    *pitch_rad = std::atan2(-C(0, 2), c_p);
    *yaw_rad = std::atan2(C(0, 1), C(0, 0));
  } else {  // gimbal lock: roll is not separable from yaw, put it all in yaw
    *roll_rad = 0.0;
    *pitch_rad = std::atan2(-C(0, 2), c_p);
    *yaw_rad = std::atan2(-C(1, 0), C(1, 1));
  }
}

Eigen::Matrix3d PhysicalYprToC_enu_sensor(double yaw_rad, double pitch_rad, double roll_rad) {
  return (Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(-pitch_rad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

double RotationAngle(const Eigen::Matrix3d& C) {
  return std::acos(std::clamp((C.trace() - 1.0) * 0.5, -1.0, 1.0));
}

}  // namespace threedro::core
