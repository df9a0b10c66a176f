#include "solvers/dro_config.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <string>
#include <vector>

#include "core/error.hpp"

namespace threedro::solvers {

DroMode ParseDroMode(const std::string& name) {
  if (name == "auto" || name.empty()) return DroMode::kAuto;
  if (name == "dro") return DroMode::kDro;
  if (name == "dro-g") return DroMode::kDroG;
  if (name == "dro-d") return DroMode::kDroD;
  if (name == "dro-gd") return DroMode::kDroGD;
  throw core::ConfigError("unknown mode '" + name + "' (known: auto, dro, dro-g, dro-d, dro-gd)");
}

std::string DroModeName(DroMode mode) {
  switch (mode) {
    case DroMode::kAuto:
      return "auto";
    case DroMode::kDro:
      return "dro";
    case DroMode::kDroG:
      return "dro-g";
    case DroMode::kDroD:
      return "dro-d";
    case DroMode::kDroGD:
      return "dro-gd";
  }
  return "auto";
}

namespace {

template <typename T>
void Get(const YAML::Node& parent, const char* section, const char* key, const std::string& file,
         T* out) {
  const YAML::Node s = parent[section];
  if (!s || !s.IsMap()) return;
  const YAML::Node v = s[key];
  if (!v) return;
  try {
    *out = v.as<T>();
  } catch (const YAML::Exception& e) {
    throw core::ConfigError(file + ": " + section + ": " + key + ": bad value (" + e.what() + ")");
  }
}

}  // namespace

DroConfig LoadDroConfig(const std::string& path, DroConfig c) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw core::ConfigError(path + ": cannot read YAML (" + e.what() + ")");
  }
  if (!root.IsMap()) throw core::ConfigError(path + ": expected a YAML map");

  // Mode: our key, else derived from the reference's switches.
  std::string mode;
  Get(root, "estimation", "mode", path, &mode);
  if (!mode.empty()) {
    c.mode = ParseDroMode(mode);
  } else if (root["estimation"]) {
    bool doppler = false, direct = true, gyro = true;
    std::string motion;
    Get(root, "estimation", "doppler_cost", path, &doppler);
    Get(root, "estimation", "direct_cost", path, &direct);
    Get(root, "estimation", "use_gyro", path, &gyro);
    Get(root, "estimation", "motion_model", path, &motion);
    if (motion.find("const_w") != std::string::npos) gyro = false;
    if (root["estimation"]["doppler_cost"] || root["estimation"]["use_gyro"] || !motion.empty()) {
      if (!direct) {
        c.mode = DroMode::kDroD;
      } else if (!gyro) {
        c.mode = DroMode::kDro;
      } else {
        c.mode = doppler ? DroMode::kDroGD : DroMode::kDroG;
      }
    }
  }
  Get(root, "estimation", "max_acceleration", path, &c.max_acceleration_mps2);
  Get(root, "estimation", "gyro_bias_estimation", path, &c.gyro_bias_estimation);
  Get(root, "estimation", "gyro_bias_prior", path, &c.gyro_bias_prior_radps);
  Get(root, "estimation", "vy_bias_prior", path, &c.vy_bias_prior_mps);
  Get(root, "estimation", "ang_vel_bias", path, &c.ang_vel_bias_radps);
  Get(root, "estimation", "optimisation_first_step", path, &c.solver.first_step);
  Get(root, "estimation", "zero_init_below", path, &c.zero_init_below_mps);
  Get(root, "estimation", "doppler_weight", path, &c.doppler_weight);
  Get(root, "imu", "min_time_bias_init", path, &c.min_time_bias_init_s);
  Get(root, "imu", "gyro_bias_max_spread", path, &c.gyro_bias_max_spread_radps);

  Get(root, "gp", "lengthscale_az", path, &c.preprocess.gp.length_scale_rows);
  Get(root, "gp", "lengthscale_range", path, &c.preprocess.gp.length_scale_bins);
  Get(root, "gp", "sz", path, &c.preprocess.gp.noise);
  c.preprocess.gp.half_rows = static_cast<int>(c.preprocess.gp.length_scale_rows);
  c.preprocess.gp.half_bins = static_cast<int>(c.preprocess.gp.length_scale_bins);

  Get(root, "radar", "ft", path, &c.preprocess.doppler.f_t_hz);
  Get(root, "radar", "meas_freq", path, &c.preprocess.doppler.f_meas_hz);
  Get(root, "radar", "del_f", path, &c.preprocess.doppler.df_hz);
  Get(root, "radar", "beta_corr_fact", path, &c.preprocess.doppler.c_corr);
  bool doppler_enabled = true;
  if (root["radar"] && root["radar"]["doppler_enabled"]) {
    Get(root, "radar", "doppler_enabled", path, &doppler_enabled);
    c.preprocess.chirp_mode =
        doppler_enabled ? core::ChirpMode::kDoppler : core::ChirpMode::kSingleChirp;
  }

  Get(root, "doppler", "min_range", path, &c.preprocess.min_range_m);
  Get(root, "doppler", "max_range", path, &c.preprocess.max_range_m);
  c.doppler.min_range_m = c.preprocess.min_range_m;
  c.doppler.max_range_m = c.preprocess.max_range_m;

  Get(root, "direct", "min_range", path, &c.direct.min_range_m);
  Get(root, "direct", "max_range", path, &c.direct.max_range_m);
  Get(root, "direct", "max_local_map_range", path, &c.local_map.max_range_m);
  Get(root, "direct", "local_map_res", path, &c.local_map.resolution_m);
  Get(root, "direct", "local_map_update_alpha", path, &c.local_map.alpha);
  Get(root, "direct", "loss", path, &c.loss);
  Get(root, "direct", "loss_scale", path, &c.loss_params.scale);
  Get(root, "direct", "update_margin", path, &c.map_update_margin_m);

  // The solver section is threedro's own (the reference's files have none), so a key it does not
  // know is a typo, not a reference key to pass over: it is an error instead of being ignored.
  std::vector<std::string> solver_keys;
  const auto solver = [&](const char* key, auto* out) {
    solver_keys.push_back(key);
    Get(root, "solver", key, path, out);
  };
  solver("method", &c.solver.method);
  solver("max_iterations", &c.solver.max_iterations);
  solver("function_tolerance", &c.solver.function_tolerance);
  solver("ascent_function_tolerance", &c.solver.ascent_function_tolerance);
  solver("parameter_tolerance", &c.solver.parameter_tolerance);
  solver("max_line_search_step_iterations", &c.solver.max_line_search_step_iterations);
  solver("eigenvalue_bfgs_scaling", &c.solver.eigenvalue_bfgs_scaling);
  if (const YAML::Node s = root["solver"]; s && s.IsMap()) {
    for (const auto& kv : s) {
      const std::string key = kv.first.as<std::string>();
      if (std::find(solver_keys.begin(), solver_keys.end(), key) != solver_keys.end()) continue;
      std::string known;
      for (const std::string& k : solver_keys) known += (known.empty() ? "" : ", ") + k;
      throw core::ConfigError(path + ": solver: unknown key '" + key + "' (known: " + known + ")");
    }
  }
  if (c.solver.max_line_search_step_iterations < 1) {
    throw core::ConfigError(path + ": solver: max_line_search_step_iterations must be >= 1");
  }
  return c;
}

void SetThreads(int threads, DroConfig* config) {
  if (threads < 1) throw core::ConfigError("threads must be >= 1");
  // The first extra thread is the look-ahead worker (run / bench: decode and prepare the next
  // scan, then join the map update through a core::SharedLoop; RunSequence's prefetch). On 2
  // cores, threads of their own for the map update or the objective as well measured slower
  // (total median 19.9 vs 15.7 ms; docs/performance.md), so they start from 3 threads on.
  // Preprocessing itself stays on one thread.
  config->local_map.threads = threads >= 3 ? threads - 1 : 1;
  config->solver.threads = threads >= 3 ? 2 : 1;
}

}  // namespace threedro::solvers
