// Round trips and bad-input behaviour of the Boreas text formats (core/io/csv_io.hpp).
#include "core/io/csv_io.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <random>

#include "core/error.hpp"
#include "core/io/text_fields.hpp"
#include "test_support.hpp"

namespace threedro::core {
namespace {

using threedro::testing::TempDir;

void WriteText(const std::filesystem::path& p, const std::string& s) {
  std::ofstream(p, std::ios::binary) << s;
}

using threedro::testing::ExpectDataError;

// Awkward doubles: tiny, huge, negative zero, values that %.6g would round.
double Awkward(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double scales[] = {1e-300, 1e-9, 1.0, 1234.5678, 6.2e5, 4.8e6, 1e300};
  return u(rng) * scales[rng() % 7];
}

TEST(CsvIo, PosesRoundTripIsExact) {
  TempDir tmp;
  std::mt19937_64 rng(7);
  std::vector<GroundTruthPose> poses(50);
  Time_us t = 1630597331060160;
  for (auto& p : poses) {
    p.t_us = (t += 250000 + static_cast<Time_us>(rng() % 1000));
    p.p_enu_m = {Awkward(rng), Awkward(rng), Awkward(rng)};
    p.v_enu_mps = {Awkward(rng), Awkward(rng), -0.0};
    p.roll_rad = Awkward(rng);
    p.pitch_rad = Awkward(rng);
    p.heading_rad = Awkward(rng);
    p.w_sensor_radps = {Awkward(rng), Awkward(rng), Awkward(rng)};
  }
  const std::string path = (tmp.path() / "applanix" / "radar_poses.csv").string();
  WritePosesCsv(path, poses);
  std::ifstream in(path);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header,
            "GPSTime,easting,northing,altitude,vel_east,vel_north,vel_up,roll,pitch,heading,"
            "angvel_z,angvel_y,angvel_x");
  const auto back = ReadPosesCsv(path);
  ASSERT_EQ(back.size(), poses.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    EXPECT_EQ(back[i].t_us, poses[i].t_us);
    EXPECT_EQ(back[i].p_enu_m, poses[i].p_enu_m);
    EXPECT_EQ(back[i].v_enu_mps, poses[i].v_enu_mps);
    EXPECT_EQ(back[i].roll_rad, poses[i].roll_rad);
    EXPECT_EQ(back[i].pitch_rad, poses[i].pitch_rad);
    EXPECT_EQ(back[i].heading_rad, poses[i].heading_rad);
    EXPECT_EQ(back[i].w_sensor_radps, poses[i].w_sensor_radps);
  }
}

TEST(CsvIo, PosesColumnOrderIsWzWyWx) {
  TempDir tmp;
  const auto path = tmp.path() / "p.csv";
  WriteText(path, "GPSTime,x,y,z,vx,vy,vz,r,p,h,wz,wy,wx\n1,2,3,4,5,6,7,8,9,10,11,12,13\n");
  const auto p = ReadPosesCsv(path.string());
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].t_us, 1);
  EXPECT_EQ(p[0].p_enu_m, Eigen::Vector3d(2, 3, 4));
  EXPECT_EQ(p[0].v_enu_mps, Eigen::Vector3d(5, 6, 7));
  EXPECT_EQ(p[0].roll_rad, 8);
  EXPECT_EQ(p[0].pitch_rad, 9);
  EXPECT_EQ(p[0].heading_rad, 10);
  EXPECT_EQ(p[0].w_sensor_radps, Eigen::Vector3d(13, 12, 11));
}

TEST(CsvIo, PosesNanosecondTimesAreDetected) {
  TempDir tmp;
  const auto path = tmp.path() / "p.csv";
  WriteText(path,
            "GPSTime,x,y,z,vx,vy,vz,r,p,h,wz,wy,wx\n"
            "1630597331060160999,0,0,0,0,0,0,0,0,0,0,0,0\n"
            "1630597331310779000,0,0,0,0,0,0,0,0,0,0,0,0\n");
  const auto p = ReadPosesCsv(path.string());
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].t_us, 1630597331060160);  // floor: 999 ns do not round up
  EXPECT_EQ(p[1].t_us, 1630597331310779);
}

TEST(CsvIo, DmuImuRoundTripIsExactAndTimesAreNanoseconds) {
  TempDir tmp;
  std::mt19937_64 rng(3);
  std::vector<ImuSample> s(200);
  Time_us t = 1733239501859565;
  for (auto& x : s) {
    x.t_us = (t += 5000 + static_cast<Time_us>(rng() % 7));
    x.gyro_radps = {Awkward(rng), Awkward(rng), Awkward(rng)};
    x.accel_mps2 = {Awkward(rng), Awkward(rng), Awkward(rng)};
  }
  const std::string path = (tmp.path() / "imu" / "dmu_imu.csv").string();
  WriteDmuImuCsv(path, s);
  std::ifstream in(path);
  std::string header, first;
  std::getline(in, header);
  std::getline(in, first);
  EXPECT_EQ(header, "time,wx,wy,wz,ax,ay,az");
  EXPECT_EQ(first.substr(0, first.find(',')), std::to_string(s[0].t_us * 1000));
  const auto back = ReadDmuImuCsv(path);
  ASSERT_EQ(back.size(), s.size());
  for (size_t i = 0; i < s.size(); ++i) {
    EXPECT_EQ(back[i].t_us, s[i].t_us);
    EXPECT_EQ(back[i].gyro_radps, s[i].gyro_radps);
    EXPECT_EQ(back[i].accel_mps2, s[i].accel_mps2);
  }
}

TEST(CsvIo, DmuImuColumnsAreFoundByName) {
  TempDir tmp;
  const auto path = tmp.path() / "dmu_imu.csv";
  // A wider layout (counters and a quaternion before the gyro), as some tools wrote it.
  WriteText(path,
            "time,raw_count,msg_num,qx,qy,qz,qw,wx,wy,wz,ax,ay,az\n"
            "1733239501859565123,9,9,9,9,9,9,0.1,0.2,0.3,1,2,3\n");
  const auto s = ReadDmuImuCsv(path.string());
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].t_us, 1733239501859565);
  EXPECT_EQ(s[0].gyro_radps, Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_EQ(s[0].accel_mps2, Eigen::Vector3d(1, 2, 3));
}

TEST(CsvIo, ApplanixImuSecondsAndReversedColumns) {
  TempDir tmp;
  const auto path = tmp.path() / "imu.csv";
  WriteText(path,
            "GPSTime,angvel_z,angvel_y,angvel_x,accelz,accely,accelx\n"
            "1630597331.060160,0.3,0.2,0.1,9.8,0.5,0.4\n"
            "1630597331.0651604,0.3,0.2,0.1,9.8,0.5,0.4\n"
            "1630597331070160,0.3,0.2,0.1,9.8,0.5,0.4\n");
  const auto s = ReadApplanixImuCsv(path.string());
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s[0].t_us, 1630597331060160);
  EXPECT_EQ(s[1].t_us, 1630597331065160);  // 7th decimal rounds to the nearest us
  EXPECT_EQ(s[2].t_us, 1630597331070160);  // microsecond values are accepted too
  EXPECT_EQ(s[0].gyro_radps, Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_EQ(s[0].accel_mps2, Eigen::Vector3d(0.4, 0.5, 9.8));
}

TEST(CsvIo, OdometryRoundTripIsExact) {
  TempDir tmp;
  std::mt19937_64 rng(11);
  std::vector<StampedPose> poses(30);
  Time_us t = 1630597331027681;
  for (auto& p : poses) {
    p.t_us = (t += 250000);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) p.T_k_0(r, c) = Awkward(rng);
  }
  const std::string path = (tmp.path() / "out" / "seq.txt").string();
  WriteOdometryTxt(path, poses);
  const auto back = ReadOdometryTxt(path);
  ASSERT_EQ(back.size(), poses.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    EXPECT_EQ(back[i].t_us, poses[i].t_us);
    EXPECT_EQ(back[i].T_k_0, poses[i].T_k_0);
  }
}

TEST(CsvIo, VelocityRoundTripIsExact) {
  TempDir tmp;
  std::mt19937_64 rng(5);
  std::vector<VelocityRecord> v(40);
  Time_us t = 1733239501859565;
  for (auto& r : v) {
    r.scan_us = (t += 250000);
    r.first_azimuth_us = r.scan_us - 3;
    r.last_azimuth_us = r.scan_us + 249000;
    r.v_mps = {Awkward(rng), Awkward(rng), Awkward(rng)};
    r.bridged = rng() % 3 == 0;
  }
  const std::string path = (tmp.path() / "velocity.csv").string();
  WriteVelocityCsv(path, v);
  const auto back = ReadVelocityCsv(path);
  ASSERT_EQ(back.size(), v.size());
  for (size_t i = 0; i < v.size(); ++i) {
    EXPECT_EQ(back[i].scan_us, v[i].scan_us);
    EXPECT_EQ(back[i].first_azimuth_us, v[i].first_azimuth_us);
    EXPECT_EQ(back[i].last_azimuth_us, v[i].last_azimuth_us);
    EXPECT_EQ(back[i].v_mps, v[i].v_mps);
    EXPECT_EQ(back[i].bridged, v[i].bridged) << "row " << i;
  }
}

TEST(CsvIo, VelocityLogWithoutBridgedColumnReadsAsEstimated) {
  TempDir tmp;
  const auto path = tmp.path() / "old.csv";
  WriteText(path,
            "scan_us,first_azimuth_us,last_azimuth_us,vx_mps,vy_mps,vz_mps\n"
            "100,90,110,1,0,0\n200,190,210,2,0,0\n");
  const auto back = ReadVelocityCsv(path.string());
  ASSERT_EQ(back.size(), 2u);
  EXPECT_FALSE(back[0].bridged);
  EXPECT_FALSE(back[1].bridged);
  EXPECT_EQ(back[1].v_mps.x(), 2.0);
  const auto bad = tmp.path() / "bad.csv";
  WriteText(bad,
            "scan_us,first_azimuth_us,last_azimuth_us,vx_mps,vy_mps,vz_mps,bridged\n"
            "100,90,110,1,0,0,0\n200,190,210,2,0,0,yes\n");
  ExpectDataError([&] { ReadVelocityCsv(bad.string()); }, {"bad.csv:3:", "bridged must be 0 or 1"});
  const auto short_row = tmp.path() / "short.csv";
  WriteText(short_row,
            "scan_us,first_azimuth_us,last_azimuth_us,vx_mps,vy_mps,vz_mps,bridged\n"
            "100,90,110,1,0,0\n");
  ExpectDataError([&] { ReadVelocityCsv(short_row.string()); }, {"short.csv:2:", "expected 7"});
}

TEST(CsvIo, CalibRoundTripIsExact) {
  TempDir tmp;
  Eigen::Matrix3d C = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized()).matrix();
  Matrix4d T = Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = C;
  T.topRightCorner<3, 1>() = Eigen::Vector3d(0.0249154195, -1.0 / 3.0, 0.316013753);
  const std::string path = (tmp.path() / "calib" / "T_radar_lidar.txt").string();
  WriteCalibTxt(path, T);
  EXPECT_EQ(ReadCalibTxt(path), T);
}

TEST(CsvIo, CalibAcceptsNumpySavetxtLayout) {
  TempDir tmp;
  const auto path = tmp.path() / "T.txt";
  WriteText(path,
            "9.992278543886063957e-01 3.928988437170594095e-02 0.0e+00 0.0e+00\n"
            "3.928988437170594095e-02 -9.992278543886063957e-01 0.0e+00 0.0e+00\n"
            "0.0e+00 0.0e+00 -1.0e+00 2.099999999999999922e-01\n"
            "0.0e+00 0.0e+00 0.0e+00 1.0e+00\n");
  const Matrix4d T = ReadCalibTxt(path.string());
  EXPECT_DOUBLE_EQ(T(2, 2), -1.0);
  EXPECT_DOUBLE_EQ(T(2, 3), 0.21);
}

// ----- bad input ------------------------------------------------------------------------------

TEST(CsvIoBadInput, MissingFileIsNamed) {
  ExpectDataError([] { ReadPosesCsv("/nonexistent/folder/radar_poses.csv"); },
                  {"/nonexistent/folder/radar_poses.csv", "not found"});
  ExpectDataError([] { ReadCalibTxt("/nonexistent/T_radar_lidar.txt"); },
                  {"T_radar_lidar.txt", "not found"});
}

TEST(CsvIoBadInput, EmptyAndHeaderOnlyFiles) {
  TempDir tmp;
  const auto empty = tmp.path() / "empty.csv";
  const auto header = tmp.path() / "header.csv";
  WriteText(empty, "");
  WriteText(header, "time,wx,wy,wz,ax,ay,az\n");
  ExpectDataError([&] { ReadPosesCsv(empty.string()); }, {"empty.csv", "empty file"});
  ExpectDataError([&] { ReadDmuImuCsv(header.string()); }, {"header.csv", "header only"});
  ExpectDataError([&] { ReadCalibTxt(empty.string()); }, {"empty.csv", "empty"});
  ExpectDataError([&] { ReadOdometryTxt(empty.string()); }, {"empty.csv", "empty"});
}

TEST(CsvIoBadInput, WrongFieldCountNamesFileAndLine) {
  TempDir tmp;
  const auto path = tmp.path() / "radar_poses.csv";
  WriteText(path,
            "GPSTime,x,y,z,vx,vy,vz,r,p,h,wz,wy,wx\n"
            "1,0,0,0,0,0,0,0,0,0,0,0,0\n"
            "2,0,0,0,0,0,0,0,0,0,0,0\n");
  ExpectDataError([&] { ReadPosesCsv(path.string()); },
                  {path.string() + ":3:", "expected 13 fields, found 12"});
}

TEST(CsvIoBadInput, NonNumericFieldNamesFileAndLine) {
  TempDir tmp;
  const auto path = tmp.path() / "dmu_imu.csv";
  WriteText(path, "time,wx,wy,wz,ax,ay,az\n1000,0,0,0,0,0,0\n2000,0,zero,0,0,0,0\n");
  ExpectDataError([&] { ReadDmuImuCsv(path.string()); },
                  {path.string() + ":3:", "not a number", "zero"});
}

TEST(CsvIoBadInput, NanAndInfAreRejected) {
  TempDir tmp;
  const auto nan = tmp.path() / "nan.csv";
  const auto inf = tmp.path() / "inf.txt";
  WriteText(nan, "GPSTime,x,y,z,vx,vy,vz,r,p,h,wz,wy,wx\n1,0,0,nan,0,0,0,0,0,0,0,0,0\n");
  WriteText(inf, "1 1 0 0 0 0 1 0 0 0 0 1 inf\n");
  ExpectDataError([&] { ReadPosesCsv(nan.string()); }, {"nan.csv:2:", "NaN/inf"});
  ExpectDataError([&] { ReadOdometryTxt(inf.string()); }, {"inf.txt:1:", "NaN/inf"});
}

TEST(CsvIoBadInput, NonIncreasingTimeIsRejected) {
  TempDir tmp;
  const auto path = tmp.path() / "velocity.csv";
  WriteText(path,
            "scan_us,first_azimuth_us,last_azimuth_us,vx_mps,vy_mps,vz_mps\n"
            "100,90,110,1,0,0\n200,190,210,1,0,0\n200,190,210,1,0,0\n");
  ExpectDataError([&] { ReadVelocityCsv(path.string()); },
                  {"velocity.csv:4:", "not after the previous"});
  const auto dmu = tmp.path() / "dmu.csv";
  WriteText(dmu, "time,wx,wy,wz,ax,ay,az\n3000,0,0,0,0,0,0\n2000,0,0,0,0,0,0\n");
  ExpectDataError([&] { ReadDmuImuCsv(dmu.string()); }, {"dmu.csv:3:", "not after"});
}

TEST(CsvIoBadInput, BrokenFirstRowIsNotTakenForAHeader) {
  TempDir tmp;
  const auto path = tmp.path() / "radar_poses.csv";
  WriteText(
      path,
      "1630597331060160x,0,0,0,0,0,0,0,0,0,0,0,0\n1630597331310779,0,0,0,0,0,0,0,0,0,0,0,0\n");
  ExpectDataError([&] { ReadPosesCsv(path.string()); }, {"radar_poses.csv:1:", "not a number"});
}

TEST(CsvIoBadInput, OdometryHasNoHeader) {
  TempDir tmp;
  const auto path = tmp.path() / "seq.txt";
  WriteText(path, "t r11 r12 r13 t1 r21 r22 r23 t2 r31 r32 r33 t3\n");
  ExpectDataError([&] { ReadOdometryTxt(path.string()); }, {"seq.txt:1:", "not a number"});
}

TEST(CsvIoBadInput, CalibValidation) {
  TempDir tmp;
  const auto rows3 = tmp.path() / "rows3.txt";
  const auto badlast = tmp.path() / "badlast.txt";
  const auto notrot = tmp.path() / "notrot.txt";
  const auto short_row = tmp.path() / "short.txt";
  WriteText(rows3, "1 0 0 0\n0 1 0 0\n0 0 1 0\n");
  WriteText(badlast, "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 1 1\n");
  WriteText(notrot, "2 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  WriteText(short_row, "1 0 0 0\n0 1 0\n0 0 1 0\n0 0 0 1\n");
  ExpectDataError([&] { ReadCalibTxt(rows3.string()); }, {"rows3.txt", "expected 4 rows"});
  ExpectDataError([&] { ReadCalibTxt(badlast.string()); }, {"badlast.txt", "0 0 0 1"});
  ExpectDataError([&] { ReadCalibTxt(notrot.string()); }, {"notrot.txt", "not a rotation"});
  ExpectDataError([&] { ReadCalibTxt(short_row.string()); }, {"short.txt:2:", "4 numbers"});
}

TEST(CsvIo, WriteFileAtomicLeavesNoTemporaryAndReplaces) {
  TempDir tmp;
  const auto path = tmp.path() / "a" / "b" / "out.txt";
  WriteFileAtomic(path.string(), "first");
  WriteFileAtomic(path.string(), "second");
  std::ifstream in(path);
  std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(s, "second");
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(path.parent_path())) {
    (void)e;
    ++n;
  }
  EXPECT_EQ(n, 1);
  // Target folder is a file: the write must fail loudly, not silently.
  const auto blocker = tmp.path() / "blocker";
  WriteText(blocker, "x");
  ExpectDataError([&] { WriteFileAtomic((blocker / "out.txt").string(), "x"); }, {"blocker"});
}

TEST(TextFields, TimeParsingIsExact) {
  using text::ParseTime;
  using text::TimeUnit;
  EXPECT_EQ(ParseTime("1733239501859565", TimeUnit::kAutoUsNs, "f", 1, "t"), 1733239501859565);
  EXPECT_EQ(ParseTime("1733239501859565999", TimeUnit::kAutoUsNs, "f", 1, "t"), 1733239501859565);
  EXPECT_EQ(ParseTime("1733239501859565999", TimeUnit::kNanoseconds, "f", 1, "t"),
            1733239501859565);
  EXPECT_EQ(ParseTime("1733239501.859565", TimeUnit::kSeconds, "f", 1, "t"), 1733239501859565);
  EXPECT_EQ(ParseTime("1.733239501859565e15", TimeUnit::kAutoUsNs, "f", 1, "t"), 1733239501859565);
  EXPECT_EQ(ParseTime("-1500", TimeUnit::kNanoseconds, "f", 1, "t"), -2);
  EXPECT_THROW(ParseTime("12a", TimeUnit::kAutoUsNs, "f", 1, "t"), DataError);
  EXPECT_THROW(ParseTime("99999999999999999999", TimeUnit::kAutoUsNs, "f", 1, "t"), DataError);
  EXPECT_THROW(ParseTime("nan", TimeUnit::kAutoUsNs, "f", 1, "t"), DataError);
}

// ----- real data -----------------------------------------------------------------------------

TEST(CsvIoReal, BoreasRadarPosesLoad) {
  const auto path =
      threedro::testing::SharedData("boreas-2021-09-02-11-42/applanix/radar_poses.csv");
  THREEDRO_REQUIRE_SHARED(path);
  const auto poses = ReadPosesCsv(path.string());
  ASSERT_EQ(poses.size(), 4134u);
  double max_speed = 0;
  for (const auto& p : poses) max_speed = std::max(max_speed, p.v_enu_mps.norm());
  EXPECT_NEAR(max_speed, 21.5, 0.3);
  EXPECT_EQ(poses.front().t_us, 1630597331060160);
  const double duration_s = UsToS(poses.back().t_us - poses.front().t_us);
  EXPECT_NEAR(duration_s, 1033, 2);
}

}  // namespace
}  // namespace threedro::core
