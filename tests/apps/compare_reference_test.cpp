// scripts/compare_reference.sh's own logic, without the DRO reference or torch: its converter and
// table (scripts/dro_reference/reference_io.py) on a stand-in reference output, judged by the
// built `threedro evaluate`, its first-scan seed, and what the harness says when it cannot run.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/io/csv_io.hpp"
#include "tests/eval/eval_test_util.hpp"
#include "tests/test_support.hpp"

namespace threedro {
namespace {

namespace fs = std::filesystem;

const char* kPython = "/usr/bin/python3";
const std::string kName = "boreas-2025-01-01-00-00";
constexpr core::Time_us kSpan_us = 249375;  // 400 azimuths at 1600 Hz
constexpr core::Time_us kPoseStampOffset_us = 625;

std::string Helper() {
  return std::string("'") + kPython + "' '" + THREEDRO_SOURCE_DIR +
         "/scripts/dro_reference/reference_io.py'";
}

std::string Q(const fs::path& p) { return "'" + p.string() + "'"; }

// A sequence folder with ground truth and (empty) radar files named by the scan times.
fs::path WriteSequence(const fs::path& root, const std::vector<core::GroundTruthPose>& gt) {
  const fs::path seq = root / kName;
  core::WritePosesCsv((seq / "applanix" / "radar_poses.csv").string(), gt);
  fs::create_directories(seq / "radar");
  for (const auto& g : gt) std::ofstream(seq / "radar" / (std::to_string(g.t_us) + ".png"));
  return seq;
}

// The reference's velocity.csv: the true body velocity + 0.1 m/s along x, + 0.5 more on scan 5.
void WriteReferenceVelocity(const fs::path& path, const std::vector<core::GroundTruthPose>& gt) {
  std::ofstream f(path);
  f << "timestamp_scan (s),timestamp_min (us),timestamp_max (us),vx,vy\n";
  for (size_t k = 0; k < gt.size(); ++k) {
    const Eigen::Vector3d v = gt[k].v_sensor_mps();
    char row[200];
    std::snprintf(row, sizeof(row), "%.6f,%lld,%lld,%.9f,%.9f\n", 1e-6 * gt[k].t_us,
                  static_cast<long long>(gt[k].t_us), static_cast<long long>(gt[k].t_us + kSpan_us),
                  v.x() + (k == 5 ? 0.6 : 0.1), v.y());
    f << row;
  }
}

// The reference's odometry: the true T_k_0, stamped with an azimuth time near the scan time.
void WriteReferenceOdometry(const fs::path& path, const std::vector<core::GroundTruthPose>& gt,
                            size_t rows) {
  std::vector<core::StampedPose> poses = testing::PerfectPrediction(gt);
  poses.resize(rows);
  for (auto& p : poses) p.t_us += kPoseStampOffset_us;
  core::WriteOdometryTxt(path.string(), poses);
}

class CompareReference : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kPython)) GTEST_SKIP() << kPython << " not found";
  }
};

TEST_F(CompareReference, ConvertsTheReferenceOutputsAndTabulatesThemAsEvaluateJudgesThem) {
  testing::TempDir tmp;
  // 60 scans at 10 m/s: 147.5 m, long enough for 100 m KITTI segments.
  const auto gt = testing::MakeGroundTruth(60, 10.0);
  const fs::path seq = WriteSequence(tmp.path() / "gt", gt);
  WriteReferenceVelocity(tmp.path() / "velocity.csv", gt);
  WriteReferenceOdometry(tmp.path() / "odometry.txt", gt, gt.size());
  const fs::path out = tmp.path() / "converted";
  auto r =
      testing::RunShell(Helper() + " convert " + Q(seq) + " " + Q(tmp.path() / "velocity.csv") +
                            " " + Q(tmp.path() / "odometry.txt") + " " + Q(out),
                        tmp.path());
  ASSERT_EQ(r.code, 0) << r.err;

  // threedro's formats, restamped with the file-name times, azimuth spans kept.
  const auto vel = core::ReadVelocityCsv((out / "velocities" / (kName + ".csv")).string());
  ASSERT_EQ(vel.size(), gt.size());
  EXPECT_EQ(vel[7].scan_us, gt[7].t_us);
  EXPECT_EQ(vel[7].first_azimuth_us, gt[7].t_us);
  EXPECT_EQ(vel[7].last_azimuth_us, gt[7].t_us + kSpan_us);
  EXPECT_NEAR(vel[5].v_mps.x(), gt[5].v_sensor_mps().x() + 0.6, 1e-8);
  const auto odo = core::ReadOdometryTxt((out / "odometry_se2" / (kName + ".txt")).string());
  ASSERT_EQ(odo.size(), gt.size());
  EXPECT_EQ(odo[3].t_us, gt[3].t_us);

  // Judged by the built evaluator, then tabulated.
  const std::string eval = std::string("'") + THREEDRO_BIN + "' evaluate --gt " +
                           Q(tmp.path() / "gt") + " --sequences " + kName;
  r = testing::RunShell(eval + " --pred " + Q(out / "odometry_se2") + " --mode se2 --velocity " +
                            Q(out / "velocities"),
                        tmp.path());
  ASSERT_EQ(r.code, 0) << r.err;
  std::ofstream(tmp.path() / "se2.txt") << r.out;
  r = testing::RunShell(eval + " --pred " + Q(out / "odometry_se2") + " --mode se3", tmp.path());
  ASSERT_EQ(r.code, 0) << r.err;
  std::ofstream(tmp.path() / "se3.txt") << r.out;
  {
    std::ofstream f(tmp.path() / "results.tsv");
    f << seq.string() << "\treference gd\tseeded\t15.3\t" << (tmp.path() / "se2.txt").string()
      << "\t" << (tmp.path() / "se3.txt").string() << "\n";
    f << seq.string() << "\tthreedro dro-gd\t\t0.0312\t" << (tmp.path() / "se2.txt").string()
      << "\t-\n";
    f << seq.string() << "\treference d\tnot run (no cache)\t-\t-\t-\n";
  }
  r = testing::RunShell(Helper() + " table " + Q(tmp.path() / "results.tsv"), tmp.path());
  ASSERT_EQ(r.code, 0) << r.err;
  // Judged at mid-scan the last scan lies past the ground truth: 59 scans, 0.1 m/s on 58 of them
  // and 0.6 m/s on one. Perfect poses: zero drift in both modes.
  char rmse[32];
  std::snprintf(rmse, sizeof(rmse), "%.4f", std::sqrt((58 * 0.01 + 0.36) / 59.0));
  EXPECT_NE(r.out.find("| gt/" + kName + " | reference gd | " + rmse +
                       " | 0.600 | 0.00 / 0.00 | 0.00 / 0.00 | 15.3 | seeded |"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("| gt/" + kName + " | threedro dro-gd | " + rmse +
                       " | 0.600 | 0.00 / 0.00 | n/a | 0.031 |  |"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("| gt/" + kName +
                       " | reference d | n/a | n/a | n/a | n/a | n/a | not run (no cache) |"),
            std::string::npos)
      << r.out;
}

TEST_F(CompareReference, ConverterRefusesOutputsThatDoNotMatchTheScans) {
  testing::TempDir tmp;
  const auto gt = testing::MakeGroundTruth(8, 10.0);
  const fs::path seq = WriteSequence(tmp.path() / "gt", gt);
  WriteReferenceVelocity(tmp.path() / "velocity.csv", gt);
  // A run that stopped after 6 scans.
  WriteReferenceOdometry(tmp.path() / "short.txt", gt, 6);
  const std::string convert =
      Helper() + " convert " + Q(seq) + " " + Q(tmp.path() / "velocity.csv") + " ";
  auto r = testing::RunShell(convert + Q(tmp.path() / "short.txt") + " " + Q(tmp.path() / "o"),
                             tmp.path());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("short.txt: 6 rows for 8 radar scans"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(tmp.path() / "o" / "velocities" / (kName + ".csv")));
  // Rows of another sequence: the times do not pair.
  auto shifted = gt;
  for (auto& g : shifted) g.t_us += 5000;
  WriteReferenceOdometry(tmp.path() / "other.txt", shifted, shifted.size());
  r = testing::RunShell(convert + Q(tmp.path() / "other.txt") + " " + Q(tmp.path() / "o"),
                        tmp.path());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("other.txt:1: time"), std::string::npos) << r.err;
}

TEST_F(CompareReference, SeedIsTheFirstScansGroundTruthBodyVelocity) {
  testing::TempDir tmp;
  auto gt = testing::MakeGroundTruth(4, 10.0);
  gt[0].v_enu_mps = Eigen::Vector3d(3.0, -4.0, 0.5);
  const fs::path seq = WriteSequence(tmp.path() / "gt", gt);
  const auto r = testing::RunShell(Helper() + " seed " + Q(seq), tmp.path());
  ASSERT_EQ(r.code, 0) << r.err;
  double vx = 0, vy = 0;
  ASSERT_EQ(std::sscanf(r.out.c_str(), "%lf,%lf", &vx, &vy), 2) << r.out;
  EXPECT_NEAR(vx, gt[0].v_sensor_mps().x(), 1e-5);
  EXPECT_NEAR(vy, gt[0].v_sensor_mps().y(), 1e-5);
}

// The reference takes the DMU's wz as the rate about the radar's z (down) axis: the view the
// harness gives it holds C_radar_dmu.row(2) w_dmu there, from the sequence's calibration, and the
// other columns unchanged. A DMU mounted z up (the simulator's) gets its wz negated.
TEST_F(CompareReference, DmuViewHoldsTheRadarZRate) {
  testing::TempDir tmp;
  const fs::path seq = tmp.path() / kName;
  fs::create_directories(seq / "calib");
  fs::create_directories(seq / "imu");
  const std::string identity = "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n";
  std::ofstream(seq / "calib" / "T_radar_lidar.txt") << identity;
  std::ofstream(seq / "calib" / "T_applanix_lidar.txt") << identity;
  // DMU x = radar x, DMU y = -radar y, DMU z = -radar z (z up).
  std::ofstream(seq / "calib" / "T_applanix_dmu.txt") << "1 0 0 0.5\n0 -1 0 0\n0 0 -1 0\n0 0 0 1\n";
  std::ofstream(seq / "imu" / "dmu_imu.csv")
      << "time,wx,wy,wz,ax,ay,az\n1000,0.1,0.2,0.3,1,2,9.8\n2000,0,0,-0.25,1,2,9.8\n";
  const fs::path out = tmp.path() / "view.csv";
  auto r = testing::RunShell(Helper() + " radar-yaw-dmu " + Q(seq) + " " + Q(out), tmp.path());
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream f(out);
  std::string header, a, b;
  std::getline(f, header);
  std::getline(f, a);
  std::getline(f, b);
  EXPECT_EQ(header, "time,wx,wy,wz,ax,ay,az");
  EXPECT_EQ(a, "1000,0.1,0.2,-0.29999999999999999,1,2,9.8");
  EXPECT_EQ(b, "2000,0,0,0.25,1,2,9.8");
  // A row that cannot be read is named.
  std::ofstream(seq / "imu" / "dmu_imu.csv") << "time,wx,wy,wz,ax,ay,az\n1000,0.1,x,0.3,1,2,9.8\n";
  r = testing::RunShell(Helper() + " radar-yaw-dmu " + Q(seq) + " " + Q(out), tmp.path());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("dmu_imu.csv:2: a gyro field is not a number"), std::string::npos) << r.err;
  fs::remove(seq / "calib" / "T_applanix_dmu.txt");
  r = testing::RunShell(Helper() + " radar-yaw-dmu " + Q(seq) + " " + Q(out), tmp.path());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("T_applanix_dmu.txt"), std::string::npos) << r.err;
}

TEST_F(CompareReference, HarnessSaysWhatIsMissing) {
  testing::TempDir tmp;
  const std::string script =
      std::string("bash '") + THREEDRO_SOURCE_DIR + "/scripts/compare_reference.sh' ";
  auto r = testing::RunShell("env -u DRO_SRC " + script + Q(tmp.path() / "nothing"), tmp.path());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("DRO_SRC is not set"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("nothing/radar not found"), std::string::npos) << r.err;
  r = testing::RunShell("env -u DRO_SRC LATERAL_BIAS=both " + script + Q(tmp.path()), tmp.path());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("LATERAL_BIAS: 'both' (zero, config, prior)"), std::string::npos) << r.err;
  fs::create_directories(tmp.path() / "not_dro");
  r = testing::RunShell("DRO_SRC=" + Q(tmp.path() / "not_dro") + " " + script + Q(tmp.path()),
                        tmp.path());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("gp_doppler.py not found"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("config_dro_gd.yaml not found"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace threedro
