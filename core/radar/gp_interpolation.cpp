#include "core/radar/gp_interpolation.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "core/error.hpp"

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

void GpChirpInterpolator::Interpolate(const MatrixXfRow& in, int parity, float mean, int bin_begin,
                                      int bin_end, MatrixXfRow* out) const {
  const int rows = static_cast<int>(in.rows());
  const int cols = static_cast<int>(in.cols());
  bin_begin = std::max(bin_begin, 0);
  bin_end = std::min(bin_end, cols);
  out->resize(rows, cols);  // no reallocation when the size is unchanged
  if (bin_end <= bin_begin || rows == 0) {
    out->setZero();
    return;
  }
  const int hb = config_.half_bins;
  const int width = bin_end - bin_begin;
  const int padded = width + 2 * hb;

  // Mean-subtracted chirp rows with hb zeros on each side; index = row / 2 (rows of this parity).
  const int chirp_rows = (rows - parity + 1) / 2;
  thread_local std::vector<float> pad;  // reused between scans: first touches are costly
  pad.assign(static_cast<size_t>(chirp_rows) * padded, 0.0f);
  for (int k = 0; k < chirp_rows; ++k) {
    const float* src = in.row(2 * k + parity).data() + bin_begin;
    float* dst = pad.data() + static_cast<size_t>(k) * padded + hb;
    for (int c = 0; c < width; ++c) dst[c] = src[c] - mean;
  }

  for (int i = 0; i < rows; ++i) {
    const GpStencil& st = ((i - parity) % 2 == 0) ? smooth_ : interp_;
    float* row_out = out->row(i).data();
    std::fill(row_out, row_out + bin_begin, 0.0f);
    std::fill(row_out + bin_end, row_out + cols, 0.0f);
    float* acc = row_out + bin_begin;
    std::fill(acc, acc + width, 0.0f);
    for (size_t r = 0; r < st.row_offsets.size(); ++r) {
      const int src_row = i + st.row_offsets[r];
      if (src_row < 0 || src_row >= rows) continue;  // zero outside the scan
      const float* src = pad.data() + static_cast<size_t>((src_row - parity) / 2) * padded;
      const float* w = st.weights.data() + r * st.width();
      for (int t = 0; t < st.width(); ++t) {
        const float wt = w[t];
        const float* s = src + t;  // out[c] += w[t] * in[c + t - hb]
        for (int c = 0; c < width; ++c) acc[c] += wt * s[c];
      }
    }
  }
}

}  // namespace threedro::core
