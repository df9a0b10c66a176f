// Doppler velocity factor: the up- and down-chirp images of one scan see every static target at
// ranges that differ by 2 * beta * |rdot|, rdot = -(cos a vx + sin a vy). In bins,
//   b_down - b_up = shift_i(v) = 2 * beta * (cos a_i vx + sin a_i vy) / resolution
// (derivation: docs/conventions.md). The score correlates the down image with the up image
// shifted back by that amount, per azimuth i and bin b:
//   S(v) = sum_{i,b: down(i,b) != 0} (down(i,b) * up_i(b - shift_i(v)))^power,
// with up_i interpolated along range (0 outside the image) and power = 3 as in DRO.
// Interpolation along range: linear by default, as in the DRO reference; optionally Catmull-Rom
// cubic (C1). Linear interpolation favours whole-bin shifts: on synthetic scans it pulls slow
// speeds towards 0 by 2-7 cm/s (1-2 cm/s at 10-15 m/s), which cubic does not (<= 1 cm/s); but
// at rest, where all shifts are whole (zero), linear returns exactly 0 on the real stationary
// Boreas-RT frame while cubic returns |v| = 0.21 m/s (weak lateral observability), and
// zero-speed detection (gyro bias) relies on the former. See docs/preprocessing.md.
// Between the two: linear interpolation between knots of the up image's Catmull-Rom curve spaced
// 1/N bin apart (range_upsampling N). The rows still peak at whole knots, so a stationary scan
// still reads exactly 0, while the speed held at 0 shrinks from one bin of shift to 1/N.
// The shift is the same for every pixel of a row, so the row's sum and its derivative in the
// fractional shift are computed in doubles and the scalar type T (double or ceres::Jet) only
// enters once per row through the chain rule: an evaluation is O(pixels), whatever T is.
#pragma once

#include <ceres/ceres.h>

#include <cmath>
#include <vector>

#include "core/radar/preprocess.hpp"

namespace threedro::factors {

// The value of a double or of a ceres::Jet (its scalar part), to pick interpolation cells.
inline double ScalarPart(double x) { return x; }
template <typename T, int N>
double ScalarPart(const ceres::Jet<T, N>& x) {
  return ScalarPart(x.a);
}

enum class RangeInterpolation { kCubic, kLinear };

struct DopplerFactorConfig {
  int power = 3;  // exponent of the per-pixel product, 1..4 (DRO: 3)
  RangeInterpolation interpolation = RangeInterpolation::kLinear;
  // Knots per bin of the linear interpolation, 1..8 (1: the up image's samples, as the DRO
  // reference; more: points of its Catmull-Rom curve in between). Linear interpolation only.
  int range_upsampling = 1;
  // Range of the down-image pixels used (also bounded by the preprocessed window).
  double min_range_m = 4.0;
  double max_range_m = 200.0;
  // Down pixels are kept this far inside the preprocessed window, so that up to the chirp offset
  // 2 beta |v| of that size (3 m: 30 m/s) a pixel compares with the up image's content, not
  // with the zeros outside the window. Such zeros score every shift below shift 0: where the
  // edge is bright (the ground of a bridge deck) they hold the estimate at v = 0 at any speed.
  double edge_margin_m = 3.0;
  // Optional lateral Doppler velocity bias of the DRO reference: the shift is computed from
  // (vx, vy + b) when vx > 3 m/s, else from (vx, vy + vx * b / 3). 0 disables it.
  double vy_bias_mps = 0.0;
};

class DopplerFactor {
 public:
  // Throws std::invalid_argument when the scan has no Doppler images or power is out of range.
  // The factor reads scan.up in place (copying its 11 MB per scan would cost more than the
  // set-up's other work): scan.up must outlive the factor and stay unchanged while it is evaluated.
  explicit DopplerFactor(const core::PreprocessedScan& scan,
                         const DopplerFactorConfig& config = {});

  // The score at planar body velocity v = (vx, vy) [m/s] in the radar frame. T: double or Jet.
  // Not thread-safe on one factor (it fills a per-row cache).
  template <typename T>
  T Score(const T* v_mps) const;

  double Score(const Eigen::Vector2d& v_mps) const { return Score(v_mps.data()); }

  int num_pixels() const { return static_cast<int>(bins_.size()); }
  int num_rows() const { return static_cast<int>(rows_.size()); }
  const DopplerFactorConfig& config() const { return config_; }

 private:
  // With linear interpolation a row's sum at integer shift n is a polynomial in the fraction f:
  // sum_b w_b (A_b + f D_b)^power, A_b = up(b + n), D_b = up(b + n + 1) - A_b. Its coefficients
  // are kept for the row's last two n, so the evaluations of a solve, whose shifts mostly stay
  // within the same bin, cost O(1) per row instead of a pass over the row's pixels.
  static constexpr int kNoShift = -2147483647 - 1;
  struct RowPoly {
    int n = kNoShift;
    double c[5] = {0.0, 0.0, 0.0, 0.0, 0.0};  // coefficient of f^k
  };
  struct Row {
    double gx, gy;        // shift in knots (bins * range_upsampling) = gx * vx + gy * vy
    int pixel_begin = 0;  // into bins_ / weights_
    int pixel_end = 0;
    int image_row = 0;
    RowPoly poly[2];    // the cache (linear interpolation); Score fills it
    int poly_next = 0;  // the slot the next new n replaces
  };
  // Sum over the row's pixels of (psi * up(b + n + f))^power and its derivative in f, f in [0, 1].
  void RowSum(Row& row, int n, double f, double* value, double* d_value_d_f) const;
  // The polynomial's coefficients at shift n (linear interpolation).
  void LinearRowPoly(const Row& row, int n, double c[5]) const;

  DopplerFactorConfig config_;
  int num_cols_ = 0;
  // Mutable: Score caches the rows' polynomials (one factor must not be scored from two threads at
  // once; the objective scores it on its calling thread only).
  mutable std::vector<Row> rows_;
  std::vector<int> bins_;        // knot of each used down-image pixel (bin * range_upsampling)
  std::vector<double> weights_;  // psi^power of each pixel
  const float* up_ = nullptr;    // the scan's up image (row-major, num_cols_ per row), a view
  // Catmull-Rom weights of up[q - 1 .. q + 2] at the knot q + r / range_upsampling, per r.
  double knot_weights_[8][4] = {};
};

template <typename T>
T DopplerFactor::Score(const T* v_mps) const {
  using std::floor;
  T vx = v_mps[0];
  T vy = v_mps[1];
  if (config_.vy_bias_mps != 0.0) {
    vy = (vx > T(3.0)) ? vy + T(config_.vy_bias_mps) : vy + vx * T(config_.vy_bias_mps / 3.0);
  }
  T score = T(0.0);
  for (Row& row : rows_) {
    const T shift = row.gx * vx + row.gy * vy;  // knots
    // Sample up at b - shift = b + n + f with integer n and f in [0, 1).
    const double minus_shift = -ScalarPart(shift);
    const double n_d = floor(minus_shift);
    const T f = -shift - T(n_d);
    const double f_scalar = minus_shift - n_d;
    double value = 0.0, slope = 0.0;
    RowSum(row, static_cast<int>(n_d), f_scalar, &value, &slope);
    // value + slope * (f - f_scalar): exact value, exact first derivatives through f.
    score += T(value) + slope * (f - T(f_scalar));
  }
  return score;
}

// cost = -weight * score, for ceres::AutoDiffFirstOrderFunction<DopplerCostFunctor, 2>.
struct DopplerCostFunctor {
  const DopplerFactor* factor;
  double weight = 1.0;
  template <typename T>
  bool operator()(const T* v_mps, T* cost) const {
    cost[0] = -weight * factor->Score(v_mps);
    return true;
  }
};

// A FirstOrderFunction of v (2 parameters) returning -weight * score; `factor` must outlive it.
ceres::FirstOrderFunction* MakeDopplerFirstOrderFunction(const DopplerFactor* factor,
                                                         double weight = 1.0);

}  // namespace threedro::factors
