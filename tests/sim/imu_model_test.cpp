// The simulated gyro integrates to the ground-truth orientation; the accelerometer reads gravity.
#include "core/sim/imu_model.hpp"

#include <gtest/gtest.h>

#include "core/lie.hpp"
#include "core/sim/route.hpp"
#include "core/sim/sensor_rig.hpp"

namespace threedro::core::sim {
namespace {

struct Fixture {
  SensorRig rig;
  Trajectory tr;
  Fixture() {
    rig.radar_tilt_rad = 0.34 * M_PI / 180;
    const VehicleSamples vs = IntegrateRoute(MakeRoute("loop"), 0, 0.05);
    std::vector<Matrix4d> T(vs.T_enu_vehicle.size());
    for (size_t i = 0; i < T.size(); ++i) T[i] = vs.T_enu_vehicle[i] * rig.T_vehicle_radar();
    tr = Trajectory::FromSamples(vs.t_us, T, 0.1);
  }
};

TEST(ImuModel, NoiseFreeGyroIntegratesToGroundTruthOver60s) {
  Fixture f;
  ImuModelConfig c;
  c.add_noise = false;
  c.add_bias = false;
  const Matrix4d T_radar_dmu = f.rig.T_radar_dmu();
  const Eigen::Matrix3d C_radar_dmu = T_radar_dmu.topLeftCorner<3, 3>();
  ASSERT_GT(RotationAngle(C_radar_dmu), 1.0);      // a real rotation, not identity
  const Time_us t0 = 5000000, t1 = t0 + 60000000;  // covers turns, hills, stops, reversing
  const std::vector<ImuSample> imu = SimulateImu(f.tr, T_radar_dmu, t0, t1, c, 1);
  ASSERT_EQ(imu.size(), 12001u);
  Eigen::Matrix3d C = f.tr.At(t0).C_enu_radar * C_radar_dmu;  // C_enu_dmu
  for (size_t k = 1; k < imu.size(); ++k) {
    const double dt = UsToS(imu[k].t_us - imu[k - 1].t_us);
    C = C * ExpSO3<double>(Eigen::Vector3d(0.5 * (imu[k].gyro_radps + imu[k - 1].gyro_radps) * dt));
  }
  const Eigen::Matrix3d C_gt = f.tr.At(t1).C_enu_radar * C_radar_dmu;
  const double err = RotationAngle(C_gt.transpose() * C);
  EXPECT_LT(err, 1e-4);
  // The motion was not trivial: the orientation changed by far more than the error.
  EXPECT_GT(RotationAngle(f.tr.At(t0).C_enu_radar.transpose() * f.tr.At(t1).C_enu_radar), 0.3);
}

TEST(ImuModel, AccelerometerReadsSpecificForceAtRest) {
  Fixture f;
  ImuModelConfig c;
  c.add_noise = false;
  c.add_bias = false;
  const std::vector<ImuSample> imu = SimulateImu(f.tr, f.rig.T_radar_dmu(), 1000000, 2000000, c, 1);
  const TrajectoryState s = f.tr.At(1500000);
  ASSERT_LT(s.v_enu_mps.norm(), 1e-6);  // the loop route starts standing still
  const Eigen::Matrix3d C_enu_dmu = s.C_enu_radar * f.rig.T_radar_dmu().topLeftCorner<3, 3>();
  const Eigen::Vector3d expected = C_enu_dmu.transpose() * Eigen::Vector3d(0, 0, c.gravity_mps2);
  EXPECT_LT((imu[100].accel_mps2 - expected).norm(), 1e-9);
  // DMU z is up in this rig: at rest it reads about +g on z.
  EXPECT_NEAR(imu[100].accel_mps2.z(), c.gravity_mps2, 0.01);
}

TEST(ImuModel, BiasNoiseAndDropouts) {
  Fixture f;
  ImuModelConfig c;
  c.add_noise = false;
  c.gyro_bias_radps = Eigen::Vector3d(1e-3, -2e-3, 3e-3);
  c.dropout_probability = 0.1;
  const std::vector<ImuSample> imu = SimulateImu(f.tr, f.rig.T_radar_dmu(), 1000000, 4000000, c, 3);
  EXPECT_LT(imu.size(), 600u * 0.95);
  EXPECT_GT(imu.size(), 600u * 0.8);
  // Standing still: the gyro reads exactly its bias.
  EXPECT_LT((imu[10].gyro_radps - c.gyro_bias_radps).norm(), 1e-9);
  for (size_t k = 1; k < imu.size(); ++k) EXPECT_GT(imu[k].t_us, imu[k - 1].t_us);
}

}  // namespace
}  // namespace threedro::core::sim
