#include "core/sim/radar_model.hpp"

#include <cmath>

#include "core/io/radar_png.hpp"

namespace threedro::core::sim {

int RadarModelConfig::num_bins() const {
  int n = static_cast<int>(std::ceil((max_range_m - range_offset_m) / resolution_m));
  // 3768 bins would make readers take the scan for Oxford data (0.0438 m).
  if (n == kOxfordBins) ++n;
  return n;
}

RadarModelConfig RadarModelConfig::BoreasOld() {
  RadarModelConfig c;
  c.type = RadarType::kBoreasOld;
  c.resolution_m = kResolutionOldBoreas_m;
  // The Boreas documentation and devkit calibration give -0.31 m for the Navtech radar of
  // every Boreas era, and the readers apply it (docs/conventions.md, "Radar scans").
  c.range_offset_m = kBoreasRtRangeOffset_m;
  c.alternating_chirps = false;
  c.row0_chirp_byte = 255;
  return c;
}

double RadarModelConfig::AzimuthOfRow_rad(int row) const {
  const int enc = (encoder_first + row * encoder_step) % encoder_size;
  return enc * 2.0 * M_PI / encoder_size;
}

std::uint8_t RadarModelConfig::ChirpByteOfRow(int row) const {
  if (!alternating_chirps) return row0_chirp_byte;
  const bool same = row % 2 == 0;
  return same ? row0_chirp_byte : static_cast<std::uint8_t>(255 - row0_chirp_byte);
}

int RadarModelConfig::DopplerSignOfRow(int row) const {
  if (!alternating_chirps) return 1;  // single chirp: treated as an up-chirp
  return ChirpByteOfRow(row) == 255 ? 1 : -1;
}

}  // namespace threedro::core::sim
