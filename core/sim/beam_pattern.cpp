#include "core/sim/beam_pattern.hpp"

#include <algorithm>
#include <cmath>

namespace threedro::core::sim {

namespace {
constexpr double kDeg = M_PI / 180.0;
constexpr double kElevationMax = M_PI / 2;

double Gauss(double x, double fwhm) {
  return std::exp(-4.0 * std::log(2.0) * (x / fwhm) * (x / fwhm));
}
double Db(double db) { return std::pow(10.0, db / 10.0); }
}  // namespace

BeamPattern::BeamPattern(const RadarModelConfig& c) {
  span_ = c.azimuth_pattern_span_deg * kDeg;
  az_fwhm_ = c.beam_azimuth_fwhm_deg * kDeg;
  az_step_ = 0.002 * kDeg;
  const int n_az = static_cast<int>(span_ / az_step_) + 2;
  az2_.resize(n_az);
  for (int i = 0; i < n_az; ++i) {
    const double d = i * az_step_;
    // One-way pattern: main lobe plus lobed sidelobes decaying as (fwhm / d)^2.
    const double lobes = std::pow(std::sin(M_PI * d / az_fwhm_), 2);
    const double side =
        d < az_fwhm_ ? 0.0 : Db(c.azimuth_sidelobe_db) * std::pow(az_fwhm_ / d, 2) * lobes;
    const double g = Gauss(d, az_fwhm_) + side;
    az2_[i] = static_cast<float>(g * g);
    az_integral_ += 2.0 * g * g * az_step_;
  }
  const double el_fwhm = c.beam_elevation_fwhm_deg * kDeg;
  el_step_ = 0.005 * kDeg;
  const int n_el = static_cast<int>(2 * kElevationMax / el_step_) + 2;
  el2_.resize(n_el);
  el_cum_.resize(n_el);
  double cum = 0;
  for (int i = 0; i < n_el; ++i) {
    const double e = -kElevationMax + i * el_step_;
    const double a = std::abs(e);
    const double level = Db(e < 0 ? c.elevation_skirt_db : c.elevation_sidelobe_db);
    const double side = level * std::min(1.0, std::pow(el_fwhm / std::max(a, 1e-9), 2));
    const double g = Gauss(e, el_fwhm) + side;
    el2_[i] = static_cast<float>(g * g);
    el_cum_[i] = static_cast<float>(cum);
    cum += g * g * el_step_;
  }
}

double BeamPattern::Lookup(const std::vector<float>& t, double x, double x0, double step) const {
  const double f = (x - x0) / step;
  if (f <= 0) return t.front();
  const auto i = static_cast<size_t>(f);
  if (i + 1 >= t.size()) return t.back();
  const double w = f - static_cast<double>(i);
  return (1 - w) * t[i] + w * t[i + 1];
}

double BeamPattern::Azimuth2(double delta_rad) const {
  const double d = std::abs(delta_rad);
  if (d >= span_) return 0.0;
  return Lookup(az2_, d, 0.0, az_step_);
}

double BeamPattern::AzimuthMain2(double delta_rad) const {
  const double g = Gauss(delta_rad, az_fwhm_);
  return g * g;
}

double BeamPattern::Elevation2(double e_rad) const {
  return Lookup(el2_, e_rad, -kElevationMax, el_step_);
}

double BeamPattern::ElevationIntegral2(double e0_rad, double e1_rad) const {
  if (e1_rad < e0_rad) std::swap(e0_rad, e1_rad);
  return Lookup(el_cum_, e1_rad, -kElevationMax, el_step_) -
         Lookup(el_cum_, e0_rad, -kElevationMax, el_step_);
}

}  // namespace threedro::core::sim
