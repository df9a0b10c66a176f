#include "apps/run/pipeline_benchmark.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "core/error.hpp"
#include "core/io/sequence.hpp"
#include "core/sim/simulator.hpp"
#include "test_support.hpp"
#include "tests/simulated_sequence_fixture.hpp"

namespace threedro {
namespace {

TEST(Quantile, InterpolatesOrderStatistics) {
  EXPECT_DOUBLE_EQ(apps::Quantile({3.0, 1.0, 2.0}, 0.5), 2.0);
  EXPECT_DOUBLE_EQ(apps::Quantile({1.0, 2.0, 3.0, 4.0}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(apps::Quantile({1.0, 2.0, 3.0, 4.0}, 1.0), 4.0);
  EXPECT_NEAR(apps::Quantile({0.0, 10.0}, 0.99), 9.9, 1e-12);
  EXPECT_TRUE(std::isnan(apps::Quantile({}, 0.5)));
}

TEST(PeakRss, IsPositive) { EXPECT_GT(apps::PeakRssMb(), 1.0); }

class PipelineBenchmarkTest : public testing::SimulatedSequenceTest<PipelineBenchmarkTest> {
 public:
  static constexpr double kDurationS = 3.0;
};

TEST_F(PipelineBenchmarkTest, ReportsEveryFieldAndTheJsonParses) {
  const core::Sequence seq = core::Sequence::Open(dir_);
  ASSERT_GE(seq.num_scans(), 8u);
  apps::PipelineBenchmarkOptions opt;
  const apps::PipelineBenchmarkResult r = apps::RunPipelineBenchmark(seq, opt);
  EXPECT_EQ(r.sequence, seq.name());
  EXPECT_EQ(r.mode, "dro-gd");  // auto on a Boreas-RT (two-chirp) sequence with a gyro
  EXPECT_EQ(r.num_scans, seq.num_scans());
  const core::RadarScan first = seq.LoadScan(0);
  EXPECT_EQ(r.num_azimuths, first.num_azimuths());
  EXPECT_EQ(r.num_bins, first.num_bins());
  EXPECT_GT(r.scans_per_second, 0.0);
  EXPECT_GT(r.wall_s, 0.0);
  double sum_of_means = 0.0;
  for (const char* name : {"decode", "preprocess", "setup", "solve", "map", "integrate", "total"}) {
    const apps::StageTiming* s = r.Stage(name);
    ASSERT_NE(s, nullptr) << name;
    EXPECT_TRUE(std::isfinite(s->median_ms)) << name;
    EXPECT_GE(s->median_ms, 0.0) << name;
    EXPECT_GE(s->p99_ms, s->median_ms) << name;
    EXPECT_GE(s->max_ms, s->p99_ms) << name;
    if (std::string(name) != "total") sum_of_means += s->mean_ms;
  }
  EXPECT_NEAR(r.Stage("total")->mean_ms, sum_of_means, 1e-6 * sum_of_means);
  EXPECT_TRUE(r.Stage("integrate")->amortised);
  EXPECT_GT(r.Stage("solve")->median_ms, 0.0);
  EXPECT_GT(r.Stage("map")->median_ms, 0.0);
  EXPECT_GT(r.iterations_mean, 0.0);
  EXPECT_GE(r.iterations_max, r.iterations_median);
  EXPECT_GE(r.evaluations_mean, r.iterations_mean);  // at least one evaluation per iteration
  EXPECT_GT(r.peak_rss_mb, 10.0);                    // a 3001^2 float map alone is 36 MB
  // The simulator writes ground truth: velocity accuracy is always available; the KITTI figures
  // only with a 100 m segment, else with a reason.
  ASSERT_TRUE(r.velocity_available) << r.velocity_note;
  // Judged at mid-scan: the last scan's middle lies past the last ground-truth row (one row per
  // scan, at its first azimuth), so it alone is not compared.
  EXPECT_EQ(r.velocity_num_used, static_cast<int>(r.num_scans) - 1);
  EXPECT_LT(r.velocity_rmse_planar_mps, 0.5);
  for (const auto* k : {&r.se2, &r.se3}) {
    if (k->available) {
      EXPECT_GT(k->num_segments, 0);
      EXPECT_TRUE(std::isfinite(k->t_err_percent));
    } else {
      EXPECT_FALSE(k->note.empty());
    }
  }

  const nlohmann::json j = nlohmann::json::parse(apps::PipelineBenchmarkJson(r));
  EXPECT_EQ(j.at("sequence").get<std::string>(), r.sequence);
  EXPECT_EQ(j.at("num_scans").get<size_t>(), r.num_scans);
  EXPECT_EQ(j.at("threads").get<int>(), 1);
  EXPECT_EQ(j.at("num_azimuths").get<int>(), r.num_azimuths);
  EXPECT_EQ(j.at("num_bins").get<int>(), r.num_bins);
  EXPECT_NEAR(j.at("stages").at("map").at("median_ms").get<double>(), r.Stage("map")->median_ms,
              1e-6 * r.Stage("map")->median_ms + 1e-9);
  EXPECT_NEAR(j.at("stages").at("total").at("p99_ms").get<double>(), r.Stage("total")->p99_ms,
              1e-6 * r.Stage("total")->p99_ms);
  EXPECT_TRUE(j.at("stages").at("integrate").at("amortised").get<bool>());
  EXPECT_NEAR(j.at("iterations").at("mean").get<double>(), r.iterations_mean, 1e-9);
  EXPECT_NEAR(j.at("evaluations_mean").get<double>(), r.evaluations_mean,
              1e-8 * r.evaluations_mean);
  EXPECT_NEAR(j.at("peak_rss_mb").get<double>(), r.peak_rss_mb, 1e-6 * r.peak_rss_mb);
  EXPECT_EQ(j.at("se2").at("available").get<bool>(), r.se2.available);
  EXPECT_EQ(j.at("se3").at("available").get<bool>(), r.se3.available);
  ASSERT_TRUE(j.at("velocity").at("rmse_mps").is_array());
  EXPECT_NEAR(j.at("velocity").at("rmse_mps").at(0).get<double>(), r.velocity_rmse_mps.x(), 1e-9);
  EXPECT_NEAR(j.at("velocity").at("rmse_planar_mps").get<double>(), r.velocity_rmse_planar_mps,
              1e-9);
}

// Per-scan rows: one per scan in scan order, whose totals are the samples the total stage
// summarises.
TEST_F(PipelineBenchmarkTest, ScanRowsAddUpToTheStages) {
  const core::Sequence seq = core::Sequence::Open(dir_);
  apps::PipelineBenchmarkOptions opt;
  opt.max_scans = 5;
  opt.evaluate = false;
  const apps::PipelineBenchmarkResult r = apps::RunPipelineBenchmark(seq, opt);
  ASSERT_EQ(r.scans.size(), 5u);
  std::vector<double> totals;
  double map_sum_ms = 0.0;
  for (size_t k = 0; k < r.scans.size(); ++k) {
    const apps::ScanStageTimes& s = r.scans[k];
    EXPECT_EQ(s.index, k);
    const double sum = s.decode_ms + s.preprocess_ms + s.setup_ms + s.solve_ms + s.map_ms +
                       r.Stage("integrate")->mean_ms;
    EXPECT_NEAR(s.total_ms, sum, 1e-9 * sum);
    EXPECT_GT(s.map_ms, 0.0);
    EXPECT_GE(s.evaluations, s.iterations);
    totals.push_back(s.total_ms);
    map_sum_ms += s.map_ms;
  }
  EXPECT_NEAR(apps::Quantile(totals, 0.5), r.Stage("total")->median_ms, 1e-9);
  EXPECT_NEAR(map_sum_ms, 1e3 * r.Stage("map")->total_s, 1e-6);

  const std::string csv = apps::PipelineBenchmarkScansCsv(r);
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line,
            "scan,decode_ms,preprocess_ms,setup_ms,solve_ms,map_ms,total_ms,iterations,"
            "evaluations,degraded,zero_init");
  size_t rows = 0;
  while (std::getline(in, line)) {
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), 10) << line;
    EXPECT_EQ(line.substr(0, line.find(',')), std::to_string(rows)) << line;
    ++rows;
  }
  EXPECT_EQ(rows, r.scans.size());
}

TEST_F(PipelineBenchmarkTest, HonoursTheScanLimit) {
  const core::Sequence seq = core::Sequence::Open(dir_);
  apps::PipelineBenchmarkOptions opt;
  opt.max_scans = 4;
  opt.evaluate = false;
  const apps::PipelineBenchmarkResult r = apps::RunPipelineBenchmark(seq, opt);
  EXPECT_EQ(r.num_scans, 4u);
  EXPECT_FALSE(r.velocity_available);
  EXPECT_FALSE(r.se2.available);
  const nlohmann::json j = nlohmann::json::parse(apps::PipelineBenchmarkJson(r));
  EXPECT_TRUE(j.at("velocity").at("rmse_mps").is_null());
}

// A gyro with no calibration to rotate it into the radar frame fails the bench as it fails run,
// naming the folder, instead of running with an identity rotation.
TEST_F(PipelineBenchmarkTest, AGyroWithoutCalibrationIsAnError) {
  testing::TempDir tmp;
  const std::filesystem::path copy = tmp.path() / "boreas-2025-01-01-00-00";
  std::filesystem::copy(dir_, copy, std::filesystem::copy_options::recursive);
  std::filesystem::remove_all(copy / "calib");
  const core::Sequence seq = core::Sequence::Open(copy.string());
  ASSERT_TRUE(seq.has_imu());
  apps::PipelineBenchmarkOptions opt;
  opt.max_scans = 2;
  try {
    apps::RunPipelineBenchmark(seq, opt);
    FAIL() << "no error";
  } catch (const core::DataError& e) {
    EXPECT_NE(std::string(e.what()).find("calibration missing"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("calib"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace threedro
