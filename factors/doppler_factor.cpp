#include "factors/doppler_factor.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "factors/simd_support.hpp"

namespace threedro::factors {

DopplerFactor::DopplerFactor(const core::PreprocessedScan& scan, const DopplerFactorConfig& config)
    : config_(config) {
  if (!scan.has_doppler || scan.up.size() == 0 || scan.down.size() == 0 ||
      scan.up.rows() != scan.down.rows() || scan.up.cols() != scan.down.cols()) {
    throw std::invalid_argument("DopplerFactor: " + scan.source +
                                " has no up/down chirp images (not a Doppler radar scan)");
  }
  if (config.power < 1 || config.power > 4) {
    throw std::invalid_argument("DopplerFactor: power must be in 1..4");
  }
  const int knots = config.range_upsampling;
  if (knots < 1 || knots > 8) {
    throw std::invalid_argument("DopplerFactor: range_upsampling must be in 1..8");
  }
  if (knots > 1 && config.interpolation != RangeInterpolation::kLinear) {
    throw std::invalid_argument("DopplerFactor: range_upsampling applies to linear interpolation");
  }
  for (int r = 0; r < knots; ++r) {
    const double t = static_cast<double>(r) / knots, t2 = t * t, t3 = t2 * t;
    knot_weights_[r][0] = -0.5 * t3 + t2 - 0.5 * t;
    knot_weights_[r][1] = 1.5 * t3 - 2.5 * t2 + 1.0;
    knot_weights_[r][2] = -1.5 * t3 + 2.0 * t2 + 0.5 * t;
    knot_weights_[r][3] = 0.5 * t3 - 0.5 * t2;
  }
  const int rows = static_cast<int>(scan.down.rows());
  num_cols_ = static_cast<int>(scan.down.cols());
  up_ = scan.up.data();

  // Pixels of the down image inside both the preprocessed window and [min_range, max_range].
  const double res = scan.resolution_m;
  if (!(config.edge_margin_m >= 0.0)) {
    throw std::invalid_argument("DopplerFactor: edge_margin_m must be >= 0");
  }
  const int margin = static_cast<int>(std::ceil(config.edge_margin_m / res));
  const int b_lo =
      std::max(scan.bin_begin + margin,
               static_cast<int>(std::ceil((config.min_range_m - scan.range_offset_m) / res)));
  const int b_hi =
      std::min(scan.bin_end - margin,
               static_cast<int>(std::floor((config.max_range_m - scan.range_offset_m) / res)) + 1);
  // b_down - b_up = 2 beta (cos a vx + sin a vy) / res (docs/conventions.md).
  const double k = 2.0 * scan.beta_s / res * knots;
  const int begin = std::max(b_lo, 0), end = std::min(b_hi, num_cols_);
  // A row's pixels are collected into scratch first and appended in one go: pushing them one at
  // a time would be most of the set-up.
  std::vector<int> row_bins(static_cast<size_t>(std::max(0, end - begin)));
  // An eighth of the window's bins (scans keep 5-10 % of them): at most one growth instead of
  // some twenty doublings, each copying the arrays.
  const size_t expected = static_cast<size_t>(rows) * row_bins.size() / 8;
  bins_.reserve(expected);
  weights_.reserve(expected);
  rows_.reserve(static_cast<size_t>(rows));
  for (int i = 0; i < rows; ++i) {
    Row row;
    const double a = scan.azimuths_rad[static_cast<size_t>(i)];
    row.gx = k * std::cos(a);
    row.gy = k * std::sin(a);
    row.image_row = i;
    row.pixel_begin = static_cast<int>(bins_.size());
    const float* d = scan.down.row(i).data();
    int n = 0;
    ForEachMarkedInSpans(
        scan.down_spans, i, d, begin, end, NonZeroMask8, [](float x) { return x != 0.0f; },
        [&](int b) { row_bins[static_cast<size_t>(n++)] = b; });
    const size_t w0 = weights_.size();
    bins_.insert(bins_.end(), row_bins.begin(), row_bins.begin() + n);
    if (knots > 1) {
      for (size_t q = w0; q < bins_.size(); ++q) bins_[q] *= knots;
    }
    weights_.resize(w0 + static_cast<size_t>(n));
    // x^power by multiplication (libm pow would be a fifth of the set-up), ((x x) x) ..., with
    // the power a constant in each loop.
    double* w = weights_.data() + w0;
    const int* jb = row_bins.data();
    switch (config.power) {
      case 1:
        for (int q = 0; q < n; ++q) w[q] = d[jb[q]];
        break;
      case 2:
        for (int q = 0; q < n; ++q) {
          const double x = d[jb[q]];
          w[q] = x * x;
        }
        break;
      case 3:
        for (int q = 0; q < n; ++q) {
          const double x = d[jb[q]];
          w[q] = x * x * x;
        }
        break;
      default:
        for (int q = 0; q < n; ++q) {
          const double x = d[jb[q]];
          w[q] = x * x * x * x;
        }
    }
    row.pixel_end = static_cast<int>(bins_.size());
    if (row.pixel_end > row.pixel_begin) rows_.push_back(row);
  }
}

namespace {

// x^(p - 1) for the small integer powers used.
inline double PowMinusOne(double x, int p) {
  switch (p) {
    case 1:
      return 1.0;
    case 2:
      return x;
    case 3:
      return x * x;
    default:
      return x * x * x;
  }
}

using core::simd::V4d;  // four doubles (GNU vector; element-wise IEEE operations)

// sum_p w_p (A_p + f D_p)^P expanded in f: c[k] = binom(P, k) sum_p w_p A_p^(P - k) D_p^k, with
// A_p = sample(j_p), D_p = sample(j_p + 1) - A_p at j_p = bins[p] + n. Pixel p adds to lane p % 4
// of each sum (four pixels side by side, then the tail one by one) and the lanes are added in a
// fixed order, so the AVX2 and the baseline builds give the same bits.
template <int P, class Sample>
__attribute__((always_inline)) inline void RowPolynomialImpl(const int* bins, const double* weights,
                                                             int count, int n, const Sample& sample,
                                                             double c[5]) {
  V4d s[P + 1] = {};
  int p = 0;
  for (; p + 4 <= count; p += 4) {
    const int* j = bins + p;
    const V4d a = {sample(j[0] + n), sample(j[1] + n), sample(j[2] + n), sample(j[3] + n)};
    const V4d b = {sample(j[0] + n + 1), sample(j[1] + n + 1), sample(j[2] + n + 1),
                   sample(j[3] + n + 1)};
    const V4d d = b - a;
    V4d w;
    std::memcpy(&w, weights + p, sizeof w);
    V4d ap[P + 1], dp[P + 1];
    ap[0] = dp[0] = V4d{1.0, 1.0, 1.0, 1.0};
    for (int k = 1; k <= P; ++k) {
      ap[k] = ap[k - 1] * a;
      dp[k] = dp[k - 1] * d;
    }
    for (int k = 0; k <= P; ++k) s[k] += w * (ap[P - k] * dp[k]);
  }
  for (; p < count; ++p) {
    const double a = sample(bins[p] + n);
    const double d = sample(bins[p] + n + 1) - a;
    double ap[P + 1], dp[P + 1];
    ap[0] = dp[0] = 1.0;
    for (int k = 1; k <= P; ++k) {
      ap[k] = ap[k - 1] * a;
      dp[k] = dp[k - 1] * d;
    }
    for (int k = 0; k <= P; ++k) s[k][p & 3] += weights[p] * (ap[P - k] * dp[k]);
  }
  constexpr double kBinomial[5][5] = {
      {1, 0, 0, 0, 0}, {1, 1, 0, 0, 0}, {1, 2, 1, 0, 0}, {1, 3, 3, 1, 0}, {1, 4, 6, 4, 1}};
  for (int k = 0; k < 5; ++k) {
    c[k] = k <= P ? kBinomial[P][k] * ((s[k][0] + s[k][1]) + (s[k][2] + s[k][3])) : 0.0;
  }
}

template <int P, class Sample>
THREEDRO_TARGET_AVX2 void RowPolynomialAvx2(const int* bins, const double* weights, int count,
                                            int n, const Sample& sample, double c[5]) {
  RowPolynomialImpl<P>(bins, weights, count, n, sample, c);
}
template <int P, class Sample>
void RowPolynomialBaseline(const int* bins, const double* weights, int count, int n,
                           const Sample& sample, double c[5]) {
  RowPolynomialImpl<P>(bins, weights, count, n, sample, c);
}

template <int P, class Sample>
void RowPolynomial(const int* bins, const double* weights, int count, int n, const Sample& sample,
                   double c[5]) {
  if (core::simd::UseAvx2()) {
    RowPolynomialAvx2<P>(bins, weights, count, n, sample, c);
  } else {
    RowPolynomialBaseline<P>(bins, weights, count, n, sample, c);
  }
}

template <class Sample>
void RowPolynomialOfPower(int power, const int* bins, const double* weights, int count, int n,
                          const Sample& sample, double c[5]) {
  switch (power) {
    case 1:
      return RowPolynomial<1>(bins, weights, count, n, sample, c);
    case 2:
      return RowPolynomial<2>(bins, weights, count, n, sample, c);
    case 3:
      return RowPolynomial<3>(bins, weights, count, n, sample, c);
    default:
      return RowPolynomial<4>(bins, weights, count, n, sample, c);
  }
}

}  // namespace

void DopplerFactor::LinearRowPoly(const Row& row, int n, double c[5]) const {
  const float* up = up_ + static_cast<size_t>(row.image_row) * num_cols_;
  const int cols = num_cols_;
  const int count = row.pixel_end - row.pixel_begin;
  const int* b = bins_.data() + row.pixel_begin;
  const double* w = weights_.data() + row.pixel_begin;
  const int knots = config_.range_upsampling;
  if (knots > 1) {
    // The knot j = q * knots + r lies r / knots of the way from up[q] to up[q + 1] on the
    // Catmull-Rom curve through up[q - 1 .. q + 2] (0 outside the image).
    const double(*kw)[4] = knot_weights_;
    auto at = [up, cols](int q) { return (q >= 0 && q < cols) ? static_cast<double>(up[q]) : 0.0; };
    auto knot = [kw, knots, at](int j) {
      const int q = j >= 0 ? j / knots : -((knots - 1 - j) / knots);
      const int r = j - q * knots;
      if (r == 0) return at(q);
      const double* cw = kw[r];
      return cw[0] * at(q - 1) + cw[1] * at(q) + cw[2] * at(q + 1) + cw[3] * at(q + 2);
    };
    RowPolynomialOfPower(config_.power, b, w, count, n, knot, c);
    return;
  }
  if (count > 0 && b[0] + n >= 0 && b[count - 1] + n + 1 < cols) {  // bins ascend in a row
    RowPolynomialOfPower(
        config_.power, b, w, count, n, [up](int j) { return static_cast<double>(up[j]); }, c);
  } else {  // 0 outside the image
    RowPolynomialOfPower(
        config_.power, b, w, count, n,
        [up, cols](int j) { return (j >= 0 && j < cols) ? static_cast<double>(up[j]) : 0.0; }, c);
  }
}

void DopplerFactor::RowSum(Row& row, int n, double f, double* value, double* d_value_d_f) const {
  if (config_.interpolation == RangeInterpolation::kLinear) {
    RowPoly* poly = row.poly[0].n == n ? &row.poly[0] : row.poly[1].n == n ? &row.poly[1] : nullptr;
    if (poly == nullptr) {
      poly = &row.poly[row.poly_next];
      row.poly_next ^= 1;
      poly->n = n;
      LinearRowPoly(row, n, poly->c);
    }
    const double* c = poly->c;
    *value = (((c[4] * f + c[3]) * f + c[2]) * f + c[1]) * f + c[0];
    *d_value_d_f = ((4.0 * c[4] * f + 3.0 * c[3]) * f + 2.0 * c[2]) * f + c[1];
    return;
  }
  const int power = config_.power;
  const float* up = up_ + static_cast<size_t>(row.image_row) * num_cols_;
  const int cols = num_cols_;
  auto at = [&](int j) { return (j >= 0 && j < cols) ? static_cast<double>(up[j]) : 0.0; };
  double s = 0.0, ds = 0.0;
  for (int p = row.pixel_begin; p < row.pixel_end; ++p) {
    const int j = bins_[static_cast<size_t>(p)] + n;
    // Catmull-Rom through up[j-1 .. j+2], f in [0, 1] between up[j] and up[j+1].
    const double p0 = at(j - 1), p1 = at(j), p2 = at(j + 1), p3 = at(j + 2);
    const double c1 = 0.5 * (p2 - p0);
    const double c2 = p0 - 2.5 * p1 + 2.0 * p2 - 0.5 * p3;
    const double c3 = 0.5 * (p3 - p0) + 1.5 * (p1 - p2);
    const double m = p1 + f * (c1 + f * (c2 + f * c3));
    const double dm = c1 + f * (2.0 * c2 + f * 3.0 * c3);
    // weights_ = psi^power: (psi m)^power = w m^power.
    const double w = weights_[static_cast<size_t>(p)];
    const double mp1 = PowMinusOne(m, power);
    s += w * mp1 * m;
    ds += w * power * mp1 * dm;
  }
  *value = s;
  *d_value_d_f = ds;
}

ceres::FirstOrderFunction* MakeDopplerFirstOrderFunction(const DopplerFactor* factor,
                                                         double weight) {
  return new ceres::AutoDiffFirstOrderFunction<DopplerCostFunctor, 2>(
      new DopplerCostFunctor{factor, weight});
}

}  // namespace threedro::factors
