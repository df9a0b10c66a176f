// The run's strict, layered configuration: every mistake a user can make in a file is an error
// naming the file, line and key; DRO reference files still load; layers merge key by key; the
// recorded effective configuration reads back to the same configuration.
#include "apps/run/run_config.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "test_support.hpp"

namespace threedro::apps {
namespace {

std::string Config(const std::string& name) {
  return std::string(THREEDRO_SOURCE_DIR) + "/data/config/" + name;
}

std::string ErrorOf(const std::vector<std::string>& files) {
  try {
    LoadRunConfig(files);
  } catch (const core::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(RunConfig, UnknownKeysSectionsAndTyposAreErrors) {
  testing::TempDir d;
  const std::string key =
      ErrorOf({testing::WriteTempFile(d, "a.yaml", "direct:\n  max_rang: 50\n")});
  EXPECT_NE(key.find("a.yaml:2: unknown key 'direct: max_rang' (did you mean 'max_range'?)"),
            std::string::npos)
      << key;
  const std::string section =
      ErrorOf({testing::WriteTempFile(d, "b.yaml", "diret:\n  max_range: 50\n")});
  EXPECT_NE(section.find("b.yaml:1: unknown section 'diret' (did you mean 'direct'?)"),
            std::string::npos)
      << section;
  const std::string kappa = ErrorOf({testing::WriteTempFile(d, "c.yaml", "kapa: 0.0\n")});
  EXPECT_NE(kappa.find("c.yaml:1: unknown key 'kapa' (did you mean 'kappa'?)"), std::string::npos)
      << kappa;
}

TEST(RunConfig, ValuesOutOfRangeAndInconsistentPairsAreErrors) {
  testing::TempDir d;
  const auto err = [&](const std::string& yaml) {
    return ErrorOf({testing::WriteTempFile(d, "v.yaml", yaml)});
  };
  EXPECT_NE(err("direct:\n  max_range: -5\n").find("v.yaml:2: direct: max_range: must be > 0"),
            std::string::npos);
  EXPECT_NE(err("direct:\n  local_map_update_alpha: 1.5\n").find("must lie in (0, 1]"),
            std::string::npos);
  EXPECT_NE(err("direct:\n  local_map_update_alpha: 0\n").find("must lie in (0, 1]"),
            std::string::npos);
  const std::string pair = err("direct:\n  min_range: 80\n");
  EXPECT_NE(pair.find("direct: min_range (" + (d.path() / "v.yaml").string() +
                      ":2) = 80 must be below direct: max_range (default) = 70"),
            std::string::npos)
      << pair;
  EXPECT_NE(err("doppler:\n  min_range: 10\n  max_range: 10\n").find("must be below"),
            std::string::npos);
  EXPECT_NE(err("direct:\n  max_range: 200\n").find("max_local_map_range"), std::string::npos);
  EXPECT_NE(err("doppler:\n  range_upsampling: 9\n").find("v.yaml:2: doppler: range_upsampling"),
            std::string::npos);
  EXPECT_NE(err("kappa: 0.7\n").find("kappa: must lie in [-0.5, 0.5]"), std::string::npos);
  EXPECT_NE(err("vz_model: tilted\n").find("tilted"), std::string::npos);
  EXPECT_NE(err("vz_regression_weights: [1, 2]\n").find("list of 4 numbers"), std::string::npos);
  EXPECT_NE(err("threads: 0\n").find("threads: must be >= 1"), std::string::npos);
  EXPECT_NE(err("corrupt_scan: maybe\n").find("unknown corrupt_scan 'maybe' (known: skip, fail)"),
            std::string::npos);
  EXPECT_NE(err("max_consecutive_corrupt_scans: -1\n").find("must be >= 0"), std::string::npos);
  EXPECT_NE(err("estimation:\n  mode: dro-x\n")
                .find("unknown mode 'dro-x' (known: auto, dro, dro-g, dro-d, dro-gd)"),
            std::string::npos);
  EXPECT_NE(err("direct:\n  loss: l2\n").find("unknown value 'l2'"), std::string::npos);
  EXPECT_NE(err("solver:\n  max_line_search_step_iterations: 0\n").find("must be >= 1"),
            std::string::npos);
  EXPECT_NE(err("radar:\n  range_resolution: 0\n").find("must be > 0"), std::string::npos);
  EXPECT_NE(err("imu:\n  type: xsens\n").find("unknown value 'xsens'"), std::string::npos);
}

// A file in the layout of the DRO reference's config_dro_gd.yaml, with every key it has.
const char* kReferenceGd = R"(data:
  multi_sequence: false
  data_path: '/data/boreas/boreas-2024-12-03-12-54'
estimation:
  doppler_cost: true
  direct_cost: true
  use_gyro: true
  gyro_bias_estimation: false
  max_acceleration: 10.0
  vy_bias_prior: 0.11
  estimate_doppler_vy_bias: true
  T_axle_radar: [[1, 0, 0, 0.51], [0, -1, 0, 0], [0, 0, -1, 1.945], [0, 0, 0, 1]]
gp:
  lengthscale_az: 1.0
  lengthscale_range: 1.0
  sz: 0.6
radar:
  ft: 76.04E9
  meas_freq: 1600.0
  del_f: 893.0E6
  beta_corr_fact: 0.944
  range_offset: -0.31
  doppler_enabled: true
imu:
  min_time_bias_init: 3.0
  type: 'dmu'
doppler:
  min_range: 4.0
  max_range: 200.0
direct:
  min_range: 4.0
  max_range: 70.0
  max_local_map_range: 150.0
  local_map_res: 0.1
  local_map_update_alpha: 0.1
log:
  verbose: true
  display: false
  save_images: false
)";

TEST(RunConfig, ReferenceFilesLoadWithNotesAndTheirRangeOffsetIsUsed) {
  testing::TempDir d;
  const LoadedRunConfig c =
      LoadRunConfig({testing::WriteTempFile(d, "config_dro_gd.yaml", kReferenceGd)});
  EXPECT_EQ(c.config.dro.mode, solvers::DroMode::kDroGD);
  EXPECT_FALSE(c.config.dro.gyro_bias_estimation);
  EXPECT_DOUBLE_EQ(c.config.dro.vy_bias_prior_mps, 0.11);
  EXPECT_TRUE(c.config.dro.sequence.radar.override_range_offset);
  EXPECT_DOUBLE_EQ(c.config.dro.sequence.radar.range_offset_m, -0.31);
  EXPECT_EQ(c.config.dro.sequence.imu_source, "dmu");
  EXPECT_EQ(c.config.dro.preprocess.chirp_mode, core::ChirpMode::kDoppler);
  EXPECT_EQ(c.config.dro.preprocess.gp.half_rows, 1);
  std::string notes;
  for (const auto& n : c.notes) notes += n + "\n";
  for (const char* key : {"data.data_path", "data.multi_sequence", "estimation.T_axle_radar",
                          "estimation.estimate_doppler_vy_bias", "log.verbose", "log.display"}) {
    EXPECT_NE(notes.find(key), std::string::npos) << key << " not noted in\n" << notes;
  }
  EXPECT_EQ(c.notes.size(), 7u) << notes;
  EXPECT_EQ(c.sources.at("estimation.mode")
                .Describe()
                .substr(c.sources.at("estimation.mode").Describe().rfind('/') + 1),
            "config_dro_gd.yaml:5")
      << "the mode came from the reference's first switch";
}

TEST(RunConfig, ModeFromReferenceSwitches) {
  testing::TempDir d;
  const auto mode = [&](const std::string& yaml) {
    return LoadRunConfig({testing::WriteTempFile(d, "m.yaml", yaml)}).config.dro.mode;
  };
  EXPECT_EQ(mode("estimation:\n  motion_model: const_vel_const_w\n"), solvers::DroMode::kDro);
  EXPECT_EQ(mode("estimation:\n  doppler_cost: true\n  direct_cost: false\n"),
            solvers::DroMode::kDroD);
  EXPECT_EQ(mode("estimation:\n  doppler_cost: false\n  use_gyro: true\n"),
            solvers::DroMode::kDroG);
  EXPECT_EQ(mode("estimation:\n  use_gyro: false\n"), solvers::DroMode::kDro);
  EXPECT_EQ(mode("estimation:\n  mode: dro-d\n  doppler_cost: true\n"), solvers::DroMode::kDroD)
      << "threedro's own key wins";
  EXPECT_EQ(mode("gp:\n  sz: 0.5\n"), solvers::DroMode::kAuto);
}

TEST(RunConfig, LayersMergeKeyByKey) {
  testing::TempDir d;
  const std::string kappa =
      testing::WriteTempFile(d, "kappa.yaml", "vz_model: kappa\nkappa: 0.0061\n");
  const LoadedRunConfig c = LoadRunConfig({Config("boreas_rt.yaml"), kappa});
  EXPECT_DOUBLE_EQ(c.config.se3.vz.kappa, 0.0061);
  EXPECT_DOUBLE_EQ(c.config.dro.vy_bias_prior_mps, 0.11) << "the first file's keys survive";
  EXPECT_EQ(c.config.dro.mode, solvers::DroMode::kDroGD);
  const std::string later =
      testing::WriteTempFile(d, "later.yaml", "estimation:\n  vy_bias_prior: 0.0\n");
  const LoadedRunConfig e = LoadRunConfig({Config("boreas_rt.yaml"), kappa, later});
  EXPECT_DOUBLE_EQ(e.config.dro.vy_bias_prior_mps, 0.0);
  EXPECT_DOUBLE_EQ(e.config.dro.max_acceleration_mps2, 10.0);
  EXPECT_EQ(e.sources.at("estimation.vy_bias_prior").Describe(), later + ":2");
  EXPECT_EQ(e.sources.at("kappa").Describe(), kappa + ":2");
  EXPECT_EQ(e.sources.count("direct.loss"), 0u) << "a default has no source";
  EXPECT_EQ(e.config.dro.doppler.range_upsampling, 1);
  const std::string knots =
      testing::WriteTempFile(d, "knots.yaml", "doppler:\n  range_upsampling: 4\n");
  EXPECT_EQ(LoadRunConfig({Config("boreas_rt.yaml"), knots}).config.dro.doppler.range_upsampling,
            4);
}

TEST(RunConfig, FlagsAreTheLastLayerAndAreChecked) {
  core::ConfigTree t = core::ConfigTree::Load({Config("boreas_rt.yaml")});
  t.Set("estimation.mode", "dro-g", "--mode");
  t.Set("threads", "2", "--threads");
  const LoadedRunConfig c = LoadRunConfig(t);
  EXPECT_EQ(c.config.dro.mode, solvers::DroMode::kDroG);
  EXPECT_EQ(c.config.threads, 2);
  EXPECT_EQ(c.sources.at("estimation.mode").Describe(), "--mode");
  core::ConfigTree bad = core::ConfigTree::Load({});
  bad.Set("direct.loss", "cubic", "--dro_loss");
  try {
    LoadRunConfig(bad);
    FAIL() << "an unknown loss must fail";
  } catch (const core::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("--dro_loss: direct: loss: unknown value 'cubic'"),
              std::string::npos)
        << e.what();
  }
}

TEST(RunConfig, EffectiveConfigReadsBackToTheSameConfig) {
  testing::TempDir d;
  for (const auto& files : std::vector<std::vector<std::string>>{
           {},
           {Config("boreas_rt.yaml")},
           {Config("oxford.yaml")},
           {Config("dro_default.yaml")},
           {Config("radiate.yaml")},
           {Config("mulran.yaml")},
           {Config("boreas.yaml")},
           {testing::WriteTempFile(d, "ref.yaml", kReferenceGd),
            testing::WriteTempFile(d, "k.yaml", "kappa: -0.002\n")}}) {
    const LoadedRunConfig c = LoadRunConfig(files);
    const std::string yaml = EffectiveConfigYaml(c, "test header\nsecond line");
    EXPECT_EQ(yaml.rfind("# test header\n# second line\n# merged from: ", 0), 0u) << yaml;
    EXPECT_NE(yaml.find("# config hash: " + ConfigHash(c.config)), std::string::npos);
    const LoadedRunConfig back = LoadRunConfig({testing::WriteTempFile(d, "effective.yaml", yaml)});
    EXPECT_EQ(ConfigHash(back.config), ConfigHash(c.config)) << yaml;
    EXPECT_TRUE(back.notes.empty()) << "the effective config holds threedro keys only";
    EXPECT_EQ(back.config.dro.mode, c.config.dro.mode);
    EXPECT_EQ(back.config.dro.sequence.radar.override_range_offset,
              c.config.dro.sequence.radar.override_range_offset);
    EXPECT_EQ(back.config.dro.preprocess.chirp_mode, c.config.dro.preprocess.chirp_mode);
    EXPECT_EQ(back.config.dro.sequence.radar.metadata_columns,
              c.config.dro.sequence.radar.metadata_columns);
    EXPECT_EQ(back.config.dro.sequence.radar.azimuths_along_columns,
              c.config.dro.sequence.radar.azimuths_along_columns);
    EXPECT_EQ(back.config.dro.sequence.timestamps_file, c.config.dro.sequence.timestamps_file);
  }
  // Different values, different hash; the hash ignores where a value came from.
  RunConfig a, b;
  b.se3.vz.kappa = 0.006;
  EXPECT_NE(ConfigHash(a), ConfigHash(b));
  EXPECT_EQ(
      ConfigHash(LoadRunConfig({testing::WriteTempFile(d, "same.yaml", "kappa: 0.0059\n")}).config),
      ConfigHash(RunConfig{}));
}

TEST(RunConfig, EveryShippedConfigLoadsWithoutNotes) {
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(THREEDRO_SOURCE_DIR) + "/data/config")) {
    if (entry.path().extension() != ".yaml") continue;
    const LoadedRunConfig c = LoadRunConfig({entry.path().string()});
    EXPECT_TRUE(c.notes.empty()) << entry.path();
  }
}

// data/config/dro_default.yaml writes the built-in defaults out: every value it names is the
// built-in one, so the two cannot drift apart.
TEST(RunConfig, DefaultFileIsTheBuiltInConfiguration) {
  EXPECT_EQ(ConfigHash(LoadRunConfig({Config("dro_default.yaml")}).config),
            ConfigHash(RunConfig{}));
}

TEST(RunConfig, SummaryNamesHashFilesModeAndKappa) {
  testing::TempDir d;
  const LoadedRunConfig c = LoadRunConfig(
      {Config("boreas_rt.yaml"), testing::WriteTempFile(d, "k.yaml", "kappa: 0.0061\n")});
  const std::string s = ConfigSummary(c);
  EXPECT_NE(s.find("config " + ConfigHash(c.config)), std::string::npos) << s;
  EXPECT_NE(s.find("boreas_rt.yaml, "), std::string::npos) << s;
  EXPECT_NE(s.find("mode dro-gd"), std::string::npos) << s;
  EXPECT_NE(s.find("kappa 0.0061"), std::string::npos) << s;
}

}  // namespace
}  // namespace threedro::apps
