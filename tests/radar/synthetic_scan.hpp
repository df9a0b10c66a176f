// A small, physically explicit renderer of Boreas-RT-like polar scans for the Doppler tests. It is
// written independently of the estimator: it only uses the physics stated here.
//   - the sensor moves with constant planar body velocity v (no rotation) during the scan;
//   - row i is measured at time t_i along azimuth a_i, direction (cos a_i, sin a_i);
//   - a static point target q seen from p_i = v (t_i - t_0) has true range r = |q - p_i| and range
//     rate rdot = -(u . v), u = (q - p_i) / r;
//   - an up-chirp row (byte 10 = 255) measures r + beta rdot, a down-chirp row r - beta rdot;
//   - power falls off as a Gaussian beam in azimuth and a Gaussian pulse in range, on top of a
//     speckle-like noise floor; bin = (r_measured - offset) / resolution.
#pragma once

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "core/types.hpp"

namespace threedro::testing {

struct SyntheticTarget {
  double x_m, y_m;  // in the radar frame at the first azimuth's time
  double power;     // peak power in [0, 1]
};

struct SyntheticScanSpec {
  int rows = 400;
  int bins = 2400;
  double resolution_m = 0.04381;
  double range_offset_m = -0.31;
  double beta_s = 0.944 * (76.04e9 + 0.5 * 893e6) / (893e6 * 1600.0);  // Boreas-RT, ~0.0505 s
  double row_period_s = 0.000625;                                      // 1600 Hz
  Eigen::Vector2d v_mps = Eigen::Vector2d::Zero();
  bool first_row_up = false;  // the real Boreas-RT frame starts with a down-chirp (byte 0)
  bool doppler = true;        // false: one chirp direction (up) for every row, byte 10 = 255
  double beam_sigma_rad = 0.012;
  double pulse_sigma_bins = 1.5;
  double noise = 0.08;
  unsigned seed = 1;
};

// Targets spread over all directions (so both velocity components are observable).
inline std::vector<SyntheticTarget> RingOfTargets(int count, double r_min_m, double r_max_m,
                                                  unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ur(r_min_m, r_max_m), ua(0.0, 2.0 * M_PI), up(0.5, 1.0);
  std::vector<SyntheticTarget> out;
  for (int k = 0; k < count; ++k) {
    const double r = ur(rng), a = ua(rng);
    out.push_back({r * std::cos(a), r * std::sin(a), up(rng)});
  }
  return out;
}

inline core::RadarScan RenderScan(const SyntheticScanSpec& s,
                                  const std::vector<SyntheticTarget>& targets) {
  core::RadarScan scan;
  scan.source = "synthetic";
  scan.resolution_m = s.resolution_m;
  scan.range_offset_m = s.range_offset_m;
  scan.byte10_meaning = s.doppler ? core::RadarByte10::kChirp : core::RadarByte10::kValid;
  scan.power_bytes.setZero(s.rows, s.bins);
  std::vector<float> row(static_cast<size_t>(s.bins));  // one row's powers before quantising
  std::mt19937 rng(s.seed);
  std::uniform_real_distribution<float> noise(0.0f, static_cast<float>(s.noise));
  const core::Time_us t0_us = 1733239501859565LL;
  for (int i = 0; i < s.rows; ++i) {
    const double t = i * s.row_period_s;
    const int encoder = 7 + 14 * i;
    const double a = encoder * 2.0 * M_PI / 5600.0;
    scan.azimuth_times_us.push_back(t0_us + static_cast<core::Time_us>(std::llround(t * 1e6)));
    scan.encoders.push_back(static_cast<std::uint16_t>(encoder));
    scan.azimuths_rad.push_back(a);
    const bool up = s.doppler ? ((i % 2 == 0) == s.first_row_up) : true;
    scan.byte10.push_back(up ? 255 : 0);
    for (int b = 0; b < s.bins; ++b) row[b] = noise(rng);
    const Eigen::Vector2d p = s.v_mps * t;
    for (const SyntheticTarget& q : targets) {
      const Eigen::Vector2d d = Eigen::Vector2d(q.x_m, q.y_m) - p;
      const double r = d.norm();
      const Eigen::Vector2d u = d / r;
      double da = std::atan2(u.y(), u.x()) - a;
      da = std::remainder(da, 2.0 * M_PI);
      const double g = std::exp(-0.5 * da * da / (s.beam_sigma_rad * s.beam_sigma_rad));
      if (g < 1e-3) continue;
      const double rdot = -u.dot(s.v_mps);
      const double r_meas = r + (up ? 1.0 : -1.0) * s.beta_s * rdot;
      const double bin = (r_meas - s.range_offset_m) / s.resolution_m;
      const int lo = std::max(0, static_cast<int>(bin - 5 * s.pulse_sigma_bins));
      const int hi = std::min(s.bins - 1, static_cast<int>(bin + 5 * s.pulse_sigma_bins) + 1);
      for (int b = lo; b <= hi; ++b) {
        const double z = (b - bin) / s.pulse_sigma_bins;
        row[b] = std::min(1.0f, row[b] + static_cast<float>(q.power * g * std::exp(-0.5 * z * z)));
      }
    }
    for (int b = 0; b < s.bins; ++b) {
      scan.power_bytes(i, b) = static_cast<std::uint8_t>(std::round(row[b] * 255.0f));
    }
  }
  scan.stamp_us = scan.azimuth_times_us.front();
  return scan;
}

}  // namespace threedro::testing
