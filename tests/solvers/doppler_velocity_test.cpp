#include "solvers/doppler_velocity.hpp"

#include <gtest/gtest.h>

#include "core/io/radar_png.hpp"
#include "core/radar/preprocess.hpp"
#include "radar/synthetic_scan.hpp"
#include "test_support.hpp"

namespace threedro::solvers {
namespace {

using testing::RenderScan;
using testing::RingOfTargets;
using testing::SyntheticScanSpec;

core::PreprocessedScan Synthetic(const Eigen::Vector2d& v, bool first_row_up, unsigned seed) {
  SyntheticScanSpec spec;
  spec.v_mps = v;
  spec.first_row_up = first_row_up;
  spec.seed = seed;
  return core::Preprocess(RenderScan(spec, RingOfTargets(120, 8.0, 95.0, seed)));
}

// Linear interpolation (default, as DRO) is biased towards 0 by a few cm/s at low speed; cubic is
// not. Tolerances are set from that measured behaviour (docs/preprocessing.md).
TEST(EstimateDopplerVelocity, RecoversForwardAndLateralVelocity) {
  for (const auto interp :
       {factors::RangeInterpolation::kLinear, factors::RangeInterpolation::kCubic}) {
    const double tol = interp == factors::RangeInterpolation::kLinear ? 0.08 : 0.03;
    struct Case {
      Eigen::Vector2d v_true, v_init;
      bool first_row_up;
    };
    for (const Case& c : {Case{{10.0, 0.0}, {9.0, 0.4}, false}, Case{{6.0, 2.0}, {6.6, 1.5}, true},
                          Case{{-4.0, -1.0}, {-3.4, -1.3}, false}}) {
      const core::PreprocessedScan s = Synthetic(c.v_true, c.first_row_up, 7);
      DopplerVelocityConfig config;
      config.v_init_mps = c.v_init;
      config.factor.interpolation = interp;
      DopplerVelocityReport report;
      const Eigen::Vector2d v = EstimateDopplerVelocity(s, config, &report);
      EXPECT_NEAR(v.x(), c.v_true.x(), tol) << report.message;
      EXPECT_NEAR(v.y(), c.v_true.y(), tol) << report.message;
      EXPECT_GT(report.final_score, report.initial_score);
      EXPECT_GT(report.num_pixels, 0);
    }
  }
}

TEST(EstimateDopplerVelocity, CoarseSearchFindsAColdStartAtSpeed) {
  const core::PreprocessedScan s = Synthetic(Eigen::Vector2d(12.0, 0.5), false, 11);
  DopplerVelocityConfig config;  // seeded from rest
  config.coarse_search_max_mps = 30.0;
  const Eigen::Vector2d v = EstimateDopplerVelocity(s, config);
  EXPECT_NEAR(v.x(), 12.0, 0.08);
  EXPECT_NEAR(v.y(), 0.5, 0.08);
}

TEST(EstimateDopplerVelocity, StationarySyntheticScanGivesZero) {
  const core::PreprocessedScan s = Synthetic(Eigen::Vector2d::Zero(), false, 3);
  const Eigen::Vector2d v = EstimateDopplerVelocity(s);
  EXPECT_LT(v.norm(), 0.03);
}

TEST(EstimateDopplerVelocity, RejectsSingleChirpScans) {
  SyntheticScanSpec spec;
  spec.doppler = false;
  const core::PreprocessedScan s = core::Preprocess(RenderScan(spec, RingOfTargets(20, 8, 50, 1)));
  EXPECT_THROW(EstimateDopplerVelocity(s), std::invalid_argument);
}

// The real Boreas-RT frame was recorded with the vehicle at rest: dro-d must find |v| ~ 0, from
// rest and from a seed of 2 m/s.
TEST(EstimateDopplerVelocity, RealStationaryBoreasRtFrame) {
  const auto path =
      threedro::testing::SharedData("boreas-rt-single-frame/radar/1733239501859565.png");
  THREEDRO_REQUIRE_SHARED(path);
  const core::RadarScan raw = core::ReadRadarPng(path.string());
  ASSERT_TRUE(raw.has_doppler());
  const core::PreprocessedScan s = core::Preprocess(raw);
  for (const Eigen::Vector2d& init : {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(2.0, 0.0)}) {
    DopplerVelocityConfig config;
    config.v_init_mps = init;
    DopplerVelocityReport report;
    const Eigen::Vector2d v = EstimateDopplerVelocity(s, config, &report);
    EXPECT_LT(v.norm(), 0.2) << "v = " << v.transpose() << ", init " << init.transpose() << ": "
                             << report.message;
    EXPECT_GT(report.num_pixels, 1000);
  }
  // Cubic interpolation has no kink at zero shift; it must still stay near rest (its flat lateral
  // direction gives |v| ~ 0.21 m/s on this frame).
  DopplerVelocityConfig cubic;
  cubic.factor.interpolation = factors::RangeInterpolation::kCubic;
  cubic.v_init_mps = Eigen::Vector2d(2.0, 0.0);
  EXPECT_LT(EstimateDopplerVelocity(s, cubic).norm(), 0.3);
}

}  // namespace
}  // namespace threedro::solvers
