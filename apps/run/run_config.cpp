#include "apps/run/run_config.hpp"

#include <cmath>
#include <optional>
#include <type_traits>

#include "core/error.hpp"
#include "factors/losses.hpp"
#include "solvers/enum_table.hpp"
#include "solvers/vertical_velocity_model.hpp"

namespace threedro::apps {
namespace {

namespace ck = core::checks;

// The DRO reference's mode switches; read only, the effective config records the mode instead.
struct ReferenceSwitches {
  std::optional<bool> doppler_cost, direct_cost, use_gyro;
  std::optional<std::string> motion_model;
};

std::string BoolText(bool b) { return b ? "true" : "false"; }

template <int N>
std::function<void(const YAML::Node&)> ReadVector(Eigen::Matrix<double, N, 1>* out) {
  return [out](const YAML::Node& node) {
    const std::vector<double> v = core::config_detail::As<std::vector<double>>(node);
    if (static_cast<int>(v.size()) != N) {
      throw core::ConfigError("expected a list of " + std::to_string(N) + " numbers, got " +
                              std::to_string(v.size()));
    }
    for (int i = 0; i < N; ++i) {
      if (!std::isfinite(v[static_cast<size_t>(i)])) throw core::ConfigError("must be finite");
      (*out)(i) = v[static_cast<size_t>(i)];
    }
  };
}

template <int N>
std::function<std::string()> WriteVector(const Eigen::Matrix<double, N, 1>* v) {
  return [v] { return core::ConfigWriter::ToYaml(std::vector<double>(v->data(), v->data() + N)); };
}

// A key whose value is one of a few names, each standing for a value of the field (`what` in
// the error: the key's last part).
template <typename V, typename E>
void Enum(V& v, const std::string& path, E* field, const solvers::EnumTable<E>& names,
          const std::string& doc = "") {
  const std::string known = solvers::EnumNames(names, " | ");
  const std::string what = path.substr(path.rfind('.') + 1);
  v.Custom(
      path,
      [field, names, what](const YAML::Node& n) {
        *field = solvers::ParseEnum(names, what, n.IsScalar() ? n.Scalar() : std::string());
      },
      [field, names] { return solvers::EnumName(names, *field); },
      doc.empty() ? known : known + "; " + doc);
}

// Every key, in the order the effective configuration lists them. `sw` is null when writing.
template <typename V>
void Schema(V& v, RunConfig* c, ReferenceSwitches* sw) {
  solvers::DroConfig& d = c->dro;
  const auto none = ck::Finite();

  // Top level: the run, the 3DRO stage and the fault policies.
  v.Field("threads", &c->threads, ck::AtLeast(1), "threads of one run; --threads overrides");
  v.Custom(
      "vz_model", [&](const YAML::Node& n) { c->se3.vz.model = n.as<std::string>(); },
      [&] { return core::ConfigWriter::ToYaml(c->se3.vz.model); },
      "none | kappa | kappa_signed | regression | measured");
  v.Field("kappa", &c->se3.vz.kappa, ck::InRange(-0.5, false, 0.5, false),
          "v_z = kappa |v_xy|; kappa = sin(a) cos(a) for a tilt a");
  v.Custom("vz_regression_weights",
           ReadVector<solvers::kVzRegressionSize>(&c->se3.vz.regression_weights),
           WriteVector<solvers::kVzRegressionSize>(&c->se3.vz.regression_weights),
           "|v_xy|, d|v_xy|/dt, roll rate, pitch rate");
  v.Field("gyro_bias_estimate", &c->se3.bias.estimate);
  v.Field("gyro_bias_stationary_speed_mps", &c->se3.bias.stationary_speed_mps, ck::NonNegative());
  v.Field("gyro_bias_max_change_radps", &c->se3.bias.max_change_radps, ck::Positive());
  v.Field("gyro_bias_max_spread_radps", &c->se3.bias.max_spread_radps, ck::Positive());
  v.Field("gyro_bias_min_stop_s", &c->se3.bias.min_stop_s, ck::NonNegative());
  v.Custom("gyro_bias_radps", ReadVector<3>(&c->se3.bias.initial_bias_radps),
           WriteVector<3>(&c->se3.bias.initial_bias_radps), "initial gyro bias, radar frame");
  v.Field("integration_exact_twist", &c->se3.exact_twist_step);
  Enum(v, "corrupt_scan", &c->faults.corrupt_scan, CorruptScanPolicies());
  v.Field("max_consecutive_corrupt_scans", &c->faults.max_consecutive_corrupt_scans,
          ck::AtLeast(0));
  v.Field("imu_long_gap_s", &c->faults.imu_long_gap_s, ck::NonNegative(), "0: one scan period");

  // estimation:
  Enum(v, "estimation.mode", &d.mode, solvers::DroModes());
  if constexpr (std::is_same_v<V, core::ConfigReader>) {
    // The DRO reference's switches, from which the mode follows when `mode` is not given.
    v.Custom("estimation.doppler_cost",
             [&](const YAML::Node& n) { sw->doppler_cost = core::config_detail::As<bool>(n); }, {});
    v.Custom("estimation.direct_cost",
             [&](const YAML::Node& n) { sw->direct_cost = core::config_detail::As<bool>(n); }, {});
    v.Custom("estimation.use_gyro",
             [&](const YAML::Node& n) { sw->use_gyro = core::config_detail::As<bool>(n); }, {});
    v.Custom("estimation.motion_model", [&](const YAML::Node& n) { sw->motion_model = n.Scalar(); },
             {});
  }
  v.Field("estimation.max_acceleration", &d.max_acceleration_mps2, ck::Positive(), "m/s^2");
  v.Field("estimation.gyro_bias_estimation", &d.gyro_bias_estimation);
  v.Field("estimation.gyro_bias_prior", &d.gyro_bias_prior_radps, none, "rad/s");
  v.Field("estimation.vy_bias_prior", &d.vy_bias_prior_mps, none, "m/s");
  v.Field("estimation.ang_vel_bias", &d.ang_vel_bias_radps, none, "rad/s");
  v.Field("estimation.optimisation_first_step", &d.solver.first_step, ck::Positive());
  v.Field("estimation.zero_init_below", &d.zero_init_below_mps, ck::NonNegative(), "m/s");
  v.Field("estimation.doppler_weight", &d.doppler_weight, ck::NonNegative());
  v.Field("estimation.doppler_start_bootstrap", &d.doppler_start_bootstrap);
  v.Field("estimation.degenerate_below", &d.degenerate_below, ck::NonNegative(),
          "scan structure's along / across conditioning flagged degenerate below this (0: off)");

  // gp:
  v.Field("gp.lengthscale_az", &d.preprocess.gp.length_scale_rows, ck::Positive(), "rows");
  v.Field("gp.lengthscale_range", &d.preprocess.gp.length_scale_bins, ck::Positive(), "bins");
  v.Field("gp.sz", &d.preprocess.gp.noise, ck::Positive());

  // radar:
  v.Field("radar.ft", &d.preprocess.doppler.f_t_hz, ck::Positive(), "Hz");
  v.Field("radar.meas_freq", &d.preprocess.doppler.f_meas_hz, ck::Positive(), "Hz");
  v.Field("radar.del_f", &d.preprocess.doppler.df_hz, ck::Positive(), "Hz");
  v.Field("radar.beta_corr_fact", &d.preprocess.doppler.c_corr, ck::NonNegative());
  v.Custom(
      "radar.doppler_enabled",
      [&](const YAML::Node& n) {
        if (n.IsScalar() && n.Scalar() == "auto") {
          d.preprocess.chirp_mode = core::ChirpMode::kAuto;
          return;
        }
        d.preprocess.chirp_mode = core::config_detail::As<bool>(n) ? core::ChirpMode::kDoppler
                                                                   : core::ChirpMode::kSingleChirp;
      },
      [&]() -> std::string {
        switch (d.preprocess.chirp_mode) {
          case core::ChirpMode::kDoppler:
            return "true";
          case core::ChirpMode::kSingleChirp:
            return "false";
          case core::ChirpMode::kAuto:
            break;
        }
        return "auto";
      },
      "auto: alternating chirp bytes mean Doppler");
  v.Custom(
      "radar.chirp_up",
      [&](const YAML::Node& n) {
        d.preprocess.single_chirp_sign =
            core::config_detail::As<bool>(n) ? core::kUpChirpSign : core::kDownChirpSign;
      },
      [&] { return BoolText(d.preprocess.single_chirp_sign == core::kUpChirpSign); },
      "single-chirp radar: the chirp's direction");
  v.Alias("radar.resolution", "radar.range_resolution");
  v.Custom(
      "radar.range_resolution",
      [&](const YAML::Node& n) {
        if (n.IsScalar() && n.Scalar() == "auto") {
          d.sequence.radar.resolution_m = 0.0;
          return;
        }
        const double r = core::config_detail::As<double>(n);
        if (!(r > 0.0 && std::isfinite(r))) throw core::ConfigError("must be > 0");
        d.sequence.radar.resolution_m = r;
      },
      [&]() -> std::string {
        return d.sequence.radar.resolution_m > 0 ? core::FormatDouble(d.sequence.radar.resolution_m)
                                                 : "auto";
      },
      "m per bin; auto: the date and bin-count rules");
  v.Custom(
      "radar.range_offset",
      [&](const YAML::Node& n) {
        if (n.IsScalar() && n.Scalar() == "auto") {
          d.sequence.radar.override_range_offset = false;
          return;
        }
        const double o = core::config_detail::As<double>(n);
        if (!(std::abs(o) <= 100.0))
          throw core::ConfigError("must be a finite offset within +-100 m");
        d.sequence.radar.range_offset_m = o;
        d.sequence.radar.override_range_offset = true;
      },
      [&]() -> std::string {
        return d.sequence.radar.override_range_offset
                   ? core::FormatDouble(d.sequence.radar.range_offset_m)
                   : "auto";
      },
      "m, range = bin * resolution + offset; auto: by bin count");
  v.Field("radar.encoder_bin_size", &d.sequence.radar.encoder_size, ck::IntInRange(1, 65536),
          "encoder counts per turn");
  v.Field("radar.folder", &d.sequence.radar_folder, ck::NonEmpty(),
          "scan folder inside the sequence");
  v.Field("radar.timestamps_file", &d.sequence.timestamps_file, {},
          "RADIATE's Frame/Time file; empty: scan times from the file names");
  v.Field("radar.metadata_columns", &d.sequence.radar.metadata_columns, {},
          "false: every pixel is a range bin (RADIATE, MulRan)");
  // The layout of scans without metadata columns. With them these keys would be ignored, so they
  // are not written then, and CheckPairs rejects them.
  if (!std::is_same_v<V, core::ConfigWriter> || !d.sequence.radar.metadata_columns) {
    core::RadarPngOptions& o = d.sequence.radar;
    Enum(v, "radar.azimuth_axis", &o.azimuths_along_columns, {{"rows", false}, {"columns", true}},
         "an azimuth is an image row or column");
    v.Field("radar.azimuths_clockwise", &o.azimuths_clockwise);
    Enum(v, "radar.chirps", &o.chirps,
         {{"single", core::ChirpPattern::kSingle},
          {"up_down", core::ChirpPattern::kUpDown},
          {"down_up", core::ChirpPattern::kDownUp}},
         "azimuth 0 first");
    v.Custom(
        "radar.scan_period_s",
        [&](const YAML::Node& n) {
          if (n.IsScalar() && n.Scalar() == "auto") {
            d.sequence.scan_period_s = 0.0;
            return;
          }
          const double p = core::config_detail::As<double>(n);
          if (!(p > 0.0 && p <= 10.0)) throw core::ConfigError("must be a sweep time in (0, 10] s");
          d.sequence.scan_period_s = p;
        },
        [&]() -> std::string {
          return d.sequence.scan_period_s > 0 ? core::FormatDouble(d.sequence.scan_period_s)
                                              : "auto";
        },
        "s per turn; auto: the median interval between scan times");
    Enum(v, "radar.scan_stamp", &o.stamp,
         {{"first", core::ScanStamp::kFirst},
          {"middle", core::ScanStamp::kMiddle},
          {"last", core::ScanStamp::kLast}},
         "the azimuth the scan time belongs to");
  }

  // imu:
  v.Field("imu.type", &d.sequence.imu_source,
          ck::OneOf({"auto", "dmu", "dmu_infilled", "applanix", "none"}), "the gyro's file");
  v.Field("imu.min_time_bias_init", &d.min_time_bias_init_s, ck::NonNegative(), "s");
  v.Field("imu.gyro_bias_max_spread", &d.gyro_bias_max_spread_radps, ck::Positive(), "rad/s");

  // doppler:
  v.Field("doppler.min_range", &d.preprocess.min_range_m, ck::NonNegative(), "m");
  v.Field("doppler.max_range", &d.preprocess.max_range_m, ck::Positive(), "m");
  v.Field("doppler.edge_margin", &d.doppler.edge_margin_m, ck::NonNegative(),
          "m; the Doppler factor's pixels stay this far inside the window");
  v.Field("doppler.range_upsampling", &d.doppler.range_upsampling, ck::IntInRange(1, 8),
          "knots per range bin of the Doppler factor's linear interpolation");

  // direct:
  v.Field("direct.min_range", &d.direct.min_range_m, ck::NonNegative(), "m");
  v.Field("direct.max_range", &d.direct.max_range_m, ck::Positive(), "m");
  v.Field("direct.max_local_map_range", &d.local_map.max_range_m, ck::Positive(), "m");
  v.Field("direct.local_map_res", &d.local_map.resolution_m, ck::Positive(), "m");
  v.Field("direct.local_map_update_alpha", &d.local_map.alpha, ck::InRange(0, true, 1, false));
  v.Field("direct.loss", &d.loss, ck::OneOf(factors::LossNames()));
  v.Field("direct.loss_scale", &d.loss_params.scale, ck::Positive());
  v.Field("direct.update_margin", &d.map_update_margin_m, none, "m; < 0: the whole map");

  // solver:
  v.Field("solver.method", &d.solver.method, ck::OneOf({"lbfgs", "gradient_ascent"}));
  v.Field("solver.max_iterations", &d.solver.max_iterations, ck::AtLeast(1));
  v.Field("solver.function_tolerance", &d.solver.function_tolerance, ck::Positive());
  v.Field("solver.ascent_function_tolerance", &d.solver.ascent_function_tolerance, ck::Positive());
  v.Field("solver.parameter_tolerance", &d.solver.parameter_tolerance, ck::Positive());
  v.Field("solver.max_line_search_step_iterations", &d.solver.max_line_search_step_iterations,
          ck::AtLeast(1));
  v.Field("solver.eigenvalue_bfgs_scaling", &d.solver.eigenvalue_bfgs_scaling);

  // Keys of the DRO reference's files that threedro has no use for.
  v.Accept("data.*", "threedro takes the sequence from --sequence / --dataset");
  v.Accept("log.*", "threedro's outputs are set by flags (--display_dir, --progress)");
  v.Accept("estimation.estimate_doppler_vy_bias",
           "threedro applies the fixed estimation: vy_bias_prior");
  v.Accept("estimation.T_axle_radar", "threedro's velocities are in the radar frame");
  v.Accept("estimation.smooth_vy", "threedro does not low-pass the lateral velocity");
  v.Accept("estimation.vy_smoothing_alpha", "threedro does not low-pass the lateral velocity");
}

// Lists the schema's paths.
struct KeyCollector {
  std::vector<std::string> keys;
  template <typename T>
  void Field(const std::string& p, T*, core::ConfigCheck<T> = {}, const std::string& = "") {
    keys.push_back(p);
  }
  void Custom(const std::string& p, const std::function<void(const YAML::Node&)>&,
              const std::function<std::string()>&, const std::string& = "") {
    keys.push_back(p);
  }
  void Alias(const std::string&, const std::string&) {}
  void Accept(const std::string&, const std::string&) {}
};

std::string Shown(const std::string& path) {
  std::string s = path;
  if (const size_t dot = s.rfind('.'); dot != std::string::npos) s.replace(dot, 1, ": ");
  return s;
}

// Checks between keys, naming both and where each came from.
void CheckPairs(const RunConfig& c, const core::ConfigReader& reader) {
  const auto where = [&](const std::string& path) {
    const core::ConfigLeaf* leaf = reader.Given(path);
    return Shown(path) + " (" + (leaf ? leaf->source.Describe() : std::string("default")) + ")";
  };
  const auto below = [&](const std::string& lo, double lo_v, const std::string& hi, double hi_v) {
    if (lo_v < hi_v) return;
    throw core::ConfigError(where(lo) + " = " + core::FormatDouble(lo_v) + " must be below " +
                            where(hi) + " = " + core::FormatDouble(hi_v));
  };
  const solvers::DroConfig& d = c.dro;
  below("doppler.min_range", d.preprocess.min_range_m, "doppler.max_range",
        d.preprocess.max_range_m);
  below("direct.min_range", d.direct.min_range_m, "direct.max_range", d.direct.max_range_m);
  if (d.direct.max_range_m > d.local_map.max_range_m) {
    throw core::ConfigError(where("direct.max_range") + " = " +
                            core::FormatDouble(d.direct.max_range_m) + " lies beyond " +
                            where("direct.max_local_map_range") + " = " +
                            core::FormatDouble(d.local_map.max_range_m) +
                            ": those pixels would have no map to register against");
  }
  if (d.local_map.resolution_m * 4 > d.local_map.max_range_m) {
    throw core::ConfigError(where("direct.local_map_res") + " is too coarse for " +
                            where("direct.max_local_map_range"));
  }
  if (d.sequence.radar.metadata_columns) {
    for (const char* key : {"radar.azimuth_axis", "radar.azimuths_clockwise", "radar.chirps",
                            "radar.scan_period_s", "radar.scan_stamp"}) {
      if (reader.Given(key)) {
        throw core::ConfigError(where(key) +
                                " applies only to scans without metadata columns (radar: "
                                "metadata_columns: false); the metadata columns give the "
                                "azimuths, times and chirps");
      }
    }
  }
  solvers::MakeVerticalVelocityModel(c.se3.vz);  // an unknown model name fails here, not mid-run
}

}  // namespace

LoadedRunConfig LoadRunConfig(const core::ConfigTree& tree) {
  LoadedRunConfig out;
  out.files = tree.files();
  RunConfig& c = out.config;
  ReferenceSwitches sw;
  core::ConfigReader reader(tree);
  Schema(reader, &c, &sw);
  reader.Finish();
  out.notes = reader.notes();

  // The mode from the reference's switches when threedro's own key is absent.
  if (!reader.Given("estimation.mode") &&
      (sw.doppler_cost || sw.direct_cost || sw.use_gyro || sw.motion_model)) {
    bool gyro = sw.use_gyro.value_or(true);
    if (sw.motion_model && sw.motion_model->find("const_w") != std::string::npos) gyro = false;
    if (!sw.direct_cost.value_or(true)) {
      c.dro.mode = solvers::DroMode::kDroD;
    } else if (!gyro) {
      c.dro.mode = solvers::DroMode::kDro;
    } else {
      c.dro.mode =
          sw.doppler_cost.value_or(false) ? solvers::DroMode::kDroGD : solvers::DroMode::kDroG;
    }
  }
  // Derived settings.
  solvers::DroConfig& d = c.dro;
  if (tree.Find("radar.resolution")) d.sequence.radar.resolution_key = "radar: resolution";
  d.preprocess.gp.half_rows = static_cast<int>(d.preprocess.gp.length_scale_rows);
  d.preprocess.gp.half_bins = static_cast<int>(d.preprocess.gp.length_scale_bins);
  d.doppler.min_range_m = d.preprocess.min_range_m;
  d.doppler.max_range_m = d.preprocess.max_range_m;
  CheckPairs(c, reader);

  for (const std::string& path : KnownConfigKeys()) {
    if (const core::ConfigLeaf* leaf = reader.Given(path)) out.sources[path] = leaf->source;
  }
  if (!reader.Given("estimation.mode")) {
    for (const char* s : {"estimation.doppler_cost", "estimation.direct_cost",
                          "estimation.use_gyro", "estimation.motion_model"}) {
      if (const core::ConfigLeaf* leaf = reader.Given(s)) {
        out.sources["estimation.mode"] = leaf->source;
        break;
      }
    }
  }
  return out;
}

LoadedRunConfig LoadRunConfig(const std::vector<std::string>& files) {
  return LoadRunConfig(core::ConfigTree::Load(files));
}

std::string EffectiveConfigYaml(const LoadedRunConfig& loaded, const std::string& header) {
  RunConfig c = loaded.config;
  core::ConfigWriter writer(loaded.sources);
  Schema(writer, &c, nullptr);
  std::string out;
  std::istringstream lines(header);
  for (std::string line; std::getline(lines, line);) out += "# " + line + "\n";
  out += "# merged from: ";
  if (loaded.files.empty()) out += "(no file: the built-in defaults)";
  for (size_t i = 0; i < loaded.files.size(); ++i) out += (i ? ", " : "") + loaded.files[i];
  out += "\n# config hash: " + ConfigHash(loaded.config) + "\n";
  return out + writer.Yaml();
}

std::string ConfigHash(const RunConfig& config) {
  RunConfig c = config;
  core::ConfigWriter writer({});
  Schema(writer, &c, nullptr);
  return core::Fingerprint(writer.Values());
}

std::string ConfigSummary(const LoadedRunConfig& loaded) {
  const RunConfig& c = loaded.config;
  std::string files;
  for (const std::string& f : loaded.files) files += (files.empty() ? "" : ", ") + f;
  return "config " + ConfigHash(c) + ": files " + (files.empty() ? "none (defaults)" : files) +
         "; mode " + solvers::DroModeName(c.dro.mode) + "; vz_model " + c.se3.vz.model +
         ", kappa " + core::FormatDouble(c.se3.vz.kappa);
}

std::vector<std::string> KnownConfigKeys() {
  KeyCollector collector;
  RunConfig c;
  Schema(collector, &c, nullptr);
  return collector.keys;
}

solvers::DroConfig LoadDroConfig(const std::string& path) {
  return LoadRunConfig({path}).config.dro;
}

}  // namespace threedro::apps
