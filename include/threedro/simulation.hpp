// The simulator: writes a Boreas-RT sequence folder driven by a real trajectory or a route
// (docs/simulator.md; the same as `threedro simulate`).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "threedro/export.hpp"

namespace threedro {

// Every option of `threedro simulate`, each field named as its flag (trajectory_csv is
// --trajectory) and defaulting as the flag does. A std::optional field left empty is a flag not
// given: the value of the preset (sensor_errors, realism) or of the radar model / route. The
// presets are applied first, then every field that is set, as on the command line.
struct SimulationOptions {
  // Motion and world.
  std::string trajectory_csv;  // a real applanix/radar_poses.csv; empty: the route
  std::string route = "loop";  // loop, hills, tour, rural, straight, circle
  // suburbs, industrial, urban, urban_canyon, forest, farm, regional, tunnel, skyway, freeway,
  // empty
  std::string scene = "suburbs";
  double start_s = 0.0;
  double duration_s = 0.0;  // 0: as long as the trajectory / route allows
  std::uint64_t seed = 1;
  bool moving_vehicles = true;  // traffic in the scenes that have it

  // Radar and output.
  std::string radar = "rt";  // "rt" (Navtech RAS6, Boreas-RT, Doppler) or "boreas" (CIR304-H)
  double max_range_m = 100.0;
  double resolution_m = 0.0;             // range bin size [m]; 0: the radar's own
  std::optional<double> range_offset_m;  // empty: the radar's
  std::optional<double> tilt_deg;        // nose-up tilt; empty: 0.34 (routes), 0 (real)
  std::string layout = "boreas";         // scan files: boreas, radiate or mulran
  double imu_dropout = 0.0;              // probability that an IMU sample is missing, [0, 1)
  bool overwrite = false;                // replace an existing output folder
  int threads = 2;                       // the output does not depend on it

  // Sensor errors: the preset "none" (exact files) or "dataset" (Boreas-RT's published
  // magnitudes), then each error that is set.
  std::string sensor_errors = "none";
  std::optional<double> doppler_c_corr;  // the radar's true Doppler factor (model: 0.944)
  std::optional<double> doppler_vy_bias_mps;
  std::optional<double> range_scale_error;  // measured range = (1 + this) * true range
  std::optional<double> radar_time_offset_ms;
  std::optional<double> mount_yaw_error_deg;
  std::optional<double> gyro_bias_dps;  // per axis (model: ~0.1 deg/h)

  // Realism: the preset "none" (off) or "road" (texture, artefacts and correlated noise at the
  // real frame's magnitudes), then each part that is set.
  std::string realism = "none";
  std::optional<double> noise_range_correlation;  // [0, 0.999]; none: 0, road: 0.99
  std::optional<bool> facade_texture;
  std::optional<bool> multipath;
  std::optional<bool> range_sidelobes;
  std::optional<double> down_chirp_gain_db;
  std::optional<double> range_response_bins;  // model: 0.7
  std::optional<double> phase_noise_range_m;  // model: 25
  std::optional<double> near_floor_db;        // none: no near-range floor
  std::optional<double> near_floor_range_m;   // none: 40
};

struct SimulationSummary {
  size_t num_scans = 0;
  size_t num_imu_samples = 0;
};

// Writes the sequence into out_dir (built aside and renamed at the end: a failure never leaves
// a half-written folder). Throws std::invalid_argument for bad options (an unknown name, a value
// out of its range, a non-finite number), std::runtime_error for bad input files.
THREEDRO_API SimulationSummary Simulate(const SimulationOptions& options,
                                        const std::string& out_dir);

}  // namespace threedro
