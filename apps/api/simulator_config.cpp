// threedro::api::ToSimulatorConfig: SimulationOptions onto the simulator's config.
#include "apps/api/simulator_config.hpp"

#include <cmath>
#include <string>
#include <type_traits>

#include "core/error.hpp"

namespace threedro::api {
namespace {

using core::ConfigError;

void RequireFinite(double value, const char* name) {
  if (!std::isfinite(value)) {
    throw ConfigError(std::string("simulate: --") + name + " must be a finite number, got " +
                      std::to_string(value));
  }
}

// A set option replaces the field. A set number must be finite: inside the simulator a NaN means
// "not given", which would silently undo what the caller asked for.
template <typename T>
void Override(const std::optional<T>& value, const char* name, T* field) {
  if (!value) return;
  if constexpr (std::is_floating_point_v<T>) RequireFinite(*value, name);
  *field = *value;
}

}  // namespace

core::sim::SimulatorConfig ToSimulatorConfig(const SimulationOptions& o) {
  if (o.threads < 1) throw ConfigError("simulate: --threads must be >= 1");
  if (!(o.start_s >= 0.0) || !(o.duration_s >= 0.0)) {
    throw ConfigError("simulate: --start_s and --duration_s must be >= 0");
  }
  RequireFinite(o.start_s, "start_s");
  RequireFinite(o.duration_s, "duration_s");
  RequireFinite(o.max_range_m, "max_range_m");
  RequireFinite(o.resolution_m, "resolution_m");
  if (!(o.imu_dropout >= 0.0 && o.imu_dropout < 1.0)) {
    throw ConfigError("simulate: --imu_dropout must be in [0, 1), got " +
                      std::to_string(o.imu_dropout));
  }
  core::sim::SimulatorConfig c;
  c.trajectory_csv = o.trajectory_csv;
  c.route = o.route;
  c.scene = o.scene;
  c.start_s = o.start_s;
  c.duration_s = o.duration_s;
  c.seed = o.seed;
  c.moving_vehicles = o.moving_vehicles;
  c.radar = o.radar;
  c.max_range_m = o.max_range_m;
  c.resolution_m = o.resolution_m;
  Override(o.range_offset_m, "range_offset_m", &c.range_offset_m);
  Override(o.tilt_deg, "tilt_deg", &c.tilt_deg);
  c.layout = o.layout;
  c.imu.dropout_probability = o.imu_dropout;
  c.overwrite = o.overwrite;
  c.threads = o.threads;

  c.sensor_errors = core::sim::SensorErrorPreset(o.sensor_errors);
  core::sim::SensorErrors& e = c.sensor_errors;
  Override(o.doppler_c_corr, "doppler_c_corr", &e.doppler_c_corr);
  Override(o.doppler_vy_bias_mps, "doppler_vy_bias_mps", &e.doppler_vy_bias_mps);
  Override(o.range_scale_error, "range_scale_error", &e.range_scale_error);
  Override(o.radar_time_offset_ms, "radar_time_offset_ms", &e.radar_time_offset_ms);
  Override(o.mount_yaw_error_deg, "mount_yaw_error_deg", &e.mount_yaw_error_deg);
  Override(o.gyro_bias_dps, "gyro_bias_dps", &e.gyro_bias_dps);

  core::sim::ApplyRealismPreset(o.realism, &c);
  Override(o.noise_range_correlation, "noise_range_correlation", &c.noise_range_correlation);
  core::sim::Realism& re = c.realism;
  Override(o.facade_texture, "facade_texture", &re.facade_texture);
  Override(o.multipath, "multipath", &re.multipath_ghosts);
  Override(o.range_sidelobes, "range_sidelobes", &re.range_sidelobes);
  Override(o.down_chirp_gain_db, "down_chirp_gain_db", &re.down_chirp_gain_db);
  Override(o.range_response_bins, "range_response_bins", &re.range_response_bins);
  Override(o.phase_noise_range_m, "phase_noise_range_m", &re.phase_noise_range_m);
  Override(o.near_floor_db, "near_floor_db", &re.near_floor_db);
  Override(o.near_floor_range_m, "near_floor_range_m", &re.near_floor_range_m);
  return c;
}

}  // namespace threedro::api
