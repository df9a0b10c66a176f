// Sequence discovery and lookups on a tiny synthetic sequence folder written with our writers.
#include "core/io/sequence.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "core/error.hpp"
#include "core/io/csv_io.hpp"
#include "core/lie.hpp"
#include "test_support.hpp"

namespace threedro::core {
namespace {

namespace fs = std::filesystem;
using threedro::testing::TempDir;

using threedro::testing::ExpectDataError;

constexpr Time_us kT0 = 1733239501859565;
constexpr Time_us kScanPeriod = 250000;

RadarScan TinyScan(Time_us t0, int rows, std::uint8_t marker) {
  RadarScan s;
  s.power_bytes = MatrixXu8Row::Zero(rows, 16);
  s.power_bytes(0, 0) = marker;
  for (int i = 0; i < rows; ++i) {
    s.azimuth_times_us.push_back(t0 + i * 625);
    s.encoders.push_back(static_cast<std::uint16_t>(7 + 14 * i));
    s.byte10.push_back(i % 2 ? 255 : 0);
  }
  return s;
}

Matrix4d Pose(double yaw, double x, double y, double z) {
  Matrix4d T = SE2ToSE3(x, y, yaw);
  T(2, 3) = z;
  return T;
}

// A sequence folder: 5 scans written out of order (names 0..4 * 250 ms), DMU at 200 Hz, poses,
// calibration.
struct TinySequence {
  TempDir tmp;
  fs::path dir;
  Calibration calib;
  TinySequence() {
    dir = tmp.path() / "boreas-2024-12-03-12-54";
    const int order[] = {3, 0, 4, 1, 2};
    for (int k : order) {
      const Time_us t = kT0 + k * kScanPeriod;
      WriteRadarPng((dir / "radar" / (std::to_string(t) + ".png")).string(),
                    TinyScan(t, 8, static_cast<std::uint8_t>(k + 1)));
    }
    std::vector<ImuSample> imu;
    for (Time_us t = kT0 - 20000; t < kT0 + 5 * kScanPeriod; t += 5000) {
      ImuSample s;
      s.t_us = t;
      s.gyro_radps = {0.0, 0.0, 1e-6 * static_cast<double>(t - kT0)};
      imu.push_back(s);
    }
    WriteDmuImuCsv((dir / "imu" / "dmu_imu.csv").string(), imu);
    std::vector<GroundTruthPose> gt;
    for (int k = 0; k < 5; ++k) {
      GroundTruthPose p;
      p.t_us = kT0 + k * kScanPeriod;
      p.p_enu_m = {1.0 * k, 2.0, 3.0};
      gt.push_back(p);
    }
    WritePosesCsv((dir / "applanix" / "radar_poses.csv").string(), gt);
    calib.T_radar_lidar = Pose(0.3, 0.1, -0.2, 0.5);
    calib.T_applanix_lidar = Pose(-1.2, 0.7, 0.0, 1.1);
    calib.T_applanix_dmu = Pose(2.0, -0.4, 0.3, -0.2);
    WriteCalibTxt((dir / "calib" / "T_radar_lidar.txt").string(), calib.T_radar_lidar);
    WriteCalibTxt((dir / "calib" / "T_applanix_lidar.txt").string(), calib.T_applanix_lidar);
    WriteCalibTxt((dir / "calib" / "T_applanix_dmu.txt").string(), calib.T_applanix_dmu);
    std::ofstream(dir / "radar" / "notes.txt") << "ignored: not a png";
    fs::create_directories(dir / "radar" / "cart");  // sub-folders are ignored
  }
};

TEST(Sequence, DiscoversScansInTimeOrder) {
  TinySequence ts;
  const Sequence seq = Sequence::Open(ts.dir.string());
  EXPECT_EQ(seq.name(), "boreas-2024-12-03-12-54");
  ASSERT_EQ(seq.num_scans(), 5u);
  for (size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(seq.scan_stamp_us(i), kT0 + static_cast<Time_us>(i) * kScanPeriod);
    EXPECT_EQ(fs::path(seq.scan_path(i)).filename().string(),
              std::to_string(seq.scan_stamp_us(i)) + ".png");
  }
  // Trailing slash or "." give the same name.
  EXPECT_EQ(Sequence::Open(ts.dir.string() + "/").name(), "boreas-2024-12-03-12-54");
  EXPECT_EQ(Sequence::Open((ts.dir / ".").string()).name(), "boreas-2024-12-03-12-54");
}

TEST(Sequence, LoadScanDecodesTheRightFileOnDemand) {
  TinySequence ts;
  const Sequence seq = Sequence::Open(ts.dir.string());
  // Lazy: a scan deleted after Open fails only when it is loaded.
  fs::remove(seq.scan_path(4));
  for (size_t i = 0; i < 4; ++i) {
    const RadarScan s = seq.LoadScan(i);
    EXPECT_EQ(s.stamp_us, seq.scan_stamp_us(i));
    EXPECT_EQ(s.azimuth_times_us.front(), seq.scan_stamp_us(i));
    EXPECT_EQ(s.power_bytes(0, 0), static_cast<int>(i + 1));  // marker of file i
    EXPECT_EQ(s.byte10_meaning, RadarByte10::kChirp);
  }
  ExpectDataError([&] { seq.LoadScan(4); }, {seq.scan_path(4), "not found"});
  EXPECT_THROW(seq.LoadScan(5), std::out_of_range);
}

TEST(Sequence, RadarOptionsReachLoadScan) {
  TinySequence ts;
  SequenceOptions o;
  o.radar.resolution_m = 0.5;
  o.radar.byte10 = Byte10Mode::kValid;
  const RadarScan s = Sequence::Open(ts.dir.string(), o).LoadScan(0);
  EXPECT_EQ(s.resolution_m, 0.5);
  EXPECT_EQ(s.byte10_meaning, RadarByte10::kValid);
}

TEST(Sequence, ImuBetweenBracketsTheInterval) {
  TinySequence ts;
  const Sequence seq = Sequence::Open(ts.dir.string());
  EXPECT_EQ(seq.imu_source(), "dmu");
  ASSERT_TRUE(seq.has_imu());
  const Time_us t0 = kT0 + 2 * kScanPeriod + 1234, t1 = t0 + 249103;
  const auto s = seq.ImuBetween(t0, t1);
  ASSERT_GE(s.size(), 3u);
  EXPECT_LT(s.front().t_us, t0);
  EXPECT_GE(s[1].t_us, t0);
  EXPECT_GT(s.back().t_us, t1);
  EXPECT_LE(s[s.size() - 2].t_us, t1);
  EXPECT_EQ(s.size(), 52u);  // 50 samples inside (5 ms apart) + one each side
  for (size_t i = 1; i < s.size(); ++i) EXPECT_EQ(s[i].t_us - s[i - 1].t_us, 5000);
  // At the ends of the log there is nothing to add.
  const auto head = seq.ImuBetween(kT0 - 100000, kT0 - 20000);
  ASSERT_EQ(head.size(), 2u);
  EXPECT_EQ(head.front().t_us, kT0 - 20000);
  EXPECT_TRUE(seq.ImuBetween(t1, t0).empty());
}

TEST(Sequence, GroundTruthAtIsExact) {
  TinySequence ts;
  const Sequence seq = Sequence::Open(ts.dir.string());
  ASSERT_TRUE(seq.has_ground_truth());
  const auto p = seq.GroundTruthAt(kT0 + 3 * kScanPeriod);
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->p_enu_m.x(), 3.0);
  EXPECT_FALSE(seq.GroundTruthAt(kT0 + 3 * kScanPeriod + 1).has_value());
  EXPECT_FALSE(seq.GroundTruthAt(kT0 - 1).has_value());
}

TEST(Sequence, CalibrationAndTRadarDmu) {
  TinySequence ts;
  const Sequence seq = Sequence::Open(ts.dir.string());
  ASSERT_TRUE(seq.has_calibration());
  const Calibration& c = seq.calibration();
  EXPECT_EQ(c.T_radar_lidar, ts.calib.T_radar_lidar);
  // A point in the DMU frame, carried to the radar through the applanix and lidar frames.
  const Eigen::Vector4d p_dmu(1.0, -2.0, 0.5, 1.0);
  const Eigen::Vector4d p_applanix = ts.calib.T_applanix_dmu * p_dmu;
  const Eigen::Vector4d p_lidar = ts.calib.T_applanix_lidar.inverse() * p_applanix;
  const Eigen::Vector4d p_radar = ts.calib.T_radar_lidar * p_lidar;
  EXPECT_LT((c.T_radar_dmu() * p_dmu - p_radar).norm(), 1e-12);
  EXPECT_LT((seq.T_radar_imu() - c.T_radar_dmu()).norm(), 1e-15);
  EXPECT_LT((c.T_radar_applanix() * p_applanix - p_radar).norm(), 1e-12);
}

TEST(Sequence, ImuSourceSelection) {
  TinySequence ts;
  SequenceOptions o;
  o.imu_source = "applanix";
  ExpectDataError([&] { Sequence::Open(ts.dir.string(), o); }, {"applanix/imu.csv", "not found"});
  o.imu_source = "none";
  EXPECT_FALSE(Sequence::Open(ts.dir.string(), o).has_imu());
  o.imu_source = "gps";
  EXPECT_THROW(Sequence::Open(ts.dir.string(), o), ConfigError);
  // auto falls back to applanix/imu.csv when there is no DMU file.
  fs::remove(ts.dir / "imu" / "dmu_imu.csv");
  std::ofstream(ts.dir / "applanix" / "imu.csv")
      << "GPSTime,angvel_z,angvel_y,angvel_x,accelz,accely,accelx\n"
      << "1733239501.859565,0.3,0.2,0.1,9.8,0,0\n";
  const Sequence seq = Sequence::Open(ts.dir.string());
  EXPECT_EQ(seq.imu_source(), "applanix");
  ASSERT_EQ(seq.imu().size(), 1u);
  EXPECT_EQ(seq.imu()[0].t_us, kT0);
  EXPECT_EQ(seq.imu()[0].gyro_radps.x(), 0.1);
  EXPECT_LT((seq.T_radar_imu() - seq.calibration().T_radar_applanix()).norm(), 1e-15);
}

TEST(SequenceReal, OxfordFolderOpensWithRadarOnly) {
  const auto dir = threedro::testing::SharedData("oxford-2019-01-10-14-36-48-tiny");
  THREEDRO_REQUIRE_SHARED(dir);
  const Sequence seq = Sequence::Open(dir.string());
  EXPECT_EQ(seq.name(), "oxford-2019-01-10-14-36-48-tiny");
  ASSERT_EQ(seq.num_scans(), 11u);
  EXPECT_EQ(seq.scan_stamp_us(0), 1547131046353776);
  for (size_t i = 1; i < seq.num_scans(); ++i) {
    const Time_us dt = seq.scan_stamp_us(i) - seq.scan_stamp_us(i - 1);
    EXPECT_GT(dt, 240000);  // 4 Hz, in time order
    EXPECT_LT(dt, 260000);
  }
  EXPECT_FALSE(seq.has_imu());
  EXPECT_EQ(seq.imu_source(), "none");
  EXPECT_FALSE(seq.has_ground_truth());
  EXPECT_FALSE(seq.has_calibration());
  const RadarScan last = seq.LoadScan(10);
  EXPECT_EQ(last.stamp_us, 1547131048845472);
  EXPECT_EQ(last.num_bins(), 3768);
  EXPECT_EQ(last.resolution_m, 0.0438);
}

// ----- bad input ------------------------------------------------------------------------------

TEST(SequenceBadInput, MissingCalibrationWithRequireCalibration) {
  TinySequence ts;
  fs::remove(ts.dir / "calib" / "T_applanix_dmu.txt");
  EXPECT_FALSE(Sequence::Open(ts.dir.string()).has_calibration());
  SequenceOptions o;
  o.require_calibration = true;
  ExpectDataError([&] { Sequence::Open(ts.dir.string(), o); },
                  {"calib/T_applanix_dmu.txt", "calibration file not found"});
}

TEST(Sequence, OlderBoreasNeedsNoDmuCalibration) {
  // Older Boreas: Applanix IMU and no T_applanix_dmu.txt; the two lidar transforms suffice.
  TinySequence ts;
  fs::remove(ts.dir / "imu" / "dmu_imu.csv");
  fs::remove(ts.dir / "calib" / "T_applanix_dmu.txt");
  std::ofstream(ts.dir / "applanix" / "imu.csv")
      << "GPSTime,angvel_z,angvel_y,angvel_x,accelz,accely,accelx\n"
      << "1733239501.859565,0.3,0.2,0.1,9.8,0,0\n";
  SequenceOptions o;
  o.require_calibration = true;
  const Sequence seq = Sequence::Open(ts.dir.string(), o);
  EXPECT_EQ(seq.imu_source(), "applanix");
  EXPECT_TRUE(seq.has_calibration());
  EXPECT_EQ(seq.calibration().T_applanix_dmu, Matrix4d::Identity());
  fs::remove(ts.dir / "calib" / "T_applanix_lidar.txt");
  ExpectDataError([&] { Sequence::Open(ts.dir.string(), o); },
                  {"calib/T_applanix_lidar.txt", "calibration file not found"});
  EXPECT_FALSE(Sequence::Open(ts.dir.string()).has_calibration());
}

TEST(SequenceBadInput, EmptyRadarFolder) {
  TempDir tmp;
  fs::create_directories(tmp.path() / "seq" / "radar");
  ExpectDataError([&] { Sequence::Open((tmp.path() / "seq").string()); },
                  {"seq/radar", "no radar scans"});
}

TEST(SequenceBadInput, MissingFolders) {
  TempDir tmp;
  ExpectDataError([&] { Sequence::Open((tmp.path() / "nope").string()); },
                  {"nope", "sequence folder not found"});
  fs::create_directories(tmp.path() / "seq");
  ExpectDataError([&] { Sequence::Open((tmp.path() / "seq").string()); },
                  {"seq/radar", "radar folder not found"});
}

TEST(SequenceBadInput, NonNumericScanName) {
  TinySequence ts;
  WriteRadarPng((ts.dir / "radar" / "scan_0001.png").string(), TinyScan(kT0, 4, 0));
  ExpectDataError([&] { Sequence::Open(ts.dir.string()); },
                  {"scan_0001.png", "<timestamp_us>.png"});
}

TEST(SequenceBadInput, DuplicateScanTime) {
  TinySequence ts;
  // Same number with a leading zero: same time, different file.
  WriteRadarPng((ts.dir / "radar" / ("0" + std::to_string(kT0) + ".png")).string(),
                TinyScan(kT0, 4, 0));
  ExpectDataError([&] { Sequence::Open(ts.dir.string()); }, {"same scan time"});
}

TEST(SequenceBadInput, MalformedImuFileIsReportedAtOpen) {
  TinySequence ts;
  std::ofstream(ts.dir / "imu" / "dmu_imu.csv") << "time,wx,wy,wz,ax,ay,az\n1000,0,0\n";
  ExpectDataError([&] { Sequence::Open(ts.dir.string()); }, {"dmu_imu.csv:2:", "expected 7"});
}

}  // namespace
}  // namespace threedro::core
