// Gaussian-process interpolation of one chirp's azimuths onto every azimuth of the scan.
//
// A Doppler radar alternates up- and down-chirps by azimuth, so each chirp image holds every
// other row. With a squared-exponential kernel of fixed length scales (in rows of the full scan
// and in range bins), fixed noise and a fixed neighbourhood on a regular grid, the GP posterior
// mean at a row is a fixed linear filter of its neighbours: one stencil for rows measured by the
// chirp ("smooth": neighbours at row offsets -2, 0, +2) and one for the rows in between
// ("interp": row offsets -1, +1). Both stencils are computed once, then applied as filters.
#pragma once

#include <vector>

#include "core/radar/row_filter.hpp"
#include "core/types.hpp"

namespace threedro::core {

struct GpConfig {
  double length_scale_rows = 2.0;  // along azimuth, in rows of the full scan
  double length_scale_bins = 4.0;  // along range, in bins
  double noise = 0.6;  // measurement noise std (added as noise^2 to the kernel diagonal)
  // Neighbourhood half-widths: rows [-half_rows, half_rows], bins [-half_bins, half_bins].
  // The DRO reference uses the length scales (truncated): 2 rows x 4 bins.
  int half_rows = 2;
  int half_bins = 4;
};

// Posterior-mean weights of the GP on its regular neighbourhood.
struct GpStencil {
  std::vector<int> row_offsets;  // offsets in rows of the full scan
  int half_bins = 0;
  // weights[r * (2 * half_bins + 1) + (b + half_bins)] for row_offsets[r], bin offset b.
  std::vector<float> weights;

  int width() const { return 2 * half_bins + 1; }
  float weight(int r, int b) const { return weights[r * width() + b + half_bins]; }
};

// One chirp's rows near a block of output rows, mean-subtracted and zero-padded by half_bins on
// both sides: the input of GpChirpInterpolator::InterpolateRow. Reused between calls. The stored
// rows are first, first + 2, ... (count of them); scan row R sits in slot ((R - parity) / 2) %
// capacity, so that AdvanceRows keeps the rows two consecutive blocks share where they are.
struct GpChirpRows {
  int parity = 0;
  int scan_rows = 0;  // rows of the full scan
  int first = 0;      // scan row of the first stored row
  int count = 0;
  int capacity = 0;  // slots of `padded` floats in data
  int bin_begin = 0;
  int bin_end = 0;
  int padded = 0;     // floats per stored row: (bin_end - bin_begin) + 2 * half_bins
  float mean = 0.0f;  // subtracted from every sample
  std::vector<float> data;

  const float* row(int scan_row) const { return data.data() + offset(scan_row); }
  float* row(int scan_row) { return data.data() + offset(scan_row); }
  size_t offset(int scan_row) const {
    return static_cast<size_t>((scan_row - parity) / 2 % capacity) * static_cast<size_t>(padded);
  }
};

class GpChirpInterpolator {
 public:
  explicit GpChirpInterpolator(const GpConfig& config = {});

  const GpStencil& smooth_stencil() const { return smooth_; }  // at rows of the chirp
  const GpStencil& interp_stencil() const { return interp_; }  // at rows between them

  // Interpolates the chirp whose rows are those of the raw scan's power_bytes with row % 2 ==
  // parity onto all rows of `out` (resized to its size), over bins [bin_begin, bin_end). Each
  // input sample is the power PowerOfByte(byte) minus `mean` (the same float bits as subtracting
  // from the float powers). Samples outside the rows of the scan or outside [bin_begin, bin_end)
  // count as zero (after the mean subtraction); bins outside the window are set to 0 in `out`.
  void Interpolate(const MatrixXu8Row& power_bytes, int parity, float mean, int bin_begin,
                   int bin_end, MatrixXfRow* out) const;

  // Row-by-row form of Interpolate (same values, bit for bit), so that a caller can process each
  // row while it is in cache and split the rows over threads. LoadRows keeps the chirp rows that
  // output rows [row_begin, row_end) need (bin_begin < bin_end, clamped to the scan's columns);
  // InterpolateRow then writes row i (in [row_begin, row_end)) over the window to
  // out[0, bin_end - bin_begin).
  void LoadRows(const MatrixXu8Row& power_bytes, int parity, float mean, int bin_begin, int bin_end,
                int row_begin, int row_end, GpChirpRows* rows) const;
  // LoadRows for the next block of rows of the same scan (same power_bytes, parity, mean, bins as
  // the LoadRows or AdvanceRows that last filled `rows`): loads only the chirp rows the previous
  // block did not hold. Falls back to LoadRows when parity, mean, bins or sizes differ.
  void AdvanceRows(const MatrixXu8Row& power_bytes, int parity, float mean, int bin_begin,
                   int bin_end, int row_begin, int row_end, GpChirpRows* rows) const;
  void InterpolateRow(const GpChirpRows& rows, int i, float* out) const;
  // InterpolateRow, also returning ComputeRowMoments of the row written (the same bits), summed
  // as it is produced. The window must hold at least one bin.
  RowMoments InterpolateRowMoments(const GpChirpRows& rows, int i, float* out) const;

 private:
  GpConfig config_;
  GpStencil smooth_;
  GpStencil interp_;
};

// The posterior-mean stencil of a GP with the config's kernel whose training points are the grid
// {row_offsets} x [-half_bins, half_bins], predicting at offset (0, 0). Exposed for tests.
GpStencil ComputeGpStencil(const GpConfig& config, const std::vector<int>& row_offsets);

}  // namespace threedro::core
