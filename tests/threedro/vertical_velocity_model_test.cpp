// Vertical-velocity models: the registry, each model's formula, and the features they read.
#include "solvers/vertical_velocity_model.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "core/error.hpp"

namespace threedro {
namespace {

solvers::VzFeatures Features(double vx, double vy) {
  solvers::VzFeatures f;
  f.vx_mps = vx;
  f.speed_xy_mps = std::hypot(vx, vy);
  return f;
}

TEST(VerticalVelocityModel, BuiltInModels) {
  solvers::VerticalVelocityConfig c;
  c.kappa = 0.01;
  c.model = "none";
  EXPECT_EQ(solvers::MakeVerticalVelocityModel(c)->Vz_mps(Features(10, 0)), 0.0);
  c.model = "kappa";
  EXPECT_DOUBLE_EQ(solvers::MakeVerticalVelocityModel(c)->Vz_mps(Features(-6, 8)), 0.1);
  c.model = "kappa_signed";
  const auto signed_model = solvers::MakeVerticalVelocityModel(c);
  EXPECT_DOUBLE_EQ(signed_model->Vz_mps(Features(6, 8)), 0.1);
  EXPECT_DOUBLE_EQ(signed_model->Vz_mps(Features(-6, 8)), -0.1);  // reversing
  c.model = "regression";
  c.regression_weights << 0.01, 0.5, 2.0, -3.0;
  solvers::VzFeatures f = Features(10, 0);
  f.speed_rate_mps2 = 0.2;
  f.roll_rate_radps = 0.01;
  f.pitch_rate_radps = 0.02;
  EXPECT_DOUBLE_EQ(solvers::MakeVerticalVelocityModel(c)->Vz_mps(f), 0.1 + 0.1 + 0.02 - 0.06);
  c.model = "tilted";
  try {
    solvers::MakeVerticalVelocityModel(c);
    FAIL() << "expected ConfigError";
  } catch (const core::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("kappa_signed"), std::string::npos) << e.what();
  }
}

class ConstantModel : public solvers::VerticalVelocityModel {
 public:
  std::string name() const override { return "constant_test"; }
  double Vz_mps(const solvers::VzFeatures&) const override { return 0.25; }
};

TEST(VerticalVelocityModel, RegistryTakesNewModels) {
  solvers::RegisterVerticalVelocityModel("constant_test", [](const auto&) {
    return std::unique_ptr<solvers::VerticalVelocityModel>(new ConstantModel());
  });
  const auto names = solvers::VerticalVelocityModelNames();
  EXPECT_NE(std::find(names.begin(), names.end(), "constant_test"), names.end());
  solvers::VerticalVelocityConfig c;
  c.model = "constant_test";
  EXPECT_EQ(solvers::MakeVerticalVelocityModel(c)->Vz_mps({}), 0.25);
}

TEST(VerticalVelocityModel, FeaturesFromLogAndGyro) {
  std::vector<core::VelocityRecord> records(2);
  records[0].scan_us = 1'000'000;
  records[0].first_azimuth_us = 1'000'000;
  records[0].last_azimuth_us = 1'249'000;
  records[0].v_mps = Eigen::Vector3d(3.0, 4.0, 0.2);
  records[1] = records[0];
  records[1].scan_us += 250'000;
  records[1].first_azimuth_us += 250'000;
  records[1].last_azimuth_us += 250'000;
  records[1].v_mps = Eigen::Vector3d(6.0, 8.0, 0.0);
  std::vector<core::ImuSample> gyro;
  for (core::Time_us t = 900'000; t < 1'600'000; t += 5'000) {
    core::ImuSample s;
    s.t_us = t;
    // Roll rate 0.01 in scan 0, 0.03 in scan 1; pitch rate -0.02 throughout.
    s.gyro_radps = Eigen::Vector3d(t < 1'250'000 ? 0.01 : 0.03, -0.02, 0.5);
    gyro.push_back(s);
  }
  const auto f = solvers::ComputeVzFeatures(records, gyro);
  ASSERT_EQ(f.size(), 2u);
  EXPECT_DOUBLE_EQ(f[0].speed_xy_mps, 5.0);
  EXPECT_DOUBLE_EQ(f[0].logged_vz_mps, 0.2);
  EXPECT_EQ(f[0].speed_rate_mps2, 0.0);
  EXPECT_DOUBLE_EQ(f[1].speed_rate_mps2, 5.0 / 0.25);
  EXPECT_NEAR(f[0].roll_rate_radps, 0.01, 1e-15);
  EXPECT_NEAR(f[1].roll_rate_radps, 0.03, 1e-15);
  EXPECT_NEAR(f[1].pitch_rate_radps, -0.02, 1e-15);
}

TEST(VerticalVelocityModel, TiltFromKappa) {
  const double a = 0.34 * M_PI / 180.0;
  EXPECT_NEAR(solvers::TiltFromKappa_rad(std::sin(a) * std::cos(a)), a, 1e-15);
  EXPECT_THROW(solvers::TiltFromKappa_rad(0.6), core::ConfigError);
}

}  // namespace
}  // namespace threedro
