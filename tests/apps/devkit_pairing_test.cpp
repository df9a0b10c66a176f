// Run outputs judged the devkit's way: every output of `threedro run` has one row per radar frame,
// also when scans were skipped (their rows bridged), so pairing rows by index (`evaluate
// --pairing index`, the devkit's eval_odom) gives exactly the by-time result on each of them; and
// metrics.csv and `evaluate --csv` give the same numbers in the same units.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "core/io/csv_io.hpp"
#include "test_support.hpp"

namespace threedro::testing {
namespace {

namespace fs = std::filesystem;

const std::string kSeq = "boreas-2030-03-03-00-00";

ShellResult Threedro(const std::string& args, const fs::path& dir) {
  return RunShell(std::string("'") + THREEDRO_BIN + "' " + args, dir);
}

// CSV rows of `evaluate --csv` or metrics.csv, split on commas.
std::vector<std::vector<std::string>> CsvRows(const fs::path& p) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(ReadText(p));
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    rows.push_back(f);
  }
  return rows;
}

class DevkitPairing : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    const fs::path seq = Seq();
    // 14 s at about 12 m/s: 168 m, room for 100 m segments.
    const ShellResult sim = Threedro(
        "simulate --route=loop --start_s=30 --duration_s=14 --seed=5 "
        "--progress=false --out='" +
            seq.string() + "'",
        dir_->path());
    ASSERT_EQ(sim.code, 0) << sim.err;
    std::vector<fs::path> scans;
    for (const auto& e : fs::directory_iterator(seq / "radar")) scans.push_back(e.path());
    std::sort(scans.begin(), scans.end());
    ASSERT_GE(scans.size(), 50u);
    num_scans_ = scans.size();
    // One corrupt scan, then two in a row.
    for (size_t k : {17u, 33u, 34u}) {
      const std::string text = ReadText(scans[k]);
      std::ofstream(scans[k], std::ios::binary | std::ios::trunc) << text.substr(0, 300);
    }
    const ShellResult run = Threedro(
        "run --progress=false --sequence='" + seq.string() + "' --out='" + Out().string() + "'",
        dir_->path());
    ASSERT_EQ(run.code, 0) << run.err;
    ASSERT_NE(run.err.find("skipped corrupt scan"), std::string::npos) << run.err;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static fs::path Seq() { return dir_->path() / "data" / kSeq; }
  static fs::path Out() { return dir_->path() / "out"; }
  static ShellResult Evaluate(const fs::path& pred, const std::string& mode,
                              const std::string& extra, const fs::path& csv) {
    return Threedro("evaluate --pred='" + pred.string() + "' --gt='" + Seq().string() +
                        "' --mode=" + mode + " --csv='" + csv.string() + "' " + extra,
                    dir_->path());
  }
  static TempDir* dir_;
  static size_t num_scans_;
};
TempDir* DevkitPairing::dir_ = nullptr;
size_t DevkitPairing::num_scans_ = 0;

TEST_F(DevkitPairing, ByIndexEqualsByTimeOnEveryRunOutputWithSkippedScans) {
  const auto velocities = core::ReadVelocityCsv((Out() / "velocities" / (kSeq + ".csv")).string());
  ASSERT_EQ(velocities.size(), num_scans_);
  int bridged = 0;
  for (const auto& v : velocities) bridged += v.bridged ? 1 : 0;
  EXPECT_EQ(bridged, 3);
  for (const char* folder : {"odometry_se2", "odometry_no_vz", "odometry"}) {
    for (const char* mode : {"se2", "se3"}) {
      SCOPED_TRACE(std::string(folder) + " " + mode);
      const fs::path pred = Out() / folder;
      ASSERT_EQ(core::ReadOdometryTxt((pred / (kSeq + ".txt")).string()).size(), num_scans_);
      const fs::path by_time = dir_->path() / (std::string(folder) + mode + "_time.csv");
      const fs::path by_index = dir_->path() / (std::string(folder) + mode + "_index.csv");
      const ShellResult t = Evaluate(pred, mode, "--pairing=time", by_time);
      // SE(3) on radar_poses.csv (the sequence has no lidar poses), as the by-time figure.
      const ShellResult i = Evaluate(pred, mode, "--pairing=index --gt_poses=radar", by_index);
      ASSERT_EQ(t.code, 0) << t.err;
      ASSERT_EQ(i.code, 0) << i.err;
      EXPECT_EQ(i.err.find("differ in time"), std::string::npos) << i.err;
      EXPECT_NE(i.out.find("rows paired by index"), std::string::npos) << i.out;
      EXPECT_EQ(ReadText(by_index), ReadText(by_time));
      const auto rows = CsvRows(by_time);
      ASSERT_EQ(rows.size(), 3u);
      EXPECT_GT(std::stod(rows[1][2]), 0.0);
    }
  }
}

// The devkit's SE(3) benchmark: odometry_boreas3d has one row per lidar_poses.csv row, in the
// applanix frame; by index (the default ground truth then: lidar poses cropped to the camera's
// span, step 10) it scores as by time, and close to the radar-frame odometry/ by time.
TEST_F(DevkitPairing, Boreas3dOutputMatchesTheLidarGroundTruthRowByRow) {
  const auto lidar = core::ReadPosesCsv((Seq() / "applanix" / "lidar_poses.csv").string());
  const auto pred = core::ReadOdometryTxt((Out() / "odometry_boreas3d" / (kSeq + ".txt")).string());
  ASSERT_EQ(pred.size(), lidar.size());
  for (size_t k = 0; k < pred.size(); ++k) ASSERT_EQ(pred[k].t_us, lidar[k].t_us) << "row " << k;
  const fs::path by_index = dir_->path() / "b3d_index.csv";
  const fs::path by_time = dir_->path() / "b3d_time.csv";
  const ShellResult i = Evaluate(Out() / "odometry_boreas3d", "se3", "--pairing=index", by_index);
  const ShellResult t =
      Evaluate(Out() / "odometry_boreas3d", "se3", "--pairing=time --gt_poses=lidar", by_time);
  ASSERT_EQ(i.code, 0) << i.err;
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(i.out.find("lidar_poses.csv in the applanix frame"), std::string::npos) << i.out;
  EXPECT_NE(i.out.find("prediction: 4 rows (2 before, 0 inside, 2 after"), std::string::npos)
      << "the devkit's crop drops 2 rows at either end\n"
      << i.out;
  EXPECT_EQ(ReadText(by_index), ReadText(by_time));
  const ShellResult r = Evaluate(Out() / "odometry", "se3", "", dir_->path() / "radar_se3.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  const double t_lidar = std::stod(CsvRows(by_index)[1][2]);
  const double t_radar = std::stod(CsvRows(dir_->path() / "radar_se3.csv")[1][2]);
  EXPECT_GT(t_lidar, 0.0);
  EXPECT_NEAR(t_lidar, t_radar, 0.5 * t_radar) << "the same trajectory, judged in two frames";
}

// metrics.csv (run) and `evaluate --csv` give each variant's figures in the same units
// (t in %, r in deg/100 m) and agree to metrics.csv's 10 significant digits.
TEST_F(DevkitPairing, MetricsCsvAndEvaluateCsvAgreeInTheSameUnits) {
  const auto metrics = CsvRows(Out() / "metrics.csv");
  ASSERT_GE(metrics.size(), 2u);
  ASSERT_EQ(metrics[0][5], "r_err_deg_per_100m");
  std::map<std::string, std::string> folder_of = {
      {"dro", "odometry_se2"}, {"3dro_no_vz", "odometry_no_vz"}, {"3dro", "odometry"}};
  int compared = 0;
  for (size_t k = 1; k < metrics.size(); ++k) {
    const auto& m = metrics[k];
    if (!folder_of.count(m[2])) continue;
    const fs::path csv = dir_->path() / ("m_" + m[2] + m[3] + ".csv");
    const ShellResult e = Evaluate(Out() / folder_of[m[2]], m[3], "", csv);
    ASSERT_EQ(e.code, 0) << e.err;
    const auto rows = CsvRows(csv);
    ASSERT_EQ(rows[0][3], "r_err_deg_per_100m");
    const double t = std::stod(rows[1][2]), r = std::stod(rows[1][3]);
    EXPECT_NEAR(std::stod(m[4]), t, 1e-9 * t) << m[2] << " " << m[3];
    EXPECT_NEAR(std::stod(m[5]), r, 1e-9 * r) << m[2] << " " << m[3];
    ++compared;
  }
  EXPECT_EQ(compared, 6);
}

// Without the bridged rows (as a run wrote them before), pairing by index compares every row
// after the first gap with the wrong scan's ground truth: reported, or the devkit's failure.
TEST_F(DevkitPairing, WithoutBridgedRowsIndexPairingIsMisalignedAndSaysSo) {
  const auto poses = core::ReadOdometryTxt((Out() / "odometry_se2" / (kSeq + ".txt")).string());
  const auto velocities = core::ReadVelocityCsv((Out() / "velocities" / (kSeq + ".csv")).string());
  std::vector<core::StampedPose> kept;
  for (size_t k = 0; k < poses.size(); ++k) {
    if (!velocities[k].bridged) kept.push_back(poses[k]);
  }
  ASSERT_EQ(kept.size(), num_scans_ - 3);
  const fs::path pred = dir_->path() / "unbridged";
  core::WriteOdometryTxt((pred / (kSeq + ".txt")).string(), kept);
  const ShellResult t = Evaluate(pred, "se2", "--pairing=time", dir_->path() / "u_time.csv");
  ASSERT_EQ(t.code, 0) << t.err;
  const ShellResult i = Evaluate(pred, "se2", "--pairing=index", dir_->path() / "u_index.csv");
  if (i.code == 0) {
    EXPECT_NE(i.err.find("pairs differ in time (first: row 17"), std::string::npos) << i.err;
    EXPECT_NE(ReadText(dir_->path() / "u_index.csv"), ReadText(dir_->path() / "u_time.csv"));
  } else {
    EXPECT_EQ(i.code, 2);
    EXPECT_NE(i.err.find("IndexError"), std::string::npos) << i.err;
    EXPECT_FALSE(fs::exists(dir_->path() / "u_index.csv")) << "nothing written on error";
  }
}

}  // namespace
}  // namespace threedro::testing
