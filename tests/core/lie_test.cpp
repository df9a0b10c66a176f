#include "core/lie.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

namespace threedro::core {
namespace {

Eigen::Matrix3d AxisAngle(const Eigen::Vector3d& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

TEST(LieTest, ExpSO3MatchesAxisAngleClosedForm) {
  const Eigen::Vector3d axis(0.3, -0.5, 0.8);
  for (double angle : {1e-9, 1e-4, 0.3, 1.5, 3.0}) {
    const Eigen::Matrix3d C = ExpSO3<double>(axis.normalized() * angle);
    EXPECT_TRUE(C.isApprox(AxisAngle(axis, angle), 1e-12)) << angle;
  }
}

TEST(LieTest, LogSO3InvertsExpIncludingNearPi) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    Eigen::Vector3d axis(u(rng), u(rng), u(rng));
    const double angle = (i % 4 == 0) ? M_PI - 1e-7 : std::abs(u(rng)) * M_PI;
    const Eigen::Vector3d phi = axis.normalized() * angle;
    const Eigen::Vector3d back = LogSO3(ExpSO3<double>(phi));
    EXPECT_TRUE(ExpSO3<double>(back).isApprox(ExpSO3<double>(phi), 1e-9));
    EXPECT_LE(back.norm(), M_PI + 1e-12);
  }
  EXPECT_NEAR(LogSO3(ExpSO3<double>(Eigen::Vector3d(0, 0, 1e-10))).z(), 1e-10, 1e-20);
}

TEST(LieTest, ExpSE3OfPureRotationAboutZWithForwardVelocityIsCircularArc) {
  // Constant twist: yaw rate w and forward speed v for 1 s traces a circle of radius v / w.
  const double v = 10.0, w = 0.5;
  Eigen::Matrix<double, 6, 1> xi;
  xi << v, 0, 0, 0, 0, w;
  const Matrix4d T = ExpSE3(xi);
  EXPECT_NEAR(T(0, 3), v / w * std::sin(w), 1e-12);
  EXPECT_NEAR(T(1, 3), v / w * (1 - std::cos(w)), 1e-12);
  EXPECT_NEAR(T(2, 3), 0.0, 1e-12);
  EXPECT_TRUE((T.topLeftCorner<3, 3>().isApprox(AxisAngle(Eigen::Vector3d::UnitZ(), w), 1e-12)));
}

TEST(LieTest, LogSE3InvertsExpSE3) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int i = 0; i < 100; ++i) {
    Eigen::Matrix<double, 6, 1> xi;
    for (int k = 0; k < 6; ++k) xi(k) = u(rng);
    xi.tail<3>() *= 0.9;  // keep |phi| < pi
    EXPECT_TRUE(LogSE3(ExpSE3(xi)).isApprox(xi, 1e-9));
  }
}

TEST(LieTest, InverseSE3ComposesToIdentity) {
  Eigen::Matrix<double, 6, 1> xi;
  xi << 1, -2, 3, 0.1, 0.2, -0.3;
  const Matrix4d T = ExpSE3(xi);
  EXPECT_TRUE((T * InverseSE3(T)).isApprox(Matrix4d::Identity(), 1e-12));
}

TEST(LieTest, BoreasYawPitchRollElementaryMatrices) {
  // Pure yaw: Rz(y) = [[c, s, 0], [-s, c, 0], [0, 0, 1]] as written in the devkit.
  const Eigen::Matrix3d Cy = YprToC_enu_sensor(0.4, 0.0, 0.0);
  EXPECT_NEAR(Cy(0, 1), std::sin(0.4), 1e-15);
  EXPECT_NEAR(Cy(1, 0), -std::sin(0.4), 1e-15);
  const Eigen::Matrix3d Cp = YprToC_enu_sensor(0.0, 0.3, 0.0);
  EXPECT_NEAR(Cp(0, 2), -std::sin(0.3), 1e-15);
  const Eigen::Matrix3d Cr = YprToC_enu_sensor(0.0, 0.0, 0.2);
  EXPECT_NEAR(Cr(1, 2), std::sin(0.2), 1e-15);
  // Order: roll * pitch * yaw.
  EXPECT_TRUE(YprToC_enu_sensor(0.4, 0.3, 0.2).isApprox(Cr * Cp * Cy, 1e-15));
}

TEST(LieTest, BoreasYawPitchRollRoundTrip) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  for (int i = 0; i < 200; ++i) {
    const double y = u(rng), p = u(rng) * 0.49, r = u(rng);
    double y2, p2, r2;
    C_enu_sensorToYpr(YprToC_enu_sensor(y, p, r), &y2, &p2, &r2);
    EXPECT_NEAR(y2, y, 1e-9);
    EXPECT_NEAR(p2, p, 1e-9);
    EXPECT_NEAR(r2, r, 1e-9);
  }
  // The radar frame of Boreas has roll near pi (z down): still recovered.
  double y2, p2, r2;
  C_enu_sensorToYpr(YprToC_enu_sensor(0.25, 0.03, 3.126), &y2, &p2, &r2);
  EXPECT_NEAR(r2, 3.126, 1e-12);
  // Gimbal lock: the rotation, not the angles, must round-trip.
  const Eigen::Matrix3d G = YprToC_enu_sensor(0.7, M_PI / 2, 0.2);
  C_enu_sensorToYpr(G, &y2, &p2, &r2);
  EXPECT_TRUE(YprToC_enu_sensor(y2, p2, r2).isApprox(G, 1e-9));
}

TEST(LieTest, SE2ToSE3IsRotationAboutZ) {
  const Matrix4d T = SE2ToSE3(1.0, 2.0, 0.3);
  EXPECT_TRUE((T.topLeftCorner<3, 3>().isApprox(AxisAngle(Eigen::Vector3d::UnitZ(), 0.3), 1e-15)));
  EXPECT_DOUBLE_EQ(T(0, 3), 1.0);
  EXPECT_DOUBLE_EQ(T(2, 3), 0.0);
}

TEST(LieTest, RotationAngleClampsRoundOff) {
  EXPECT_DOUBLE_EQ(RotationAngle(Eigen::Matrix3d::Identity() * (1 + 1e-15)), 0.0);
  EXPECT_NEAR(RotationAngle(AxisAngle(Eigen::Vector3d::UnitX(), 2.0)), 2.0, 1e-12);
}

}  // namespace
}  // namespace threedro::core

namespace threedro::core {
namespace {

TEST(LieTest, PhysicalYprKeepsHeadingAndTiesPitchToTheVehicle) {
  // z-down radar frame (roll pi): x axis points along the heading, raised by the pitch, at any
  // heading. The devkit matrix agrees on heading but not on pitch away from heading 0.
  for (double yaw : {0.0, 0.7, 1.6, -2.5}) {
    const Eigen::Vector3d x = PhysicalYprToC_enu_sensor(yaw, 0.05, M_PI) * Eigen::Vector3d::UnitX();
    EXPECT_NEAR(std::atan2(x.y(), x.x()), yaw, 1e-12);
    EXPECT_NEAR(std::asin(x.z()), 0.05, 1e-12);
    const Eigen::Vector3d xd = YprToC_enu_sensor(yaw, 0.0, M_PI) * Eigen::Vector3d::UnitX();
    EXPECT_NEAR(std::atan2(xd.y(), xd.x()), yaw, 1e-12);
  }
  const Eigen::Vector3d z = PhysicalYprToC_enu_sensor(0.3, 0.0, M_PI) * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(z.z(), -1.0, 1e-12);
}

}  // namespace
}  // namespace threedro::core
