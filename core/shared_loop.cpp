#include "core/shared_loop.hpp"

namespace threedro::core {

void SharedLoop::RunChunks(const Body& body, int slot) {
  for (int c = next_.fetch_add(1); c < num_chunks_; c = next_.fetch_add(1)) {
    try {
      body(c, slot);
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!error_) error_ = std::current_exception();
      next_.store(num_chunks_);  // hand out nothing more
      return;
    }
  }
}

void SharedLoop::Run(int num_chunks, const Body& body) {
  if (num_chunks <= 0) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    body_ = &body;
    num_chunks_ = num_chunks;
    next_.store(0);
    error_ = nullptr;
    ++generation_;
  }
  cv_.notify_all();
  RunChunks(body, 0);
  std::exception_ptr error;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    body_ = nullptr;  // a helper arriving now finds nothing to join
    cv_.wait(lock, [&] { return helpers_inside_ == 0; });
    std::swap(error, error_);
  }
  if (error) std::rethrow_exception(error);
}

void SharedLoop::HelpUntilStopped() {
  std::unique_lock<std::mutex> lock(mutex_);
  std::uint64_t seen = 0;
  for (;;) {
    cv_.wait(lock, [&] { return stop_ || (body_ != nullptr && generation_ != seen); });
    if (stop_) {
      stop_ = false;  // consumed: the next HelpUntilStopped waits again
      return;
    }
    seen = generation_;
    const Body* body = body_;
    ++helpers_inside_;
    lock.unlock();
    RunChunks(*body, 1);
    lock.lock();
    --helpers_inside_;
    cv_.notify_all();
  }
}

void SharedLoop::Stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
}

}  // namespace threedro::core
