#include "factors/doppler_factor.hpp"

#include <algorithm>
#include <cmath>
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
  const int rows = static_cast<int>(scan.down.rows());
  num_cols_ = static_cast<int>(scan.down.cols());
  up_ = scan.up.data();

  // Pixels of the down image inside both the preprocessed window and [min_range, max_range].
  const double res = scan.resolution_m;
  const int b_lo =
      std::max(scan.bin_begin,
               static_cast<int>(std::ceil((config.min_range_m - scan.range_offset_m) / res)));
  const int b_hi =
      std::min(scan.bin_end,
               static_cast<int>(std::floor((config.max_range_m - scan.range_offset_m) / res)) + 1);
  // b_down - b_up = 2 beta (cos a vx + sin a vy) / res (docs/conventions.md).
  const double k = 2.0 * scan.beta_s / res;
  const int begin = std::max(b_lo, 0), end = std::min(b_hi, num_cols_);
  // A row's pixels are collected into scratch first and appended in one go: pushing them one at
  // a time was most of the set-up.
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
    ForEachMarked(
        d, begin, end, NonZeroMask8, [](float x) { return x != 0.0f; },
        [&](int b) { row_bins[static_cast<size_t>(n++)] = b; });
    bins_.insert(bins_.end(), row_bins.begin(), row_bins.begin() + n);
    const size_t w0 = weights_.size();
    weights_.resize(w0 + static_cast<size_t>(n));
    for (int q = 0; q < n; ++q) {
      const double x = d[row_bins[static_cast<size_t>(q)]];
      double w = x;  // x^power by multiplication (libm pow was a fifth of the setup)
      for (int p = 1; p < config.power; ++p) w *= x;
      weights_[w0 + static_cast<size_t>(q)] = w;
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

// The linear-interpolation row sum for a fixed power, all samples inside the row: no bound checks
// and no branches in the loop (the common case; the general loop below handles the rest). Pixel p
// of the row adds to lane p % 4 of each sum, the lanes are added in a fixed order at the end: the
// AVX2 build below does the same operations 4 pixels at a time, so both give the same bits.
template <int P>
void LinearRowSumScalar(const float* up, const int* bins, const double* weights, int begin,
                        int count, int n, double f, double s[4], double ds[4]) {
  for (int p = begin; p < count; ++p) {
    const float* q = up + bins[p] + n;
    const double p1 = q[0], p2 = q[1];
    const double dm = p2 - p1;
    const double m = p1 + f * dm;
    const double mp1 = PowMinusOne(m, P);
    s[p & 3] += weights[p] * mp1 * m;
    ds[p & 3] += weights[p] * P * mp1 * dm;
  }
}

#ifdef THREEDRO_HAVE_AVX2_KERNELS

// The two samples of a pixel are adjacent floats: one 64-bit gather lane per pixel.
template <int P>
__attribute__((target("avx2"))) void LinearRowSumAvx2(const float* up, const int* bins,
                                                      const double* weights, int count, int n,
                                                      double f, double s[4], double ds[4]) {
  const __m256d vf = _mm256_set1_pd(f), vp = _mm256_set1_pd(static_cast<double>(P));
  const __m128i vn = _mm_set1_epi32(n);
  __m256d vs = _mm256_setzero_pd(), vds = _mm256_setzero_pd();
  int k = 0;
  for (; k + 4 <= count; k += 4) {
    const __m128i idx =
        _mm_add_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(bins + k)), vn);
    __m256d p1, p2;
    SplitFloatPairs(GatherFloatPairs(up, idx), &p1, &p2);
    const __m256d dm = _mm256_sub_pd(p2, p1);
    const __m256d m = _mm256_add_pd(p1, _mm256_mul_pd(vf, dm));
    __m256d mp1 = _mm256_set1_pd(1.0);
    if constexpr (P == 2) mp1 = m;
    if constexpr (P == 3) mp1 = _mm256_mul_pd(m, m);
    if constexpr (P >= 4) mp1 = _mm256_mul_pd(_mm256_mul_pd(m, m), m);
    const __m256d w = _mm256_loadu_pd(weights + k);
    vs = _mm256_add_pd(vs, _mm256_mul_pd(_mm256_mul_pd(w, mp1), m));
    vds = _mm256_add_pd(vds, _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(w, vp), mp1), dm));
  }
  _mm256_storeu_pd(s, vs);
  _mm256_storeu_pd(ds, vds);
  LinearRowSumScalar<P>(up, bins, weights, k, count, n, f, s, ds);
}
#endif

template <int P>
void LinearRowSum(const float* up, const int* bins, const double* weights, int count, int n,
                  double f, double* value, double* d_value_d_f) {
  double s[4] = {0.0, 0.0, 0.0, 0.0}, ds[4] = {0.0, 0.0, 0.0, 0.0};
#ifdef THREEDRO_HAVE_AVX2_KERNELS
  if (UseAvx2Kernels()) {
    LinearRowSumAvx2<P>(up, bins, weights, count, n, f, s, ds);
  } else {
    LinearRowSumScalar<P>(up, bins, weights, 0, count, n, f, s, ds);
  }
#else
  LinearRowSumScalar<P>(up, bins, weights, 0, count, n, f, s, ds);
#endif
  *value = (s[0] + s[1]) + (s[2] + s[3]);
  *d_value_d_f = (ds[0] + ds[1]) + (ds[2] + ds[3]);
}

}  // namespace

void DopplerFactor::RowSum(const Row& row, int n, double f, double* value,
                           double* d_value_d_f) const {
  const int power = config_.power;
  const float* up = up_ + static_cast<size_t>(row.image_row) * num_cols_;
  const int cols = num_cols_;
  const int count = row.pixel_end - row.pixel_begin;
  if (config_.interpolation == RangeInterpolation::kLinear && count > 0 &&
      bins_[static_cast<size_t>(row.pixel_begin)] + n >= 0 &&
      bins_[static_cast<size_t>(row.pixel_end) - 1] + n + 1 < cols) {  // bins ascend in a row
    const int* b = bins_.data() + row.pixel_begin;
    const double* w = weights_.data() + row.pixel_begin;
    switch (power) {
      case 1:
        return LinearRowSum<1>(up, b, w, count, n, f, value, d_value_d_f);
      case 2:
        return LinearRowSum<2>(up, b, w, count, n, f, value, d_value_d_f);
      case 3:
        return LinearRowSum<3>(up, b, w, count, n, f, value, d_value_d_f);
      default:
        return LinearRowSum<4>(up, b, w, count, n, f, value, d_value_d_f);
    }
  }
  auto at = [&](int j) { return (j >= 0 && j < cols) ? static_cast<double>(up[j]) : 0.0; };
  double s = 0.0, ds = 0.0;
  const bool cubic = config_.interpolation == RangeInterpolation::kCubic;
  for (int p = row.pixel_begin; p < row.pixel_end; ++p) {
    const int j = bins_[static_cast<size_t>(p)] + n;
    double m, dm;
    if (cubic) {  // Catmull-Rom through up[j-1 .. j+2], f in [0, 1] between up[j] and up[j+1]
      const double p0 = at(j - 1), p1 = at(j), p2 = at(j + 1), p3 = at(j + 2);
      const double c1 = 0.5 * (p2 - p0);
      const double c2 = p0 - 2.5 * p1 + 2.0 * p2 - 0.5 * p3;
      const double c3 = 0.5 * (p3 - p0) + 1.5 * (p1 - p2);
      m = p1 + f * (c1 + f * (c2 + f * c3));
      dm = c1 + f * (2.0 * c2 + f * 3.0 * c3);
    } else {
      const double p1 = at(j), p2 = at(j + 1);
      m = p1 + f * (p2 - p1);
      dm = p2 - p1;
    }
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
