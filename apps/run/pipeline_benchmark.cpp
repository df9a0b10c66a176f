#include "apps/run/pipeline_benchmark.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <sstream>

#include "apps/run/odometry_engine.hpp"
#include "apps/run/run_config.hpp"
#include "apps/run/run_results.hpp"
#include "core/error.hpp"
#include "core/eval/odometry_evaluation.hpp"
#include "core/eval/velocity_metrics.hpp"
#include "solvers/dro_pipeline.hpp"
#include "solvers/pose_integrator.hpp"

namespace threedro::apps {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a) {
  return std::chrono::duration<double>(Clock::now() - a).count();
}

StageTiming Summarise(const std::string& name, const std::vector<double>& seconds) {
  StageTiming t;
  t.name = name;
  if (seconds.empty()) return t;
  std::vector<double> ms(seconds.size());
  for (size_t i = 0; i < seconds.size(); ++i) ms[i] = 1e3 * seconds[i];
  t.median_ms = Quantile(ms, 0.5);
  t.p99_ms = Quantile(ms, 0.99);
  t.max_ms = *std::max_element(ms.begin(), ms.end());
  double sum = 0.0;
  for (double s : seconds) sum += s;
  t.total_s = sum;
  t.mean_ms = 1e3 * sum / seconds.size();
  return t;
}

// ordered_json keeps the keys in the order written here; NaN and Inf are written as null.
nlohmann::ordered_json KittiJson(const KittiFigures& k) {
  nlohmann::ordered_json j;
  j["available"] = k.available;
  j["t_err_percent"] = k.available ? k.t_err_percent : NAN;
  j["r_err_deg_per_100m"] = k.available ? k.r_err_deg_per_100m : NAN;
  j["num_segments"] = k.num_segments;
  j["note"] = k.note;
  return j;
}

}  // namespace

const StageTiming* PipelineBenchmarkResult::Stage(const std::string& name) const {
  for (const auto& s : stages) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const double pos = std::clamp(q, 0.0, 1.0) * (v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - lo) * (v[hi] - v[lo]);
}

double PeakRssMb() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmHWM:", 0) == 0) {
      std::istringstream s(line.substr(6));
      double kb = 0.0;
      if (s >> kb) return kb / 1024.0;
    }
  }
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;  // Linux: kilobytes
}

PipelineBenchmarkResult RunPipelineBenchmark(const core::Sequence& seq,
                                             const PipelineBenchmarkOptions& options) {
  if (options.threads < 1) throw core::ConfigError("bench: --threads must be >= 1");
  cv::setNumThreads(options.threads > 1 ? options.threads : 0);
  PipelineBenchmarkResult out;
  out.sequence = seq.name();
  out.threads = options.threads;

  RunConfig config;
  config.dro = options.dro;
  config.se3 = options.integration;
  config.threads = options.threads;
  config.faults.corrupt_scan = CorruptScanPolicy::kFail;  // a benchmark runs every scan or none
  // As run: a gyro without calibration is an error, not an identity rotation.
  OdometryEngine engine(config, seq);

  std::vector<double> decode_s;
  SequenceRunOptions feed;
  feed.max_scans = options.max_scans;
  feed.faults = config.faults;
  feed.prefetch = options.threads > 1;
  const auto t0 = Clock::now();
  engine.RunSequence(seq, feed, [&](const FedScan& f) {
    if (decode_s.empty()) {
      out.num_azimuths = f.scan->num_azimuths();
      out.num_bins = f.scan->num_bins();
    }
    if (decode_s.size() <= f.index) decode_s.resize(f.index + 1, 0.0);
    decode_s[f.index] = f.decode_s;
  });
  const RunResults& collected = engine.results();
  const std::vector<solvers::ScanResult>& results = collected.scans();

  // SE(3) integration: one pass over the sequence.
  auto t = Clock::now();
  solvers::IntegrationResult se3;
  const bool have_se3 = seq.has_imu() && !results.empty();
  if (have_se3) se3 = engine.Integrate();
  const double integrate_s = Seconds(t);
  out.wall_s = Seconds(t0);
  out.mode = solvers::DroModeName(engine.pipeline().mode());
  out.num_scans = results.size();
  out.scans_per_second = out.wall_s > 0 ? out.num_scans / out.wall_s : 0.0;

  const size_t m = results.size();
  std::vector<double> pre(m), setup(m), solve(m), map(m), integ(m), total(m);
  std::vector<double> iters(m);
  double evaluations = 0.0;
  for (size_t k = 0; k < m; ++k) {
    const solvers::ScanResult& r = results[k];
    pre[k] = r.times.preprocess_s;
    setup[k] = r.times.setup_s;
    solve[k] = r.times.solve_s;
    map[k] = r.times.map_s;
    integ[k] = m > 0 ? integrate_s / m : 0.0;
    const double dec = r.index < decode_s.size() ? decode_s[r.index] : 0.0;
    total[k] = dec + pre[k] + setup[k] + solve[k] + map[k] + integ[k];
    ScanStageTimes st;
    st.index = r.index;
    st.decode_ms = 1e3 * dec;
    st.preprocess_ms = 1e3 * pre[k];
    st.setup_ms = 1e3 * setup[k];
    st.solve_ms = 1e3 * solve[k];
    st.map_ms = 1e3 * map[k];
    st.total_ms = 1e3 * total[k];
    st.iterations = r.solve.iterations;
    st.evaluations = r.solve.evaluations;
    st.degraded = r.degraded;
    st.zero_init = r.zero_init;
    out.scans.push_back(st);
    iters[k] = r.solve.iterations;
    evaluations += r.solve.evaluations;
    out.iterations_max = std::max(out.iterations_max, r.solve.iterations);
    out.num_degraded += r.degraded ? 1 : 0;
  }
  out.stages.push_back(Summarise("decode", decode_s));
  out.stages.push_back(Summarise("preprocess", pre));
  out.stages.push_back(Summarise("setup", setup));
  out.stages.push_back(Summarise("solve", solve));
  out.stages.push_back(Summarise("map", map));
  out.stages.push_back(Summarise("integrate", integ));
  out.stages.back().amortised = true;
  out.stages.back().total_s = integrate_s;
  out.stages.push_back(Summarise("total", total));
  if (m > 0) {
    double sum = 0.0;
    for (double x : iters) sum += x;
    out.iterations_mean = sum / m;
    out.iterations_median = Quantile(iters, 0.5);
    out.evaluations_mean = evaluations / m;
  }
  out.peak_rss_mb = PeakRssMb();

  if (options.evaluate && seq.has_ground_truth() && m > 0) {
    const auto& gt = seq.ground_truth();
    out.se2 = EvaluateKitti(gt, collected.se2_poses(), core::OdometryMode::kSE2, seq.name());
    if (have_se3) {
      out.se3 = EvaluateKitti(gt, se3.poses, core::OdometryMode::kSE3, seq.name());
    } else {
      out.se3.note = "no IMU: no SE(3) integration";
    }
    try {
      // Judged at mid-scan, the time a scan's velocity stands for (core/eval/velocity_metrics.hpp).
      core::VelocityMetricsOptions vopt;
      vopt.at = core::VelocityJudgeTime::kMidScan;
      const core::VelocityErrorStats v =
          core::EvaluateVelocity(have_se3 ? se3.velocities : collected.velocities(), gt, vopt);
      out.velocity_available = true;
      out.velocity_rmse_mps = v.rmse_mps;
      out.velocity_rmse_planar_mps = std::hypot(v.rmse_mps.x(), v.rmse_mps.y());
      out.velocity_num_used = v.num_used;
    } catch (const core::DataError& e) {
      out.velocity_note = e.what();
    }
  } else {
    const std::string why = options.evaluate ? "no ground truth" : "evaluation off";
    out.se2.note = out.se3.note = out.velocity_note = why;
  }
  return out;
}

std::string PipelineBenchmarkJson(const PipelineBenchmarkResult& r) {
  nlohmann::ordered_json j;
  j["sequence"] = r.sequence;
  j["mode"] = r.mode;
  j["num_scans"] = r.num_scans;
  j["num_azimuths"] = r.num_azimuths;
  j["num_bins"] = r.num_bins;
  j["threads"] = r.threads;
  j["wall_s"] = r.wall_s;
  j["scans_per_second"] = r.scans_per_second;
  nlohmann::ordered_json& stages = j["stages"] = nlohmann::ordered_json::object();
  for (const StageTiming& s : r.stages) {
    stages[s.name] = {{"median_ms", s.median_ms}, {"p99_ms", s.p99_ms},
                      {"mean_ms", s.mean_ms},     {"max_ms", s.max_ms},
                      {"total_s", s.total_s},     {"amortised", s.amortised}};
  }
  j["iterations"] = {
      {"mean", r.iterations_mean}, {"median", r.iterations_median}, {"max", r.iterations_max}};
  j["evaluations_mean"] = r.evaluations_mean;
  j["num_degraded"] = r.num_degraded;
  j["peak_rss_mb"] = r.peak_rss_mb;
  j["se2"] = KittiJson(r.se2);
  j["se3"] = KittiJson(r.se3);
  nlohmann::ordered_json& v = j["velocity"];
  v["available"] = r.velocity_available;
  if (r.velocity_available) {
    v["rmse_mps"] = {r.velocity_rmse_mps.x(), r.velocity_rmse_mps.y(), r.velocity_rmse_mps.z()};
    v["rmse_planar_mps"] = r.velocity_rmse_planar_mps;
  } else {
    v["rmse_mps"] = nullptr;
    v["rmse_planar_mps"] = nullptr;
  }
  v["num_used"] = r.velocity_num_used;
  v["note"] = r.velocity_note;
  // Paths are bytes, not necessarily UTF-8: invalid sequences become U+FFFD.
  return j.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
}

std::string PipelineBenchmarkScansCsv(const PipelineBenchmarkResult& r) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(3);
  o << "scan,decode_ms,preprocess_ms,setup_ms,solve_ms,map_ms,total_ms,iterations,evaluations,"
       "degraded,zero_init\n";
  for (const ScanStageTimes& s : r.scans) {
    o << s.index << ',' << s.decode_ms << ',' << s.preprocess_ms << ',' << s.setup_ms << ','
      << s.solve_ms << ',' << s.map_ms << ',' << s.total_ms << ',' << s.iterations << ','
      << s.evaluations << ',' << (s.degraded ? 1 : 0) << ',' << (s.zero_init ? 1 : 0) << '\n';
  }
  return o.str();
}

std::string PipelineBenchmarkText(const PipelineBenchmarkResult& r) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(2);
  o << r.sequence << ": " << r.num_scans << " scans of " << r.num_azimuths << " x " << r.num_bins
    << " bins, mode " << r.mode << ", " << r.threads << " thread(s), " << r.wall_s << " s wall, "
    << r.scans_per_second << " scans/s\n";
  o << "stage          median ms    p99 ms   mean ms\n";
  for (const auto& s : r.stages) {
    o << std::left << std::setw(12) << s.name << std::right << std::setw(12) << s.median_ms
      << std::setw(10) << s.p99_ms << std::setw(10) << s.mean_ms
      << (s.amortised ? "  (amortised)" : "") << "\n";
  }
  o << "ceres iterations per scan: mean " << r.iterations_mean << ", median " << r.iterations_median
    << ", max " << r.iterations_max << "; objective evaluations per scan " << r.evaluations_mean
    << "; degraded " << r.num_degraded << "\npeak RSS " << r.peak_rss_mb << " MB\n";
  o << std::setprecision(4);
  for (const auto* k : {&r.se2, &r.se3}) {
    o << (k == &r.se2 ? "SE(2)" : "SE(3)") << " KITTI: ";
    if (k->available) {
      o << k->t_err_percent << " %, " << k->r_err_deg_per_100m << " deg/100 m (" << k->num_segments
        << " segments)\n";
    } else {
      o << "n/a (" << k->note << ")\n";
    }
  }
  o << "velocity RMSE at mid-scan: ";
  if (r.velocity_available) {
    o << "x " << r.velocity_rmse_mps.x() << ", y " << r.velocity_rmse_mps.y() << ", z "
      << r.velocity_rmse_mps.z() << ", planar " << r.velocity_rmse_planar_mps << " m/s ("
      << r.velocity_num_used << " scans)\n";
  } else {
    o << "n/a (" << r.velocity_note << ")\n";
  }
  return o.str();
}

}  // namespace threedro::apps
