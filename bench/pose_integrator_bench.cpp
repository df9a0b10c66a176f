// SE(3) pose integration cost per radar scan (4 Hz scans, 200 Hz gyro: ~50 steps per scan), the
// paper's "< 1 ms per scan on one CPU core" stage. Reported in docs/3dro.md.
#include <benchmark/benchmark.h>

#include <cmath>

#include "solvers/pose_integrator.hpp"

namespace {

using threedro::core::ImuSample;
using threedro::core::Time_us;
using threedro::core::VelocityRecord;

struct Inputs {
  std::vector<VelocityRecord> records;
  std::vector<ImuSample> imu;
};

Inputs MakeInputs(int num_scans) {
  Inputs in;
  const Time_us t0 = 1'700'000'000'000'000;
  for (int i = 0; i < num_scans; ++i) {
    VelocityRecord r;
    r.scan_us = t0 + i * 250'000;
    r.first_azimuth_us = r.scan_us;
    r.last_azimuth_us = r.scan_us + 249'375;
    r.v_mps = Eigen::Vector3d(10.0 + std::sin(0.01 * i), 0.1 * std::cos(0.02 * i), 0.0);
    in.records.push_back(r);
  }
  for (Time_us t = t0 - 10'000; t <= in.records.back().scan_us + 10'000; t += 5'000) {
    ImuSample s;
    s.t_us = t;
    const double x = 1e-6 * static_cast<double>(t - t0);
    s.gyro_radps =
        Eigen::Vector3d(0.01 * std::sin(3 * x), 0.02 * std::cos(2 * x), 0.2 * std::sin(0.1 * x));
    in.imu.push_back(s);
  }
  return in;
}

// The whole stage as `run` calls it: rotate, bias, v_z model, integrate.
void BM_IntegratePoses(benchmark::State& state) {
  const Inputs in = MakeInputs(static_cast<int>(state.range(0)));
  threedro::solvers::PoseIntegratorConfig config;
  const Eigen::Matrix3d C = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  for (auto _ : state) {
    auto res = threedro::solvers::IntegratePoses(in.records, in.imu, C, config);
    benchmark::DoNotOptimize(res.poses.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.counters["us_per_scan"] = benchmark::Counter(
      static_cast<double>(state.range(0)) * state.iterations(),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert, benchmark::Counter::kIs1000);
}
BENCHMARK(BM_IntegratePoses)->Arg(400)->Arg(4000)->Unit(benchmark::kMillisecond);

// The integration loop alone (gyro already in the radar frame and bias-free).
void BM_IntegrateVelocities(benchmark::State& state) {
  const Inputs in = MakeInputs(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    auto res = threedro::solvers::IntegrateVelocities(in.records, in.imu);
    benchmark::DoNotOptimize(res.poses.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_IntegrateVelocities)->Arg(4000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
