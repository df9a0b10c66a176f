// A point reflector appears where the geometry, the motion during the sweep and the chirp-
// dependent Doppler shift put it; beam-pattern effects (elevation, ground) behave physically.
#include "core/sim/scan_renderer.hpp"

#include <gtest/gtest.h>

#include "core/sim/simulator.hpp"

namespace threedro::core::sim {
namespace {

double WrapPi(double a) { return std::atan2(std::sin(a), std::cos(a)); }

// A simulation on a route with an empty world and an ideal (noise-free) radar.
Simulation IdealSimulation(const std::string& route, double tilt_deg = 0.34) {
  SimulatorConfig c;
  c.route = route;
  c.scene = "empty";
  c.duration_s = 20;
  c.max_range_m = 60;
  c.tilt_deg = tilt_deg;
  c.radar_override = true;
  c.radar_model.add_noise = false;
  c.radar_model.add_speckle = false;
  c.radar_model.add_leakage = false;
  c.radar_model.add_ground = false;
  return BuildSimulation(c);
}

struct Predicted {
  int row;
  double bin;
};

// Independent prediction: the row whose beam (encoder angle, row's own pose) is closest to the
// target, and the bin of r + sign * beta * rdot.
Predicted Predict(const Simulation& sim, const RadarScan& scan, const Eigen::Vector3d& p,
                  int row = -1) {
  const RadarModelConfig& r = sim.radar;
  double best = 1e9;
  Predicted out{-1, 0};
  for (int i = 0; i < r.num_azimuths; ++i) {
    if (row >= 0 && i != row) continue;
    const TrajectoryState s = sim.trajectory.At(scan.azimuth_times_us[i]);
    const Eigen::Vector3d q = s.C_enu_radar.transpose() * (p - s.p_enu_m);
    const double az = std::atan2(q.y(), q.x());  // azimuth a <-> direction (cos a, sin a, 0)
    const double delta =
        std::abs(WrapPi(az - (r.encoder_first + i * r.encoder_step) * 2 * M_PI / r.encoder_size));
    if (delta < best) {
      best = delta;
      const double range = (p - s.p_enu_m).norm();
      const double rdot = ((p - s.p_enu_m) / range).dot(-s.v_enu_mps);  // static target
      const int sign =
          (i % 2 == 1) ? +1 : -1;  // odd rows are up-chirps (byte 255), as in the real frame
      out = {i, (range + sign * r.doppler.beta_s() * rdot - r.range_offset_m) / r.resolution_m};
    }
  }
  return out;
}

// Peak row and the power-weighted bin centroid around the row's peak (weighted by the bytes:
// the power is proportional).
void FindPeak(const RadarScan& scan, int* row, double* bin) {
  int best = -1;
  for (int i = 0; i < scan.num_azimuths(); ++i)
    for (int j = 0; j < scan.num_bins(); ++j)
      if (scan.power_bytes(i, j) > best) {
        best = scan.power_bytes(i, j);
        *row = i;
      }
  *bin = -1;
  int jmax = 0;
  scan.power_bytes.row(*row).maxCoeff(&jmax);
  double s = 0, w = 0;
  for (int j = std::max(0, jmax - 4); j <= std::min(scan.num_bins() - 1, jmax + 4); ++j) {
    s += j * static_cast<double>(scan.power_bytes(*row, j));
    w += scan.power_bytes(*row, j);
  }
  *bin = s / w;
}

double RowCentroid(const RadarScan& scan, int row) {
  int jmax = 0;
  scan.power_bytes.row(row).maxCoeff(&jmax);
  double s = 0, w = 0;
  for (int j = std::max(0, jmax - 4); j <= std::min(scan.num_bins() - 1, jmax + 4); ++j) {
    s += j * static_cast<double>(scan.power_bytes(row, j));
    w += scan.power_bytes(row, j);
  }
  return s / w;
}

TEST(ScanRenderer, PointReflectorAtPredictedAzimuthBinMotionAndDoppler) {
  Simulation sim = IdealSimulation("circle");
  const Time_us t_first = sim.scan_times_us[20];
  // Place the reflector to the right-rear of where the radar is a third into the sweep, at the
  // radar's height (in the beam): there the turn and the forward motion both shift its azimuth.
  const TrajectoryState s3 = sim.trajectory.At(t_first + 134 * 625);
  const Eigen::Vector3d p =
      s3.p_enu_m + s3.C_enu_radar * Eigen::Vector3d(10.0 * std::cos(2.1), 10.0 * std::sin(2.1), 0);
  Scatterer sc;
  sc.p_m = p;
  sc.sigma = 10.f;
  sc.speckle = false;
  sim.world->AddScatterer(sc);
  const RadarScan scan = RenderScan(sim.trajectory, *sim.world, sim.radar, *sim.beam, t_first);
  ASSERT_EQ(scan.num_azimuths(), 400);
  EXPECT_EQ(scan.byte10[0], 0);
  EXPECT_EQ(scan.byte10[1], 255);
  int row = -1;
  double bin = 0;
  FindPeak(scan, &row, &bin);
  const Predicted pred = Predict(sim, scan, p);
  EXPECT_EQ(row, pred.row);
  EXPECT_NEAR(bin, pred.bin, 0.3);

  // The motion during the sweep matters here: with the row-0 pose for every row, the target
  // would be predicted several rows away.
  {
    const TrajectoryState s0 = sim.trajectory.At(t_first);
    const Eigen::Vector3d q = s0.C_enu_radar.transpose() * (p - s0.p_enu_m);
    double az = std::atan2(q.y(), q.x());
    if (az < 0) az += 2 * M_PI;
    const int static_row = static_cast<int>(std::lround(az / (2 * M_PI / 400) - 0.5));
    EXPECT_GE(std::abs(static_row - pred.row), 3);
  }

  // Both chirps: the neighbouring rows measure the opposite chirp, shifted by 2 beta rdot.
  const int other = row % 2 == 0 ? row + 1 : row - 1;
  const Predicted pred_other = Predict(sim, scan, p, other);
  EXPECT_NEAR(RowCentroid(scan, other), pred_other.bin, 0.3);
  const double up_minus_down =
      (row % 2 == 1 ? bin - RowCentroid(scan, other) : RowCentroid(scan, other) - bin);
  // The target recedes (rdot > 0): the up-chirp sees it farther, by 2 beta rdot in total.
  const TrajectoryState sr0 = sim.trajectory.At(scan.azimuth_times_us[row]);
  const double rdot = ((p - sr0.p_enu_m).normalized()).dot(-sr0.v_enu_mps);
  ASSERT_GT(rdot, 3.0);
  EXPECT_NEAR(up_minus_down, 2 * sim.radar.doppler.beta_s() * rdot / sim.radar.resolution_m, 0.5);
  EXPECT_GT(up_minus_down, 8.0);
  // Including the range offset: the measured bin is (r - offset) / res, 7 bins more than r / res.
  const TrajectoryState sr = sim.trajectory.At(scan.azimuth_times_us[row]);
  EXPECT_GT(bin, (p - sr.p_enu_m).norm() / sim.radar.resolution_m + 7.0 - 12.0);
}

TEST(ScanRenderer, OlderRadarHasSingleChirpAndFixedSign) {
  SimulatorConfig c;
  c.route = "straight";
  c.scene = "empty";
  c.duration_s = 10;
  c.max_range_m = 60;
  c.radar = "boreas";
  Simulation sim = BuildSimulation(c);
  sim.radar.add_noise = sim.radar.add_speckle = sim.radar.add_leakage = sim.radar.add_ground =
      false;
  const Time_us t_first = sim.scan_times_us[10];
  const TrajectoryState s = sim.trajectory.At(t_first + 50 * 625);
  const Eigen::Vector3d p =
      s.p_enu_m + s.C_enu_radar * Eigen::Vector3d(20 * std::cos(0.3), 20 * std::sin(0.3), 0);
  Scatterer sc;
  sc.p_m = p;
  sc.sigma = 10.f;
  sc.speckle = false;
  sim.world->AddScatterer(sc);
  const RadarScan scan = RenderScan(sim.trajectory, *sim.world, sim.radar, *sim.beam, t_first);
  for (int i = 0; i < 400; ++i) ASSERT_EQ(scan.byte10[i], 255);
  EXPECT_DOUBLE_EQ(scan.resolution_m, 0.0596);
  int row = -1;
  double bin = 0;
  FindPeak(scan, &row, &bin);
  const TrajectoryState sr = sim.trajectory.At(scan.azimuth_times_us[row]);
  const double range = (p - sr.p_enu_m).norm();
  const double rdot = ((p - sr.p_enu_m) / range).dot(-sr.v_enu_mps);
  ASSERT_LT(rdot, -5.0);
  // Every row carries the same (up-chirp) shift: r + beta rdot, with the -0.31 m Navtech offset.
  EXPECT_DOUBLE_EQ(scan.range_offset_m, -0.31);
  EXPECT_NEAR(bin, (range + sim.radar.doppler.beta_s() * rdot + 0.31) / 0.0596, 0.3);
  EXPECT_NEAR(RowCentroid(scan, row + 1), bin, 0.5);
}

// Peak byte of a point reflector at height dz above the radar, 30 m ahead.
double PeakAtHeight(double dz) {
  Simulation sim = IdealSimulation("straight", 0.0);
  const Time_us t_first = sim.scan_times_us[10];
  const TrajectoryState s = sim.trajectory.At(t_first + 100 * 625);
  Scatterer sc;
  sc.p_m = s.p_enu_m + s.C_enu_radar * Eigen::Vector3d(0.0, 30.0, 0.0) + Eigen::Vector3d(0, 0, dz);
  sc.sigma = 10.f;
  sc.speckle = false;
  sim.world->AddScatterer(sc);
  const RadarScan scan = RenderScan(sim.trajectory, *sim.world, sim.radar, *sim.beam, t_first);
  return scan.power_bytes.maxCoeff();
}

TEST(ScanRenderer, ObjectsAboveTheBeamFade) {
  const double in_beam = PeakAtHeight(0.0);
  const double above = PeakAtHeight(3.0);  // 5.7 deg above a 1.8 deg beam
  EXPECT_GT(in_beam, 60.0);
  EXPECT_GT(in_beam - above, 30.0);  // > 15 dB weaker
}

// Mean byte between 25 m and 50 m in an empty (ground-only) world.
double GroundLevel(double tilt_deg) {
  SimulatorConfig c;
  c.route = "straight";
  c.scene = "empty";
  c.duration_s = 10;
  c.max_range_m = 60;
  c.tilt_deg = tilt_deg;
  Simulation sim = BuildSimulation(c);
  const RadarScan scan =
      RenderScan(sim.trajectory, *sim.world, sim.radar, *sim.beam, sim.scan_times_us[5]);
  const int j0 = static_cast<int>(25 / 0.04381), j1 = static_cast<int>(50 / 0.04381);
  return scan.power_bytes.block(0, j0, 400, j1 - j0).cast<double>().mean();
}

TEST(ScanRenderer, GroundReturnsWhenTheBeamTiltsIntoTheRoad) {
  const double level = GroundLevel(0.0);
  const double pitched_down = GroundLevel(-3.0);  // nose down: the beam hits the road at 36 m
  EXPECT_GT(pitched_down - level, 4.0);           // > 2 dB brighter on average over all rows
}

}  // namespace
}  // namespace threedro::core::sim
