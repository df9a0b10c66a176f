// Polar radar PNG (Oxford / Boreas / Boreas-RT layout), one row per azimuth:
//   bytes 0-7  int64 azimuth timestamp [us], little-endian
//   bytes 8-9  uint16 encoder count, azimuth = encoder * 2 pi / encoder_size
//   byte  10   Boreas-RT chirp type (255 up, 0 down) or older valid flag (255 measured)
//   bytes 11.. range bins, power = byte / 255 (kept as the bytes: RadarScan::power_bytes)
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/types.hpp"

namespace threedro::core {

inline constexpr int kRadarMetaColumns = 11;
inline constexpr int kNavtechEncoderSize = 5600;
inline constexpr double kResolutionOldBoreas_m = 0.0596;
inline constexpr double kResolutionBoreasRt_m = 0.04381;
inline constexpr double kResolutionOxford_m = 0.0438;
inline constexpr int kOxfordBins = 3768;
inline constexpr double kBoreasRtRangeOffset_m = -0.31;
// Range resolution changed at 2021-09-21 00:00 UTC.
inline constexpr Time_us kResolutionChangeTime_us = 1632182400LL * 1000000LL;

enum class Byte10Mode { kAuto, kChirp, kValid };

struct RadarPngOptions {
  double resolution_m = 0.0;              // <= 0: decide from the time and bin count
  double range_offset_m = 0.0;            // used only when override_range_offset
  bool override_range_offset = false;     // default: Oxford (3768 bins) 0, else -0.31 m
  Byte10Mode byte10 = Byte10Mode::kAuto;  // auto: alternating 0/255 means chirp
  int encoder_size = kNavtechEncoderSize;
  bool require_increasing = true;  // azimuth times and encoders strictly increasing
};

// Reads and validates one scan. The scan time is taken from the file name (<t_us>.png) when
// it is numeric, else from row 0. Throws DataError naming the file (and row) on bad input.
RadarScan ReadRadarPng(const std::string& path, const RadarPngOptions& options = {});

// Decodes PNG bytes already in memory; `name` is used for the scan time and error messages.
RadarScan DecodeRadarPng(const std::string& name, const std::vector<unsigned char>& png_bytes,
                         const RadarPngOptions& options = {});

// Same, into *out, reusing its buffers when the sizes match (a fresh 2.7 MB image per scan costs
// page faults): a reader of many scans should keep one RadarScan. On a DataError *out is
// left in an unspecified (but valid) state.
void ReadRadarPng(const std::string& path, const RadarPngOptions& options, RadarScan* out);
void DecodeRadarPng(const std::string& name, const std::vector<unsigned char>& png_bytes,
                    const RadarPngOptions& options, RadarScan* out);

// Writes the exact on-disk layout (8-bit grayscale PNG, rows x (11 + bins)), the power bytes as
// they are. Written to a temporary name, then renamed.
void WriteRadarPng(const std::string& path, const RadarScan& scan);

// Resolution by acquisition time and bin count (Oxford: 3768 bins at 0.0438 m).
double DefaultRangeResolution_m(Time_us t_us, int num_bins);

// Range offset by bin count: 0 for Oxford (3768 bins), else the Navtech offset -0.31 m that the
// Boreas and Boreas-RT documentation give for all their radar data (docs/conventions.md).
double DefaultRangeOffset_m(int num_bins);

// Byte 10 meaning from the bytes themselves: kChirp when every row holds 0 or 255, both occur,
// and at least 90 % of consecutive rows differ (two chirp directions alternate by azimuth);
// kValid otherwise (valid flags are nearly all 255).
RadarByte10 DetectByte10(const std::vector<std::uint8_t>& byte10);

// Time from a file name `<digits>.<ext>` (16 digits: microseconds; more than 17: nanoseconds,
// floored to microseconds); nullopt when the stem is not all digits.
std::optional<Time_us> TimeFromFileName(const std::string& path);

}  // namespace threedro::core
