// Google Benchmark micro-benchmarks of the DRO kernels on a short simulated Boreas-RT sequence
// (written once to a temporary folder): PNG decode, bilinear map sampling (double and Jet), the
// direct objective with its gradient, and the local-map update (1 and 2 threads).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>

#include "core/io/sequence.hpp"
#include "core/radar/local_map.hpp"
#include "core/radar/preprocess.hpp"
#include "core/sim/simulator.hpp"
#include "factors/direct_factor.hpp"
#include "factors/losses.hpp"

namespace {

using namespace threedro;

struct Fixture {
  std::string dir;
  std::unique_ptr<core::Sequence> seq;
  core::RadarScan raw;
  core::PreprocessedScan pre;
  std::unique_ptr<core::LocalMap> map;
  factors::DirectPixels pixels;
};

core::PlacedScan Place(const core::PreprocessedScan& pre, const core::Pose2& T) {
  core::PlacedScan p;
  p.image = &pre.image;
  p.azimuth0_rad = pre.azimuths_rad.front();
  p.resolution_m = pre.resolution_m;
  p.range_offset_m = pre.range_offset_m;
  p.T_world_sensor.assign(pre.num_azimuths(), T);
  return p;
}

core::LocalMapConfig MapConfig(int threads) {
  core::LocalMapConfig c;  // the pipeline's: updates out to direct max range + 10 m
  c.update_range_m = 80.0;
  c.threads = threads;
  return c;
}

Fixture& F() {
  static Fixture f = [] {
    Fixture x;
    x.dir = (std::filesystem::temp_directory_path() / "threedro_dro_kernels_bench").string();
    core::sim::SimulatorConfig sc;
    sc.route = "straight";
    sc.scene = "suburbs";
    sc.duration_s = 1.0;
    sc.overwrite = true;
    core::sim::SimulateSequence(sc, x.dir);
    x.seq = std::make_unique<core::Sequence>(core::Sequence::Open(x.dir));
    x.raw = x.seq->LoadScan(1);
    x.pre = core::Preprocess(x.raw, {});
    x.map = std::make_unique<core::LocalMap>(MapConfig(1));
    x.map->Update(Place(x.pre, core::Pose2{}), core::Pose2{});
    x.pixels = factors::MakeDirectPixels(x.pre, {}, nullptr, x.pre.azimuth_times_us.front(),
                                         core::Pose2{});
    return x;
  }();
  return f;
}

void BM_PngDecode(benchmark::State& state) {
  const core::Sequence& seq = *F().seq;  // set up outside the timed loop
  for (auto _ : state) benchmark::DoNotOptimize(seq.LoadScan(0));
}
BENCHMARK(BM_PngDecode)->Unit(benchmark::kMillisecond);

template <typename T>
void BM_BilinearSample(benchmark::State& state) {
  const core::MapView v = F().map->RegistrationView();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(700.0, 2300.0);
  std::vector<T> rows(4096), cols(4096);
  for (size_t k = 0; k < rows.size(); ++k) {
    rows[k] = T(u(rng));
    cols[k] = T(u(rng));
  }
  for (auto _ : state) {
    T sum(0.0);
    for (size_t k = 0; k < rows.size(); ++k) {
      sum += core::BilinearSample(v.data, v.rows, v.cols, v.stride, rows[k], cols[k]);
    }
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * rows.size());
}
BENCHMARK_TEMPLATE(BM_BilinearSample, double);
BENCHMARK_TEMPLATE(BM_BilinearSample, ceres::Jet<double, 2>);

void BM_DirectCostGradient(benchmark::State& state) {
  factors::ObjectiveInputs in;
  in.pixels = &F().pixels;
  in.map = F().map->RegistrationView();
  in.num_parameters = 3;
  const auto f = factors::MakeObjective("dro_cubic", in);
  const double x[3] = {0.3, 0.0, 0.0};
  double cost = 0.0, grad[3];
  for (auto _ : state) {
    f->Evaluate(x, &cost, grad);
    benchmark::DoNotOptimize(cost);
  }
  state.counters["pixels"] = F().pixels.num_pixels();
}
BENCHMARK(BM_DirectCostGradient)->Unit(benchmark::kMillisecond);

void BM_MapUpdate(benchmark::State& state) {
  core::LocalMap map(MapConfig(static_cast<int>(state.range(0))));
  const core::PlacedScan p = Place(F().pre, core::Pose2{});
  map.Update(p, core::Pose2{});
  for (auto _ : state) map.Update(p, core::Pose2{});
}
BENCHMARK(BM_MapUpdate)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
