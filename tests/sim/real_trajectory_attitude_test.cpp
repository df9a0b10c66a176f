// The simulator takes the physical radar attitude out of a real radar_poses.csv. Proof on the
// real 2021 trajectory: the simulated radar's body velocity stays in its x-y plane to within a
// small tilt, as a rigidly mounted radar on a car must; the devkit matrix reading of the same
// angles would not (conventions.md, "Caveat: pitch and roll under the devkit matrix").
#include <gtest/gtest.h>

#include <cmath>

#include "core/io/csv_io.hpp"
#include "core/sim/simulator.hpp"
#include "test_support.hpp"

namespace threedro::core::sim {
namespace {

TEST(RealTrajectoryAttitudeTest, SimulatedRadarVelocityStaysInItsPlane) {
  const auto csv = testing::SharedData("boreas-2021-09-02-11-42/applanix/radar_poses.csv");
  THREEDRO_REQUIRE_SHARED(csv);
  SimulatorConfig config;
  config.trajectory_csv = csv.string();
  config.start_s = 100.0;
  config.duration_s = 300.0;
  config.scene = "empty";
  const Simulation sim = BuildSimulation(config);

  double sum_sq = 0.0, sum_sq_devkit = 0.0;
  int n = 0;
  for (Time_us t : sim.scan_times_us) {
    const GroundTruthPose g = GroundTruthAt(sim.trajectory, t);
    const double speed = g.v_enu_mps.norm();
    if (speed < 5.0) continue;
    // The ground truth written is in the devkit convention, so reading it back with the devkit
    // matrix gives the simulated (physical) attitude.
    const double vz = g.v_sensor_mps().z() / speed;
    sum_sq += vz * vz;
    ++n;
  }
  ASSERT_GT(n, 200);
  const double rms = std::sqrt(sum_sq / n);
  // Same angles of the input file under the devkit matrix: heading-dependent pitch error.
  const auto gt = ReadPosesCsv(csv.string());
  int m = 0;
  for (const GroundTruthPose& g : gt) {
    const double speed = g.v_enu_mps.norm();
    if (speed < 5.0) continue;
    const double vz = g.v_sensor_mps().z() / speed;
    sum_sq_devkit += vz * vz;
    ++m;
  }
  const double rms_devkit = std::sqrt(sum_sq_devkit / m);
  EXPECT_LT(rms, 0.012) << "simulated radar: rms body vz/|v| " << rms;
  EXPECT_GT(rms_devkit, 2.0 * rms) << "devkit reading of the input: " << rms_devkit;
}

}  // namespace
}  // namespace threedro::core::sim
