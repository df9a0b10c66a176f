// Doppler range shift of an FMCW spinning radar (Navtech RAS6 on Boreas-RT).
//
// A target at true range r with range rate rdot (positive when it recedes) appears at
//   r_measured = r + sign * beta * rdot,
// sign = +1 for an up-chirp azimuth (Boreas-RT byte 10 = 255), -1 for a down-chirp azimuth
// (byte 10 = 0). For a STATIC target seen at azimuth a from a sensor moving with planar body
// velocity v = (vx, vy) in the radar frame (x forward, y right, azimuth a pointing along
// (cos a, sin a)), rdot = -(cos a * vx + sin a * vy). Derivation and proof:
// docs/conventions.md, "Doppler sign and preprocessing".
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>

namespace threedro::core {

// Radar constants of the Doppler shift; defaults are the Boreas-RT Navtech RAS6 values.
struct DopplerConstants {
  double f_t_hz = 76.04e9;  // start frequency of the sweep
  double df_hz = 893e6;     // sweep bandwidth
  double f_meas_hz = 1600;  // azimuth (chirp) rate
  double c_corr = 0.944;  // empirical correction factor (the DRO reference uses 0.80 on old Boreas)

  // beta [s]: range shift per unit range rate, c_corr * (f_t + df / 2) / (df * f_meas), ~0.05 s.
  double beta_s() const { return c_corr * (f_t_hz + 0.5 * df_hz) / (df_hz * f_meas_hz); }
};

// Chirp sign of a row: +1 up-chirp, -1 down-chirp.
inline constexpr std::int8_t kUpChirpSign = 1;
inline constexpr std::int8_t kDownChirpSign = -1;

// Range rate of a static target at azimuth (cos_a, sin_a) seen from a sensor moving with planar
// body velocity (vx, vy): the sensor approaching the target shrinks the range.
template <typename T>
T StaticRangeRate_mps(const T& vx_mps, const T& vy_mps, double cos_a, double sin_a) {
  return -(cos_a * vx_mps + sin_a * vy_mps);
}

// r_measured - r_true for a static target: sign * beta * rdot.
template <typename T>
T DopplerRangeShift_m(const T& vx_mps, const T& vy_mps, double cos_a, double sin_a, int sign,
                      double beta_s) {
  return (static_cast<double>(sign) * beta_s) * StaticRangeRate_mps(vx_mps, vy_mps, cos_a, sin_a);
}

// The true range of a static target given its measured range: r_measured - shift.
template <typename T>
T DopplerCorrectedRange_m(const T& range_measured_m, const T& vx_mps, const T& vy_mps, double cos_a,
                          double sin_a, int sign, double beta_s) {
  return range_measured_m - DopplerRangeShift_m(vx_mps, vy_mps, cos_a, sin_a, sign, beta_s);
}

// The shift is linear in v: shift_m = g . v with this g (handy to precompute per azimuth).
inline Eigen::Vector2d DopplerShiftGradient_m_per_mps(double azimuth_rad, int sign, double beta_s) {
  const double k = -static_cast<double>(sign) * beta_s;
  return Eigen::Vector2d(k * std::cos(azimuth_rad), k * std::sin(azimuth_rad));
}

}  // namespace threedro::core
