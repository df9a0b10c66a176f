#include "factors/doppler_factor.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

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
  up_ = scan.up;
  binomial_.assign(static_cast<size_t>(config.power) + 1, 1.0);
  for (int k = 1; k <= config.power; ++k) {
    binomial_[static_cast<size_t>(k)] =
        binomial_[static_cast<size_t>(k) - 1] * (config.power - k + 1) / k;
  }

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
  for (int i = 0; i < rows; ++i) {
    Row row;
    const double a = scan.azimuths_rad[static_cast<size_t>(i)];
    row.gx = k * std::cos(a);
    row.gy = k * std::sin(a);
    row.image_row = i;
    row.pixel_begin = static_cast<int>(bins_.size());
    const float* d = scan.down.row(i).data();
    for (int b = std::max(b_lo, 0); b < std::min(b_hi, num_cols_); ++b) {
      if (d[b] != 0.0f) {
        bins_.push_back(b);
        weights_.push_back(std::pow(static_cast<double>(d[b]), config.power));
      }
    }
    row.pixel_end = static_cast<int>(bins_.size());
    if (row.pixel_end > row.pixel_begin) rows_.push_back(row);
  }
}

void DopplerFactor::RowPolynomial(const Row& row, int n, double* c) const {
  const int power = config_.power;
  for (int k = 0; k <= power; ++k) c[k] = 0.0;
  const float* up = up_.row(row.image_row).data();
  const int cols = num_cols_;
  for (int p = row.pixel_begin; p < row.pixel_end; ++p) {
    const int j = bins_[static_cast<size_t>(p)] + n;
    const double a = (j >= 0 && j < cols) ? up[j] : 0.0;
    const double a1 = (j + 1 >= 0 && j + 1 < cols) ? up[j + 1] : 0.0;
    const double b = a1 - a;
    const double w = weights_[static_cast<size_t>(p)];
    switch (power) {  // (a + f b)^power expanded in f, without the binomials
      case 1:
        c[0] += w * a;
        c[1] += w * b;
        break;
      case 2:
        c[0] += w * a * a;
        c[1] += w * a * b;
        c[2] += w * b * b;
        break;
      case 3: {
        const double wa = w * a, wb = w * b;
        c[0] += wa * a * a;
        c[1] += wa * a * b;
        c[2] += wa * b * b;
        c[3] += wb * b * b;
        break;
      }
      default: {
        double ak[5] = {1, a, a * a, a * a * a, a * a * a * a};
        double bk = 1.0;
        for (int k = 0; k <= power; ++k) {
          c[k] += w * ak[power - k] * bk;
          bk *= b;
        }
      }
    }
  }
  for (int k = 0; k <= power; ++k) c[k] *= binomial_[static_cast<size_t>(k)];
}

ceres::FirstOrderFunction* MakeDopplerFirstOrderFunction(const DopplerFactor* factor,
                                                         double weight) {
  return new ceres::AutoDiffFirstOrderFunction<DopplerCostFunctor, 2>(
      new DopplerCostFunctor{factor, weight});
}

}  // namespace threedro::factors
