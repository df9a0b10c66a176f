// `threedro simulate`: writes one simulated Boreas-RT sequence folder (core/sim/simulator.hpp),
// its scans optionally in the RADIATE or MulRan layout (--layout).
#include <gflags/gflags.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <thread>

#include "apps/api/simulator_config.hpp"
#include "apps/command.hpp"
#include "apps/common_flags.hpp"
#include "core/sim/simulator.hpp"

DEFINE_string(trajectory, "", "simulate: a real Boreas applanix/radar_poses.csv to drive along");
DEFINE_string(
    route, "loop",
    "simulate: built-in route when no --trajectory: loop, hills, tour (380 s), rural, straight, "
    "circle");
DEFINE_string(scene, "suburbs",
              "simulate: suburbs, industrial, urban, urban_canyon, forest, farm, regional, "
              "tunnel, skyway, freeway, empty");
DEFINE_double(start_s, 0.0, "simulate: start this many seconds into the trajectory / route");
DEFINE_double(duration_s, 0.0, "simulate: seconds to simulate (0: all)");
DEFINE_double(
    max_range_m, 100.0,
    "simulate: maximum range of the scans [m] (299.7: the 6848 bins of a real Boreas-RT scan)");
DEFINE_string(radar, "rt",
              "simulate: rt (Navtech RAS6, Boreas-RT) or boreas (CIR304-H, older Boreas)");
DEFINE_double(
    tilt_deg, std::nan(""),
    "simulate: nose-up radar tilt [deg] (default 0.34 for routes, 0 for real trajectories)");
DEFINE_bool(moving_vehicles, true, "simulate: traffic in the presets that have it");
DEFINE_double(gyro_bias_dps, std::nan(""),
              "simulate: gyro bias per axis [deg/s] (default ~0.1 deg/h)");
DEFINE_string(sensor_errors, "none",
              "simulate: sensor-error preset: none, or dataset (published Boreas-RT magnitudes, "
              "docs/simulator.md); the flags below override single errors");
DEFINE_double(doppler_c_corr, std::nan(""),
              "simulate: the radar's true Doppler correction factor (default 0.944, the RAS6's)");
DEFINE_double(doppler_vy_bias_mps, 0.0,
              "simulate: lateral velocity bias of the Doppler shift [m/s] (real RAS6: 0.11)");
DEFINE_double(range_scale_error, 0.0, "simulate: measured range = (1 + this) * true range");
DEFINE_double(radar_time_offset_ms, 0.0,
              "simulate: radar stamps = measurement time + this, against IMU and ground truth");
DEFINE_double(mount_yaw_error_deg, 0.0,
              "simulate: the calibration and radar ground truth are yawed by this from the true "
              "radar mount [deg]");
DEFINE_double(noise_range_correlation, 0.0,
              "simulate: opt-in: correlation of the receiver noise between neighbouring range "
              "bins, [0, 0.999] (0: independent)");
DEFINE_string(realism, "none",
              "simulate: realistic configuration: none, or road (texture, artefacts and "
              "correlated noise at the real frame's magnitudes, docs/simulator.md); the flags "
              "below override single parts");
DEFINE_bool(facade_texture, false,
            "simulate: windows, doors, balconies and signs on building faces");
DEFINE_bool(multipath, false, "simulate: multipath ghosts of strong targets behind building faces");
DEFINE_bool(range_sidelobes, false, "simulate: range-FFT sidelobes around every return");
DEFINE_double(down_chirp_gain_db, 0.0,
              "simulate: level of the down-chirp rows over the up-chirp rows [dB] (real: 0.75)");
DEFINE_double(range_response_bins, std::nan(""),
              "simulate: std-dev of the range impulse response [bins] (default 0.7; real 3.4)");
DEFINE_double(phase_noise_range_m, std::nan(""),
              "simulate: the noise floor rises as 1 + (this / r)^2 towards near range [m] "
              "(default 25)");
DEFINE_double(near_floor_db, std::nan(""),
              "simulate: near-range clutter floor above the far noise at r = 0 [dB] (road: 10)");
DEFINE_double(near_floor_range_m, 40.0,
              "simulate: range at which the near-range clutter floor has halved [m]");
DEFINE_double(imu_dropout, 0.0, "simulate: probability that an IMU sample is missing");
DEFINE_bool(overwrite, false, "simulate: replace an existing --out folder");
DEFINE_string(layout, "boreas",
              "simulate: scan layout: boreas (radar/<t_us>.png with metadata columns), radiate "
              "(Navtech_Polar/ + Navtech_Polar.txt, no metadata) or mulran "
              "(sensor_data/radar/polar/<t_ns>.png, no metadata)");
DEFINE_double(resolution_m, 0.0, "simulate: range bin size [m] (0: the radar's own)");
DEFINE_double(range_offset_m, std::nan(""), "simulate: range offset [m] (default: the radar's)");

namespace {

// Explicitly set on the command line. gflags also counts a flag whose value differs from its
// default as set, and a NaN default never equals itself: a NaN still at its NaN default is not
// given.
bool Given(const char* name) {
  const gflags::CommandLineFlagInfo info = gflags::GetCommandLineFlagInfoOrDie(name);
  return !info.is_default && !(info.current_value == "nan" && info.default_value == "nan");
}

template <typename T>
std::optional<T> IfGiven(const char* name, T value) {
  return Given(name) ? std::optional<T>(value) : std::nullopt;
}

// The flags as the public options; threedro::api::ToSimulatorConfig maps them onto the simulator
// as threedro::Simulate does.
threedro::SimulationOptions OptionsFromFlags() {
  threedro::SimulationOptions o;
  o.trajectory_csv = FLAGS_trajectory;
  o.route = FLAGS_route;
  o.scene = FLAGS_scene;
  o.start_s = FLAGS_start_s;
  o.duration_s = FLAGS_duration_s;
  o.seed = static_cast<std::uint64_t>(FLAGS_seed);
  o.moving_vehicles = FLAGS_moving_vehicles;
  o.radar = FLAGS_radar;
  o.max_range_m = FLAGS_max_range_m;
  o.resolution_m = FLAGS_resolution_m;
  o.range_offset_m = IfGiven("range_offset_m", FLAGS_range_offset_m);
  o.tilt_deg = IfGiven("tilt_deg", FLAGS_tilt_deg);
  o.layout = FLAGS_layout;
  o.imu_dropout = FLAGS_imu_dropout;
  o.overwrite = FLAGS_overwrite;
  // Use both cores unless told otherwise.
  o.threads = Given("threads")
                  ? FLAGS_threads
                  : static_cast<int>(std::max(2u, std::thread::hardware_concurrency()));
  o.sensor_errors = FLAGS_sensor_errors;
  o.doppler_c_corr = IfGiven("doppler_c_corr", FLAGS_doppler_c_corr);
  o.doppler_vy_bias_mps = IfGiven("doppler_vy_bias_mps", FLAGS_doppler_vy_bias_mps);
  o.range_scale_error = IfGiven("range_scale_error", FLAGS_range_scale_error);
  o.radar_time_offset_ms = IfGiven("radar_time_offset_ms", FLAGS_radar_time_offset_ms);
  o.mount_yaw_error_deg = IfGiven("mount_yaw_error_deg", FLAGS_mount_yaw_error_deg);
  o.gyro_bias_dps = IfGiven("gyro_bias_dps", FLAGS_gyro_bias_dps);
  o.realism = FLAGS_realism;
  o.noise_range_correlation = IfGiven("noise_range_correlation", FLAGS_noise_range_correlation);
  o.facade_texture = IfGiven("facade_texture", FLAGS_facade_texture);
  o.multipath = IfGiven("multipath", FLAGS_multipath);
  o.range_sidelobes = IfGiven("range_sidelobes", FLAGS_range_sidelobes);
  o.down_chirp_gain_db = IfGiven("down_chirp_gain_db", FLAGS_down_chirp_gain_db);
  o.range_response_bins = IfGiven("range_response_bins", FLAGS_range_response_bins);
  o.phase_noise_range_m = IfGiven("phase_noise_range_m", FLAGS_phase_noise_range_m);
  o.near_floor_db = IfGiven("near_floor_db", FLAGS_near_floor_db);
  o.near_floor_range_m = IfGiven("near_floor_range_m", FLAGS_near_floor_range_m);
  return o;
}

int RunSimulate() {
  const threedro::core::sim::SimulatorConfig c =
      threedro::api::ToSimulatorConfig(OptionsFromFlags());

  const auto start = std::chrono::steady_clock::now();
  auto bar = [&](size_t done, size_t total) {
    if (!FLAGS_progress) return;
    const double el =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double eta = done > 0 ? el * (total - done) / done : 0.0;
    const int width = 30;
    const int fill = total ? static_cast<int>(width * done / total) : width;
    std::fprintf(stderr, "\rsimulate [%-*.*s] %zu/%zu scans  %.1fs  ETA %.0fs ", width, fill,
                 "##############################", done, total, el, eta);
    if (done == total) std::fprintf(stderr, "\n");
  };
  const auto s = threedro::core::sim::SimulateSequence(c, FLAGS_out, bar);
  std::cout << "wrote " << FLAGS_out << ": " << s.num_scans << " scans, " << s.num_imu_samples
            << " IMU samples, " << s.num_scatterers << " scatterers; " << s.scans_per_second
            << " scans/s\n";
  return 0;
}

}  // namespace

THREEDRO_REGISTER_COMMAND("simulate", "write a simulated Boreas-RT sequence folder",
                          "--out SEQDIR [--trajectory radar_poses.csv | --route NAME] "
                          "[--scene PRESET] [--start_s S] [--duration_s D] [--seed N] "
                          "[--max_range_m M] [--radar rt|boreas] [--tilt_deg A] "
                          "[--layout boreas|radiate|mulran] [--resolution_m R] "
                          "[--range_offset_m O] [--sensor_errors none|dataset] "
                          "[--doppler_c_corr C] [--doppler_vy_bias_mps B] [--range_scale_error E] "
                          "[--radar_time_offset_ms T] [--mount_yaw_error_deg A] "
                          "[--gyro_bias_dps G] [--noise_range_correlation R] "
                          "[--realism none|road] [--facade_texture] [--multipath] "
                          "[--range_sidelobes] [--down_chirp_gain_db G] "
                          "[--range_response_bins S] [--phase_noise_range_m R] "
                          "[--near_floor_db G] [--near_floor_range_m R]",
                          {"out",
                           "trajectory",
                           "route",
                           "scene",
                           "start_s",
                           "duration_s",
                           "seed",
                           "max_range_m",
                           "radar",
                           "tilt_deg",
                           "moving_vehicles",
                           "gyro_bias_dps",
                           "imu_dropout",
                           "overwrite",
                           "threads",
                           "progress",
                           "layout",
                           "resolution_m",
                           "range_offset_m",
                           "sensor_errors",
                           "doppler_c_corr",
                           "doppler_vy_bias_mps",
                           "range_scale_error",
                           "radar_time_offset_ms",
                           "mount_yaw_error_deg",
                           "noise_range_correlation",
                           "realism",
                           "facade_texture",
                           "multipath",
                           "range_sidelobes",
                           "down_chirp_gain_db",
                           "range_response_bins",
                           "phase_noise_range_m",
                           "near_floor_db",
                           "near_floor_range_m"},
                          RunSimulate);
