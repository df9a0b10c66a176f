// SO(3) / SE(3) / SE(2) helpers and the Boreas yaw-pitch-roll convention.
// Exp/Log follow the usual right-handed, active convention: Exp(phi) rotates by |phi| about
// phi/|phi|. Templated where a Ceres Jet must pass through.
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "core/types.hpp"

namespace threedro::core {

template <typename T>
Eigen::Matrix<T, 3, 3> Hat(const Eigen::Matrix<T, 3, 1>& v) {
  Eigen::Matrix<T, 3, 3> m;
  m << T(0), -v(2), v(1), v(2), T(0), -v(0), -v(1), v(0), T(0);
  return m;
}

inline Eigen::Vector3d Vee(const Eigen::Matrix3d& m) {
  return Eigen::Vector3d(m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1)) * 0.5;
}

// Rodrigues' formula; a Taylor series near zero keeps it exact and differentiable there.
template <typename T>
Eigen::Matrix<T, 3, 3> ExpSO3(const Eigen::Matrix<T, 3, 1>& phi) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T theta2 = phi.squaredNorm();
  const Eigen::Matrix<T, 3, 3> K = Hat(phi);
  T a, b;
  if (theta2 < T(1e-12)) {
    a = T(1) - theta2 / T(6);
    b = T(0.5) - theta2 / T(24);
  } else {
    const T theta = sqrt(theta2);
    a = sin(theta) / theta;
    b = (T(1) - cos(theta)) / theta2;
  }
  return Eigen::Matrix<T, 3, 3>::Identity() + a * K + b * K * K;
}

// Inverse of ExpSO3, returns phi with |phi| in [0, pi].
Eigen::Vector3d LogSO3(const Eigen::Matrix3d& C);

// Left Jacobian of SO(3): ExpSE3 translation part is J(phi) * rho.
Eigen::Matrix3d LeftJacobianSO3(const Eigen::Vector3d& phi);

// xi = (rho, phi): translation-like part first, rotation second.
Matrix4d ExpSE3(const Eigen::Matrix<double, 6, 1>& xi);
Eigen::Matrix<double, 6, 1> LogSE3(const Matrix4d& T);

Matrix4d InverseSE3(const Matrix4d& T);
// Re-orthonormalises the rotation block (after long products).
Matrix4d NormalizeSE3(const Matrix4d& T);
Matrix4d MakeSE3(const Eigen::Matrix3d& C, const Eigen::Vector3d& r);

// SE(2) pose (x, y, yaw) embedded in SE(3) about z.
Matrix4d SE2ToSE3(double x_m, double y_m, double yaw_rad);

// Boreas / pyboreas orientation: C_enu_sensor = Rx(r) * Ry(p) * Rz(y) with the elementary
// matrices written as in facts.md (each is the transpose of the active rotation).
Eigen::Matrix3d YprToC_enu_sensor(double yaw_rad, double pitch_rad, double roll_rad);
// Inverse of YprToC_enu_sensor (the devkit's branch choice, pitch in [-pi/2, pi/2]).
void C_enu_sensorToYpr(const Eigen::Matrix3d& C, double* yaw_rad, double* pitch_rad,
                       double* roll_rad);

// The heading-independent reading of the same three angles, C_enu_sensor = Rz(y) Ry(-p) Rx(r)
// with active elementary rotations (x forward, pitch > 0 nose up for the z-down radar frame).
// The 2021 Boreas ground truth's vehicle motion is consistent with this reading and not with the
// devkit's (docs/conventions.md, "Caveat: pitch and roll under the devkit matrix"): the
// simulator uses it to take the physical attitude out of a real radar_poses.csv. Evaluation keeps
// YprToC_enu_sensor, as the official evaluator does.
Eigen::Matrix3d PhysicalYprToC_enu_sensor(double yaw_rad, double pitch_rad, double roll_rad);

// Rotation angle of C in [0, pi], robust to round-off outside [-1, 1].
double RotationAngle(const Eigen::Matrix3d& C);

}  // namespace threedro::core
