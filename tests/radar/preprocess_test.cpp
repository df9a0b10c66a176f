#include "core/radar/preprocess.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/error.hpp"
#include "core/io/radar_png.hpp"
#include "radar/synthetic_scan.hpp"
#include "test_support.hpp"

namespace threedro::core {
namespace {

// A power in [0, 1] quantised to the byte a scan stores.
std::uint8_t Byte(float power) { return static_cast<std::uint8_t>(std::lround(power * 255.0f)); }

RadarScan ConstantScan(int rows, int cols, bool doppler, bool first_row_up = false) {
  RadarScan s;
  s.source = "test.png";
  s.resolution_m = 0.04381;
  s.range_offset_m = 0.0;
  s.byte10_meaning = doppler ? RadarByte10::kChirp : RadarByte10::kValid;
  s.power_bytes.setZero(rows, cols);
  for (int i = 0; i < rows; ++i) {
    s.azimuth_times_us.push_back(1000 + 625 * i);
    s.encoders.push_back(static_cast<std::uint16_t>(7 + 14 * i));
    s.azimuths_rad.push_back((7 + 14 * i) * 2.0 * M_PI / 5600.0);
    const bool up = (i % 2 == 0) == first_row_up;
    s.byte10.push_back(doppler ? (up ? 255 : 0) : 255);
  }
  return s;
}

TEST(ThresholdRow, SingleSpikeClosedForm) {
  const int n = 100;
  const float h = 0.8f;
  std::vector<float> row(n, 0.0f);
  row[40] = h;
  ThresholdRow(row.data(), 0, n, 2.0, /*subtract_mean=*/true);
  // mean = h / n, unbiased std = h / sqrt(n).
  const double expected = h - (h / n + 2.0 * h / std::sqrt(n));
  EXPECT_NEAR(row[40], expected, 1e-6);
  for (int c = 0; c < n; ++c) {
    if (c != 40) {
      EXPECT_EQ(row[c], 0.0f);
    }
  }
}

TEST(ThresholdRow, WithoutMeanOnlyTheStdIsSubtracted) {
  std::vector<float> row = {1.0f, 3.0f};  // std = sqrt(2)
  ThresholdRow(row.data(), 0, 2, 1.0, /*subtract_mean=*/false);
  EXPECT_NEAR(row[0], 0.0, 1e-7);
  EXPECT_NEAR(row[1], 3.0 - std::sqrt(2.0), 1e-6);
}

TEST(GaussianKernel, NineTapsSigmaThree) {
  const std::vector<float> k = GaussianKernel(9, 3.0);
  ASSERT_EQ(k.size(), 9u);
  double sum = 0.0;
  for (float v : k) sum += v;
  EXPECT_NEAR(sum, 1.0, 1e-6);
  for (int t = 0; t < 9; ++t) EXPECT_NEAR(k[t] / k[4], std::exp(-(t - 4) * (t - 4) / 18.0), 1e-6);
  EXPECT_THROW(GaussianKernel(8, 3.0), ConfigError);
}

TEST(BlurRow, ReflectsAtTheEnds) {
  const std::vector<float> k = GaussianKernel(9, 3.0);
  std::vector<float> row(20, 0.0f), scratch;
  row[1] = 1.0f;
  BlurRow(row.data(), 0, 20, k, &scratch);
  // Bin 0 sees the spike at bin 1 directly (offset 1) and, reflected about bin 0, also at bin -1.
  EXPECT_NEAR(row[0], 2.0 * k[3], 1e-6);   // x[-1] = x[1]: two copies at distance 1
  EXPECT_NEAR(row[1], k[4] + k[2], 1e-6);  // itself, and its mirror image at bin -1
  EXPECT_NEAR(row[5], k[0], 1e-6);
  EXPECT_EQ(row[6], 0.0f);
}

TEST(NormalizeRowMax, ScalesToOneAndKeepsZeroRows) {
  std::vector<float> row = {0.0f, 0.5f, 0.25f};
  NormalizeRowMax(row.data(), 0, 3);
  EXPECT_FLOAT_EQ(row[1], 1.0f);
  EXPECT_FLOAT_EQ(row[2], 0.5f);
  std::vector<float> zero(4, 0.0f);
  NormalizeRowMax(zero.data(), 0, 4);
  for (float v : zero) EXPECT_EQ(v, 0.0f);
}

TEST(Preprocess, SingleChirpSpikeBecomesNormalisedGaussian) {
  RadarScan s = ConstantScan(4, 200, /*doppler=*/false);
  s.power_bytes(2, 100) = Byte(0.9f);
  const PreprocessedScan p = Preprocess(s);
  EXPECT_FALSE(p.has_doppler);
  EXPECT_EQ(p.up.size(), 0);
  EXPECT_EQ(p.bin_begin, 0);
  EXPECT_EQ(p.bin_end, 200);
  for (int8_t sign : p.doppler_sign) EXPECT_EQ(sign, kUpChirpSign);
  for (int c = 0; c < 200; ++c) {
    const int d = c - 100;
    const double expected = std::abs(d) <= 4 ? std::exp(-d * d / 18.0) : 0.0;
    EXPECT_NEAR(p.image(2, c), expected, 1e-5) << c;
    EXPECT_EQ(p.image(0, c), 0.0f);  // a flat row has nothing above mean + 2 std
  }
}

TEST(Preprocess, SingleChirpSignIsConfigurable) {
  RadarScan s = ConstantScan(4, 50, false);
  PreprocessConfig c;
  c.single_chirp_sign = kDownChirpSign;
  for (int8_t sign : Preprocess(s, c).doppler_sign) EXPECT_EQ(sign, kDownChirpSign);
  c.single_chirp_sign = 0;
  EXPECT_THROW(Preprocess(s, c), ConfigError);
}

// Up-chirp rows hold a target at bin 500, down-chirp rows one at bin 600: each GP image must show
// its own chirp's target on every interior row, and the direct image each row's own chirp.
void CheckChirpSplit(bool first_row_up) {
  const int rows = 40, cols = 1200;
  RadarScan s = ConstantScan(rows, cols, /*doppler=*/true, first_row_up);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> noise(0.0f, 0.05f);
  for (int i = 0; i < rows; ++i) {
    for (int c = 0; c < cols; ++c) s.power_bytes(i, c) = Byte(noise(rng));
    const int target = s.is_up_chirp(i) ? 500 : 600;
    for (int d = -2; d <= 2; ++d) s.power_bytes(i, target + d) = Byte(0.9f - 0.1f * std::abs(d));
  }
  const PreprocessedScan p = Preprocess(s);
  ASSERT_TRUE(p.has_doppler);
  ASSERT_EQ(p.up.rows(), rows);
  ASSERT_EQ(p.down.cols(), cols);
  auto argmax = [](const MatrixXfRow& m, int r) {
    int best = 0;
    for (int c = 0; c < m.cols(); ++c)
      if (m(r, c) > m(r, best)) best = c;
    return best;
  };
  for (int i = 0; i < rows; ++i) {
    const bool up = (i % 2 == 0) == first_row_up;
    EXPECT_EQ(p.doppler_sign[i], up ? kUpChirpSign : kDownChirpSign);
    if (i < 2 || i >= rows - 2) {  // GP rows without both neighbours are zeroed
      EXPECT_EQ(p.up.row(i).maxCoeff(), 0.0f);
      continue;
    }
    EXPECT_EQ(argmax(p.up, i), 500) << "row " << i;
    EXPECT_EQ(argmax(p.down, i), 600) << "row " << i;
    EXPECT_FLOAT_EQ(p.up.row(i).maxCoeff(), 1.0f);
    EXPECT_EQ(argmax(p.image, i), up ? 500 : 600) << "row " << i;
  }
}

TEST(Preprocess, ChirpSplitFirstRowDown) { CheckChirpSplit(false); }
TEST(Preprocess, ChirpSplitFirstRowUp) { CheckChirpSplit(true); }

TEST(Preprocess, DopplerWindowAndEdgesAreZero) {
  RadarScan s = ConstantScan(20, 5000, true);
  s.range_offset_m = -0.31;
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int i = 0; i < 20; ++i)
    for (int c = 0; c < 5000; ++c) s.power_bytes(i, c) = Byte(u(rng));
  const PreprocessedScan p = Preprocess(s);
  // 4 m .. 200 m at 0.04381 m, offset -0.31 m.
  EXPECT_EQ(p.bin_begin, static_cast<int>(std::ceil(4.31 / 0.04381)));
  EXPECT_EQ(p.bin_end, static_cast<int>(std::floor(200.31 / 0.04381)) + 1);
  EXPECT_GE(p.BinRange_m(p.bin_begin), 4.0);
  EXPECT_LT(p.BinRange_m(p.bin_begin - 1), 4.0);
  for (const MatrixXfRow* m : {&p.up, &p.down, &p.image}) {
    for (int i = 0; i < 20; ++i) {
      for (int c = 0; c < p.bin_begin + 4; ++c) ASSERT_EQ((*m)(i, c), 0.0f);
      for (int c = p.bin_end - 4; c < 5000; ++c) ASSERT_EQ((*m)(i, c), 0.0f);
      EXPECT_GE(m->row(i).minCoeff(), 0.0f);
      EXPECT_LE(m->row(i).maxCoeff(), 1.0f);
    }
  }
  EXPECT_NEAR(p.beta_s, 0.944 * (76.04e9 + 446.5e6) / (893e6 * 1600.0), 1e-12);
}

TEST(Preprocess, RejectsBadInput) {
  RadarScan s = ConstantScan(10, 300, true);
  s.byte10[5] = 0;  // rows 4, 5, 6: three down-chirps in a row
  try {
    Preprocess(s);
    FAIL() << "expected DataError";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("test.png"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("row 5"), std::string::npos);
  }
  PreprocessConfig single;
  single.chirp_mode = ChirpMode::kSingleChirp;
  EXPECT_NO_THROW(Preprocess(s, single));

  RadarScan mismatch = ConstantScan(10, 300, false);
  mismatch.azimuths_rad.pop_back();
  EXPECT_THROW(Preprocess(mismatch), DataError);

  RadarScan empty;
  EXPECT_THROW(Preprocess(empty), DataError);

  RadarScan short_scan = ConstantScan(10, 50, true);  // 50 bins end before 4 m
  EXPECT_THROW(Preprocess(short_scan), DataError);
}

// The spans Preprocess records for an image hold every non-zero pixel: outside them each pixel
// is +0.0f bit for bit; within a row they increase, lie inside the row and are apart by at least
// one bin (a run of non-zero bins never crosses two). Returns the fraction of pixels they cover.
double CheckSpans(const MatrixXfRow& img, const RowSpans& spans, const std::string& what) {
  EXPECT_TRUE(spans.known()) << what;
  EXPECT_EQ(spans.rows(), img.rows()) << what;
  const int cols = static_cast<int>(img.cols());
  long covered = 0, outside_nonzero = 0;
  for (int i = 0; i < img.rows(); ++i) {
    std::vector<char> inside(static_cast<size_t>(cols), 0);
    int last_end = -1;
    spans.ForEach(i, -1000, cols + 1000, [&](int b, int e) {
      EXPECT_GT(b, last_end) << what << " row " << i;
      EXPECT_GE(b, 0) << what;
      EXPECT_LE(e, cols) << what;
      last_end = e;
      covered += e - b;
      for (int j = std::max(b, 0); j < std::min(e, cols); ++j) inside[static_cast<size_t>(j)] = 1;
    });
    const float zero = 0.0f;
    for (int j = 0; j < cols; ++j) {
      if (inside[static_cast<size_t>(j)]) continue;
      const float v = img(i, j);
      outside_nonzero += std::memcmp(&v, &zero, sizeof v) != 0;
    }
  }
  EXPECT_EQ(outside_nonzero, 0) << what;
  return static_cast<double>(covered) / static_cast<double>(img.size());
}

TEST(Preprocess, SpansHoldEveryNonZeroPixel) {
  threedro::testing::SyntheticScanSpec spec;
  spec.rows = 120;
  spec.bins = 1800;
  spec.v_mps = Eigen::Vector2d(6.0, 0.5);
  const RadarScan doppler =
      threedro::testing::RenderScan(spec, threedro::testing::RingOfTargets(60, 6.0, 70.0, 3));
  spec.doppler = false;
  const RadarScan single =
      threedro::testing::RenderScan(spec, threedro::testing::RingOfTargets(60, 6.0, 70.0, 4));
  PreprocessedScan p;  // recycled across the calls, as the pipeline does
  for (int blur_taps : {9, 1}) {
    for (int threads : {1, 2}) {
      PreprocessConfig config;
      config.blur_taps = blur_taps;
      config.threads = threads;
      const std::string what =
          "blur " + std::to_string(blur_taps) + ", " + std::to_string(threads) + " threads";
      Preprocess(doppler, config, &p);
      const double f_image = CheckSpans(p.image, p.image_spans, "image, " + what);
      CheckSpans(p.up, p.up_spans, "up, " + what);
      CheckSpans(p.down, p.down_spans, "down, " + what);
      Preprocess(single, config, &p);
      EXPECT_FALSE(p.up_spans.known());
      const double f_single = CheckSpans(p.image, p.image_spans, "single chirp, " + what);
      if (blur_taps == 9) {  // the blur's skipped blocks leave most of each row out
        EXPECT_LT(f_image, 0.5) << what;
        EXPECT_LT(f_single, 0.5) << what;
      }
    }
  }
  // Swapped images take their spans along.
  Preprocess(doppler, PreprocessConfig{}, &p);
  PreprocessedScan other;
  SwapImages(&p, &other);
  EXPECT_FALSE(p.image_spans.known());
  CheckSpans(other.image, other.image_spans, "swapped image");
  CheckSpans(other.down, other.down_spans, "swapped down");
}

// The real Boreas-RT frame: row 0 is a down-chirp (byte 0), odd rows are up-chirps; both GP
// images must be populated, normalised, and agree with each other at rest (the vehicle is
// stationary, so both chirps see every target at the same range).
TEST(Preprocess, RealBoreasRtFrame) {
  const auto path =
      threedro::testing::SharedData("boreas-rt-single-frame/radar/1733239501859565.png");
  THREEDRO_REQUIRE_SHARED(path);
  const RadarScan raw = ReadRadarPng(path.string());
  const PreprocessedScan p = Preprocess(raw);
  ASSERT_TRUE(p.has_doppler);
  ASSERT_EQ(p.num_azimuths(), 400);
  ASSERT_EQ(p.num_bins(), 6848);
  EXPECT_EQ(p.doppler_sign[0], kDownChirpSign);
  EXPECT_EQ(p.doppler_sign[1], kUpChirpSign);
  EXPECT_NEAR(p.BinRange_m(p.bin_begin), 4.0, 0.05);
  int rows_with_returns = 0;
  double dot = 0.0, nu = 0.0, nd = 0.0;
  for (int i = 2; i < 398; ++i) {
    if (p.up.row(i).maxCoeff() > 0.5f && p.down.row(i).maxCoeff() > 0.5f) ++rows_with_returns;
    EXPECT_LE(p.up.row(i).maxCoeff(), 1.0f);
    dot += p.up.row(i).cast<double>().dot(p.down.row(i).cast<double>());
    nu += p.up.row(i).cast<double>().squaredNorm();
    nd += p.down.row(i).cast<double>().squaredNorm();
    EXPECT_EQ(p.image.row(i), (i % 2 ? p.up.row(i) : p.down.row(i)));
  }
  // (a row's maximum can fall in the zeroed edge bins of the window, hence > 0.5, not == 1)
  EXPECT_EQ(rows_with_returns, 396);
  // The spans hold every non-zero pixel, in a small part of the images.
  EXPECT_LT(CheckSpans(p.image, p.image_spans, "real image"), 0.3);
  EXPECT_LT(CheckSpans(p.up, p.up_spans, "real up"), 0.3);
  EXPECT_LT(CheckSpans(p.down, p.down_spans, "real down"), 0.3);
  // Normalised correlation of the two chirp images at zero shift.
  EXPECT_GT(dot / std::sqrt(nu * nd), 0.75);  // 0.84 here; 0.67 if misaligned by 10 bins
}

}  // namespace
}  // namespace threedro::core
