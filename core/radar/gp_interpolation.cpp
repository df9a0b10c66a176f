#include "core/radar/gp_interpolation.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/error.hpp"
#include "core/radar/row_filter.hpp"

namespace threedro::core {

GpStencil ComputeGpStencil(const GpConfig& config, const std::vector<int>& row_offsets) {
  if (config.length_scale_rows <= 0.0 || config.length_scale_bins <= 0.0 || config.noise < 0.0 ||
      config.half_rows < 1 || config.half_bins < 0 || row_offsets.empty()) {
    throw ConfigError("GP interpolation: length scales must be > 0, noise >= 0, half_rows >= 1");
  }
  GpStencil stencil;
  stencil.row_offsets = row_offsets;
  stencil.half_bins = config.half_bins;
  const int width = stencil.width();
  const int n = static_cast<int>(row_offsets.size()) * width;
  auto kernel = [&](double dr, double db) {
    const double a = dr / config.length_scale_rows;
    const double b = db / config.length_scale_bins;
    return std::exp(-0.5 * (a * a + b * b));
  };
  Eigen::MatrixXd K(n, n);
  Eigen::VectorXd k_star(n);
  for (int p = 0; p < n; ++p) {
    const double rp = row_offsets[p / width];
    const double bp = p % width - config.half_bins;
    k_star(p) = kernel(rp, bp);
    for (int q = 0; q < n; ++q) {
      const double rq = row_offsets[q / width];
      const double bq = q % width - config.half_bins;
      K(p, q) = kernel(rp - rq, bp - bq);
    }
    K(p, p) += config.noise * config.noise;
  }
  // Posterior mean at (0, 0): k_*^T K^-1 y, so the weights are K^-1 k_* (K symmetric).
  const Eigen::VectorXd w = K.ldlt().solve(k_star);
  stencil.weights.resize(static_cast<size_t>(n));
  for (int p = 0; p < n; ++p) stencil.weights[static_cast<size_t>(p)] = static_cast<float>(w(p));
  return stencil;
}

namespace {

std::vector<int> SameParityOffsets(int half_rows) {
  std::vector<int> offsets;
  for (int r = -half_rows; r <= half_rows; ++r) {
    if (r % 2 == 0) offsets.push_back(r);
  }
  return offsets;
}

std::vector<int> OtherParityOffsets(int half_rows) {
  std::vector<int> offsets;
  for (int r = -half_rows; r <= half_rows; ++r) {
    if (r % 2 != 0) offsets.push_back(r);
  }
  return offsets;
}

}  // namespace

GpChirpInterpolator::GpChirpInterpolator(const GpConfig& config)
    : config_(config),
      smooth_(ComputeGpStencil(config, SameParityOffsets(config.half_rows))),
      interp_(ComputeGpStencil(config, OtherParityOffsets(config.half_rows))) {}

namespace {

// Scan rows of this parity that the stencils of output rows [row_begin, row_end) reach: first and
// count.
void NeededRows(int scan_rows, int half_rows, int parity, int row_begin, int row_end, int* first,
                int* count) {
  int f = std::max(row_begin - half_rows, 0);
  if ((f - parity) % 2 != 0) ++f;
  const int last = std::min(row_end + half_rows, scan_rows);  // exclusive
  *first = f;
  *count = last > f ? (last - f + 1) / 2 : 0;
}

// Stores the powers of scan row r (bins [rows.bin_begin, rows.bin_end)) minus the mean,
// zero-padded.
void StoreRow(const MatrixXu8Row& power_bytes, int r, int hb, GpChirpRows* rows) {
  const int width = rows->bin_end - rows->bin_begin;
  float* dst = rows->row(r);
  std::fill(dst, dst + hb, 0.0f);
  if (width > 0) {
    SubtractPowerBytes(power_bytes.row(r).data() + rows->bin_begin, width, rows->mean, dst + hb);
  }
  std::fill(dst + hb + std::max(width, 0), dst + rows->padded, 0.0f);
}

}  // namespace

void GpChirpInterpolator::LoadRows(const MatrixXu8Row& power_bytes, int parity, float mean,
                                   int bin_begin, int bin_end, int row_begin, int row_end,
                                   GpChirpRows* rows) const {
  const int scan_rows = static_cast<int>(power_bytes.rows());
  const int hr = config_.half_rows;
  const int hb = config_.half_bins;
  rows->parity = parity;
  rows->scan_rows = scan_rows;
  rows->mean = mean;
  rows->bin_begin = std::max(bin_begin, 0);
  rows->bin_end = std::min(bin_end, static_cast<int>(power_bytes.cols()));
  const int width = std::max(rows->bin_end - rows->bin_begin, 0);
  rows->padded = width + 2 * hb;
  NeededRows(scan_rows, hr, parity, row_begin, row_end, &rows->first, &rows->count);
  // Room for any block of as many rows, so that AdvanceRows need not grow it.
  rows->capacity = std::max({rows->count, (row_end - row_begin + 2 * hr + 1) / 2, 1});
  rows->data.resize(static_cast<size_t>(rows->capacity) * static_cast<size_t>(rows->padded));
  for (int k = 0; k < rows->count; ++k) StoreRow(power_bytes, rows->first + 2 * k, hb, rows);
}

void GpChirpInterpolator::AdvanceRows(const MatrixXu8Row& power_bytes, int parity, float mean,
                                      int bin_begin, int bin_end, int row_begin, int row_end,
                                      GpChirpRows* rows) const {
  const int scan_rows = static_cast<int>(power_bytes.rows());
  const int hr = config_.half_rows;
  const int hb = config_.half_bins;
  int first = 0, count = 0;
  NeededRows(scan_rows, hr, parity, row_begin, row_end, &first, &count);
  const bool same = rows->parity == parity && rows->scan_rows == scan_rows &&
                    std::memcmp(&rows->mean, &mean, sizeof mean) == 0 &&
                    rows->bin_begin == std::max(bin_begin, 0) &&
                    rows->bin_end == std::min(bin_end, static_cast<int>(power_bytes.cols())) &&
                    count <= rows->capacity;
  if (!same) {
    LoadRows(power_bytes, parity, mean, bin_begin, bin_end, row_begin, row_end, rows);
    return;
  }
  const int old_first = rows->first;
  const int old_end = rows->first + 2 * rows->count;
  rows->first = first;
  rows->count = count;
  for (int k = 0; k < count; ++k) {
    const int r = first + 2 * k;
    if (r < old_first || r >= old_end) StoreRow(power_bytes, r, hb, rows);
  }
}

namespace {

// Calls correlate(src, weights, num_src, taps) with the chirp rows of output row i's stencil and
// their weights, in stencil order; rows outside the scan count as zero (are left out).
template <typename Correlate>
auto WithStencilRows(const GpStencil& st, const GpChirpRows& rows, int i,
                     const Correlate& correlate) {
  const int n = static_cast<int>(st.row_offsets.size());
  constexpr int kStack = 32;
  const float* src_stack[kStack];
  const float* w_stack[kStack];
  std::vector<const float*> src_heap, w_heap;
  const float** src = src_stack;
  const float** w = w_stack;
  if (n > kStack) {
    src_heap.resize(static_cast<size_t>(n));
    w_heap.resize(static_cast<size_t>(n));
    src = src_heap.data();
    w = w_heap.data();
  }
  int used = 0;
  for (int r = 0; r < n; ++r) {
    const int src_row = i + st.row_offsets[static_cast<size_t>(r)];
    if (src_row < 0 || src_row >= rows.scan_rows) continue;
    src[used] = rows.row(src_row);
    w[used] = st.weights.data() + static_cast<size_t>(r) * static_cast<size_t>(st.width());
    ++used;
  }
  return correlate(src, w, used, st.width());
}

}  // namespace

void GpChirpInterpolator::InterpolateRow(const GpChirpRows& rows, int i, float* out) const {
  const GpStencil& st = ((i - rows.parity) % 2 == 0) ? smooth_ : interp_;
  WithStencilRows(st, rows, i, [&](const float* const* src, const float* const* w, int n, int t) {
    return CorrelateRows(src, w, n, t, rows.bin_end - rows.bin_begin, out);
  });
}

RowMoments GpChirpInterpolator::InterpolateRowMoments(const GpChirpRows& rows, int i,
                                                      float* out) const {
  const GpStencil& st = ((i - rows.parity) % 2 == 0) ? smooth_ : interp_;
  return WithStencilRows(
      st, rows, i, [&](const float* const* src, const float* const* w, int n, int t) {
        return CorrelateRowsMoments(src, w, n, t, rows.bin_end - rows.bin_begin, out);
      });
}

void GpChirpInterpolator::Interpolate(const MatrixXu8Row& power_bytes, int parity, float mean,
                                      int bin_begin, int bin_end, MatrixXfRow* out) const {
  const int rows = static_cast<int>(power_bytes.rows());
  const int cols = static_cast<int>(power_bytes.cols());
  bin_begin = std::max(bin_begin, 0);
  bin_end = std::min(bin_end, cols);
  out->resize(rows, cols);  // no reallocation when the size is unchanged
  if (bin_end <= bin_begin || rows == 0) {
    out->setZero();
    return;
  }
  thread_local GpChirpRows chirp;  // reused between scans: first touches are costly
  LoadRows(power_bytes, parity, mean, bin_begin, bin_end, 0, rows, &chirp);
  for (int i = 0; i < rows; ++i) {
    float* row_out = out->row(i).data();
    std::fill(row_out, row_out + bin_begin, 0.0f);
    std::fill(row_out + bin_end, row_out + cols, 0.0f);
    InterpolateRow(chirp, i, row_out + bin_begin);
  }
}

}  // namespace threedro::core
