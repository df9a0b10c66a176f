#include "core/io/scan_prefetcher.hpp"

#include <utility>

namespace threedro::core {

ScanPrefetcher::ScanPrefetcher(const Sequence& seq, bool background) : seq_(seq) {
  if (background) worker_ = std::thread([this] { Worker(); });
}

ScanPrefetcher::~ScanPrefetcher() {
  if (!worker_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  worker_.join();
}

void ScanPrefetcher::Worker() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    cv_.wait(lock, [this] { return stop_ || state_ == State::kRequested; });
    if (stop_) return;
    state_ = State::kBusy;
    const size_t i = index_;
    lock.unlock();
    std::exception_ptr error;
    try {
      seq_.LoadScan(i, &slot_);
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    error_ = error;
    state_ = State::kReady;
    cv_.notify_all();
  }
}

void ScanPrefetcher::Load(size_t i, RadarScan* out) {
  if (!worker_.joinable()) {
    seq_.LoadScan(i, out);
    return;
  }
  std::exception_ptr error;
  bool have = false;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    if (state_ != State::kIdle) {
      // Wait for the decode in flight (ours or one to discard): the slot is the worker's until
      // then.
      cv_.wait(lock, [this] { return state_ == State::kReady; });
      if (index_ == i) {
        have = true;
        error = error_;
        if (!error) std::swap(*out, slot_);
      }
      error_ = nullptr;
      state_ = State::kIdle;
    }
  }
  if (!have) {
    try {
      seq_.LoadScan(i, out);
    } catch (...) {
      error = std::current_exception();
    }
  }
  if (i + 1 < seq_.num_scans()) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      index_ = i + 1;
      state_ = State::kRequested;
    }
    cv_.notify_all();
  }
  if (error) std::rethrow_exception(error);
}

}  // namespace threedro::core
