#include "core/radar/preprocess.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.hpp"

namespace threedro::core {

void ThresholdRow(float* row, int begin, int end, double std_factor, bool subtract_mean) {
  const int n = end - begin;
  if (n <= 0) return;
  // Independent partial sums (the serial dependency chain of one accumulator is the bottleneck);
  // sum of squares about a provisional mean keeps the one-pass variance accurate.
  const float* x = row + begin;
  const double shift = x[0];
  double s[4] = {0, 0, 0, 0}, q[4] = {0, 0, 0, 0};
  int c = 0;
  for (; c + 4 <= n; c += 4) {
    for (int k = 0; k < 4; ++k) {
      const double d = x[c + k] - shift;
      s[k] += d;
      q[k] += d * d;
    }
  }
  for (; c < n; ++c) {
    const double d = x[c] - shift;
    s[0] += d;
    q[0] += d * d;
  }
  const double sum = s[0] + s[1] + s[2] + s[3];
  const double sq = q[0] + q[1] + q[2] + q[3];
  const double mean = shift + sum / n;
  const double var = n > 1 ? std::max(0.0, (sq - sum * sum / n) / (n - 1)) : 0.0;
  const float threshold =
      static_cast<float>((subtract_mean ? mean : 0.0) + std_factor * std::sqrt(var));
  for (int k = begin; k < end; ++k) row[k] = std::max(row[k] - threshold, 0.0f);
}

std::vector<float> GaussianKernel(int taps, double sigma) {
  if (taps < 1 || taps % 2 == 0 || sigma <= 0.0) {
    throw ConfigError("Gaussian blur: taps must be odd and >= 1, sigma > 0");
  }
  std::vector<double> k(static_cast<size_t>(taps));
  const int h = taps / 2;
  double sum = 0.0;
  for (int t = 0; t < taps; ++t) {
    const double x = (t - h) / sigma;
    k[static_cast<size_t>(t)] = std::exp(-0.5 * x * x);
    sum += k[static_cast<size_t>(t)];
  }
  std::vector<float> out(k.size());
  for (size_t t = 0; t < k.size(); ++t) out[t] = static_cast<float>(k[t] / sum);
  return out;
}

namespace {

// Reflect-101 index into [0, n): -1 -> 1, n -> n - 2 (n == 1 maps everything to 0).
int Reflect(int i, int n) {
  if (n == 1) return 0;
  const int period = 2 * (n - 1);
  i %= period;
  if (i < 0) i += period;
  return i < n ? i : period - i;
}

}  // namespace

void BlurRow(float* row, int begin, int end, const std::vector<float>& kernel,
             std::vector<float>* scratch) {
  const int n = end - begin;
  const int taps = static_cast<int>(kernel.size());
  const int h = taps / 2;
  if (n <= 0 || taps == 1) return;
  scratch->resize(static_cast<size_t>(n + 2 * h));
  float* s = scratch->data();
  const float* x = row + begin;
  // Only the 2h padding samples need the reflection.
  for (int i = 0; i < h; ++i) {
    s[i] = x[Reflect(i - h, n)];
    s[n + h + i] = x[Reflect(n + i, n)];
  }
  std::copy(x, x + n, s + h);
  float* y = row + begin;
  for (int c = 0; c < n; ++c) y[c] = 0.0f;
  for (int t = 0; t < taps; ++t) {
    const float kt = kernel[static_cast<size_t>(t)];
    const float* st = s + t;
    for (int c = 0; c < n; ++c) y[c] += kt * st[c];
  }
}

void NormalizeRowMax(float* row, int begin, int end) {
  float mx = 0.0f;
  for (int c = begin; c < end; ++c) mx = std::max(mx, row[c]);
  if (!(mx > 0.0f)) {
    for (int c = begin; c < end; ++c) row[c] = 0.0f;
    return;
  }
  const float inv = 1.0f / mx;
  for (int c = begin; c < end; ++c) row[c] *= inv;
}

namespace {

void CheckConfig(const PreprocessConfig& config) {
  if (!(config.std_factor >= 0.0)) throw ConfigError("preprocess: std_factor must be >= 0");
  if (!(config.max_range_m > config.min_range_m)) {
    throw ConfigError("preprocess: max_range_m must be > min_range_m");
  }
  if (config.single_chirp_sign != kUpChirpSign && config.single_chirp_sign != kDownChirpSign) {
    throw ConfigError("preprocess: single_chirp_sign must be +1 or -1");
  }
}

void CheckScan(const RadarScan& scan) {
  const int rows = scan.num_azimuths();
  const int cols = scan.num_bins();
  if (rows < 1 || cols < 1) throw DataError(scan.source, 0, "empty radar scan");
  const auto n = static_cast<size_t>(rows);
  if (scan.azimuths_rad.size() != n || scan.azimuth_times_us.size() != n ||
      scan.byte10.size() != n) {
    throw DataError(scan.source, 0,
                    "radar scan has " + std::to_string(rows) +
                        " power rows but a different number of azimuths, times or chirp bytes");
  }
  if (!(scan.resolution_m > 0.0)) throw DataError(scan.source, 0, "range resolution must be > 0");
  for (int i = 0; i < rows; ++i) {
    if (!std::isfinite(scan.azimuths_rad[static_cast<size_t>(i)])) {
      throw DataError(scan.source, 0, "non-finite azimuth in row " + std::to_string(i));
    }
    const float* p = scan.power.row(i).data();
    for (int c = 0; c < cols; ++c) {
      if (!std::isfinite(p[c])) {
        throw DataError(
            scan.source, 0,
            "non-finite power in row " + std::to_string(i) + ", bin " + std::to_string(c));
      }
    }
  }
}

// Parity (0 or 1) of the up-chirp rows; throws unless byte 10 alternates strictly 255 / 0.
int UpChirpParity(const RadarScan& scan) {
  const int rows = scan.num_azimuths();
  if (rows < 2) throw DataError(scan.source, 0, "a Doppler scan needs at least 2 azimuths");
  const int parity = scan.byte10[0] == 255 ? 0 : 1;
  for (int i = 0; i < rows; ++i) {
    const std::uint8_t expected = (i % 2 == parity) ? 255 : 0;
    if (scan.byte10[static_cast<size_t>(i)] != expected) {
      std::ostringstream msg;
      msg << "chirp byte of row " << i << " is " << int(scan.byte10[static_cast<size_t>(i)])
          << ", expected " << int(expected)
          << " (Doppler preprocessing needs up/down chirps alternating by azimuth)";
      throw DataError(scan.source, 0, msg.str());
    }
  }
  return parity;
}

float WindowMean(const MatrixXfRow& img, int parity, int begin, int end) {
  double sum = 0.0;
  long count = 0;
  for (int i = parity; i < img.rows(); i += 2) {
    const float* p = img.row(i).data();
    for (int c = begin; c < end; ++c) sum += p[c];
    count += end - begin;
  }
  return count > 0 ? static_cast<float>(sum / count) : 0.0f;
}

}  // namespace

PreprocessedScan Preprocess(const RadarScan& scan, const PreprocessConfig& config) {
  PreprocessedScan out;
  Preprocess(scan, config, &out);
  return out;
}

void Preprocess(const RadarScan& scan, const PreprocessConfig& config, PreprocessedScan* out_ptr) {
  CheckConfig(config);
  CheckScan(scan);
  const int rows = scan.num_azimuths();
  const int cols = scan.num_bins();

  PreprocessedScan& out = *out_ptr;
  out.stamp_us = scan.stamp_us;
  out.azimuth_times_us = scan.azimuth_times_us;
  out.azimuths_rad = scan.azimuths_rad;
  out.resolution_m = scan.resolution_m;
  out.range_offset_m = scan.range_offset_m;
  out.beta_s = config.doppler.beta_s();
  out.source = scan.source;

  const bool doppler = config.chirp_mode == ChirpMode::kDoppler ||
                       (config.chirp_mode == ChirpMode::kAuto && scan.has_doppler());
  out.has_doppler = doppler;
  const std::vector<float> blur = GaussianKernel(config.blur_taps, config.blur_sigma_bins);
  std::vector<float> scratch;

  if (!doppler) {
    out.doppler_sign.assign(static_cast<size_t>(rows), config.single_chirp_sign);
    out.bin_begin = 0;
    out.bin_end = cols;
    out.image = scan.power;
    out.up.resize(0, 0);
    out.down.resize(0, 0);
    for (int i = 0; i < rows; ++i) {
      float* r = out.image.row(i).data();
      ThresholdRow(r, 0, cols, config.std_factor, /*subtract_mean=*/true);
      BlurRow(r, 0, cols, blur, &scratch);
      NormalizeRowMax(r, 0, cols);
    }
    return;
  }

  const int up_parity = UpChirpParity(scan);
  out.doppler_sign.resize(static_cast<size_t>(rows));
  for (int i = 0; i < rows; ++i) {
    out.doppler_sign[static_cast<size_t>(i)] = (i % 2 == up_parity) ? kUpChirpSign : kDownChirpSign;
  }
  // Bins whose range lies in [min_range_m, max_range_m].
  const double b0 = std::ceil((config.min_range_m - scan.range_offset_m) / scan.resolution_m);
  const double b1 = std::floor((config.max_range_m - scan.range_offset_m) / scan.resolution_m) + 1;
  out.bin_begin = static_cast<int>(std::clamp(b0, 0.0, static_cast<double>(cols)));
  out.bin_end = static_cast<int>(std::clamp(b1, 0.0, static_cast<double>(cols)));
  const int begin = out.bin_begin;
  const int end = out.bin_end;
  if (end - begin < 2 * config.gp.half_bins + 1) {
    std::ostringstream msg;
    msg << "range window [" << config.min_range_m << ", " << config.max_range_m
        << "] m holds too few of the scan's " << cols << " bins";
    throw DataError(scan.source, 0, msg.str());
  }

  const GpChirpInterpolator gp(config.gp);
  const int hr = config.gp.half_rows;
  const int hb = config.gp.half_bins;
  for (int which = 0; which < 2; ++which) {
    const int parity = which == 0 ? up_parity : 1 - up_parity;
    MatrixXfRow* img = which == 0 ? &out.up : &out.down;
    gp.Interpolate(scan.power, parity, WindowMean(scan.power, parity, begin, end), begin, end, img);
    for (int i = 0; i < rows; ++i) {
      float* r = img->row(i).data();
      if (i < hr || i >= rows - hr) {  // GP rows without neighbours on both sides
        std::fill(r + begin, r + end, 0.0f);
        continue;
      }
      ThresholdRow(r, begin, end, config.std_factor, /*subtract_mean=*/false);
      BlurRow(r, begin, end, blur, &scratch);
      NormalizeRowMax(r, begin, end);
      std::fill(r + begin, r + begin + hb, 0.0f);
      std::fill(r + end - hb, r + end, 0.0f);
    }
  }
  out.image.resize(rows, cols);
  for (int i = 0; i < rows; ++i) {
    out.image.row(i) = (i % 2 == up_parity) ? out.up.row(i) : out.down.row(i);
  }
}

}  // namespace threedro::core
