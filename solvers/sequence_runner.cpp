#include "solvers/sequence_runner.hpp"

#include <algorithm>
#include <chrono>
#include <optional>

#include "core/error.hpp"

namespace threedro::solvers {

size_t SelectedScans(const core::Sequence& seq, const SequenceRunOptions& options) {
  return options.max_scans > 0 ? std::min(seq.num_scans(), options.max_scans) : seq.num_scans();
}

SequenceRunStats RunSequence(const core::Sequence& seq, DroPipeline* dro,
                             const SequenceRunOptions& options,
                             const std::function<void(const FedScan&)>& before_process,
                             const std::function<void(const SkippedScan&)>& on_skip) {
  using Clock = std::chrono::steady_clock;
  auto seconds = [](Clock::time_point a) {
    return std::chrono::duration<double>(Clock::now() - a).count();
  };
  SequenceRunStats stats;
  const size_t n = SelectedScans(seq, options);
  const auto t0 = Clock::now();
  // One scan of look-ahead: the IMU window of a scan followed by unreadable ones reaches the next
  // readable scan.
  ScanStream stream(seq, n, options.faults, options.prefetch);
  size_t reported = 0;
  auto next = [&](double* decode_s) {
    const auto t = Clock::now();
    std::optional<StreamedScan> s = stream.Next();
    *decode_s = seconds(t);
    for (; reported < stream.skipped().size(); ++reported) {
      if (on_skip) on_skip(stream.skipped()[reported]);
    }
    return s;
  };
  double cur_decode_s = 0.0, next_decode_s = 0.0;
  core::Time_us prev_first_us = 0;
  bool first = true;
  for (std::optional<StreamedScan> cur = next(&cur_decode_s); cur;) {
    std::optional<StreamedScan> ahead = next(&next_decode_s);
    const core::RadarScan& scan = cur->scan;
    std::vector<core::ImuSample> imu;
    if (options.use_imu) {
      const core::Time_us from = first ? scan.azimuth_times_us.front() : prev_first_us;
      core::Time_us to = scan.azimuth_times_us.back();
      if (ahead && ahead->skipped_before > 0) {
        to = std::max(to, ahead->scan.azimuth_times_us.front());
      }
      imu = seq.ImuBetween(from, to);
    }
    first = false;
    prev_first_us = scan.azimuth_times_us.front();
    if (before_process) before_process({cur->index, &scan, cur_decode_s});
    dro->Process(scan, imu);
    ++stats.num_processed;
    cur = std::move(ahead);
    cur_decode_s = next_decode_s;
  }
  if (first && !stream.skipped().empty()) {  // every scan was skipped
    throw core::DataError(seq.dir(), 0, "no readable radar scan");
  }
  dro->Finish();
  stats.skipped = stream.skipped();
  stats.wall_s = seconds(t0);
  return stats;
}

}  // namespace threedro::solvers
