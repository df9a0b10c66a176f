// Radar PNG reader/writer (core/io/radar_png.hpp): round trips, real Boreas-RT and Oxford scans,
// and every bad-input case the reader must reject.
#include "core/io/radar_png.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "core/error.hpp"
#include "test_support.hpp"

namespace threedro::core {
namespace {

using threedro::testing::SharedData;
using threedro::testing::TempDir;

using threedro::testing::ExpectDataError;

std::vector<unsigned char> ReadBytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void WriteBytes(const std::filesystem::path& p, const std::vector<unsigned char>& b) {
  std::ofstream(p, std::ios::binary)
      .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

// A Boreas-RT-like scan: alternating chirps, random power bytes, jittered azimuth times.
RadarScan MakeScan(int rows, int bins, Time_us t0, std::uint32_t seed) {
  std::mt19937 rng(seed);
  RadarScan s;
  s.power_bytes.resize(rows, bins);
  Time_us t = t0;
  for (int i = 0; i < rows; ++i) {
    s.azimuth_times_us.push_back(t);
    t += 600 + static_cast<Time_us>(rng() % 100);
    s.encoders.push_back(static_cast<std::uint16_t>(7 + 14 * i));
    s.byte10.push_back(i % 2 ? 255 : 0);
    for (int j = 0; j < bins; ++j) s.power_bytes(i, j) = static_cast<std::uint8_t>(rng() % 256);
  }
  s.stamp_us = t0;
  return s;
}

TEST(RadarPng, RoundTripIsExact) {
  TempDir tmp;
  const RadarScan s = MakeScan(400, 300, 1733239501859565, 1);
  const std::string path = (tmp.path() / "radar" / "1733239501859565.png").string();
  WriteRadarPng(path, s);
  const RadarScan back = ReadRadarPng(path);
  EXPECT_EQ(back.stamp_us, s.stamp_us);
  EXPECT_EQ(back.azimuth_times_us, s.azimuth_times_us);
  EXPECT_EQ(back.encoders, s.encoders);
  EXPECT_EQ(back.byte10, s.byte10);
  EXPECT_TRUE(back.power_bytes == s.power_bytes);
  EXPECT_EQ(back.byte10_meaning, RadarByte10::kChirp);
  ASSERT_EQ(back.azimuths_rad.size(), 400u);
  EXPECT_DOUBLE_EQ(back.azimuths_rad[1], 21 * 2 * M_PI / 5600);
  EXPECT_EQ(back.source, path);
  // Nothing but the PNG is left in the folder (temporary + rename).
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(tmp.path() / "radar")) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 1);
}

TEST(RadarPng, WriterStoresEveryByteAsItIs) {
  TempDir tmp;
  RadarScan s = MakeScan(2, 256, 1733239501859565, 2);
  for (int j = 0; j < 256; ++j) {
    s.power_bytes(0, j) = static_cast<std::uint8_t>(j);
    s.power_bytes(1, j) = static_cast<std::uint8_t>(255 - j);
  }
  const std::string path = (tmp.path() / "x.png").string();
  WriteRadarPng(path, s);
  // Read back by OpenCV, not by our reader: the range bins follow the 11 metadata bytes.
  const cv::Mat img = cv::imread(path, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(img.type(), CV_8UC1);
  ASSERT_EQ(img.rows, 2);
  ASSERT_EQ(img.cols, kRadarMetaColumns + 256);
  for (int j = 0; j < 256; ++j) {
    EXPECT_EQ(img.at<std::uint8_t>(0, kRadarMetaColumns + j), j);
    EXPECT_EQ(img.at<std::uint8_t>(1, kRadarMetaColumns + j), 255 - j);
  }
}

TEST(RadarPng, LayoutIsLittleEndianOxford) {
  // Build the bytes by hand and check the decoder reads them as documented.
  cv::Mat img(2, 13, CV_8UC1, cv::Scalar(0));
  const std::int64_t t0 = 0x0102030405060708LL, t1 = t0 + 1;
  for (int k = 0; k < 8; ++k) {
    img.at<std::uint8_t>(0, k) = static_cast<std::uint8_t>(t0 >> (8 * k));
    img.at<std::uint8_t>(1, k) = static_cast<std::uint8_t>(t1 >> (8 * k));
  }
  img.at<std::uint8_t>(0, 8) = 0x34;  // encoder 0x1234 = 4660
  img.at<std::uint8_t>(0, 9) = 0x12;
  img.at<std::uint8_t>(1, 8) = 0x35;
  img.at<std::uint8_t>(1, 9) = 0x12;
  img.at<std::uint8_t>(0, 10) = 255;
  img.at<std::uint8_t>(1, 10) = 7;
  img.at<std::uint8_t>(0, 11) = 51;
  img.at<std::uint8_t>(1, 12) = 255;
  std::vector<unsigned char> png;
  ASSERT_TRUE(cv::imencode(".png", img, png));
  const RadarScan s = DecodeRadarPng("scan.png", png);
  EXPECT_EQ(s.azimuth_times_us[0], t0);
  EXPECT_EQ(s.encoders[0], 4660);
  EXPECT_EQ(s.encoders[1], 4661);
  EXPECT_EQ(s.byte10[1], 7);
  EXPECT_EQ(s.byte10_meaning, RadarByte10::kValid);  // 7 is neither 0 nor 255
  EXPECT_EQ(s.num_bins(), 2);
  EXPECT_EQ(s.power_bytes(0, 0), 51);
  EXPECT_EQ(PowerOfByte(s.power_bytes(0, 0)), 0.2f);
  EXPECT_EQ(s.power_bytes(1, 1), 255);
  EXPECT_EQ(PowerOfByte(s.power_bytes(1, 1)), 1.0f);
  EXPECT_EQ(s.stamp_us, t0);  // non-numeric name: row-0 time
}

TEST(RadarPng, Byte10DetectionAndOverride) {
  std::vector<std::uint8_t> alternating, valid, mostly;
  for (int i = 0; i < 400; ++i) {
    alternating.push_back(i % 2 ? 255 : 0);
    valid.push_back(i == 17 ? 0 : 255);
    mostly.push_back((i % 2 || i == 100) ? 255 : 0);  // one dropped azimuth breaks the pattern
  }
  EXPECT_EQ(DetectByte10(alternating), RadarByte10::kChirp);
  EXPECT_EQ(DetectByte10(mostly), RadarByte10::kChirp);
  EXPECT_EQ(DetectByte10(valid), RadarByte10::kValid);
  EXPECT_EQ(DetectByte10(std::vector<std::uint8_t>(400, 255)), RadarByte10::kValid);
  EXPECT_EQ(DetectByte10({0}), RadarByte10::kValid);

  TempDir tmp;
  const std::string path = (tmp.path() / "1733239501859565.png").string();
  WriteRadarPng(path, MakeScan(10, 20, 1733239501859565, 3));
  RadarPngOptions o;
  o.byte10 = Byte10Mode::kValid;
  EXPECT_EQ(ReadRadarPng(path, o).byte10_meaning, RadarByte10::kValid);
  RadarScan flat = MakeScan(10, 20, 1733239501859565, 3);
  std::fill(flat.byte10.begin(), flat.byte10.end(), 255);
  WriteRadarPng(path, flat);
  EXPECT_EQ(ReadRadarPng(path).byte10_meaning, RadarByte10::kValid);
  o.byte10 = Byte10Mode::kChirp;
  EXPECT_EQ(ReadRadarPng(path, o).byte10_meaning, RadarByte10::kChirp);
}

TEST(RadarPng, ResolutionAndOffsetRules) {
  EXPECT_EQ(DefaultRangeResolution_m(kResolutionChangeTime_us - 1, 3360), kResolutionOldBoreas_m);
  EXPECT_EQ(DefaultRangeResolution_m(kResolutionChangeTime_us + 1, 6848), kResolutionBoreasRt_m);
  EXPECT_EQ(DefaultRangeResolution_m(kResolutionChangeTime_us + 1, kOxfordBins),
            kResolutionOxford_m);
  EXPECT_EQ(DefaultRangeOffset_m(6848), -0.31);
  EXPECT_EQ(DefaultRangeOffset_m(kOxfordBins), 0.0);

  TempDir tmp;
  const std::string path = (tmp.path() / "1600000000000000.png").string();  // 2020: old res
  WriteRadarPng(path, MakeScan(4, 30, 1600000000000000, 4));
  const RadarScan d = ReadRadarPng(path);
  EXPECT_EQ(d.resolution_m, 0.0596);
  EXPECT_EQ(d.range_offset_m, -0.31);
  EXPECT_DOUBLE_EQ(d.BinRange_m(10), 10 * 0.0596 - 0.31);
  RadarPngOptions o;
  o.resolution_m = 0.1;
  o.override_range_offset = true;
  o.range_offset_m = 0.25;
  const RadarScan s = ReadRadarPng(path, o);
  EXPECT_EQ(s.resolution_m, 0.1);
  EXPECT_EQ(s.range_offset_m, 0.25);
}

TEST(RadarPng, ScanTimeFromFileName) {
  EXPECT_EQ(TimeFromFileName("/a/b/1733239501859565.png"), 1733239501859565);
  EXPECT_EQ(TimeFromFileName("1733239501859565123.png"), 1733239501859565);  // nanoseconds
  EXPECT_EQ(TimeFromFileName("radar_0001.png"), std::nullopt);
  EXPECT_EQ(TimeFromFileName("12ab.png"), std::nullopt);
  EXPECT_EQ(TimeFromFileName(".png"), std::nullopt);

  TempDir tmp;
  const std::string path = (tmp.path() / "1733239501900000.png").string();
  WriteRadarPng(path, MakeScan(4, 30, 1733239501859565, 5));
  EXPECT_EQ(ReadRadarPng(path).stamp_us, 1733239501900000);  // the name wins over row 0
}

// ----- real data -----------------------------------------------------------------------------

TEST(RadarPngReal, BoreasRtFrame) {
  const auto path = SharedData("boreas-rt-single-frame/radar/1733239501859565.png");
  THREEDRO_REQUIRE_SHARED(path);
  const RadarScan s = ReadRadarPng(path.string());
  ASSERT_EQ(s.num_azimuths(), 400);
  EXPECT_EQ(s.num_bins(), 6848);
  EXPECT_EQ(s.stamp_us, 1733239501859565);
  // The file-name time is that of row 0 in this real file (not row M/2 - 1 as documented).
  EXPECT_EQ(s.stamp_us, s.azimuth_times_us.front());
  const Time_us sweep = s.azimuth_times_us.back() - s.azimuth_times_us.front();
  EXPECT_NEAR(static_cast<double>(sweep), 249000.0, 1000.0);  // measured: 249103 us
  for (int i = 1; i < 400; ++i) {
    EXPECT_GT(s.azimuth_times_us[i], s.azimuth_times_us[i - 1]);
    EXPECT_EQ(s.encoders[i] - s.encoders[i - 1], 14);
    EXPECT_NE(s.byte10[i], s.byte10[i - 1]);
  }
  EXPECT_EQ(s.encoders.front(), 7);
  EXPECT_EQ(s.encoders.back(), 5593);
  EXPECT_EQ(s.byte10[0], 0);  // row 0 is a down-chirp, odd rows are up-chirps
  EXPECT_TRUE(s.is_up_chirp(1));
  EXPECT_EQ(s.byte10_meaning, RadarByte10::kChirp);
  EXPECT_TRUE(s.has_doppler());
  EXPECT_EQ(s.resolution_m, 0.04381);
  EXPECT_EQ(s.range_offset_m, -0.31);
  EXPECT_GT(s.power_bytes.maxCoeff(), 127);  // real returns, not an empty image
}

TEST(RadarPngReal, BoreasRtFrameRewritesIdentically) {
  const auto path = SharedData("boreas-rt-single-frame/radar/1733239501859565.png");
  THREEDRO_REQUIRE_SHARED(path);
  const RadarScan s = ReadRadarPng(path.string());
  TempDir tmp;
  const std::string out = (tmp.path() / path.filename()).string();
  WriteRadarPng(out, s);
  // Pixel-identical to the original file.
  const cv::Mat a = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  const cv::Mat b = cv::imread(out, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.type(), b.type());
  EXPECT_EQ(cv::countNonZero(a != b), 0);
}

TEST(RadarPngReal, OxfordScans) {
  const auto dir = SharedData("oxford-2019-01-10-14-36-48-tiny/radar");
  THREEDRO_REQUIRE_SHARED(dir);
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".png") continue;
    const RadarScan s = ReadRadarPng(e.path().string());
    ++n;
    EXPECT_EQ(s.num_azimuths(), 400);
    EXPECT_EQ(s.num_bins(), 3768);
    EXPECT_EQ(s.resolution_m, 0.0438);
    EXPECT_EQ(s.range_offset_m, 0.0);
    EXPECT_EQ(s.byte10_meaning, RadarByte10::kValid);
    EXPECT_EQ(s.stamp_us, s.azimuth_times_us.front()) << e.path();
    for (auto b : s.byte10) EXPECT_EQ(b, 255);
  }
  EXPECT_EQ(n, 11);
}

// ----- bad input -----------------------------------------------------------------------------

TEST(RadarPngBadInput, TruncatedPng) {
  TempDir tmp;
  const auto good = tmp.path() / "1733239501859565.png";
  WriteRadarPng(good.string(), MakeScan(50, 200, 1733239501859565, 6));
  std::vector<unsigned char> bytes = ReadBytes(good);
  bytes.resize(bytes.size() / 2);
  const auto bad = tmp.path() / "truncated.png";
  WriteBytes(bad, bytes);
  ExpectDataError([&] { ReadRadarPng(bad.string()); }, {"truncated.png", "truncated or corrupt"});
  // A truncated header (signature only) too.
  bytes.resize(12);
  WriteBytes(bad, bytes);
  ExpectDataError([&] { ReadRadarPng(bad.string()); }, {"truncated.png", "cannot decode"});
}

TEST(RadarPngBadInput, NotAPngAndEmpty) {
  TempDir tmp;
  const auto txt = tmp.path() / "text.png";
  WriteBytes(txt, {'h', 'e', 'l', 'l', 'o', ' ', 'w', 'o', 'r', 'l', 'd'});
  ExpectDataError([&] { ReadRadarPng(txt.string()); }, {"text.png", "not a PNG"});
  const auto empty = tmp.path() / "empty.png";
  WriteBytes(empty, {});
  ExpectDataError([&] { ReadRadarPng(empty.string()); }, {"empty.png", "empty file"});
  ExpectDataError([&] { ReadRadarPng((tmp.path() / "missing.png").string()); },
                  {"missing.png", "not found"});
}

TEST(RadarPngBadInput, NarrowerThan12Columns) {
  cv::Mat img(4, 11, CV_8UC1, cv::Scalar(1));
  std::vector<unsigned char> png;
  ASSERT_TRUE(cv::imencode(".png", img, png));
  ExpectDataError([&] { DecodeRadarPng("narrow.png", png); },
                  {"narrow.png", "11 columns", "at least 12"});
}

TEST(RadarPngBadInput, ColourOr16BitPng) {
  std::vector<unsigned char> png;
  ASSERT_TRUE(cv::imencode(".png", cv::Mat(4, 20, CV_8UC3, cv::Scalar(1, 2, 3)), png));
  ExpectDataError([&] { DecodeRadarPng("rgb.png", png); }, {"rgb.png", "single-channel"});
  ASSERT_TRUE(cv::imencode(".png", cv::Mat(4, 20, CV_16UC1, cv::Scalar(1)), png));
  ExpectDataError([&] { DecodeRadarPng("deep.png", png); }, {"deep.png", "8-bit"});
}

TEST(RadarPngBadInput, NonMonotonicAzimuthTimes) {
  TempDir tmp;
  RadarScan s = MakeScan(20, 30, 1733239501859565, 7);
  std::swap(s.azimuth_times_us[5], s.azimuth_times_us[6]);
  const auto path = tmp.path() / "1733239501859565.png";
  WriteRadarPng(path.string(), s);
  ExpectDataError([&] { ReadRadarPng(path.string()); },
                  {"1733239501859565.png", "azimuth row 6", "azimuth time"});
  RadarPngOptions lax;
  lax.require_increasing = false;
  EXPECT_EQ(ReadRadarPng(path.string(), lax).num_azimuths(), 20);
}

TEST(RadarPngBadInput, NonMonotonicOrOversizedEncoders) {
  TempDir tmp;
  RadarScan s = MakeScan(20, 30, 1733239501859565, 8);
  s.encoders[9] = s.encoders[8];
  const auto path = tmp.path() / "enc.png";
  WriteRadarPng(path.string(), s);
  ExpectDataError([&] { ReadRadarPng(path.string()); }, {"enc.png", "azimuth row 9", "encoder"});
  s = MakeScan(20, 30, 1733239501859565, 8);
  s.encoders[3] = 5600;
  WriteRadarPng(path.string(), s);
  ExpectDataError([&] { ReadRadarPng(path.string()); },
                  {"enc.png", "azimuth row 3", "encoder 5600", "5600"});
}

TEST(RadarPngBadInput, WriterRejectsInconsistentScan) {
  TempDir tmp;
  RadarScan s = MakeScan(5, 30, 1733239501859565, 9);
  s.encoders.pop_back();
  const auto path = tmp.path() / "bad.png";
  ExpectDataError([&] { WriteRadarPng(path.string(), s); }, {"bad.png", "inconsistent"});
  EXPECT_FALSE(std::filesystem::exists(path));
}

}  // namespace
}  // namespace threedro::core
