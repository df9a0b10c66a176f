// threedro::Simulate against `threedro simulate`: the same options write the same bytes, presets
// and the options over them included; a bad name or value is std::invalid_argument. This file
// includes public headers only.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "test_support.hpp"
#include "threedro/threedro.hpp"

namespace threedro {
namespace {

namespace fs = std::filesystem;

// Every file below a folder, by its relative path.
std::set<fs::path> FilesBelow(const fs::path& dir) {
  std::set<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) files.insert(fs::relative(e.path(), dir));
  }
  return files;
}

void ExpectSameFolder(const fs::path& a, const fs::path& b) {
  const std::set<fs::path> files = FilesBelow(a);
  EXPECT_GT(files.size(), 5u) << a;
  EXPECT_EQ(files, FilesBelow(b));
  for (const fs::path& rel : files) {
    EXPECT_TRUE(testing::ReadText(a / rel) == testing::ReadText(b / rel)) << rel << " differs";
  }
}

// The relative paths of the files whose bytes differ between two folders of the same files.
std::set<fs::path> DifferingFiles(const fs::path& a, const fs::path& b) {
  std::set<fs::path> differ;
  for (const fs::path& rel : FilesBelow(a)) {
    if (testing::ReadText(a / rel) != testing::ReadText(b / rel)) differ.insert(rel);
  }
  return differ;
}

// A short moving stretch with the smallest range that keeps it quick: 3 scans.
SimulationOptions Short() {
  SimulationOptions o;
  o.route = "loop";
  o.start_s = 12.0;
  o.duration_s = 0.75;
  o.max_range_m = 40.0;
  o.threads = 1;  // the CLI runs with 2: the thread count does not change a byte
  return o;
}
const char* const kShortFlags =
    " --route loop --start_s 12 --duration_s 0.75 --max_range_m 40 --progress=false";

void RunCli(const std::string& flags, const fs::path& out, const fs::path& dir) {
  const testing::ShellResult r = testing::RunShell(
      std::string(THREEDRO_BIN) + " simulate --out " + out.string() + kShortFlags + flags, dir);
  ASSERT_EQ(r.code, 0) << flags << "\n" << r.out << r.err;
}

TEST(SimulateApi, RoadRealismInTheCanyonEqualsTheCli) {
  testing::TempDir d;
  SimulationOptions o = Short();
  o.scene = "urban_canyon";
  o.realism = "road";
  o.near_floor_db = 6.0;  // over the preset's 10
  o.multipath = false;
  Simulate(o, (d.path() / "api").string());
  RunCli(" --scene urban_canyon --realism road --near_floor_db 6 --multipath=false",
         d.path() / "cli", d.path());
  ExpectSameFolder(d.path() / "api", d.path() / "cli");
  // The preset and the overrides reached the scans: neither the plain canyon nor the road
  // preset alone writes them.
  SimulationOptions plain = Short();
  plain.scene = "urban_canyon";
  Simulate(plain, (d.path() / "plain").string());
  o.near_floor_db.reset();
  Simulate(o, (d.path() / "preset_only").string());
  for (const char* other : {"plain", "preset_only"}) {
    const std::set<fs::path> differ = DifferingFiles(d.path() / "api", d.path() / other);
    EXPECT_EQ(differ.size(), 3u) << other;  // the three scans, nothing else
    for (const fs::path& rel : differ) EXPECT_EQ(rel.parent_path(), "radar") << rel;
  }
}

TEST(SimulateApi, DatasetSensorErrorsAndRadarOptionsEqualTheCli) {
  testing::TempDir d;
  SimulationOptions o = Short();
  o.sensor_errors = "dataset";
  o.doppler_vy_bias_mps = 0.3;  // over the preset's 0.11
  o.seed = 3;
  o.moving_vehicles = false;
  o.tilt_deg = 1.0;
  o.range_offset_m = 0.2;
  o.resolution_m = 0.05;
  o.imu_dropout = 0.05;
  o.layout = "radiate";
  Simulate(o, (d.path() / "api").string());
  RunCli(
      " --sensor_errors dataset --doppler_vy_bias_mps 0.3 --seed 3 --moving_vehicles=false "
      "--tilt_deg 1 --range_offset_m 0.2 --resolution_m 0.05 --imu_dropout 0.05 --layout radiate",
      d.path() / "cli", d.path());
  ExpectSameFolder(d.path() / "api", d.path() / "cli");
  // The errors reached the files the radar's mount and clock show in.
  o.sensor_errors = "none";
  o.doppler_vy_bias_mps.reset();
  Simulate(o, (d.path() / "exact").string());
  const std::set<fs::path> differ = DifferingFiles(d.path() / "api", d.path() / "exact");
  EXPECT_TRUE(differ.count("calib/T_radar_lidar.txt"));
  EXPECT_TRUE(differ.count("applanix/radar_poses.csv"));
  EXPECT_TRUE(differ.count("imu/dmu_imu.csv"));  // the gyro bias
}

TEST(SimulateApi, ABadNameOrValueIsInvalidArgumentAndWritesNothing) {
  testing::TempDir d;
  const fs::path out = d.path() / "x";
  struct Case {
    std::function<void(SimulationOptions*)> set;
    const char* message;
  };
  const std::vector<Case> cases = {
      {[](SimulationOptions* o) { o->scene = "moon"; }, "unknown scene 'moon'"},
      {[](SimulationOptions* o) { o->realism = "city"; },
       "--realism must be none or road, got 'city'"},
      {[](SimulationOptions* o) { o->sensor_errors = "road"; },
       "--sensor_errors must be none or dataset, got 'road'"},
      {[](SimulationOptions* o) {
         o->sensor_errors = "dataset";
         o->mount_yaw_error_deg = 30.0;
       },
       "--mount_yaw_error_deg must be within +-10 deg"},
      {[](SimulationOptions* o) {
         o->realism = "road";
         o->near_floor_db = std::nan("");
       },
       "--near_floor_db must be a finite number"},
      {[](SimulationOptions* o) { o->range_response_bins = 0.0; },
       "--range_response_bins must be in [0.2, 20]"},
      {[](SimulationOptions* o) { o->imu_dropout = 1.0; }, "--imu_dropout must be in [0, 1)"},
      {[](SimulationOptions* o) { o->threads = 0; }, "--threads must be >= 1"},
      {[](SimulationOptions* o) { o->layout = "kitti"; },
       "--layout must be boreas, radiate or mulran"},
  };
  for (const Case& c : cases) {
    SimulationOptions o = Short();
    c.set(&o);
    std::string msg = "no error";
    try {
      Simulate(o, out.string());
    } catch (const std::invalid_argument& e) {
      msg = e.what();
    } catch (const std::exception& e) {
      msg = std::string("not invalid_argument: ") + e.what();
    }
    EXPECT_NE(msg.find(c.message), std::string::npos) << "want '" << c.message << "', got: " << msg;
    EXPECT_FALSE(fs::exists(out));
  }
  // The CLI says the same, from the same function.
  for (const auto& [flag, message] : std::vector<std::pair<std::string, std::string>>{
           {" --realism city", "--realism must be none or road, got 'city'"},
           {" --imu_dropout -0.1", "--imu_dropout must be in [0, 1)"}}) {
    const testing::ShellResult r = testing::RunShell(
        std::string(THREEDRO_BIN) + " simulate --out " + out.string() + kShortFlags + flag,
        d.path());
    EXPECT_EQ(r.code, 2) << flag;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
}

}  // namespace
}  // namespace threedro
