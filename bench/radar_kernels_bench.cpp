// Radar kernels on a Boreas-RT-sized scan (400 azimuths x 6848 bins): GP chirp interpolation,
// full preprocessing, and Doppler factor evaluations (value and autodiff gradient).
#include <benchmark/benchmark.h>

#include <random>

#include "core/radar/gp_interpolation.hpp"
#include "core/radar/preprocess.hpp"
#include "factors/doppler_factor.hpp"

namespace {

using threedro::core::MatrixXfRow;
using threedro::core::RadarScan;

// Noise floor plus a few hundred bright returns, alternating chirps as on Boreas-RT.
const RadarScan& BenchScan() {
  static const RadarScan scan = [] {
    RadarScan s;
    const int rows = 400, bins = 6848;
    s.source = "bench";
    s.resolution_m = 0.04381;
    s.range_offset_m = -0.31;
    s.byte10_meaning = threedro::core::RadarByte10::kChirp;
    s.power.resize(rows, bins);
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> noise(0.0f, 0.15f);
    std::uniform_int_distribution<int> bin(100, 4500);
    for (int i = 0; i < rows; ++i) {
      s.azimuth_times_us.push_back(625 * i);
      s.encoders.push_back(static_cast<std::uint16_t>(7 + 14 * i));
      s.azimuths_rad.push_back((7 + 14 * i) * 2.0 * M_PI / 5600.0);
      s.byte10.push_back(i % 2 == 0 ? 0 : 255);
      for (int c = 0; c < bins; ++c) s.power(i, c) = noise(rng);
      for (int k = 0; k < 20; ++k) {
        const int b = bin(rng);
        for (int d = -2; d <= 2; ++d) s.power(i, b + d) = 0.9f;
      }
    }
    return s;
  }();
  return scan;
}

void BM_GpInterpolateOneChirp(benchmark::State& state) {
  const RadarScan& s = BenchScan();
  const threedro::core::GpChirpInterpolator gp;
  MatrixXfRow out;
  for (auto _ : state) {
    gp.Interpolate(s.power, 0, 0.1f, 99, 4573, &out);  // the 4-200 m window
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_GpInterpolateOneChirp)->Unit(benchmark::kMillisecond);

void BM_PreprocessDoppler(benchmark::State& state) {
  const RadarScan& s = BenchScan();
  for (auto _ : state) {
    auto p = threedro::core::Preprocess(s);
    benchmark::DoNotOptimize(p.image.data());
  }
}
BENCHMARK(BM_PreprocessDoppler)->Unit(benchmark::kMillisecond);

void BM_PreprocessDopplerReused(benchmark::State& state) {
  const RadarScan& s = BenchScan();
  threedro::core::PreprocessedScan p;
  for (auto _ : state) {
    threedro::core::Preprocess(s, {}, &p);
    benchmark::DoNotOptimize(p.image.data());
  }
}
BENCHMARK(BM_PreprocessDopplerReused)->Unit(benchmark::kMillisecond);

void BM_PreprocessSingleChirp(benchmark::State& state) {
  RadarScan s = BenchScan();
  s.byte10_meaning = threedro::core::RadarByte10::kValid;
  for (auto _ : state) {
    auto p = threedro::core::Preprocess(s);
    benchmark::DoNotOptimize(p.image.data());
  }
}
BENCHMARK(BM_PreprocessSingleChirp)->Unit(benchmark::kMillisecond);

const threedro::core::PreprocessedScan& BenchPreprocessed() {
  static const auto p = threedro::core::Preprocess(BenchScan());
  return p;
}

void BM_DopplerFactorBuild(benchmark::State& state) {
  const auto& p = BenchPreprocessed();
  for (auto _ : state) {
    threedro::factors::DopplerFactor f(p);
    benchmark::DoNotOptimize(f.num_pixels());
  }
}
BENCHMARK(BM_DopplerFactorBuild)->Unit(benchmark::kMillisecond);

void BM_DopplerFactorGradient(benchmark::State& state) {
  const auto& p = BenchPreprocessed();
  threedro::factors::DopplerFactorConfig config;
  config.interpolation = state.range(0) == 0 ? threedro::factors::RangeInterpolation::kLinear
                                             : threedro::factors::RangeInterpolation::kCubic;
  const threedro::factors::DopplerFactor f(p, config);
  std::unique_ptr<ceres::FirstOrderFunction> fn(
      threedro::factors::MakeDopplerFirstOrderFunction(&f));
  const double v[2] = {3.3, 0.4};
  double cost, grad[2];
  for (auto _ : state) {
    fn->Evaluate(v, &cost, grad);
    benchmark::DoNotOptimize(cost);
  }
  state.counters["pixels"] = f.num_pixels();
}
BENCHMARK(BM_DopplerFactorGradient)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
