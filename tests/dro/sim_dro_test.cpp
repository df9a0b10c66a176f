// DRO on a short simulated Boreas-RT suburbs sequence driven by the shared real trajectory:
// planar velocity RMSE against the simulator's ground truth and the SE(2) end-point drift, modes
// dro-g and dro-gd. Kept short (20 s) for CI; the 120 s figures in docs/results.md come from
// scripts/dro_results.sh.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/io/sequence.hpp"
#include "core/lie.hpp"
#include "core/sim/simulator.hpp"
#include "solvers/dro_config.hpp"
#include "solvers/dro_pipeline.hpp"
#include "solvers/sequence_runner.hpp"
#include "test_support.hpp"

namespace threedro {
namespace {

struct Errors {
  double v_rmse_mps = 0.0;
  double drift_pct = 0.0;
  double path_m = 0.0;
};

Errors RunMode(const core::Sequence& seq, solvers::DroMode mode) {
  solvers::DroConfig c =
      solvers::LoadDroConfig(std::string(THREEDRO_SOURCE_DIR) + "/data/config/boreas_rt.yaml");
  c.mode = mode;
  // The simulated radar has no lateral Doppler bias; the real RAS6's prior (0.11 m/s) would bias
  // dro-gd's heading (0.59 % vs 0.12 % drift on 20 s).
  c.vy_bias_prior_mps = 0.0;
  solvers::DroPipeline dro(c, seq.T_radar_imu().topLeftCorner<3, 3>(), true);
  std::vector<solvers::ScanResult> res;
  dro.SetCallback([&](const solvers::ScanResult& r) { res.push_back(r); });
  solvers::RunSequence(seq, &dro, {});
  Errors e;
  double sq = 0.0;
  int n = 0;
  const auto gt0 = seq.GroundTruthAt(res.front().stamp_us);
  EXPECT_TRUE(gt0.has_value());
  Eigen::Vector3d prev_p = gt0->p_enu_m;
  for (const auto& r : res) {
    const auto gt = seq.GroundTruthAt(r.stamp_us);
    if (!gt) continue;
    e.path_m += (gt->p_enu_m - prev_p).norm();
    prev_p = gt->p_enu_m;
    if (r.index < 2) continue;  // bootstrap scans
    const Eigen::Vector2d v_gt = gt->v_sensor_mps().head<2>();
    sq += (r.v_mps - v_gt).squaredNorm();
    ++n;
  }
  e.v_rmse_mps = std::sqrt(sq / std::max(n, 1));
  // End point: the last scan in the first scan's sensor frame (planar part).
  const auto gtN = seq.GroundTruthAt(res.back().stamp_us);
  const core::Matrix4d T_0_N = core::InverseSE3(gt0->T_enu_sensor()) * gtN->T_enu_sensor();
  const core::Pose2 est = res.front().T_world_stamp.Inverse() * res.back().T_world_stamp;
  e.drift_pct = 100.0 * (est.r_m - T_0_N.block<2, 1>(0, 3)).norm() / std::max(e.path_m, 1.0);
  std::printf("%s: planar velocity RMSE %.3f m/s, end-point drift %.2f %% of %.1f m\n",
              solvers::DroModeName(mode).c_str(), e.v_rmse_mps, e.drift_pct, e.path_m);
  return e;
}

// A Boreas-RT sequence of `scene` driven by the shared real trajectory from start_s.
core::Sequence SimulateReal(const testing::TempDir& tmp, const std::string& traj,
                            const std::string& scene, double start_s, double duration_s) {
  core::sim::SimulatorConfig sc;
  sc.trajectory_csv = traj;
  sc.scene = scene;
  sc.start_s = start_s;
  sc.duration_s = duration_s;
  const std::string dir = (tmp.path() / "boreas-2025-01-01-00-00").string();
  core::sim::SimulateSequence(sc, dir);
  return core::Sequence::Open(dir);
}

TEST(SimulatedDro, SuburbsShort) {
  const auto traj = testing::SharedData("boreas-2021-09-02-11-42/applanix/radar_poses.csv");
  THREEDRO_REQUIRE_SHARED(traj);
  testing::TempDir tmp;
  const core::Sequence seq = SimulateReal(tmp, traj.string(), "suburbs", 100.0, 20.0);
  ASSERT_GT(seq.num_scans(), 60u);
  for (solvers::DroMode m : {solvers::DroMode::kDroG, solvers::DroMode::kDroGD}) {
    const Errors e = RunMode(seq, m);
    EXPECT_GT(e.path_m, 50.0);
    EXPECT_LT(e.v_rmse_mps, 0.3) << solvers::DroModeName(m);
    EXPECT_LT(e.drift_pct, 2.0) << solvers::DroModeName(m);
  }
}

// A straight, accelerating stretch of the real trajectory (t = 244 s: 9.3 -> 17.2 m/s, heading
// change < 1 deg) driven through the `tunnel` scene: the walls are self-similar along the axis, so
// the direct term alone cannot see forward motion (dro-g stays near rest from its bootstrap on),
// while the Doppler term measures it (docs/results.md, tunnel). A simulator that leaked along-axis
// structure into the tunnel, or a Doppler term that stopped constraining v, fails this.
TEST(SimulatedDro, StraightTunnelNeedsDoppler) {
  const auto traj = testing::SharedData("boreas-2021-09-02-11-42/applanix/radar_poses.csv");
  THREEDRO_REQUIRE_SHARED(traj);
  testing::TempDir tmp;
  const core::Sequence seq = SimulateReal(tmp, traj.string(), "tunnel", 244.0, 10.0);
  ASSERT_GT(seq.num_scans(), 30u);
  const Errors g = RunMode(seq, solvers::DroMode::kDroG);
  const Errors gd = RunMode(seq, solvers::DroMode::kDroGD);
  EXPECT_GT(gd.path_m, 60.0);
  EXPECT_LT(gd.v_rmse_mps, 0.4);
  EXPECT_LT(gd.drift_pct, 3.0);
  EXPECT_GT(g.v_rmse_mps, 3.0);  // degenerate: the scene, not the estimator, decides this
}

// A run that begins at speed (t = 800 s: 12.0 -> 13.3 m/s) in `freeway`. From rest, the Doppler
// chirps' offset at 12 m/s is outside the score's basin, so dro-gd used to read v = 0 for the
// first 100 scans (and then flag every later scan as degraded against that stale speed). The
// cold start searches forward speed on the Doppler term; every scan, the first included, must be
// close.
TEST(SimulatedDro, MovingStartWithDoppler) {
  const auto traj = testing::SharedData("boreas-2021-09-02-11-42/applanix/radar_poses.csv");
  THREEDRO_REQUIRE_SHARED(traj);
  testing::TempDir tmp;
  const core::Sequence seq = SimulateReal(tmp, traj.string(), "freeway", 800.0, 6.0);
  ASSERT_GT(seq.num_scans(), 20u);
  solvers::DroConfig c;
  c.mode = solvers::DroMode::kDroGD;
  solvers::DroPipeline dro(c, seq.T_radar_imu().topLeftCorner<3, 3>(), true);
  std::vector<solvers::ScanResult> res;
  dro.SetCallback([&](const solvers::ScanResult& r) { res.push_back(r); });
  solvers::RunSequence(seq, &dro, {});
  ASSERT_EQ(res.size(), seq.num_scans());
  int degraded = 0;
  for (const auto& r : res) {
    const auto gt = seq.GroundTruthAt(r.stamp_us);
    ASSERT_TRUE(gt.has_value());
    const Eigen::Vector2d v_gt = gt->v_sensor_mps().head<2>();
    ASSERT_GT(v_gt.norm(), 10.0);  // the scene really starts at speed
    EXPECT_LT((r.v_mps - v_gt).norm(), 0.6) << "scan " << r.index;
    degraded += r.degraded ? 1 : 0;
  }
  EXPECT_LE(degraded, 1);
}

}  // namespace
}  // namespace threedro
