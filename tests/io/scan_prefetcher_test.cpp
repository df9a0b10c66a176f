// ScanPrefetcher serves exactly what Sequence::LoadScan serves, in order, out of order, with an
// unreadable scan in the middle, and with or without its background thread.
#include "core/io/scan_prefetcher.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "test_support.hpp"

namespace threedro::core {
namespace {

namespace fs = std::filesystem;

constexpr Time_us kT0 = 1733239501859565;

// Scan k: 6 rows x 20 bins, bin (0, 0) = (k + 1) / 255 marks the file.
struct MarkedSequence {
  threedro::testing::TempDir tmp;
  fs::path dir;
  explicit MarkedSequence(int scans) {
    dir = tmp.path() / "boreas-2024-12-03-12-54";
    for (int k = 0; k < scans; ++k) {
      const Time_us t = kT0 + k * 250000;
      RadarScan s;
      s.power = MatrixXfRow::Zero(6, 20);
      s.power(0, 0) = static_cast<float>(k + 1) / 255.0f;
      s.power(5, 19) = 1.0f;
      for (int i = 0; i < 6; ++i) {
        s.azimuth_times_us.push_back(t + i * 625);
        s.encoders.push_back(static_cast<std::uint16_t>(7 + 14 * i));
        s.byte10.push_back(i % 2 ? 255 : 0);
      }
      WriteRadarPng((dir / "radar" / (std::to_string(t) + ".png")).string(), s);
    }
  }
};

void ExpectSameScan(const RadarScan& a, const RadarScan& b) {
  EXPECT_EQ(a.stamp_us, b.stamp_us);
  EXPECT_EQ(a.source, b.source);
  EXPECT_EQ(a.azimuth_times_us, b.azimuth_times_us);
  EXPECT_EQ(a.encoders, b.encoders);
  EXPECT_EQ(a.byte10, b.byte10);
  EXPECT_EQ(a.byte10_meaning, b.byte10_meaning);
  EXPECT_EQ(a.power, b.power);
}

TEST(ScanPrefetcher, SameScansAsLoadScanInAnyOrder) {
  MarkedSequence ms(6);
  const Sequence seq = Sequence::Open(ms.dir.string());
  for (bool background : {false, true}) {
    ScanPrefetcher reader(seq, background);
    RadarScan scan;  // one buffer, as a pipeline keeps it
    for (size_t i : {0, 1, 2, 4, 3, 5, 5, 0}) {
      reader.Load(i, &scan);
      EXPECT_EQ(scan.power(0, 0), static_cast<float>(i + 1) / 255.0f) << i;
      ExpectSameScan(scan, seq.LoadScan(i));
    }
    EXPECT_THROW(reader.Load(6, &scan), std::out_of_range);
  }
}

TEST(ScanPrefetcher, UnreadableScanThrowsAtItsTurnAndTheNextStillLoads) {
  MarkedSequence ms(4);
  const Sequence seq = Sequence::Open(ms.dir.string());
  std::ofstream(seq.scan_path(2), std::ios::trunc) << "not a png";
  for (bool background : {false, true}) {
    ScanPrefetcher reader(seq, background);
    RadarScan scan;
    reader.Load(0, &scan);
    reader.Load(1, &scan);  // scan 2 is now being decoded in the background
    threedro::testing::ExpectDataError([&] { reader.Load(2, &scan); },
                                       {seq.scan_path(2), "not a PNG"});
    reader.Load(3, &scan);
    EXPECT_EQ(scan.power(0, 0), 4.0f / 255.0f);
  }
}

}  // namespace
}  // namespace threedro::core
