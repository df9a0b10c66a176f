#include "core/radar/gp_interpolation.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

namespace threedro::core {
namespace {

TEST(GpStencil, SinglePointIsShrunkByTheNoise) {
  GpConfig c;
  c.half_bins = 0;
  const GpStencil st = ComputeGpStencil(c, {0});
  ASSERT_EQ(st.weights.size(), 1u);
  EXPECT_NEAR(st.weights[0], 1.0 / (1.0 + 0.36), 1e-6);
}

TEST(GpStencil, TwoNeighboursClosedForm) {
  GpConfig c;
  c.half_bins = 0;
  const GpStencil st = ComputeGpStencil(c, {-1, 1});
  // K = [[1 + s2, e], [e, 1 + s2]], e = k(2 rows); k_* = k(1 row) for both.
  const double e = std::exp(-0.5 * (2.0 / 2.0) * (2.0 / 2.0));
  const double ks = std::exp(-0.5 * (1.0 / 2.0) * (1.0 / 2.0));
  const double w = ks / (1.0 + 0.36 + e);
  ASSERT_EQ(st.weights.size(), 2u);
  EXPECT_NEAR(st.weights[0], w, 1e-6);
  EXPECT_NEAR(st.weights[1], w, 1e-6);
}

TEST(GpStencil, DefaultShapesAndSymmetry) {
  const GpChirpInterpolator gp;
  const GpStencil& s = gp.smooth_stencil();
  const GpStencil& i = gp.interp_stencil();
  EXPECT_EQ(s.row_offsets, (std::vector<int>{-2, 0, 2}));
  EXPECT_EQ(i.row_offsets, (std::vector<int>{-1, 1}));
  EXPECT_EQ(s.width(), 9);
  for (int b = -4; b <= 4; ++b) {
    EXPECT_FLOAT_EQ(s.weight(0, b), s.weight(2, b));
    EXPECT_FLOAT_EQ(s.weight(1, b), s.weight(1, -b));
    EXPECT_FLOAT_EQ(i.weight(0, b), i.weight(1, b));
  }
  // The measured row itself dominates.
  EXPECT_GT(s.weight(1, 0), s.weight(0, 0));
}

// The posterior mean of an independent dense GP solve on each pixel's actual neighbourhood
// (zero-padded outside the scan and the window) must equal the filter's output.
TEST(GpChirpInterpolator, MatchesDenseGpPosteriorMean) {
  const int rows = 12, cols = 40, begin = 5, end = 33;
  MatrixXu8Row in(rows, cols);
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> u(0, 255);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) in(r, c) = static_cast<std::uint8_t>(u(rng));
  const float mean = 0.4f;
  const GpConfig cfg;
  const GpChirpInterpolator gp(cfg);
  for (int parity = 0; parity < 2; ++parity) {
    MatrixXfRow out;
    gp.Interpolate(in, parity, mean, begin, end, &out);
    ASSERT_EQ(out.rows(), rows);
    ASSERT_EQ(out.cols(), cols);
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        if (c < begin || c >= end) {
          EXPECT_EQ(out(r, c), 0.0f);
          continue;
        }
        // Training points: rows of this parity within 2 rows, bins within 4.
        std::vector<Eigen::Vector2d> x;
        std::vector<double> y;
        for (int dr = -2; dr <= 2; ++dr) {
          const int rr = r + dr;
          if (((rr % 2) + 2) % 2 != parity) continue;
          for (int db = -4; db <= 4; ++db) {
            const int cc = c + db;
            const bool inside = rr >= 0 && rr < rows && cc >= begin && cc < end;
            x.emplace_back(dr, db);
            y.push_back(inside ? PowerOfByte(in(rr, cc)) - mean : 0.0);
          }
        }
        const int n = static_cast<int>(x.size());
        Eigen::MatrixXd K(n, n);
        Eigen::VectorXd ks(n), yy(n);
        for (int p = 0; p < n; ++p) {
          auto k = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
            const double d0 = (a.x() - b.x()) / 2.0, d1 = (a.y() - b.y()) / 4.0;
            return std::exp(-0.5 * (d0 * d0 + d1 * d1));
          };
          ks(p) = k(x[p], Eigen::Vector2d::Zero());
          yy(p) = y[p];
          for (int q = 0; q < n; ++q) K(p, q) = k(x[p], x[q]) + (p == q ? 0.36 : 0.0);
        }
        const double expected = ks.dot(K.inverse() * yy);
        EXPECT_NEAR(out(r, c), expected, 2e-5)
            << "parity " << parity << " row " << r << " bin " << c;
      }
    }
  }
}

// A field smooth on the scale of the length scales is reproduced, after the row normalisation
// preprocessing applies, at azimuths the chirp did not measure. The rows of the other chirp hold
// the extreme byte 255, which would show if they were read.
TEST(GpChirpInterpolator, ReproducesSmoothFieldAtHeldOutRows) {
  const int rows = 60, cols = 200;
  MatrixXu8Row in(rows, cols);
  auto f = [](int r, int c) {
    return 0.5 + 0.25 * std::sin(2.0 * M_PI * r / 30.0) * std::cos(2.0 * M_PI * c / 80.0);
  };
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      in(r, c) = r % 2 == 0 ? static_cast<std::uint8_t>(std::lround(255.0 * f(r, c))) : 255;
    }
  }
  const GpChirpInterpolator gp;
  MatrixXfRow out;
  gp.Interpolate(in, /*parity=*/0, /*mean=*/0.5f, 0, cols, &out);
  double sum_interp = 0.0;
  for (float w : gp.interp_stencil().weights) sum_interp += w;
  for (int r = 3; r < rows - 3; r += 2) {  // held-out (odd) rows, away from the scan ends
    for (int c = 10; c < cols - 10; ++c) {
      // Posterior mean of the zero-mean field, in units of the stencil's total weight, to 4 % of
      // the field's amplitude 0.25 plus the bytes' rounding (at most 1 / 510).
      EXPECT_NEAR(out(r, c) / sum_interp, f(r, c) - 0.5, 0.01 + 1.0 / 510.0) << r << " " << c;
    }
  }
}

}  // namespace
}  // namespace threedro::core
