#include "factors/doppler_factor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "core/radar/preprocess.hpp"
#include "factors/simd_support.hpp"
#include "radar/synthetic_scan.hpp"

namespace threedro::factors {
namespace {

using testing::RenderScan;
using testing::RingOfTargets;
using testing::SyntheticScanSpec;

core::PreprocessedScan SyntheticPreprocessed(const Eigen::Vector2d& v, bool first_row_up = false,
                                             unsigned seed = 1) {
  SyntheticScanSpec spec;
  spec.v_mps = v;
  spec.first_row_up = first_row_up;
  spec.seed = seed;
  return core::Preprocess(RenderScan(spec, RingOfTargets(120, 8.0, 95.0, seed)));
}

// The score written out pixel by pixel, with the interpolation spelled out as the Catmull-Rom
// basis (or linear weights), independent of the factor's per-row evaluation.
double BruteForceScore(const core::PreprocessedScan& s, const Eigen::Vector2d& v, int power,
                       RangeInterpolation interpolation, int knots_per_bin = 1) {
  const double k = 2.0 * s.beta_s / s.resolution_m;
  const int margin =
      static_cast<int>(std::ceil(DopplerFactorConfig().edge_margin_m / s.resolution_m));
  const int b_lo = std::max(s.bin_begin + margin,
                            static_cast<int>(std::ceil((4.0 - s.range_offset_m) / s.resolution_m)));
  double score = 0.0;
  for (int i = 0; i < s.down.rows(); ++i) {
    const double a = s.azimuths_rad[i];
    const double shift = k * (std::cos(a) * v.x() + std::sin(a) * v.y());
    for (int b = b_lo; b < s.bin_end - margin; ++b) {
      const double psi = s.down(i, b);
      if (psi == 0.0) continue;
      const double x = b - shift;
      const int j = static_cast<int>(std::floor(x));
      const double f = x - j;
      auto up = [&](int c) { return (c >= 0 && c < s.up.cols()) ? double(s.up(i, c)) : 0.0; };
      auto catmull_rom = [&](int c, double t) {
        const double t2 = t * t, t3 = t2 * t;
        return up(c - 1) * (-0.5 * t3 + t2 - 0.5 * t) + up(c) * (1.5 * t3 - 2.5 * t2 + 1.0) +
               up(c + 1) * (-1.5 * t3 + 2.0 * t2 + 0.5 * t) + up(c + 2) * (0.5 * t3 - 0.5 * t2);
      };
      double m = (1.0 - f) * up(j) + f * up(j + 1);
      if (interpolation == RangeInterpolation::kCubic) m = catmull_rom(j, f);
      if (knots_per_bin > 1) {  // linear between points of the curve 1 / knots_per_bin apart
        const double xk = x * knots_per_bin;
        const double jk = std::floor(xk), fk = xk - jk;
        auto knot = [&](double k) {
          const double q = std::floor(k / knots_per_bin);
          return catmull_rom(static_cast<int>(q), k / knots_per_bin - q);
        };
        m = (1.0 - fk) * knot(jk) + fk * knot(jk + 1);
      }
      score += std::pow(psi * m, power);
    }
  }
  return score;
}

TEST(DopplerFactor, ScoreMatchesBruteForce) {
  const core::PreprocessedScan s = SyntheticPreprocessed(Eigen::Vector2d(6.0, 1.0));
  for (int power = 1; power <= 4; ++power) {
    for (RangeInterpolation interp : {RangeInterpolation::kCubic, RangeInterpolation::kLinear}) {
      DopplerFactorConfig c;
      c.power = power;
      c.interpolation = interp;
      const DopplerFactor f(s, c);
      ASSERT_GT(f.num_pixels(), 1000);
      for (const Eigen::Vector2d& v : {Eigen::Vector2d(0, 0), Eigen::Vector2d(6.0, 1.0),
                                       Eigen::Vector2d(-3.3, 2.7), Eigen::Vector2d(25.1, -4.2)}) {
        const double expected = BruteForceScore(s, v, power, interp);
        EXPECT_NEAR(f.Score(v), expected, 1e-9 * std::max(1.0, std::abs(expected)))
            << "power " << power << " v " << v.transpose();
      }
    }
    for (int knots : {2, 3, 4}) {
      DopplerFactorConfig c;
      c.power = power;
      c.range_upsampling = knots;
      const DopplerFactor f(s, c);
      for (const Eigen::Vector2d& v : {Eigen::Vector2d(0, 0), Eigen::Vector2d(6.0, 1.0),
                                       Eigen::Vector2d(-3.3, 2.7), Eigen::Vector2d(0.31, -0.12)}) {
        const double expected = BruteForceScore(s, v, power, RangeInterpolation::kLinear, knots);
        EXPECT_NEAR(f.Score(v), expected, 1e-9 * std::max(1.0, std::abs(expected)))
            << "power " << power << " knots " << knots << " v " << v.transpose();
      }
    }
  }
}

// The factor looks for its pixels only inside the spans Preprocess recorded: the same pixels, the
// same bits, as a search of the whole window.
TEST(DopplerFactor, SpansGiveTheWholeWindowsPixels) {
  const core::PreprocessedScan s = SyntheticPreprocessed(Eigen::Vector2d(6.0, 1.0));
  ASSERT_TRUE(s.down_spans.known());
  core::PreprocessedScan whole = s;
  whole.down_spans.Clear();
  for (int power : {1, 3}) {
    DopplerFactorConfig c;
    c.power = power;
    const DopplerFactor a(s, c), b(whole, c);
    ASSERT_GT(a.num_pixels(), 1000);
    EXPECT_EQ(a.num_pixels(), b.num_pixels());
    for (const Eigen::Vector2d& v : {Eigen::Vector2d(6.0, 1.0), Eigen::Vector2d(-3.3, 2.7)}) {
      EXPECT_EQ(a.Score(v), b.Score(v)) << power;
    }
  }
}

// Linear interpolation caches each row's polynomial for its last two integer shifts: whatever
// the order of the evaluations (repeats, two shifts alternating, a third one evicting), a factor's
// score and gradient are those of a fresh factor evaluated once at the same velocity.
TEST(DopplerFactor, CachedRowPolynomialsGiveTheFreshFactorsBits) {
  const core::PreprocessedScan s = SyntheticPreprocessed(Eigen::Vector2d(6.0, 1.0));
  const double k = 2.0 * s.beta_s / s.resolution_m;  // bins of shift per m/s along the beam
  for (int power = 1; power <= 4; ++power) {
    DopplerFactorConfig c;
    c.power = power;
    const DopplerFactor cached(s, c);
    std::unique_ptr<ceres::FirstOrderFunction> fn(MakeDopplerFirstOrderFunction(&cached));
    // Steps of 0.3 bins of the largest shift: rows cross integer shifts back and forth.
    const double dv = 0.3 / k;
    const std::vector<Eigen::Vector2d> sequence = {
        {6.0, 1.0},          {6.0 + dv, 1.0}, {6.0, 1.0},     {6.0 + 2 * dv, 1.0 - dv},
        {6.0 + dv, 1.0},     {6.0, 1.0},      {6.0, 1.0},     {-3.3, 2.7},
        {6.0 + 5 * dv, 1.0}, {6.0, 1.0},      {6.0 + dv, 1.0}};
    for (const Eigen::Vector2d& v : sequence) {
      const DopplerFactor fresh(s, c);
      std::unique_ptr<ceres::FirstOrderFunction> fresh_fn(MakeDopplerFirstOrderFunction(&fresh));
      double cost[2], grad[2][2];
      ASSERT_TRUE(fn->Evaluate(v.data(), &cost[0], grad[0]));
      ASSERT_TRUE(fresh_fn->Evaluate(v.data(), &cost[1], grad[1]));
      EXPECT_EQ(cost[0], cost[1]) << "power " << power << " v " << v.transpose();
      EXPECT_EQ(grad[0][0], grad[1][0]) << power;
      EXPECT_EQ(grad[0][1], grad[1][1]) << power;
      EXPECT_EQ(cached.Score(v), fresh.Score(v));
    }
  }
}

// The AVX2 and the baseline polynomial passes do the same operations in the same order: the same
// bits (a fresh factor per build, so that neither reads the other's cache).
TEST(DopplerFactor, Avx2AndBaselineRowPolynomialsGiveTheSameBits) {
  if (!core::simd::Avx2Flag().load()) GTEST_SKIP() << "no AVX2 on this CPU";
  const core::PreprocessedScan s = SyntheticPreprocessed(Eigen::Vector2d(6.0, 1.0));
  for (int power = 1; power <= 4; ++power) {
    DopplerFactorConfig c;
    c.power = power;
    for (const Eigen::Vector2d& v : {Eigen::Vector2d(0, 0), Eigen::Vector2d(6.03, 0.91),
                                     Eigen::Vector2d(-3.3, 2.7), Eigen::Vector2d(25.1, -4.2)}) {
      double cost[2], grad[2][2];
      for (int avx2 = 0; avx2 < 2; ++avx2) {
        core::simd::Avx2Flag().store(avx2 == 1);
        const DopplerFactor f(s, c);
        std::unique_ptr<ceres::FirstOrderFunction> fn(MakeDopplerFirstOrderFunction(&f));
        ASSERT_TRUE(fn->Evaluate(v.data(), &cost[avx2], grad[avx2]));
      }
      core::simd::Avx2Flag().store(true);
      EXPECT_EQ(cost[0], cost[1]) << power;
      EXPECT_EQ(grad[0][0], grad[1][0]) << power;
      EXPECT_EQ(grad[0][1], grad[1][1]) << power;
    }
  }
}

// Required for every factor: the autodiff gradient equals central differences.
TEST(DopplerFactor, AutodiffGradientMatchesCentralDifferences) {
  const core::PreprocessedScan s = SyntheticPreprocessed(Eigen::Vector2d(8.0, -0.7));
  DopplerFactorConfig cubic, linear, upsampled;
  cubic.interpolation = RangeInterpolation::kCubic;
  upsampled.range_upsampling = 4;
  for (const DopplerFactorConfig& config : {cubic, linear, upsampled}) {
    const DopplerFactor f(s, config);
    std::unique_ptr<ceres::FirstOrderFunction> fn(MakeDopplerFirstOrderFunction(&f, 0.5));
    ASSERT_EQ(fn->NumParameters(), 2);
    for (const Eigen::Vector2d& v : {Eigen::Vector2d(7.61, -0.53), Eigen::Vector2d(8.237, -0.911),
                                     Eigen::Vector2d(1.13, 0.27), Eigen::Vector2d(-4.71, 2.09)}) {
      double cost = 0.0;
      double grad[2];
      ASSERT_TRUE(fn->Evaluate(v.data(), &cost, grad));
      EXPECT_NEAR(cost, -0.5 * f.Score(v), 1e-9 * std::abs(cost));
      const double h = 1e-7;
      for (int d = 0; d < 2; ++d) {
        Eigen::Vector2d vp = v, vm = v;
        vp[d] += h;
        vm[d] -= h;
        const double numeric = -0.5 * (f.Score(vp) - f.Score(vm)) / (2.0 * h);
        EXPECT_NEAR(grad[d], numeric, 1e-5 * std::max(1.0, std::abs(numeric)))
            << "v " << v.transpose() << " d " << d;
      }
      EXPECT_GT(std::abs(grad[0]) + std::abs(grad[1]), 0.0);
    }
  }
}

// Sign proof on a scan rendered with the physical convention (up-chirp measures r + beta rdot):
// the score, scanned over the velocity, peaks at the true velocity and not at its mirror image.
void ExpectPeakAt(const Eigen::Vector2d& v_true, bool first_row_up) {
  const core::PreprocessedScan s = SyntheticPreprocessed(v_true, first_row_up);
  const DopplerFactor f(s);
  // Coarse grid (0.5 m/s ~ 1.2 bins of shift, finer than a blurred return), then a fine one.
  auto argmax = [&](const Eigen::Vector2d& centre, const Eigen::Vector2d& half, double step) {
    Eigen::Vector2d best = centre;
    double best_score = -1.0;
    for (double vx = centre.x() - half.x(); vx <= centre.x() + half.x() + 1e-9; vx += step) {
      for (double vy = centre.y() - half.y(); vy <= centre.y() + half.y() + 1e-9; vy += step) {
        const double score = f.Score(Eigen::Vector2d(vx, vy));
        if (score > best_score) {
          best_score = score;
          best = Eigen::Vector2d(vx, vy);
        }
      }
    }
    return best;
  };
  const Eigen::Vector2d coarse = argmax(Eigen::Vector2d(0, 0), Eigen::Vector2d(15, 4), 0.5);
  const Eigen::Vector2d best = argmax(coarse, Eigen::Vector2d(0.5, 0.5), 0.05);
  EXPECT_NEAR(best.x(), v_true.x(), 0.1) << "first_row_up " << first_row_up;
  EXPECT_NEAR(best.y(), v_true.y(), 0.1) << "first_row_up " << first_row_up;
  EXPECT_GT(f.Score(v_true), 2.0 * f.Score(-v_true));
}

TEST(DopplerFactor, ForwardMotionPeaksAtPositiveVx) {
  ExpectPeakAt(Eigen::Vector2d(10.0, 0.0), false);
  ExpectPeakAt(Eigen::Vector2d(10.0, 0.0), true);
}

TEST(DopplerFactor, LateralMotionPeaksAtItsSign) {
  ExpectPeakAt(Eigen::Vector2d(0.0, 3.0), false);
  ExpectPeakAt(Eigen::Vector2d(2.0, -2.5), true);
}

TEST(DopplerFactor, RangeLimitsAndBias) {
  const core::PreprocessedScan s = SyntheticPreprocessed(Eigen::Vector2d(5.0, 0.0));
  DopplerFactorConfig near;
  near.max_range_m = 40.0;
  EXPECT_LT(DopplerFactor(s, near).num_pixels(), DopplerFactor(s).num_pixels());
  // With a lateral bias b the factor sees (vx, vy + b) above 3 m/s.
  DopplerFactorConfig biased;
  biased.vy_bias_mps = 0.3;
  const DopplerFactor fb(s, biased);
  const DopplerFactor f(s);
  EXPECT_NEAR(fb.Score(Eigen::Vector2d(5.0, -0.3)), f.Score(Eigen::Vector2d(5.0, 0.0)), 1e-9);
  EXPECT_NEAR(fb.Score(Eigen::Vector2d(1.5, -0.15)), f.Score(Eigen::Vector2d(1.5, 0.0)), 1e-9);
}

// A bright band against the window's near edge that does not move with the chirps (the simulated
// receiver's near-range noise floor; on the road, leakage and close clutter): below the window the
// up image is 0, so with no margin every shift loses that band's pairs, and the score peaks at
// v = 0 whatever the speed. The default margin leaves the band out and keeps the true speed.
TEST(DopplerFactor, ABrightNearEdgeDoesNotHoldTheScoreAtZero) {
  core::PreprocessedScan s = SyntheticPreprocessed(Eigen::Vector2d(10.0, 0.0));
  const int band = static_cast<int>(2.0 / s.resolution_m);
  for (int i = 0; i < s.up.rows(); ++i) {
    for (int b = s.bin_begin; b < s.bin_begin + band; ++b) {
      const float level = 1.0f - 0.5f * static_cast<float>(b - s.bin_begin) / band;
      s.up(i, b) = std::max(s.up(i, b), level);
      s.down(i, b) = std::max(s.down(i, b), level);
    }
  }
  s.up_spans.Clear();  // written outside what Preprocess recorded
  s.down_spans.Clear();
  auto best_vx = [&](const DopplerFactor& f) {
    double best = 0.0, best_score = -1.0;
    for (double vx = -5.0; vx <= 25.0; vx += 0.25) {
      const double score = f.Score(Eigen::Vector2d(vx, 0.0));
      if (score > best_score) {
        best_score = score;
        best = vx;
      }
    }
    return best;
  };
  DopplerFactorConfig none;
  none.edge_margin_m = 0.0;
  EXPECT_NEAR(best_vx(DopplerFactor(s, none)), 0.0, 0.3);  // the failure the margin prevents
  EXPECT_NEAR(best_vx(DopplerFactor(s)), 10.0, 0.3);
  DopplerFactorConfig negative;
  negative.edge_margin_m = -1.0;
  EXPECT_THROW(DopplerFactor(s, negative), std::invalid_argument);
}

// Why a slow start sticks at v = 0 (docs/results.md, "What the urban start from rest still
// lacks"): with linear interpolation a row's score sum w (A + f D)^3 is convex in the fraction f
// of its shift, so as long as no row's shift reaches a whole bin (here below about 0.8 m/s) the
// score along vx is convex on either side of 0 and a sub-bin speed peaks at exactly 0. Catmull-Rom
// has no such convexity and keeps the speed.
TEST(DopplerFactor, LinearInterpolationHoldsASubBinSpeedAtZero) {
  const core::PreprocessedScan s = SyntheticPreprocessed(Eigen::Vector2d(0.25, 0.0));
  auto best_vx = [](const DopplerFactor& f) {
    double best = 0.0, best_score = -1.0;
    for (double vx = -0.6; vx <= 0.6 + 1e-9; vx += 0.01) {
      const double score = f.Score(Eigen::Vector2d(vx, 0.0));
      if (score > best_score) {
        best_score = score;
        best = vx;
      }
    }
    return best;
  };
  EXPECT_NEAR(best_vx(DopplerFactor(s)), 0.0, 1e-6);
  DopplerFactorConfig cubic;
  cubic.interpolation = RangeInterpolation::kCubic;
  EXPECT_NEAR(best_vx(DopplerFactor(s, cubic)), 0.25, 0.05);
  DopplerFactorConfig upsampled;
  upsampled.range_upsampling = 4;
  EXPECT_NEAR(best_vx(DopplerFactor(s, upsampled)), 0.25, 0.05);
}

// With knots between the bins the rows still peak at whole knots, and at rest every row's shift
// is a whole knot: a stationary scan's score peaks at exactly 0, as with plain linear
// interpolation (the gyro-bias estimate's stationary test relies on it), which Catmull-Rom does
// not guarantee.
TEST(DopplerFactor, UpsampledLinearInterpolationKeepsRestAtExactlyZero) {
  const core::PreprocessedScan s = SyntheticPreprocessed(Eigen::Vector2d::Zero(), false, 3);
  DopplerFactorConfig upsampled;
  upsampled.range_upsampling = 4;
  const DopplerFactor f(s, upsampled);
  const double at_rest = f.Score(Eigen::Vector2d::Zero());
  const double k = 2.0 * s.beta_s / s.resolution_m * 4;  // knots of shift per m/s
  for (double dv : {0.02 / k, 0.1 / k, 0.5 / k}) {
    for (const Eigen::Vector2d& d : {Eigen::Vector2d(1, 0), Eigen::Vector2d(-1, 0),
                                     Eigen::Vector2d(0, 1), Eigen::Vector2d(0.6, -0.8)}) {
      EXPECT_LT(f.Score(dv * d), at_rest) << dv * d.transpose();
    }
  }
}

TEST(DopplerFactor, RejectsBadRangeUpsampling) {
  const core::PreprocessedScan s = SyntheticPreprocessed(Eigen::Vector2d::Zero());
  for (int knots : {0, 9}) {
    DopplerFactorConfig c;
    c.range_upsampling = knots;
    EXPECT_THROW(DopplerFactor f(s, c), std::invalid_argument) << knots;
  }
  DopplerFactorConfig cubic;
  cubic.interpolation = RangeInterpolation::kCubic;
  cubic.range_upsampling = 2;
  EXPECT_THROW(DopplerFactor f(s, cubic), std::invalid_argument);
}

TEST(DopplerFactor, RejectsScansWithoutChirps) {
  SyntheticScanSpec spec;
  spec.doppler = false;
  const core::PreprocessedScan s = core::Preprocess(RenderScan(spec, RingOfTargets(10, 8, 50, 1)));
  EXPECT_THROW(DopplerFactor f(s), std::invalid_argument);
  const core::PreprocessedScan d = SyntheticPreprocessed(Eigen::Vector2d::Zero());
  DopplerFactorConfig c;
  c.power = 0;
  EXPECT_THROW(DopplerFactor f(d, c), std::invalid_argument);
}

}  // namespace
}  // namespace threedro::factors
