// Tabulated antenna patterns of the simulated radar (two-way power gains, peak 1).
#pragma once

#include <vector>

#include "core/sim/radar_model.hpp"

namespace threedro::core::sim {

class BeamPattern {
 public:
  explicit BeamPattern(const RadarModelConfig& config);

  // Two-way azimuth gain at offset delta from the beam centre (0 beyond the pattern span).
  double Azimuth2(double delta_rad) const;
  // Main-lobe-only two-way azimuth gain (for occlusion: sidelobes do not shadow).
  double AzimuthMain2(double delta_rad) const;
  // Two-way elevation gain at elevation e (positive above the beam plane).
  double Elevation2(double e_rad) const;
  // Integral of the two-way elevation gain over [e0, e1] [rad]: what a vertical surface spanning
  // those elevations collects.
  double ElevationIntegral2(double e0_rad, double e1_rad) const;
  // Integral of the two-way azimuth gain over all offsets [rad] (ground clutter cell width).
  double azimuth_integral2_rad() const { return az_integral_; }
  double elevation_integral2_rad() const { return ElevationIntegral2(-1.5, 1.5); }
  double span_rad() const { return span_; }

 private:
  double Lookup(const std::vector<float>& table, double x, double x0, double step) const;
  double span_, az_step_, el_step_;
  double az_fwhm_, az_integral_ = 0;
  std::vector<float> az2_, el2_, el_cum_;
};

}  // namespace threedro::core::sim
