// End-to-end velocity recovery without the simulator: a point-and-wall scene rendered into
// polar scans with the project's conventions (x forward, y right, z down; azimuth a along
// (cos a, sin a); each azimuth measured at its own time; yaw rate about the radar z axis), then
// DRO in modes dro-g (gyro) and dro (constant yaw rate as a state).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/io/radar_png.hpp"
#include "solvers/dro_pipeline.hpp"

namespace threedro {
namespace {

constexpr int kRows = 400;
constexpr int kBins = 1300;
constexpr double kRes = 0.0596;
constexpr core::Time_us kAzimuthUs = 625;
constexpr core::Time_us kT0 = 1'600'000'000'000'000;

const Eigen::Vector2d kV(8.0, 0.3);  // body velocity [m/s]
constexpr double kW = 0.12;          // yaw rate [rad/s]

std::vector<Eigen::Vector2d> Scene() {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::vector<Eigen::Vector2d> pts;
  for (int k = 0; k < 500; ++k) pts.emplace_back(10 + 60 * U(rng), 70 * U(rng));
  for (double s = -40; s < 80; s += 0.3) {  // two walls along the road and one across
    pts.emplace_back(s, 12.0 + 0.5 * std::sin(0.2 * s));
    pts.emplace_back(s, -15.0);
  }
  for (double s = -20; s < 20; s += 0.3) pts.emplace_back(55.0, s);
  return pts;
}

core::Pose2 PoseAt(double t_s) { return core::ConstantYawRatePose(kV, kW, t_s); }

core::RadarScan Render(int k, const std::vector<Eigen::Vector2d>& pts, std::mt19937* rng) {
  core::RadarScan s;
  s.resolution_m = kRes;
  s.byte10_meaning = core::RadarByte10::kValid;
  s.power_bytes = core::MatrixXu8Row::Zero(kRows, kBins);
  std::vector<float> row(kBins);  // one row's powers, quantised to bytes once complete
  std::uniform_real_distribution<float> noise(0.0f, 0.08f);
  const core::Time_us t_first = kT0 + k * kRows * kAzimuthUs;
  s.stamp_us = t_first;
  s.source = "synthetic_" + std::to_string(k);
  const double beam = 2.0 * M_PI / kRows;
  for (int i = 0; i < kRows; ++i) {
    const core::Time_us t = t_first + i * kAzimuthUs;
    const std::uint16_t enc = static_cast<std::uint16_t>(7 + 14 * i);
    const double a = enc * 2.0 * M_PI / core::kNavtechEncoderSize;
    s.azimuth_times_us.push_back(t);
    s.encoders.push_back(enc);
    s.azimuths_rad.push_back(a);
    s.byte10.push_back(255);
    const core::Pose2 T_s_w = PoseAt(core::UsToS(t - kT0)).Inverse();
    for (int j = 0; j < kBins; ++j) row[j] = noise(*rng);
    for (const auto& p : pts) {
      const Eigen::Vector2d q = T_s_w * p;
      const double r = q.norm();
      double da = std::remainder(std::atan2(q.y(), q.x()) - a, 2.0 * M_PI);
      if (std::abs(da) > 1.5 * beam || r > (kBins - 3) * kRes) continue;
      const double gain = std::exp(-0.5 * std::pow(da / (0.6 * beam), 2));
      const double b = r / kRes;
      for (int j = std::max(0, int(b) - 4); j <= std::min(kBins - 1, int(b) + 4); ++j) {
        const double g = gain * std::exp(-0.5 * std::pow((j - b) / 1.5, 2));
        row[j] = std::min(1.0f, row[j] + static_cast<float>(0.8 * g));
      }
    }
    for (int j = 0; j < kBins; ++j) {
      s.power_bytes(i, j) = static_cast<std::uint8_t>(std::lround(row[j] * 255.0f));
    }
  }
  return s;
}

std::vector<core::ImuSample> Gyro(core::Time_us t0, core::Time_us t1) {
  std::vector<core::ImuSample> g;
  for (core::Time_us t = t0 - 10'000; t <= t1 + 10'000; t += 5000) {
    core::ImuSample s;
    s.t_us = t;
    s.gyro_radps = Eigen::Vector3d(0.0, 0.0, kW);  // DMU frame = radar frame here
    g.push_back(s);
  }
  return g;
}

std::vector<solvers::ScanResult> RunDroOn(solvers::DroMode mode, int scans) {
  solvers::DroConfig c;
  c.mode = mode;
  c.preprocess.doppler.c_corr = 0.0;  // the synthetic radar has no Doppler shift
  c.local_map.max_range_m = 90.0;
  solvers::DroPipeline dro(c, Eigen::Matrix3d::Identity(), mode != solvers::DroMode::kDro);
  std::vector<solvers::ScanResult> out;
  dro.SetCallback([&](const solvers::ScanResult& r) { out.push_back(r); });
  const auto pts = Scene();
  std::mt19937 rng(11);
  core::Time_us prev_first = 0;
  for (int k = 0; k < scans; ++k) {
    const core::RadarScan s = Render(k, pts, &rng);
    const core::Time_us from = k == 0 ? s.azimuth_times_us.front() : prev_first;
    dro.Process(s, Gyro(from, s.azimuth_times_us.back()));
    prev_first = s.azimuth_times_us.front();
  }
  dro.Finish();
  return out;
}

void Check(const std::vector<solvers::ScanResult>& res, int scans, bool with_w) {
  ASSERT_EQ(static_cast<int>(res.size()), scans);
  double sq = 0.0;
  for (const auto& r : res) {
    const double e = (r.v_mps - kV).norm();
    std::printf("scan %zu v (%.3f, %.3f) w %.4f err %.3f m/s it %d %s\n", r.index, r.v_mps.x(),
                r.v_mps.y(), r.yaw_rate_radps, e, r.solve.iterations, r.degraded ? "DEGRADED" : "");
    // Scans 0 and 1 come out of the moving-start bootstrap (scan 0 takes scan 1's velocity).
    if (r.index >= 2) {
      sq += e * e;
      EXPECT_LT(e, 0.1) << r.index;
    } else {
      EXPECT_LT(e, 0.5) << r.index;
    }
    if (with_w && r.index >= 2) {
      EXPECT_NEAR(r.yaw_rate_radps, kW, 0.03) << r.index;
    }
  }
  const double rmse = std::sqrt(sq / (res.size() - 2));
  std::printf("velocity RMSE (scans 2..) %.4f m/s\n", rmse);
  EXPECT_LT(rmse, 0.05);
  // Pose at the last scan time vs the closed form.
  const auto& last = res.back();
  const core::Pose2 gt = PoseAt(core::UsToS(last.stamp_us - kT0));
  const double dist = kV.norm() * core::UsToS(last.stamp_us - kT0);
  std::printf("final position error %.3f m over %.1f m\n", (last.T_world_stamp.r_m - gt.r_m).norm(),
              dist);
  EXPECT_LT((last.T_world_stamp.r_m - gt.r_m).norm(), 0.03 * dist);
}

TEST(SyntheticDro, GyroModeRecoversVelocity) {
  const int n = 10;
  Check(RunDroOn(solvers::DroMode::kDroG, n), n, false);
}

TEST(SyntheticDro, NoGyroModeRecoversVelocityAndYawRate) {
  const int n = 10;
  Check(RunDroOn(solvers::DroMode::kDro, n), n, true);
}

}  // namespace
}  // namespace threedro
