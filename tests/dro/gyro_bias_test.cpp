// Gyro bias estimated while stationary (issue 4): a simulated Boreas-RT sequence that starts with
// 6 s at rest, the DMU gyro carrying a large constant bias. The pipeline must recover the bias
// projected on the radar's z axis from the stationary scans, and leave it alone when disabled.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/io/sequence.hpp"
#include "core/sim/simulator.hpp"
#include "solvers/dro_config.hpp"
#include "solvers/dro_pipeline.hpp"
#include "solvers/sequence_runner.hpp"
#include "test_support.hpp"

namespace threedro {
namespace {

struct BiasRun {
  std::vector<solvers::ScanResult> results;
  double final_bias_radps = 0.0;
};

BiasRun RunDro(const core::Sequence& seq, bool estimate) {
  solvers::DroConfig c =
      solvers::LoadDroConfig(std::string(THREEDRO_SOURCE_DIR) + "/data/config/boreas_rt.yaml");
  c.gyro_bias_estimation = estimate;
  const Eigen::Matrix3d C_radar_dmu = seq.T_radar_imu().topLeftCorner<3, 3>();
  solvers::DroPipeline dro(c, C_radar_dmu, true);
  BiasRun run;
  dro.SetCallback([&](const solvers::ScanResult& r) { run.results.push_back(r); });
  solvers::RunSequence(seq, &dro, {});
  run.final_bias_radps = dro.gyro_bias_radps();
  return run;
}

TEST(GyroBias, EstimatedFromTheStationaryStart) {
  testing::TempDir tmp;
  core::sim::SimulatorConfig sc;
  sc.route = "loop";  // 6 s at rest, then driving
  sc.duration_s = 9.0;
  sc.scene = "suburbs";
  sc.moving_vehicles = false;
  sc.imu.gyro_bias_radps = Eigen::Vector3d(2e-4, -3e-4, 1.5e-3);
  const std::string dir = (tmp.path() / "boreas-2025-01-01-00-00").string();
  core::sim::SimulateSequence(sc, dir);
  const core::Sequence seq = core::Sequence::Open(dir);
  ASSERT_GT(seq.num_scans(), 30u);
  const Eigen::Matrix3d C_radar_dmu = seq.T_radar_imu().topLeftCorner<3, 3>();
  const double truth = C_radar_dmu.row(2).dot(sc.imu.gyro_bias_radps);
  ASSERT_GT(std::abs(truth), 1e-3);

  const BiasRun on = RunDro(seq, true);
  // Sim noise is 5.8e-6 rad/s/sqrt(Hz): a 3 s mean is good to ~4e-6 rad/s.
  EXPECT_NEAR(on.final_bias_radps, truth, 3e-5);
  // Not before 3 s of stationary scans (each needing a stationary neighbour on both sides).
  for (const auto& r : on.results) {
    if (r.stamp_us - on.results.front().stamp_us < 3'000'000) {
      EXPECT_EQ(r.gyro_bias_radps, 0.0) << "scan " << r.index;
    }
  }
  // Once driving, the scans use the estimated bias: their mean yaw rate is the true one (~0 on
  // the straight start of the loop), not the bias.
  const auto& last = on.results.back();
  EXPECT_NEAR(last.gyro_bias_radps, truth, 3e-5);
  EXPECT_LT(std::abs(last.yaw_rate_radps), 2e-4);

  const BiasRun off = RunDro(seq, false);
  EXPECT_EQ(off.final_bias_radps, 0.0);
  EXPECT_NEAR(off.results.back().yaw_rate_radps, on.results.back().yaw_rate_radps + truth, 2e-4);
}

}  // namespace
}  // namespace threedro
