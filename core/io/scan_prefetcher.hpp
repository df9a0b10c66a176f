// Reads a sequence's scans with the next one decoded on a background thread: PNG decoding is
// zlib-bound (about 9 ms of a Boreas-RT scan on one core) and cannot be split, but it can run
// while the caller processes the previous scan. The scans and errors are exactly those of
// Sequence::LoadScan.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>

#include "core/io/sequence.hpp"

namespace threedro::core {

class ScanPrefetcher {
 public:
  // background = false: no thread, Load is Sequence::LoadScan. The sequence must outlive this.
  explicit ScanPrefetcher(const Sequence& seq, bool background = true);
  ~ScanPrefetcher();
  ScanPrefetcher(const ScanPrefetcher&) = delete;
  ScanPrefetcher& operator=(const ScanPrefetcher&) = delete;

  // Scan i into *out, as seq.LoadScan(i, out) (same DataError for an unreadable scan,
  // std::out_of_range past the end), then starts decoding scan i + 1. When i is the scan being
  // prefetched this only waits for it; *out's buffers are handed to the next decode, so keep
  // passing the same RadarScan.
  void Load(size_t i, RadarScan* out);

 private:
  enum class State { kIdle, kRequested, kBusy, kReady };
  void Worker();

  const Sequence& seq_;
  std::mutex mutex_;
  std::condition_variable cv_;
  State state_ = State::kIdle;
  bool stop_ = false;
  size_t index_ = 0;  // the scan requested / being decoded / decoded
  RadarScan slot_;    // touched only by the worker while kRequested / kBusy
  std::exception_ptr error_;
  std::thread worker_;
};

}  // namespace threedro::core
